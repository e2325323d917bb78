//! Regime grids and `geardyn chart` / `--shard` / `geardyn merge`: the classification on
//! cases with known answers (the linear closed form, the jump frequencies of Fig. 4),
//! thread-count independence, shard/merge byte identity, merge rejecting shards that do
//! not belong together, and the shape of the chart JSON.

use crate::common::case_params;
use geardyn_analysis::regime::{regime_row, Attractor, CellPeriodicity, GridAxis, RegimeOptions};
use geardyn_flow::Periodicity;
use geardyn_model::{Contact, Params};
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn axis(name: &str, from: f64, to: f64, n: usize) -> GridAxis {
    GridAxis {
        name: name.into(),
        from,
        to,
        n,
    }
}

/// Steady amplitude of the linear oscillator p'' + 2 zeta p' + p = fm + fah W^2 cos(W t)
/// (as in engine_closed_form.rs).
fn linear_amplitude(p: &Params) -> f64 {
    let (w, z, f) = (p.mesh.omega, p.mesh.zeta, p.mesh.fah[0]);
    f * w * w / ((1.0 - w * w).powi(2) + (2.0 * z * w).powi(2)).sqrt()
}

/// eps = 0, b = 0: the LTI oscillator. Every cell is single-valued, period 1, without
/// impact, and both sweeps reach the closed-form amplitude, even where it exceeds F_m.
#[test]
fn lti_case_is_single_valued_and_matches_the_closed_form() {
    let base = case_params("paper/fig04.json", &[("eps", 0.0), ("b", 0.0)]);
    let (x, y) = (axis("omega", 0.5, 1.5, 11), axis("fah", 0.01, 0.05, 2));
    for j in 0..2 {
        let row =
            regime_row(&base.clone().into(), &x, &y, j, &RegimeOptions::default()).expect("row");
        for c in &row.cells {
            assert_eq!(c.contact, Contact::NoImpact, "{c:?}");
            assert_eq!(c.multi_valued, Some(false), "{c:?}");
            assert_eq!(c.periodicity, CellPeriodicity::Period1Stable);
            let mut p = base.clone();
            p.mesh.omega = c.x;
            p.mesh.fah[0] = row.y;
            let exact = linear_amplitude(&p);
            for a in [&c.up, &c.down] {
                assert!(
                    (a.p_a - exact).abs() <= 1e-8 * exact,
                    "W = {}: p_a {} vs closed form {exact}",
                    c.x,
                    a.p_a
                );
            }
        }
    }
    // the second row reaches amplitudes above F_m = 0.1 (W = 1: 0.05 / 0.1 = 0.5)
    let mut p = base.clone();
    p.mesh.fah[0] = 0.05;
    assert!(linear_amplitude(&p) > 4.0 * p.mesh.fm);
}

/// eps = 0 with backlash: where the linear amplitude is below F_m (less 5 %), the
/// no-impact orbit exists; at small forcing it is the only attractor the sweeps find,
/// with the closed-form amplitude. Where it exceeds F_m (plus 5 %), every attractor
/// found separates.
#[test]
fn backlash_eps0_no_impact_exactly_where_the_linear_amplitude_is_below_fm() {
    let base = case_params("paper/fig04.json", &[("eps", 0.0)]);
    let (x, y) = (axis("omega", 0.3, 1.8, 16), axis("fah", 0.005, 0.05, 2));
    let small =
        regime_row(&base.clone().into(), &x, &y, 0, &RegimeOptions::default()).expect("row 0");
    for c in &small.cells {
        assert_eq!(c.contact, Contact::NoImpact, "fah 0.005, W = {}", c.x);
        assert_eq!(c.multi_valued, Some(false), "fah 0.005, W = {}", c.x);
        assert_eq!(c.periodicity, CellPeriodicity::Period1Stable);
    }
    let big =
        regime_row(&base.clone().into(), &x, &y, 1, &RegimeOptions::default()).expect("row 1");
    let (mut above, mut below) = (0, 0);
    for c in &big.cells {
        let mut p = base.clone();
        p.mesh.omega = c.x;
        p.mesh.fah[0] = 0.05;
        let lin = linear_amplitude(&p);
        if lin > 1.05 * p.mesh.fm {
            above += 1;
            for a in [&c.up, &c.down] {
                assert_ne!(a.contact, Contact::NoImpact, "W = {}: {a:?}", c.x);
            }
        }
        if lin < 0.95 * p.mesh.fm {
            below += 1;
            for a in [&c.up, &c.down] {
                if a.contact == Contact::NoImpact {
                    assert!((a.p_a - lin).abs() <= 1e-8 * lin, "W = {}", c.x);
                }
            }
        }
    }
    assert!(
        above >= 3 && below >= 3,
        "both kinds of cell: {above}, {below}"
    );
}

/// Fig. 4, eps = 0.2: the jumps are at W = 0.6055 (down sweep) and 0.7562 (up sweep);
/// cells strictly between are multi-valued (a no-impact and an impacting orbit), cells
/// outside by a margin are single-valued.
#[test]
fn fig04_eps02_multi_valued_between_the_jumps() {
    let base = case_params("paper/fig04.json", &[]);
    let (x, y) = (axis("omega", 0.45, 0.95, 21), axis("eps", 0.2, 0.3, 2));
    let row = regime_row(&base.clone().into(), &x, &y, 0, &RegimeOptions::default()).expect("row");
    assert_eq!(row.y, 0.2);
    let mut inside = 0;
    for c in &row.cells {
        // no attractor beyond the two sweeps' here: the starts find nothing new
        assert_eq!(c.sweeps_differ, c.multi_valued, "W = {}: {c:?}", c.x);
        if c.x > 0.6055 + 0.01 && c.x < 0.7562 - 0.01 {
            inside += 1;
            assert_eq!(c.multi_valued, Some(true), "W = {}: {c:?}", c.x);
            assert_eq!(c.attractors.len(), 2, "W = {}: {c:?}", c.x);
            assert_eq!(c.up.contact, Contact::NoImpact, "W = {}", c.x);
            assert_eq!(c.down.contact, Contact::SingleSided, "W = {}", c.x);
            assert_eq!(c.contact, Contact::SingleSided);
            assert!(c.down.p_a > 2.0 * c.up.p_a, "W = {}", c.x);
        } else if c.x < 0.6055 - 0.01 || c.x > 0.7562 + 0.01 {
            assert_eq!(c.multi_valued, Some(false), "W = {}: {c:?}", c.x);
        }
        assert_eq!(c.up.periodicity, Periodicity::Periodic { period: 1 });
    }
    assert_eq!(inside, 5, "W = 0.625 .. 0.725");
}

/// From `x0`, the reference's march (400 periods) and its Newton on its own `k`-period
/// map reach a stable orbit with the attractor's `p_max` and `p_min` to 1e-6.
fn reference_confirms(
    m: &crate::brute_ref::Model,
    x0: [f64; 2],
    k: usize,
    a: &Attractor,
    label: &str,
) {
    let marched = m.run(&x0, 400, 400).end;
    let (xr, mono) = m.fixed_point(&marched, k, 800);
    let run = m.run(&xr, k, 800);
    let radius = crate::brute_ref::eigenvalues(&mono)
        .iter()
        .map(|z| z.norm())
        .fold(0.0, f64::max);
    assert!(
        radius < 1.0,
        "{label}: unstable in the reference ({radius})"
    );
    for (got, want) in [(a.p_max, run.max[0]), (a.p_min, run.min[0])] {
        assert!(
            (got - want).abs() < 1e-6,
            "{label}, period {k}: cell {got}, reference {want}"
        );
    }
}

/// Fig. 4 at eps = 0 (backlash, constant stiffness), W = 1.40 .. 1.56: both sweeps stay on
/// the period-1 orbit (without impact from W = 1.44), but kicks of the mesh velocity reach the
/// period-2 subharmonic that impacts on the drive side. Every attractor a cell lists is
/// confirmed by the independent brute-force reference (RK4, crossings by bisection): from
/// the start named first in `reached_from` (the static state `p = b + F_m`, kicked to
/// `p' = +-m W max(a, b)` as documented), the reference's march and Newton on its own
/// k-period map reach a stable orbit of the same period, with the cell's `p_max` and
/// `p_min` to 1e-6. And with `starts = 0` the cells are those of the sweeps alone.
#[test]
fn chart_cells_list_the_attractors_the_kicks_reach_and_the_reference_confirms_them() {
    let base = case_params("paper/fig04.json", &[("eps", 0.0)]);
    let (x, y) = (axis("omega", 1.4, 1.56, 5), axis("eps", 0.0, 0.1, 2));
    let opts = RegimeOptions::default();
    assert_eq!(opts.starts, 3, "rest and one kick each way");
    let row = regime_row(&base.clone().into(), &x, &y, 0, &opts).expect("row");
    let sweeps_only = RegimeOptions {
        starts: 0,
        ..RegimeOptions::default()
    };
    let plain = regime_row(&base.clone().into(), &x, &y, 0, &sweeps_only).expect("row");
    let mut subharmonics = 0;
    for (c, p) in row.cells.iter().zip(&plain.cells) {
        let w = c.x;
        // the sweeps are the same with or without starts; without, only theirs are listed
        assert_eq!((&c.up, &c.down), (&p.up, &p.down), "W = {w}");
        assert_eq!(p.attractors.len(), 1, "W = {w}: {p:?}");
        assert_eq!(p.multi_valued, Some(false));
        assert_eq!(c.sweeps_differ, Some(false), "W = {w}");
        assert_eq!(c.attractors[0].reached_from[..2], ["up", "down"]);
        let m = crate::brute_ref::Model::of(&case_params(
            "paper/fig04.json",
            &[("eps", 0.0), ("omega", w)],
        ));
        let (b, fm) = (base.mesh.b, base.mesh.fm);
        let amp = c.up.p_a.max(c.down.p_a);
        for a in &c.attractors {
            let Periodicity::Periodic { period: k } = a.attractor.periodicity else {
                panic!("W = {w}: not periodic {a:?}");
            };
            let Some(start) = a
                .reached_from
                .iter()
                .find(|s| !["up", "down"].contains(&s.as_str()))
            else {
                continue;
            };
            let v = match start.as_str() {
                "rest" => 0.0,
                "kick +1" => w * amp.max(b),
                "kick -1" => -w * amp.max(b),
                other => panic!("start {other}"),
            };
            reference_confirms(
                &m,
                [b + fm, v],
                k,
                &a.attractor,
                &format!("W = {w}, {start}"),
            );
            if k == 2 {
                assert_eq!(a.attractor.contact, Contact::SingleSided, "W = {w}");
                assert!(
                    a.reached_from.iter().all(|s| s.starts_with("kick")),
                    "{a:?}"
                );
                subharmonics += 1;
            }
        }
        assert_eq!(c.multi_valued, Some(c.attractors.len() > 1));
        if c.attractors.len() > 1 {
            assert_eq!(c.periodicity, CellPeriodicity::PeriodK { k: 2 }, "W = {w}");
            assert_eq!(c.contact, Contact::SingleSided, "W = {w}");
        }
    }
    // (a chart run found it at W = 1.44, 1.48, 1.52, 1.56, from one kick or both)
    assert!(
        subharmonics >= 3,
        "{subharmonics} cells with the period-2 subharmonic"
    );
}

/// The same cells with a 3 x 3 grid of basin starts instead of the kicks: the grid spans
/// the window `basins` picks around the sweeps' attractor (one period-1 orbit here: its
/// section `(p, p')` plus or minus half its size), and the period-2 subharmonic is found
/// from it. Every attractor reached from a basin start is confirmed by the brute-force
/// reference: the start rebuilt from the reference's own period-1 orbit by the documented
/// rule, then the reference's march and its Newton on its k-period map reach a stable
/// orbit of the same period with the cell's `p_max` and `p_min` to 1e-6.
#[test]
fn chart_cells_list_the_attractors_a_grid_of_basin_starts_reaches() {
    let base = case_params("paper/fig04.json", &[("eps", 0.0)]);
    let (x, y) = (axis("omega", 1.4, 1.7, 4), axis("eps", 0.0, 0.1, 2));
    let opts = RegimeOptions {
        starts: 0,
        basin_starts: 3,
        ..RegimeOptions::default()
    };
    let row = regime_row(&base.clone().into(), &x, &y, 0, &opts).expect("row");
    let mut subharmonics = 0;
    for c in &row.cells {
        let w = c.x;
        let m = crate::brute_ref::Model::of(&case_params(
            "paper/fig04.json",
            &[("eps", 0.0), ("omega", w)],
        ));
        let (b, fm) = (base.mesh.b, base.mesh.fm);
        // the sweeps' attractor, the reference's: the period-1 orbit from rest
        let (orbit, _) = m.fixed_point(&m.run(&[b + fm, 0.0], 400, 400).end, 1, 800);
        let side = |v: f64| {
            let margin = (0.5 * v.abs()).max(1e-3);
            [v - margin, v, v + margin]
        };
        let (ps, vs) = (side(orbit[0]), side(orbit[1]));
        for a in &c.attractors {
            let Periodicity::Periodic { period: k } = a.attractor.periodicity else {
                panic!("W = {w}: not periodic {a:?}");
            };
            let Some(start) = a.reached_from.iter().find(|s| s.starts_with("basin ")) else {
                continue;
            };
            let (i, j) = start["basin ".len()..].split_once(',').expect("basin i,j");
            let (i, j): (usize, usize) = (i.parse().unwrap(), j.parse().unwrap());
            reference_confirms(
                &m,
                [ps[i], vs[j]],
                k,
                &a.attractor,
                &format!("W = {w}, {start}"),
            );
            if k == 2 {
                subharmonics += 1;
            }
        }
    }
    assert!(
        subharmonics >= 3,
        "{subharmonics} cells with the period-2 subharmonic"
    );
}

fn geardyn(args: &[&str], threads: Option<&str>) -> Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_geardyn"));
    cmd.args(args);
    if let Some(t) = threads {
        cmd.env("RAYON_NUM_THREADS", t);
    }
    cmd.output().expect("the geardyn binary runs")
}

fn fig04() -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("data/paper/fig04.json")
        .display()
        .to_string()
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("geardyn-chart-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch directory");
    dir.join(name)
}

fn ok(out: &Output) -> Vec<u8> {
    assert_eq!(
        out.status.code(),
        Some(0),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    out.stdout.clone()
}

/// Exit 2 with one line naming `needle`.
fn bad(out: &Output, needle: &str) {
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(out.stdout.is_empty());
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains(needle), "{err:?} lacks {needle:?}");
}

const CHART: [&str; 7] = [
    "--x",
    "omega:0.5:1.2",
    "--y",
    "eps:0:0.3",
    "--grid",
    "8:4",
    "--no-curves",
];

/// Run `base` sharded into `n`, write the shard files, merge them, return the merged
/// bytes (and the shard paths).
fn sharded(base: &[&str], n: usize, tag: &str) -> (Vec<u8>, Vec<String>) {
    let mut paths = Vec::new();
    for k in 1..=n {
        let path = scratch(&format!("{tag}-{k}of{n}.json"))
            .display()
            .to_string();
        let spec = format!("{k}/{n}");
        let mut args: Vec<&str> = base.to_vec();
        args.extend(["--shard", &spec, "--out", &path]);
        ok(&geardyn(&args, None));
        paths.push(path);
    }
    let mut args = vec!["merge"];
    // merge takes the shards in any order
    args.extend(paths.iter().rev().map(String::as_str));
    (ok(&geardyn(&args, None)), paths)
}

#[test]
fn chart_json_shape_and_thread_independence() {
    let case = fig04();
    let mut args = vec!["chart", case.as_str()];
    args.extend(CHART);
    let one = ok(&geardyn(&args, Some("1")));
    assert!(
        one == ok(&geardyn(&args, Some("2"))),
        "1 and 2 threads differ"
    );
    let v: Value = serde_json::from_slice(&one).expect("JSON");
    assert_eq!(v["schema"]["name"], "geardyn.chart");
    assert_eq!(v["schema"]["version"], 4);
    for k in ["case", "model", "params", "solver", "options", "status"] {
        assert!(v.get(k).is_some(), "missing {k}");
    }
    assert!(v.get("shard").is_none());
    assert_eq!(v["x"]["name"], "omega");
    assert_eq!(v["y"]["n"], 4);
    assert!(v["curves"].is_null());
    let rows = v["rows"].as_array().expect("rows");
    assert_eq!(rows.len(), 4);
    for (j, r) in rows.iter().enumerate() {
        assert_eq!(r["j"], j);
        let cells = r["cells"].as_array().expect("cells");
        assert_eq!(cells.len(), 8);
        for c in cells {
            assert!(c["contact"].is_string());
            assert!(c["periodicity"]["kind"].is_string());
            assert!(c["up"]["p_a"].is_number() && c["down"]["status"].is_string());
        }
    }
    assert_eq!(rows[3]["y"], 0.3);
    assert_eq!(rows[0]["cells"][7]["x"], 1.2);
}

#[test]
fn chart_shards_merge_to_the_unsharded_bytes() {
    let case = fig04();
    let mut base = vec!["chart", case.as_str()];
    base.extend(CHART);
    let whole = ok(&geardyn(&base, None));
    let (merged, paths) = sharded(&base, 3, "chart");
    assert!(merged == whole, "merged chart differs from the single run");
    let svg = scratch("merged.svg").display().to_string();
    let mut args = vec!["merge", "--svg", svg.as_str()];
    args.extend(paths.iter().map(String::as_str));
    assert!(ok(&geardyn(&args, None)) == whole);
    let text = std::fs::read_to_string(&svg).expect("svg written");
    assert!(text.contains("<svg") && text.contains("single-sided impact"));
}

#[test]
fn sweep_shards_merge_to_the_unsharded_bytes() {
    let case = fig04();
    let base = [
        "sweep", &case, "--from", "0.5", "--to", "0.8", "--step", "0.05",
    ];
    let whole = ok(&geardyn(&base, None));
    let (merged, _) = sharded(&base, 3, "sweep");
    assert!(merged == whole, "merged sweep differs from the single run");
}

#[test]
fn floquet_map_shards_merge_to_the_unsharded_bytes() {
    let case = fig04();
    let base = [
        "floquet-map",
        &case,
        "--omega",
        "0.5:2.5:24",
        "--eps",
        "0:0.8:12",
    ];
    let whole = ok(&geardyn(&base, None));
    let v: Value = serde_json::from_slice(&whole).expect("JSON");
    assert!(
        v["boundaries"].as_array().is_some_and(|b| !b.is_empty()),
        "the map has boundaries to trace across shards"
    );
    let (merged, _) = sharded(&base, 3, "map");
    assert!(
        merged == whole,
        "merged Floquet map differs from the single run"
    );
}

#[test]
fn merge_rejects_shards_that_do_not_belong_together() {
    let case = fig04();
    let mut base = vec!["chart", case.as_str()];
    base.extend(["--x", "omega:0.5:0.7", "--y", "eps:0:0.2", "--grid", "3:3"]);
    base.push("--no-curves");
    let (_, p) = sharded(&base, 3, "small");
    let other = scratch("other-2of3.json").display().to_string();
    let mut args = base.clone();
    args.extend(["--set", "zeta=0.06", "--shard", "2/3", "--out", &other]);
    ok(&geardyn(&args, None));
    bad(
        &geardyn(&["merge", &p[0], &other, &p[2]], None),
        "differ in `params`",
    );
    bad(
        &geardyn(&["merge", &p[0], &p[2]], None),
        "shard 2/3 is missing",
    );
    bad(
        &geardyn(&["merge", &p[0], &p[1], &p[1], &p[2]], None),
        "shard 2/3 is given twice",
    );
    let whole = scratch("whole.json").display().to_string();
    let mut args = base.clone();
    args.extend(["--out", &whole]);
    ok(&geardyn(&args, None));
    bad(&geardyn(&["merge", &whole], None), "not a shard");
    let sweep = scratch("sweep-1of2.json").display().to_string();
    ok(&geardyn(
        &[
            "sweep", &case, "--from", "0.5", "--to", "0.6", "--step", "0.05", "--shard", "1/2",
            "--out", &sweep,
        ],
        None,
    ));
    bad(
        &geardyn(&["merge", &p[0], &sweep], None),
        "not shards of one run",
    );
    let n2 = scratch("n2-1of2.json").display().to_string();
    let mut args = base.clone();
    args.extend(["--shard", "1/2", "--out", &n2]);
    ok(&geardyn(&args, None));
    bad(&geardyn(&["merge", &p[0], &p[1], &n2], None), "not one run");
}

/// x where a polyline crosses the level `y` (linear interpolation), if it does.
fn crossing_at(points: &[Value], y: f64) -> Option<f64> {
    let p: Vec<(f64, f64)> = points
        .iter()
        .filter_map(|q| Some((q[0].as_f64()?, q[1].as_f64()?)))
        .collect();
    p.windows(2).find_map(|w| {
        let ((x0, y0), (x1, y1)) = (w[0], w[1]);
        ((y0 - y) * (y1 - y) <= 0.0 && y0 != y1).then(|| x0 + (x1 - x0) * (y - y0) / (y1 - y0))
    })
}

/// The two independent methods of a chart agree: on every row, the grid cells (brute
/// force, sweeps) are multi-valued exactly between the two fold curves (continuation)
/// of Fig. 4's jump pair. The curves survive sharding (shard 1 traces them) and the
/// merge is byte-identical with them too.
#[test]
fn chart_grid_agrees_with_the_fold_curves_and_shards_keep_them() {
    let case = fig04();
    let base = [
        "chart",
        case.as_str(),
        "--x",
        "omega:0.55:0.8",
        "--y",
        "eps:0.15:0.25",
        "--grid",
        "6:2",
    ];
    let whole = ok(&geardyn(&base, None));
    let v: Value = serde_json::from_slice(&whole).expect("JSON");
    assert_eq!(v["options"]["curves"], true);
    let curves = v["curves"]["curves"].as_array().expect("curves");
    let folds: Vec<&Value> = curves.iter().filter(|c| c["kind"] == "fold").collect();
    assert_eq!(folds.len(), 2, "the jump pair: {curves:?}");
    for c in curves {
        assert!(c["sides"].as_array().is_some_and(|s| s.len() == 2));
        for p in c["points"].as_array().expect("points") {
            let (x, y) = (p[0].as_f64().expect("x"), p[1].as_f64().expect("y"));
            assert!((0.55 - 1e-9..=0.8 + 1e-9).contains(&x), "{x}");
            assert!((0.15 - 1e-9..=0.25 + 1e-9).contains(&y), "{y}");
        }
    }
    let mut checked = 0;
    for row in v["rows"].as_array().expect("rows") {
        let y = row["y"].as_f64().expect("y");
        let mut xs: Vec<f64> = folds
            .iter()
            .map(|f| crossing_at(f["points"].as_array().expect("points"), y).expect("crosses"))
            .collect();
        xs.sort_by(f64::total_cmp);
        for c in row["cells"].as_array().expect("cells") {
            let x = c["x"].as_f64().expect("x");
            if xs.iter().any(|f| (x - f).abs() < 0.01) {
                continue;
            }
            let between = x > xs[0] && x < xs[1];
            assert_eq!(
                c["multi_valued"],
                Value::Bool(between),
                "eps {y}, W {x}: folds at {xs:?}"
            );
            checked += 1;
        }
    }
    assert!(checked >= 8, "{checked} cells checked");
    let (merged, _) = sharded(&base, 2, "curves");
    assert!(merged == whole, "merged chart with curves differs");
}
