//! User-defined systems (`data/systems/`) through the command line: the paper's two
//! models written in the general form give the built-in models' numbers, a Floquet map
//! integrated by the engine (the path of systems the fixed-size kernels do not take)
//! agrees with the kernels' map, and every subcommand runs on every shipped system.

use serde_json::Value;
use std::path::PathBuf;
use std::process::Command;

fn case(dir: &str, name: &str) -> String {
    crate::common::data(dir)
        .join(format!("{name}.json"))
        .to_string_lossy()
        .into_owned()
}

fn geardyn(args: &[&str]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_geardyn"))
        .args(args)
        .output()
        .expect("geardyn runs")
}

fn run_json(args: &[&str]) -> Value {
    let mut all = args.to_vec();
    all.extend(["--format", "json"]);
    let out = geardyn(&all);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("stdout is JSON")
}

fn num(v: &Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

/// Both files of `name` with the same `--set`s and extra arguments.
fn both(cmd: &str, name: &str, args: &[&str]) -> (Value, Value) {
    let run = |dir: &str| {
        let file = case(dir, name);
        let mut all = vec![cmd, file.as_str()];
        all.extend_from_slice(args);
        run_json(&all)
    };
    (run("paper"), run("systems"))
}

/// The check: simulate p_a, branch special points and jumps of the general
/// form equal the built-in model's to 1e-12. `--set eps=...` on the general files uses
/// the paper's names (one mesh), so the comparison also shows they mean the same.
#[test]
fn the_paper_models_in_the_general_form_give_the_same_numbers() {
    for (name, eps, range) in [
        ("fig04", "eps=0.1", ["0.3", "1.6"]),
        ("fig11", "eps=0.2", ["0.3", "1.6"]),
    ] {
        for w in ["omega=0.7", "omega=1.2"] {
            let (a, b) = both("simulate", name, &["--set", eps, "--set", w]);
            for key in ["p_a", "p_m", "p_max", "p_min"] {
                let (x, y) = (num(&a["steady"][key]), num(&b["steady"][key]));
                assert!((x - y).abs() <= 1e-12, "{name} {w} {key}: {x} vs {y}");
            }
        }
        let args = ["--set", eps, "--from", range[0], "--to", range[1]];
        let (a, b) = both("branch", name, &args);
        let (sa, sb) = (
            a["special_points"].as_array().unwrap(),
            b["special_points"].as_array().unwrap(),
        );
        assert!(!sa.is_empty(), "{name}: the branch has special points");
        assert_eq!(sa.len(), sb.len(), "{name}: special points");
        for (x, y) in sa.iter().zip(sb) {
            assert_eq!(x["kind"], y["kind"], "{name}");
            let (wx, wy) = (num(&x["omega"]), num(&y["omega"]));
            assert!(
                (wx - wy).abs() <= 1e-12,
                "{name} {}: {wx} vs {wy}",
                x["kind"]
            );
        }
        let (a, b) = both("jumps", name, &args);
        let (ja, jb) = (
            a["jumps"].as_array().unwrap(),
            b["jumps"].as_array().unwrap(),
        );
        assert!(!ja.is_empty(), "{name}: jumps");
        assert_eq!(ja.len(), jb.len(), "{name}: jumps");
        for (x, y) in ja.iter().zip(jb) {
            assert_eq!(x["kind"], y["kind"]);
            for key in ["omega", "p_a_before", "p_a_after"] {
                let (u, v) = (num(&x[key]), num(&y[key]));
                assert!((u - v).abs() <= 1e-12, "{name} jump {key}: {u} vs {v}");
            }
        }
    }
}

/// A gearbox map is integrated by the engine on the frozen contact region, the paper's
/// by the fixed-size Magnus kernels: two integrators, one spectral radius (to the
/// maps' tolerance), on Fig. 4's pair in drive contact.
#[test]
fn an_engine_integrated_map_agrees_with_the_kernels() {
    let args = [
        "--x",
        "omega:0.4:2.6:9",
        "--y",
        "eps:0:0.6:5",
        "--no-boundaries",
    ];
    let (a, b) = both("floquet-map", "fig04", &args);
    let (ra, rb) = (
        a["spectral_radius"].as_array().unwrap(),
        b["spectral_radius"].as_array().unwrap(),
    );
    assert_eq!(ra.len(), 5);
    let mut unstable = 0;
    for (row_a, row_b) in ra.iter().zip(rb) {
        for (x, y) in row_a
            .as_array()
            .unwrap()
            .iter()
            .zip(row_b.as_array().unwrap())
        {
            let (x, y) = (num(x), num(y));
            assert!((x - y).abs() <= 1e-8 * x.max(1.0), "radius {x} vs {y}");
            unstable += usize::from(x > 1.0);
        }
    }
    // the grid crosses the principal tongue at W = 2
    assert!(
        unstable > 0,
        "no unstable point: the comparison saw no tongue"
    );
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("geardyn-systems-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir.join(name)
}

/// Every subcommand on every shipped system, on small work: exit 0 and a document
/// whose status is ok. The two-stage train (period 2 base periods, four DOFs, two varying
/// meshes: the general Magnus path) gets the shortest ranges.
#[test]
fn every_subcommand_runs_on_every_shipped_system() {
    let cases = [
        ("fig04", "eps:0:0.2:2", "mesh1"),
        ("fig11", "eps:0:0.2:2", "mesh1"),
        ("contact-ratio", "mesh1.contact_ratio:1.4:1.8:2", "mesh1"),
        ("asymmetric", "eps:0:0.2:2", "mesh1"),
        ("two-stage", "mesh1.eps:0:0.2:2", "stage1"),
    ];
    for (name, my, coord) in cases {
        let file = case("systems", name);
        let f = file.as_str();
        let short = name == "two-stage";
        let (w0, w1) = if short {
            ("0.30", "0.34")
        } else {
            ("0.5", "0.9")
        };
        let sim = run_json(&["simulate", f]);
        assert!(num(&sim["steady"]["p_a"]).is_finite(), "{name}: simulate");
        let sweep = run_json(&["sweep", f, "--from", w0, "--to", w1, "--step", "0.02"]);
        assert!(!sweep["up"].as_array().unwrap().is_empty(), "{name}: sweep");
        let branch = run_json(&["branch", f, "--from", w0, "--to", w1]);
        assert_eq!(branch["status"], "completed", "{name}: branch");
        let jumps = run_json(&["jumps", f, "--from", w0, "--to", w1]);
        assert!(jumps["jumps"].is_array(), "{name}: jumps");
        let map = run_json(&["floquet-map", f, "--x", "omega:0.4:2:3", "--y", my]);
        assert!(map["spectral_radius"].is_array(), "{name}: floquet-map");
        let grid = [
            "--x",
            &format!("omega:{w0}:{w1}:2"),
            "--y",
            my,
            "--no-curves",
        ];
        let mut chart = vec!["chart", f];
        chart.extend_from_slice(&grid);
        let whole = run_json(&chart);
        assert!(
            whole["rows"].is_array() || whole["cells"].is_array(),
            "{name}: chart"
        );
        let shards: Vec<String> = (1..=2)
            .map(|k| {
                let out = tmp(&format!("{name}-{k}.json"));
                let mut a = chart.clone();
                let shard = format!("{k}/2");
                let o = out.to_string_lossy().into_owned();
                a.extend(["--shard", &shard, "--out", &o]);
                let r = geardyn(&a);
                assert!(
                    r.status.success(),
                    "{name} shard {k}: {}",
                    String::from_utf8_lossy(&r.stderr)
                );
                o
            })
            .collect();
        let merged = run_json(&["merge", &shards[0], &shards[1]]);
        assert_eq!(
            merged["rows"], whole["rows"],
            "{name}: merged shards = one run"
        );
        let basins = run_json(&[
            "basins",
            f,
            "--omega",
            w0,
            "--x",
            &format!("{coord}:-1:1:3"),
            "--y",
            &format!("d{coord}:-0.5:0.5:2"),
        ]);
        assert!(basins["attractors"].is_array(), "{name}: basins");
    }
}

/// The folds `(kind, W)` of `jumps` on the two-stage train over `[from, to]`, with
/// `--set`s.
fn two_stage_jumps(from: &str, to: &str, sets: &[&str]) -> Vec<(String, f64)> {
    let f = case("systems", "two-stage");
    let mut args = vec!["jumps", f.as_str(), "--from", from, "--to", to];
    for s in sets {
        args.extend(["--set", s]);
    }
    let doc = run_json(&args);
    doc["jumps"]
        .as_array()
        .unwrap()
        .iter()
        .map(|j| (j["kind"].as_str().unwrap().to_string(), num(&j["omega"])))
        .collect()
}

/// `jumps` on the two-stage train reports the primary resonances of both meshes: each
/// pair of folds is found again with only that mesh excited (the other's stiffness
/// variation and transmission error off), within the shift the coupling through the
/// other mesh's variation makes, and is absent with only the other mesh excited. Each
/// pair sits below the linear resonance it softens: stage 1 (at W) on the third mode,
/// stage 2 (at W / 2) on the first, so its W is near twice that mode's frequency.
#[test]
fn two_stage_jumps_are_both_meshes_primary_resonances() {
    let only1 = ["mesh2.eps=0", "mesh2.te=0"];
    let only2 = ["mesh1.eps=0", "mesh1.te=0"];
    let sys = geardyn_model::GearSystem::new(
        &geardyn_model::Case::load(case("systems", "two-stage"))
            .unwrap()
            .params,
    )
    .unwrap();
    let modes = sys.natural_frequencies();
    for (from, to, excited, other, linear) in [
        ("0.95", "1.2", &only1, &only2, modes[2]),
        ("0.28", "0.42", &only2, &only1, 2.0 * modes[0]),
    ] {
        let full = two_stage_jumps(from, to, &[]);
        let alone = two_stage_jumps(from, to, excited);
        assert_eq!(full.len(), 2, "[{from}, {to}]: {full:?}");
        assert_eq!(alone.len(), 2, "[{from}, {to}] one mesh excited: {alone:?}");
        for ((kind, w), (kind1, w1)) in full.iter().zip(&alone) {
            assert_eq!(kind, kind1);
            assert!((w - w1).abs() < 2e-3, "{kind}: {w} (both) vs {w1} (alone)");
            // a softening jump: below the linear resonance, within 25 %
            assert!(
                *w < linear && *w > 0.75 * linear,
                "{kind} at {w}, mode at {linear}"
            );
        }
        let up = full.iter().find(|j| j.0 == "up_sweep").unwrap().1;
        let down = full.iter().find(|j| j.0 == "down_sweep").unwrap().1;
        assert!(
            down < up,
            "the hysteresis: jump down {down} below jump up {up}"
        );
        let none = two_stage_jumps(from, to, other);
        assert!(
            none.is_empty(),
            "[{from}, {to}] other mesh excited: {none:?}"
        );
    }
}

/// The Floquet map of the two-stage train (integrated by the engine) labels its tongues
/// in the system frequency W / 2 and gives each `center` in W: the label's resonance
/// from the document's natural frequencies times 2, and the traced curve comes near it;
/// principal and combination tongues both appear.
#[test]
fn two_stage_floquet_map_labels_its_tongues_in_w() {
    let f = case("systems", "two-stage");
    let doc = run_json(&[
        "floquet-map",
        &f,
        "--x",
        "omega:1.8:2.8:24",
        "--y",
        "mesh1.eps:0:0.6:8",
        "--set",
        "mesh2.eps=0.3",
    ]);
    let w: Vec<f64> = doc["natural_frequencies"]
        .as_array()
        .unwrap()
        .iter()
        .map(num)
        .collect();
    let bounds = doc["boundaries"].as_array().unwrap();
    assert!(!bounds.is_empty(), "no tongue traced");
    let mut principal = 0;
    for b in bounds {
        let modes: Vec<usize> = b["modes"]
            .as_array()
            .unwrap()
            .iter()
            .map(|m| m.as_u64().unwrap() as usize - 1)
            .collect();
        let k = num(&b["order"]);
        let sum: f64 = if modes.len() == 1 {
            2.0 * w[modes[0]]
        } else {
            modes.iter().map(|&m| w[m]).sum()
        };
        let center = num(&b["center"]);
        assert!(
            (center - 2.0 * sum / k).abs() < 1e-12 * center,
            "{}: center {center}, the label's W {}",
            b["tongue"],
            2.0 * sum / k
        );
        let nearest = b["points"]
            .as_array()
            .unwrap()
            .iter()
            .map(|p| (num(&p[0]) / center).ln().abs())
            .fold(f64::INFINITY, f64::min);
        assert!(
            nearest < 0.05,
            "{}: curve {nearest} from its center",
            b["tongue"]
        );
        principal += usize::from(b["kind"] == "principal");
    }
    assert!(principal > 0, "the tongue of 2 w4 / 4 (W = w4) is traced");
    assert!(
        principal < bounds.len(),
        "combination resonances ((w2+w4)/3, (w2+w3)/2) are traced"
    );
}
