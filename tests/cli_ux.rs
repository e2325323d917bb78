//! The binary as a user meets it: built-in cases from any folder, `geardyn cases`,
//! physical-unit cases in every command, `--threads`, the help texts and the two axis
//! syntaxes.

use geardyn_model::physical::PhysicalCase;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn root() -> &'static Path {
    Path::new(env!("CARGO_MANIFEST_DIR"))
}

/// Run the binary in `cwd`.
fn run_in(cwd: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_geardyn"))
        .current_dir(cwd)
        .args(args)
        .output()
        .expect("the geardyn binary runs")
}

fn ok(out: &Output, what: &str) -> Vec<u8> {
    assert_eq!(
        out.status.code(),
        Some(0),
        "{what}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out.stdout.clone()
}

/// A folder without a `data/` in it.
fn elsewhere(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("geardyn-ux-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch folder");
    assert!(!dir.join("data").exists());
    dir
}

/// Every case file under `data/paper`, `data/experiments` and `data/systems`, as
/// `paper/fig04`.
fn shipped_names() -> Vec<String> {
    fn walk(dir: &Path, base: &Path, out: &mut Vec<String>) {
        for e in std::fs::read_dir(dir).expect("data folder") {
            let p = e.expect("entry").path();
            if p.is_dir() {
                walk(&p, base, out);
            } else if p.extension().is_some_and(|x| x == "json") {
                let rel = p.strip_prefix(base).expect("under data/");
                let rel = rel.with_extension("");
                out.push(rel.to_str().expect("utf-8").replace('\\', "/"));
            }
        }
    }
    let base = root().join("data");
    let mut names = Vec::new();
    for sub in ["paper", "experiments", "systems"] {
        walk(&base.join(sub), &base, &mut names);
    }
    names.sort();
    names
}

#[test]
fn builtin_case_from_another_folder_gives_the_file_numbers() {
    let args = |case: &'static str| {
        [
            "simulate",
            case,
            "--set",
            "omega=0.9",
            "--max-periods",
            "400",
            "--periods",
            "1",
            "--samples",
            "8",
        ]
    };
    let file = ok(
        &run_in(root(), &args("data/paper/fig04.json")),
        "from the file",
    );
    assert!(serde_json::from_slice::<Value>(&file).is_ok());
    let away = elsewhere("builtin");
    for name in [
        "fig04",
        "paper/fig04",
        "fig04.json",
        "data/paper/fig04.json",
    ] {
        let built_in = ok(&run_in(&away, &args(name)), name);
        assert!(built_in == file, "{name}: not the file's document");
    }
    // a file of that name in the folder takes precedence over the built-in case
    let mut edited: Value = serde_json::from_str(
        &std::fs::read_to_string(root().join("data/paper/fig04.json")).unwrap(),
    )
    .unwrap();
    edited["params"]["mesh"]["eps"] = Value::from(0.3);
    std::fs::write(away.join("fig04"), edited.to_string()).unwrap();
    let local = ok(&run_in(&away, &args("fig04")), "local file");
    let v: Value = serde_json::from_slice(&local).unwrap();
    assert_eq!(v["params"]["mesh"]["eps"], 0.3);
}

#[test]
fn unknown_case_name_lists_the_built_in_ones() {
    let out = run_in(&elsewhere("unknown"), &["simulate", "fig99"]);
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("fig99") && err.contains("No such file"),
        "{err}"
    );
    for name in ["fig04", "kappa-quarter/fig10", "kubo", "munro-100"] {
        assert!(err.contains(name), "{name} not listed: {err}");
    }
}

#[test]
fn cases_lists_every_shipped_file_with_its_title() {
    let text = String::from_utf8(ok(&run_in(root(), &["cases"]), "cases")).unwrap();
    let listed: Vec<&str> = text
        .lines()
        .filter(|l| l.starts_with("  "))
        .filter_map(|l| l.split_whitespace().next())
        .collect();
    let mut sorted: Vec<String> = listed.iter().map(|s| s.to_string()).collect();
    sorted.sort();
    assert_eq!(sorted, shipped_names());
    for name in shipped_names() {
        let v: Value = serde_json::from_str(
            &std::fs::read_to_string(root().join("data").join(format!("{name}.json"))).unwrap(),
        )
        .unwrap();
        let title = v["title"].as_str().expect("every case has a title");
        let line = text
            .lines()
            .find(|l| l.split_whitespace().next() == Some(name.as_str()))
            .expect("listed");
        assert!(line.contains(title), "{line}");
        assert_eq!(
            line.contains("[physical units]"),
            v.get("source").is_some(),
            "{line}"
        );
    }
}

#[test]
fn physical_case_runs_in_simulate_with_its_conversion() {
    let out = run_in(
        &elsewhere("physical"),
        &[
            "simulate",
            "experiments/kubo",
            "--set",
            "omega=0.8",
            "--max-periods",
            "400",
            "--periods",
            "1",
            "--samples",
            "8",
        ],
    );
    let v: Value = serde_json::from_slice(&ok(&out, "kubo")).unwrap();
    // the library's conversion, independently of the binary
    let pc = PhysicalCase::load(root().join("data/experiments/kubo.json")).unwrap();
    let params = pc.to_params(0.8).unwrap();
    assert_eq!(v["params"], serde_json::to_value(&params).unwrap());
    let conv = pc.convert().unwrap();
    assert_eq!(
        v["physical"]["conversion"],
        serde_json::to_value(&conv).unwrap()
    );
    assert_eq!(v["steady"]["omega"].as_f64(), Some(0.8), "{}", v["steady"]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(err.contains("omega_n") && err.contains("Hz"), "{err}");
    // a dimensionless case has no `physical` block
    let plain = run_in(
        root(),
        &[
            "simulate",
            "fig04",
            "--max-periods",
            "400",
            "--samples",
            "8",
        ],
    );
    let v: Value = serde_json::from_slice(&ok(&plain, "fig04")).unwrap();
    assert!(v.get("physical").is_none());
}

#[test]
fn physical_case_is_accepted_by_the_other_commands() {
    let kubo = root().join("data/experiments/kubo.json");
    let kubo = kubo.to_str().unwrap();
    let runs: [&[&str]; 3] = [
        &[
            "sweep",
            kubo,
            "--from",
            "0.8",
            "--to",
            "0.82",
            "--max-periods",
            "400",
        ],
        &[
            "floquet-map",
            kubo,
            "--x",
            "omega:0.5:2:4",
            "--y",
            "zeta:0.01:0.1:3",
            "--no-boundaries",
        ],
        &[
            "chart",
            kubo,
            "--x",
            "omega:0.8:0.9:2",
            "--y",
            "fm:0.05:0.07:2",
            "--no-curves",
            "--max-periods",
            "400",
        ],
    ];
    for args in runs {
        let v: Value = serde_json::from_slice(&ok(&run_in(root(), args), args[0])).unwrap();
        assert!(
            v["physical"]["conversion"]["omega_n"]
                .as_f64()
                .is_some_and(|w| w > 0.0),
            "{}: {}",
            args[0],
            v["physical"]
        );
    }
}

#[test]
fn threads_1_and_2_write_the_same_chart() {
    // the curves use the finite differences on rayon's pool
    let args = |t: &'static str| {
        [
            "--threads",
            t,
            "chart",
            "fig04",
            "--x",
            "omega:0.55:0.75:2",
            "--y",
            "eps:0.15:0.25:2",
        ]
    };
    let one = ok(&run_in(root(), &args("1")), "1 thread");
    let two = ok(&run_in(root(), &args("2")), "2 threads");
    let v: Value = serde_json::from_slice(&one).unwrap();
    assert!(
        v["curves"]["curves"]
            .as_array()
            .is_some_and(|c| !c.is_empty()),
        "no curves traced"
    );
    assert!(one == two, "1 and 2 threads differ");
    let zero = run_in(root(), &["--threads", "0", "jumps", "fig04"]);
    assert_eq!(zero.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&zero.stderr).contains("--threads"));
}

#[test]
fn every_subcommand_help_has_an_example_units_and_readable_defaults() {
    for sub in [
        "simulate",
        "sweep",
        "branch",
        "jumps",
        "floquet-map",
        "paper",
        "chart",
        "basins",
        "merge",
        "cases",
    ] {
        let help = String::from_utf8(ok(&run_in(root(), &[sub, "--help"]), sub)).unwrap();
        let example = help
            .lines()
            .skip_while(|l| !l.starts_with("Example"))
            .any(|l| l.trim_start().starts_with(&format!("geardyn {sub}")));
        assert!(example, "{sub}: no example\n{help}");
        assert!(
            !help.contains("0.0000000"),
            "{sub}: unreadable default\n{help}"
        );
        if help.contains("--tol") {
            assert!(help.contains("1e-12"), "{sub}\n{help}");
        }
        if help.contains("--set") {
            assert!(help.contains(geardyn_model::MESH_NAMES), "{sub}\n{help}");
            assert!(help.contains(geardyn_model::BEARING_NAMES), "{sub}\n{help}");
        }
    }
    let top = String::from_utf8(ok(&run_in(root(), &["--help"]), "help")).unwrap();
    assert!(
        top.contains("omega_h / omega_n") && top.contains("--threads"),
        "{top}"
    );
    // options that do not apply are not offered
    let map = String::from_utf8(ok(&run_in(root(), &["floquet-map", "--help"]), "map")).unwrap();
    assert!(
        !map.contains("--steady-tol") && !map.contains("--max-periods"),
        "{map}"
    );
    let sim = String::from_utf8(ok(&run_in(root(), &["simulate", "--help"]), "sim")).unwrap();
    assert!(
        sim.contains("--steady-tol") && sim.contains("--max-periods"),
        "{sim}"
    );
}

#[test]
fn old_and_new_axis_syntaxes_write_the_same_documents() {
    let chart = |axes: &[&'static str]| {
        let mut a = vec!["chart", "fig04", "--no-curves", "--max-periods", "400"];
        a.extend_from_slice(axes);
        ok(&run_in(root(), &a), "chart")
    };
    let old = chart(&["--x", "omega:0.5:0.7", "--y", "eps:0:0.2", "--grid", "3:2"]);
    let new = chart(&["--x", "omega:0.5:0.7:3", "--y", "eps:0:0.2:2"]);
    assert!(old == new, "chart: --grid and NAME:FROM:TO:N differ");
    let v: Value = serde_json::from_slice(&new).unwrap();
    assert_eq!(v["x"]["n"], 3, "{}", v["x"]);
    assert_eq!(v["rows"].as_array().map(Vec::len), Some(2));
    // one count in the axis: the other from the default
    let half = chart(&["--x", "omega:0.5:0.7:3", "--y", "eps:0:0.2"]);
    let v: Value = serde_json::from_slice(&half).unwrap();
    assert_eq!(v["rows"].as_array().map(Vec::len), Some(26));
    // the counts given twice
    let both = run_in(
        root(),
        &[
            "chart",
            "fig04",
            "--x",
            "omega:0.5:0.7:3",
            "--y",
            "eps:0:0.2",
            "--grid",
            "3:2",
        ],
    );
    assert_eq!(both.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&both.stderr).contains("--grid"));
    let map = |axes: &[&'static str]| {
        let mut a = vec!["floquet-map", "fig03"];
        a.extend_from_slice(axes);
        ok(&run_in(root(), &a), "floquet-map")
    };
    let short = map(&["--omega", "0.5:2.5:12", "--eps", "0:0.8:6"]);
    let named = map(&["--x", "omega:0.5:2.5:12", "--y", "eps:0:0.8:6"]);
    assert!(
        short == named,
        "floquet-map: --omega/--eps and --x/--y differ"
    );
}
