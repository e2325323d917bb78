//! The binary against a hostile user: a table of malformed, huge and special files,
//! missing and unknown fields, NaN / infinite / negative / huge / tiny values in every
//! parameter and every flag of every subcommand, crafted shards and bad outputs. Every
//! row runs the release binary under a time limit and must give its documented exit code
//! (docs/bad-input.md): 2 with a message naming the field or flag, 1 for a solver
//! failure, 0 with no `null` measure in a document whose status is `ok`; never a panic
//! (exit 101 or 134, "panicked", "RUST_BACKTRACE"), never a hang.

use serde_json::{json, Value};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::OnceLock;
use std::time::{Duration, Instant};

/// A row that has not finished after this long is killed and fails (no hangs).
const LIMIT: Duration = Duration::from_secs(20);

/// What a row must give.
#[derive(Debug, Clone)]
enum Want {
    /// Exit 2, one line on stderr holding every needle.
    Input(Vec<String>),
    /// Exit 2 from clap (a usage error; several lines) holding every needle.
    Usage(Vec<String>),
    /// Exit 0 (or 1, a solver failure reported as such): valid but extreme input.
    Runs,
    /// Exit 1 or 2 with a message holding every needle: refused, either as bad input or
    /// as an explicit solver failure.
    Refused(Vec<String>),
}

/// One row of the table.
#[derive(Debug, Clone)]
struct Row {
    name: String,
    args: Vec<String>,
    want: Want,
}

fn row(name: impl Into<String>, args: &[&str], want: Want) -> Row {
    Row {
        name: name.into(),
        args: args.iter().map(|s| s.to_string()).collect(),
        want,
    }
}

fn input(needles: &[&str]) -> Want {
    Want::Input(needles.iter().map(|s| s.to_string()).collect())
}

fn usage(needles: &[&str]) -> Want {
    Want::Usage(needles.iter().map(|s| s.to_string()).collect())
}

fn refused(needles: &[&str]) -> Want {
    Want::Refused(needles.iter().map(|s| s.to_string()).collect())
}

/// The scratch folder of this test process.
fn scratch_dir() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("geardyn-hostile-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch folder");
    dir
}

fn scratch(name: &str, bytes: &[u8]) -> String {
    let path = scratch_dir().join(name);
    std::fs::write(&path, bytes).expect("scratch file");
    path.display().to_string()
}

fn shipped(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("data/paper")
        .join(name)
        .display()
        .to_string()
}

fn case_json(base: &str) -> Value {
    let text = std::fs::read_to_string(shipped(base)).expect("shipped case");
    serde_json::from_str(&text).expect("shipped case parses")
}

/// A shipped case with one edit, written to a scratch file.
fn edited(base: &str, name: &str, edit: impl FnOnce(&mut Value)) -> String {
    let mut v = case_json(base);
    edit(&mut v);
    scratch(
        &format!("{name}.json"),
        serde_json::to_string_pretty(&v).expect("json").as_bytes(),
    )
}

/// The paths of a JSON value whose `null` is a missing measure in an `ok` document.
fn null_measures(v: &Value, path: &str, out: &mut Vec<String>) {
    match v {
        Value::Null => out.push(path.to_string()),
        Value::Object(o) => {
            for (k, x) in o {
                // nullable by design: the curves of a --no-curves chart, a failure slot,
                // test functions where a test does not apply
                // the echoed settings (`cells: null` is "chosen by tol") are not measures
                if matches!(
                    k.as_str(),
                    "curves" | "failure" | "g" | "period" | "solver" | "options" | "settings"
                ) {
                    continue;
                }
                null_measures(x, &format!("{path}.{k}"), out);
            }
        }
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                null_measures(x, &format!("{path}[{i}]"), out);
            }
        }
        _ => {}
    }
}

/// The value of `--out` in a row's arguments.
fn out_arg(args: &[String]) -> Option<&str> {
    args.windows(2)
        .find(|w| w[0] == "--out")
        .map(|w| w[1].as_str())
}

/// Run one row; `Err` says how it broke its contract, with the output.
fn check(r: &Row) -> Result<(), String> {
    let dir = scratch_dir();
    let tag = format!("{:x}", fxhash(&r.name));
    let (so, se) = (
        dir.join(format!("{tag}.stdout")),
        dir.join(format!("{tag}.stderr")),
    );
    let mut child = Command::new(env!("CARGO_BIN_EXE_geardyn"))
        .args(&r.args)
        .current_dir(env!("CARGO_MANIFEST_DIR"))
        .stdin(Stdio::null())
        .stdout(std::fs::File::create(&so).expect("stdout file"))
        .stderr(std::fs::File::create(&se).expect("stderr file"))
        .spawn()
        .expect("the binary starts");
    let start = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().expect("wait") {
            break s;
        }
        if start.elapsed() > LIMIT {
            let _ = child.kill();
            let _ = child.wait();
            return Err(format!("no answer after {} s (killed)", LIMIT.as_secs()));
        }
        std::thread::sleep(Duration::from_millis(5));
    };
    let stdout = std::fs::read(&so).unwrap_or_default();
    let err = String::from_utf8_lossy(&std::fs::read(&se).unwrap_or_default()).into_owned();
    let _ = std::fs::remove_file(&so);
    let _ = std::fs::remove_file(&se);
    let code = status.code();
    let shown = format!("exit {code:?}, stderr {:?}", err.trim_end());
    if matches!(code, None | Some(101) | Some(134))
        || err.contains("panicked")
        || err.contains("RUST_BACKTRACE")
    {
        return Err(format!("panic or signal: {shown}"));
    }
    let has = |needles: &[String]| -> Result<(), String> {
        match needles.iter().find(|n| !err.contains(n.as_str())) {
            Some(n) => Err(format!("message lacks {n:?}: {shown}")),
            None => Ok(()),
        }
    };
    match (&r.want, code) {
        (Want::Input(n), Some(2)) => {
            if err.lines().count() != 1 || !err.starts_with("error: ") {
                return Err(format!("not one `error:` line: {shown}"));
            }
            has(n)
        }
        (Want::Usage(n), Some(2)) => has(n),
        (Want::Refused(n), Some(1 | 2)) => has(n),
        (Want::Runs, Some(1)) if err.starts_with("error: ") => Ok(()),
        (Want::Runs, Some(0)) => {
            let doc = match out_arg(&r.args) {
                Some(p) => std::fs::read(p).unwrap_or_default(),
                None => stdout,
            };
            let Ok(v) = serde_json::from_slice::<Value>(&doc) else {
                return Err(format!("exit 0 without a JSON document: {shown}"));
            };
            if v.get("status").is_none_or(|s| s == "ok") {
                let mut nulls = Vec::new();
                null_measures(&v, "", &mut nulls);
                if !nulls.is_empty() {
                    nulls.truncate(5);
                    return Err(format!("status ok with null measures at {nulls:?}"));
                }
            }
            Ok(())
        }
        _ => Err(format!("wanted {:?}: {shown}", r.want)),
    }
}

/// A stable short hash for scratch names.
fn fxhash(s: &str) -> u64 {
    s.bytes().fold(0xcbf2_9ce4_8422_2325, |h, b| {
        (h ^ u64::from(b)).wrapping_mul(0x100_0000_01b3)
    })
}

/// Run every row; fail with the list of broken rows and their output.
fn run_all(group: &str, rows: &[Row]) {
    let broken: Vec<String> = rows
        .iter()
        .filter_map(|r| {
            check(r)
                .err()
                .map(|e| format!("{}: {:?}\n    {e}", r.name, r.args))
        })
        .collect();
    assert!(
        broken.is_empty(),
        "{group}: {} of {} rows broke the bad-input contract:\n{}",
        broken.len(),
        rows.len(),
        broken.join("\n")
    );
}

/// Scalar parameters of the gear pair with the field name their messages use.
const MESH: [(&str, &str); 8] = [
    ("omega", "omega"),
    ("eps", "eps"),
    ("fm", "fm"),
    ("fah", "fah1"),
    ("fah2", "fah2"),
    ("eps2", "eps_ratios[1]"),
    ("zeta", "zeta"),
    ("b", "b"),
];

/// Scalar parameters of the rotor-bearing system.
const BEARINGS: [(&str, &str); 14] = [
    ("zeta11", "zeta11"),
    ("zeta22", "zeta22"),
    ("zeta13", "zeta13"),
    ("zeta23", "zeta23"),
    ("kappa11", "kappa11"),
    ("kappa22", "kappa22"),
    ("kappa13", "kappa13"),
    ("kappa23", "kappa23"),
    ("fb1", "fb1"),
    ("fb2", "fb2"),
    ("bb1", "bb1"),
    ("bb2", "bb2"),
    ("omega_t", "omega_t"),
    ("fat1", "fat1"),
];

/// Case files: the file itself, its structure, and every number in it.
fn case_file_rows() -> Vec<Row> {
    // built once: the tests run in parallel and must not rewrite each other's files
    static ROWS: OnceLock<Vec<Row>> = OnceLock::new();
    ROWS.get_or_init(build_case_file_rows).clone()
}

fn build_case_file_rows() -> Vec<Row> {
    let mut rows = Vec::new();
    let sim = |name: &str, file: &str, want: Want| row(name, &["simulate", file], want);
    let dir = scratch_dir().display().to_string();
    let fifo = scratch_dir().join("fifo.json");
    let _ = std::fs::remove_file(&fifo);
    let made = Command::new("mkfifo")
        .arg(&fifo)
        .status()
        .is_ok_and(|s| s.success());
    assert!(made, "mkfifo makes the FIFO row's file");
    let fifo = fifo.display().to_string();
    let link = scratch_dir().join("zero-link.json");
    let _ = std::fs::remove_file(&link);
    std::os::unix::fs::symlink("/dev/zero", &link).expect("symlink");
    let link = link.display().to_string();
    let mut huge = case_json("fig04.json");
    huge["notes"] = Value::String("x".repeat(5 << 20));
    let huge = scratch("huge.json", huge.to_string().as_bytes());
    let deep = scratch(
        "deep.json",
        format!("{{\"name\": {}", "[".repeat(100_000)).as_bytes(),
    );
    let long_number = scratch(
        "long_number.json",
        case_json("fig04.json")
            .to_string()
            .replace(
                "\"omega\":1.0",
                &format!("\"omega\":1.{}", "0".repeat(100_000)),
            )
            .as_bytes(),
    );
    let bom = scratch(
        "bom.json",
        [
            b"\xef\xbb\xbf".as_slice(),
            case_json("fig04.json").to_string().as_bytes(),
        ]
        .concat()
        .as_slice(),
    );
    let file_rows = [
        (
            "dev_zero",
            "/dev/zero".to_string(),
            input(&["/dev/zero", "not a regular file"]),
        ),
        (
            "dev_null",
            "/dev/null".to_string(),
            input(&["/dev/null", "not a regular file"]),
        ),
        (
            "dev_urandom",
            "/dev/urandom".to_string(),
            input(&["/dev/urandom", "not a regular file"]),
        ),
        (
            "fifo",
            fifo.clone(),
            input(&["fifo.json", "not a regular file"]),
        ),
        (
            "symlink_to_dev_zero",
            link,
            input(&["zero-link.json", "not a regular file"]),
        ),
        ("directory", dir.clone(), input(&["is a directory"])),
        (
            "missing",
            "/nonexistent/case.json".into(),
            input(&["/nonexistent/case.json", "No such file"]),
        ),
        (
            "huge_5mb",
            huge,
            input(&["huge.json", "larger than the limit of 4 MiB"]),
        ),
        (
            "deeply_nested",
            deep,
            input(&["deep.json", "invalid type: sequence"]),
        ),
        ("100k_digit_number", long_number, Want::Runs),
        ("utf8_bom", bom, input(&["bom.json"])),
        (
            "binary",
            scratch("binary.json", b"\xff\xfe\x00\x7b\x80"),
            input(&["binary.json", "UTF-8"]),
        ),
        (
            "empty",
            scratch("empty.json", b""),
            input(&["empty.json", "empty"]),
        ),
        (
            "whitespace",
            scratch("ws.json", b"  \n\t "),
            input(&["ws.json", "empty"]),
        ),
        (
            "plain_text",
            scratch("text.json", b"hello"),
            input(&["text.json", "not a JSON object"]),
        ),
        (
            "array",
            scratch("array.json", b"[1, 2, 3]"),
            input(&["array.json", "not a JSON object"]),
        ),
        (
            "number",
            scratch("number.json", b"42"),
            input(&["number.json", "not a JSON object"]),
        ),
        (
            "truncated",
            scratch(
                "truncated.json",
                &case_json("fig04.json").to_string().as_bytes()[..90],
            ),
            input(&["truncated.json", "EOF"]),
        ),
        (
            "nul_bytes",
            scratch("nul.json", b"{\"name\": \"a\x00b\"}"),
            input(&["nul.json"]),
        ),
        (
            "trailing_garbage",
            scratch(
                "trailing.json",
                format!("{} x", case_json("fig04.json")).as_bytes(),
            ),
            input(&["trailing.json", "trailing characters"]),
        ),
        (
            "two_documents",
            scratch(
                "two.json",
                format!("{0}{0}", case_json("fig04.json")).as_bytes(),
            ),
            input(&["two.json", "trailing characters"]),
        ),
        (
            "nan_literal",
            scratch(
                "nan.json",
                case_json("fig04.json")
                    .to_string()
                    .replace("\"omega\":1.0", "\"omega\":NaN")
                    .as_bytes(),
            ),
            input(&["params.mesh.omega", "JSON has no NaN"]),
        ),
        (
            "infinity_literal",
            scratch(
                "inf.json",
                case_json("fig04.json")
                    .to_string()
                    .replace("\"eps\":0.2", "\"eps\":Infinity")
                    .as_bytes(),
            ),
            input(&["params.mesh.eps", "JSON has no NaN"]),
        ),
        (
            "1e400",
            scratch(
                "e400.json",
                case_json("fig04.json")
                    .to_string()
                    .replace("\"omega\":1.0", "\"omega\":1e400")
                    .as_bytes(),
            ),
            input(&["params.mesh.omega", "out of range"]),
        ),
        (
            "duplicate_key",
            scratch(
                "dup.json",
                case_json("fig04.json")
                    .to_string()
                    .replacen("\"name\":", "\"name\":\"a\",\"name\":", 1)
                    .as_bytes(),
            ),
            input(&["duplicate field `name`"]),
        ),
    ];
    for (name, file, want) in file_rows {
        rows.push(sim(&format!("file_{name}"), &file, want));
    }
    for key in [
        "schema", "name", "title", "model", "params", "figure", "notes",
    ] {
        let want = match key {
            "name" | "model" | "params" => input(&[&format!("missing field `{key}`")]),
            _ => Want::Runs,
        };
        let f = edited("fig04.json", &format!("no_{key}"), |v| {
            v.as_object_mut().expect("object").remove(key);
        });
        rows.push(sim(&format!("missing_top_{key}"), &f, want));
    }
    for key in ["omega", "eps", "fm", "fah", "zeta", "b"] {
        let f = edited("fig04.json", &format!("no_mesh_{key}"), |v| {
            v["params"]["mesh"]
                .as_object_mut()
                .expect("object")
                .remove(key);
        });
        rows.push(sim(
            &format!("missing_mesh_{key}"),
            &f,
            input(&["params.mesh", &format!("missing field `{key}`")]),
        ));
    }
    for key in [
        "zeta11", "zeta22", "zeta13", "zeta23", "kappa11", "kappa22", "kappa13", "kappa23",
    ] {
        let f = edited("fig11.json", &format!("no_bearing_{key}"), |v| {
            v["params"]["bearings"]
                .as_object_mut()
                .expect("object")
                .remove(key);
        });
        rows.push(sim(
            &format!("missing_bearing_{key}"),
            &f,
            input(&["params.bearings", &format!("missing field `{key}`")]),
        ));
    }
    for (level, path) in [
        ("top", ""),
        ("params", "params"),
        ("mesh", "params.mesh"),
        ("bearings", "params.bearings"),
        ("figure", "figure"),
    ] {
        let f = edited("fig11.json", &format!("unknown_{level}"), |v| {
            let mut o = &mut *v;
            for k in path.split('.').filter(|k| !k.is_empty()) {
                o = &mut o[k];
            }
            o["zzz"] = json!(1);
        });
        let field = if path.is_empty() {
            "zzz".to_string()
        } else {
            format!("{path}.zzz")
        };
        rows.push(sim(
            &format!("unknown_field_{level}"),
            &f,
            input(&[&format!("field `{field}`"), "unknown field `zzz`"]),
        ));
    }
    for key in ["omega", "eps", "fm", "zeta", "b"] {
        for (kind, value, needle) in [
            ("string", json!("1"), "invalid type: string"),
            ("null", Value::Null, "invalid type: null"),
            ("object", json!({"a": 1}), "invalid type: map"),
            ("bool", json!(true), "invalid type: boolean"),
        ] {
            let f = edited("fig04.json", &format!("{kind}_{key}"), |v| {
                v["params"]["mesh"][key] = value
            });
            rows.push(sim(
                &format!("{kind}_for_{key}"),
                &f,
                input(&[&format!("params.mesh.{key}"), needle]),
            ));
        }
    }
    // every number of the file out of its range
    for (key, field) in [
        ("omega", "omega"),
        ("eps", "eps"),
        ("fm", "fm"),
        ("zeta", "zeta"),
        ("b", "b"),
    ] {
        for v in [1e300, -1e300, 1e7] {
            let f = edited("fig04.json", &format!("mesh_{key}_{v:e}"), |c| {
                c["params"]["mesh"][key] = json!(v)
            });
            rows.push(sim(
                &format!("file_{key}={v:e}"),
                &f,
                input(&[&format!("`{field}`")]),
            ));
        }
    }
    for (key, _) in BEARINGS.iter().filter(|(k, _)| *k != "fat1") {
        for v in [1e300, -1e300, 1e7] {
            let f = edited("fig11.json", &format!("bearing_{key}_{v:e}"), |c| {
                c["params"]["bearings"][*key] = json!(v)
            });
            rows.push(sim(
                &format!("file_{key}={v:e}"),
                &f,
                input(&[&format!("`{key}`")]),
            ));
        }
    }
    let f = edited("fig04.json", "fah_1e300", |c| {
        c["params"]["mesh"]["fah"] = json!([0.01, 1e300])
    });
    rows.push(sim("file_fah2=1e300", &f, input(&["`fah2`"])));
    let f = edited("fig04.json", "phase_1e300", |c| {
        c["params"]["mesh"]["eps_phases"] = json!([1e300])
    });
    rows.push(sim("file_eps_phase=1e300", &f, input(&["`eps_phases[0]`"])));
    let f = edited("fig04.json", "fah_100k", |c| {
        c["params"]["mesh"]["fah"] = json!(vec![0.0; 100_000])
    });
    rows.push(sim(
        "file_fah_100k_entries",
        &f,
        input(&["`fah`", "at most 32"]),
    ));
    let f = edited("fig04.json", "eps_values_bad", |c| {
        c["figure"]["eps_values"] = json!([0.1, 1e300])
    });
    rows.push(sim(
        "file_figure_eps_1e300",
        &f,
        input(&["figure.eps_values[1]"]),
    ));
    let f = edited("fig04.json", "range_bad", |c| {
        c["figure"]["omega_range"] = json!([1e-300, 1e300])
    });
    rows.push(row(
        "file_figure_range_huge_sweep",
        &["sweep", &f],
        input(&["`to`"]),
    ));
    rows
}

/// `--set NAME=VALUE` with every bad kind of value for every scalar parameter.
fn set_rows() -> Vec<Row> {
    // built once: the tests run in parallel and must not rewrite each other's files
    static ROWS: OnceLock<Vec<Row>> = OnceLock::new();
    ROWS.get_or_init(build_set_rows).clone()
}

fn build_set_rows() -> Vec<Row> {
    let mut rows = Vec::new();
    let (fig04, fig11) = (shipped("fig04.json"), shipped("fig11.json"));
    let all = MESH
        .iter()
        .map(|p| (&fig04, p))
        .chain(BEARINGS.iter().map(|p| (&fig11, p)));
    for (case, (name, field)) in all {
        for v in ["nan", "inf", "-inf", "1e308", "-1e308", "1e7", "1e400"] {
            let set = format!("{name}={v}");
            // 1e400 reads as inf
            rows.push(row(
                format!("set_{set}"),
                &["simulate", case, "--set", &set],
                input(&[&format!("`{field}`")]),
            ));
        }
        // tiny but valid: the run must end cleanly either way
        let set = format!("{name}=1e-300");
        let tiny = if *name == "omega" || *name == "omega_t" {
            input(&[&format!("`{name}`")])
        } else {
            Want::Runs
        };
        let tiny = match *name {
            "omega_t" => Want::Runs,
            "kappa11" | "kappa22" => input(&[&format!("`{name}`"), ">= 1e-6"]),
            // a torque fluctuation needs its frequency, which fig11 does not set
            "fat1" => input(&["`omega_t`"]),
            _ => tiny,
        };
        rows.push(row(
            format!("set_{set}"),
            &[
                "simulate",
                case,
                "--set",
                &set,
                "--max-periods",
                "200",
                "--periods",
                "1",
                "--samples",
                "8",
            ],
            tiny,
        ));
    }
    for (name, case) in [
        ("omega", &fig04),
        ("zeta", &fig04),
        ("b", &fig04),
        ("zeta11", &fig11),
        ("zeta23", &fig11),
        ("kappa11", &fig11),
        ("kappa13", &fig11),
        ("bb1", &fig11),
        ("bb2", &fig11),
        ("omega_t", &fig11),
    ] {
        let set = format!("{name}=-1");
        rows.push(row(
            format!("set_{set}"),
            &["simulate", case, "--set", &set],
            input(&[&format!("`{name}`")]),
        ));
    }
    for (name, set, want) in [
        ("omega_1e-20", "omega=1e-20", input(&["`omega`", ">= 1e-3"])),
        (
            "kappa22_1e308_fig11",
            "kappa22=1e308",
            input(&["`kappa22`"]),
        ),
        ("no_equals", "eps", input(&["--set", "NAME=VALUE"])),
        ("empty_name", "=1", input(&["--set", "NAME=VALUE"])),
        (
            "not_a_number",
            "eps=abc",
            input(&["--set eps", "not a number"]),
        ),
        (
            "two_equals",
            "eps=1=2",
            input(&["--set eps", "not a number"]),
        ),
        (
            "unknown",
            "nosuch=1",
            input(&["unknown parameter `nosuch`"]),
        ),
        (
            "huge_index",
            "fah100000000000000000000000=1",
            input(&["fah100000000000000000000000", "between 1 and 32"]),
        ),
        (
            "index_33",
            "eps33=0.01",
            input(&["eps33", "between 1 and 32"]),
        ),
        ("index_0", "fah0=0.01", input(&["unknown parameter `fah0`"])),
        ("load_ratio_nan", "load_ratio=nan", input(&["`load_ratio`"])),
        ("load_ratio_huge", "load_ratio=1e308", input(&["`fm`"])),
        (
            "control_chars",
            "ep\u{1b}s=1",
            input(&["unknown parameter"]),
        ),
    ] {
        let case = if set.starts_with("kappa") {
            &fig11
        } else {
            &fig04
        };
        rows.push(row(
            format!("set_{name}"),
            &["simulate", case, "--set", set],
            want,
        ));
    }
    rows
}

/// Every flag of every computing subcommand, with NaN, infinite, negative, zero, huge
/// and tiny values.
fn flag_rows() -> Vec<Row> {
    // built once: the tests run in parallel and must not rewrite each other's files
    static ROWS: OnceLock<Vec<Row>> = OnceLock::new();
    ROWS.get_or_init(build_flag_rows).clone()
}

fn build_flag_rows() -> Vec<Row> {
    let mut rows = Vec::new();
    let c = shipped("fig04.json");
    let c = c.as_str();
    let short = ["--max-periods", "200"];
    let r = |name: &str, args: &[&str], want: Want| row(name, args, want);
    for sub in [
        "simulate",
        "sweep",
        "branch",
        "jumps",
        "chart",
        "floquet-map",
    ] {
        let extra: &[&str] = match sub {
            "chart" => &[
                "--x",
                "omega:0.5:1",
                "--y",
                "eps:0:0.2",
                "--grid",
                "2:2",
                "--no-curves",
            ],
            "sweep" => &["--from", "1", "--to", "1.02"],
            "floquet-map" => &["--omega", "0.5:1:3", "--eps", "0:0.2:3"],
            _ => &[],
        };
        let with = |flag: &str, v: &str| -> Vec<String> {
            let mut a = vec![sub.to_string(), c.to_string()];
            a.extend(extra.iter().map(|s| s.to_string()));
            a.push(format!("{flag}={v}"));
            a
        };
        for (flag, field) in [("--tol", "tol"), ("--steady-tol", "steady.tol")] {
            for v in ["nan", "inf", "-inf", "-1", "0", "1e300"] {
                let args = with(flag, v);
                let args: Vec<&str> = args.iter().map(String::as_str).collect();
                // a huge tolerance is valid: the coarsest propagator, the first repeat;
                // floquet-map marches to no steady state and has no --steady-tol
                let want = if sub == "floquet-map" && flag == "--steady-tol" {
                    usage(&["--steady-tol"])
                } else if v == "1e300" {
                    Want::Runs
                } else {
                    input(&[&format!("`{field}`")])
                };
                rows.push(r(&format!("{sub}_{flag}={v}"), &args, want));
            }
        }
        // tiny tolerances: no cell count reaches them, said so (the count must not wrap)
        let args = with("--tol", "1e-300");
        let args: Vec<&str> = args.iter().map(String::as_str).collect();
        rows.push(r(&format!("{sub}_--tol=1e-300"), &args, refused(&["tol"])));
        for (flag, v, want) in [
            ("--cells", "0", input(&["`cells`"])),
            ("--cells", "18446744073709551615", input(&["`cells`"])),
            ("--cells", "-1", usage(&["--cells"])),
            ("--cells", "1.5", usage(&["--cells"])),
            ("--max-periods", "0", input(&["`steady.max_periods`"])),
            (
                "--max-periods",
                "99999999999999999999",
                usage(&["--max-periods"]),
            ),
            ("--order", "5", usage(&["--order"])),
            (
                "--out",
                "/nonexistent/dir/x.json",
                input(&["--out", "/nonexistent/dir"]),
            ),
            (
                "--out",
                "/dev/full",
                input(&["--out", "not a regular file"]),
            ),
            ("--out", "/tmp", input(&["--out", "is a folder"])),
            ("--out", c, input(&["--out", "is the input"])),
        ] {
            // floquet-map marches to no steady state and has no --max-periods
            let want = if sub == "floquet-map" && flag == "--max-periods" {
                usage(&["--max-periods"])
            } else {
                want
            };
            let args = with(flag, v);
            let args: Vec<&str> = args.iter().map(String::as_str).collect();
            rows.push(r(&format!("{sub}_{flag}={v}"), &args, want));
        }
    }
    for (name, args, want) in [
        ("periods_0", vec!["--periods", "0"], input(&["--periods"])),
        (
            "periods_huge",
            vec!["--periods", "100001"],
            input(&["--periods"]),
        ),
        ("samples_0", vec!["--samples", "0"], input(&["--samples"])),
        (
            "periods_x_samples",
            vec!["--periods", "100000", "--samples", "100000"],
            input(&["--periods", "--samples"]),
        ),
        (
            "periods_negative",
            vec!["--periods", "-1"],
            usage(&["'-1'"]),
        ),
        ("x0_nan", vec!["--x0", "nan,0"], input(&["--x0"])),
        ("x0_inf", vec!["--x0", "0,inf"], input(&["--x0"])),
        ("x0_three", vec!["--x0", "1,2,3"], input(&["--x0"])),
        ("x0_empty", vec!["--x0", ""], input(&["--x0"])),
        ("x0_words", vec!["--x0", "a,b"], input(&["--x0"])),
        (
            "x0_huge",
            vec![
                "--x0",
                "1e300,0",
                "--transient",
                "--periods",
                "1",
                "--samples",
                "4",
            ],
            refused(&["x0"]),
        ),
        (
            "x0_tiny",
            vec![
                "--x0",
                "1e-300,-1e-300",
                "--transient",
                "--periods",
                "1",
                "--samples",
                "4",
            ],
            Want::Runs,
        ),
    ] {
        let mut a = vec!["simulate", c];
        a.extend(args);
        a.extend(short);
        rows.push(r(&format!("simulate_{name}"), &a, want));
    }
    let sweep = |name: &str, args: &[&str], want: Want| {
        let mut a = vec!["sweep", c];
        a.extend(args);
        row(format!("sweep_{name}"), &a, want)
    };
    for (flag, field) in [("--from", "from"), ("--to", "to"), ("--step", "step")] {
        for v in ["nan", "inf", "-inf", "-1", "0", "1e300"] {
            let mut args = vec!["--from", "1", "--to", "1.02", "--step", "0.01"];
            let at = args.iter().position(|a| *a == flag).expect("flag") + 1;
            args[at] = v;
            let want = match (flag, v) {
                // a huge step is a one-point sweep
                ("--step", "1e300") => Want::Runs,
                // from > to is what a huge from breaks first
                ("--from", "1e300") => input(&["`to`", "must be >= from"]),
                _ => input(&[&format!("`{field}`")]),
            };
            rows.push(sweep(&format!("{flag}={v}"), &args, want));
        }
    }
    rows.push(sweep(
        "step_1e-21",
        &["--from", "1", "--to", "1.1", "--step", "1e-21"],
        input(&["`step`", "10^6"]),
    ));
    rows.push(sweep(
        "step_5e-324",
        &["--from", "1", "--to", "1.1", "--step", "5e-324"],
        input(&["`step`"]),
    ));
    rows.push(sweep(
        "from_1e-20",
        &["--from", "1e-20", "--to", "1", "--step", "0.5"],
        input(&["omega"]),
    ));
    rows.push(sweep(
        "direction",
        &["--direction", "sideways"],
        usage(&["--direction"]),
    ));
    rows.push(sweep(
        "shard_-1/2",
        &["--from", "1", "--to", "1.02", "--shard", "-1/2"],
        usage(&["'-1'"]),
    ));
    for s in [
        "0/0",
        "1/0",
        "a/b",
        "1/100001",
        "18446744073709551616/1",
        "2/1",
        "",
    ] {
        rows.push(sweep(
            &format!("shard_{s}"),
            &["--from", "1", "--to", "1.02", "--shard", s],
            input(&["--shard"]),
        ));
    }
    let branch = |name: &str, sub: &str, args: &[&str], want: Want| {
        let mut a = vec![sub, c];
        a.extend(args);
        row(format!("{sub}_{name}"), &a, want)
    };
    for sub in ["branch", "jumps"] {
        for (flag, v, want) in [
            ("--from", "nan", input(&["--from"])),
            ("--from", "inf", input(&["--from"])),
            ("--from", "1e300", input(&["--from"])),
            ("--to", "-1e300", input(&["--to"])),
            ("--to", "1e-300", input(&["--to"])),
            ("--period", "0", input(&["--period"])),
            ("--period", "17", input(&["--period"])),
            ("--period", "-1", usage(&["--period"])),
            ("--ds-max", "nan", input(&["ds"])),
            ("--ds-max", "-1", input(&["ds"])),
            ("--ds-max", "0", input(&["ds"])),
            ("--ds-max", "inf", input(&["ds"])),
            ("--ds-max", "1e300", Want::Runs),
            ("--max-steps", "0", input(&["max_steps"])),
            ("--max-steps", "-1", usage(&["--max-steps"])),
        ] {
            let arg = format!("{flag}={v}");
            let (from, to) = match flag {
                "--from" => (arg.clone(), "--to=1".to_string()),
                "--to" => ("--from=0.5".to_string(), arg.clone()),
                _ => ("--from=0.5".to_string(), "--to=1".to_string()),
            };
            let mut a = vec![from.as_str(), to.as_str()];
            if !matches!(flag, "--from" | "--to") {
                a.push(&arg);
            }
            rows.push(branch(&arg, sub, &a, want));
        }
    }
    for (p, want) in [
        ("nosuch", input(&["--param", "nosuch"])),
        ("", input(&["--param"])),
        ("fah40", input(&["fah40"])),
        ("kappa11", input(&["--param", "kappa11"])),
    ] {
        rows.push(branch(
            &format!("param_{p}"),
            "branch",
            &["--param", p, "--from", "0.5", "--to", "1"],
            want,
        ));
    }
    rows.push(branch(
        "and_missing",
        "jumps",
        &["--markdown", "--and", "/nonexistent/x.json"],
        input(&["/nonexistent/x.json"]),
    ));
    rows.push(branch(
        "and_dev_zero",
        "jumps",
        &["--markdown", "--and", "/dev/zero"],
        input(&["/dev/zero"]),
    ));
    let map = |name: &str, args: &[&str], want: Want| {
        let mut a = vec!["floquet-map", c];
        a.extend(args);
        row(format!("floquet-map_{name}"), &a, want)
    };
    for (spec, want) in [
        ("nan:1:10", input(&["omega", "finite"])),
        ("0.5:inf:10", input(&["omega", "finite"])),
        ("0.5:2:1", input(&["omega", "at least 2"])),
        ("0.5:2:-1", input(&["omega"])),
        ("0.5:2:1000000000000", input(&["omega", "at most"])),
        ("1e300:1e301:3", input(&["omega"])),
        ("1e-20:1e-19:3", input(&["omega"])),
        ("0.5:2", input(&["omega", "FROM:TO:N"])),
    ] {
        rows.push(map(
            &format!("omega_{spec}"),
            &["--omega", spec, "--eps", "0:0.2:3"],
            want,
        ));
    }
    for (spec, want) in [
        // an undamped map is the classic Ince-Strutt chart: valid (only steady states need zeta > 0)
        ("zeta:0:0.1:3", Want::Runs),
        ("zeta:-1:0.1:3", input(&["zeta"])),
        ("b:-1:1:3", input(&["`b`"])),
        ("fm:1e300:1e301:3", input(&["fm"])),
        ("eps:0:2:3", input(&["eps"])),
        ("nosuch:0:1:3", input(&["nosuch"])),
    ] {
        rows.push(map(
            &format!("x_{spec}"),
            &["--x", spec, "--y", "omega:0.5:1:3"],
            want,
        ));
    }
    rows.push(map(
        "kappa22_huge_fig11",
        &["--x", "kappa22:1e300:1e301:3", "--y", "omega:0.5:1:3"],
        input(&["kappa22"]),
    ));
    rows.push(map(
        "shard_svg",
        &[
            "--omega",
            "0.5:1:3",
            "--eps",
            "0:0.2:3",
            "--shard",
            "1/2",
            "--svg",
            "/tmp/x.svg",
        ],
        input(&["--svg", "--shard"]),
    ));
    rows.push(map(
        "svg_is_input",
        &["--omega", "0.5:1:3", "--eps", "0:0.2:3", "--svg", c],
        input(&["--svg", "is the input"]),
    ));
    rows.push(map(
        "svg_no_folder",
        &[
            "--omega",
            "0.5:1:3",
            "--eps",
            "0:0.2:3",
            "--svg",
            "/nonexistent/m.svg",
        ],
        input(&["--svg", "/nonexistent"]),
    ));
    let chart = |name: &str, x: &str, y: &str, extra: &[&str], want: Want| {
        let mut a = vec!["chart", c, "--x", x, "--y", y, "--no-curves"];
        a.extend(extra);
        row(format!("chart_{name}"), &a, want)
    };
    for (x, want) in [
        ("zeta:0:0.1", input(&["zeta"])),
        ("omega:1e-20:1", input(&["omega"])),
        ("omega:nan:1", input(&["--x", "finite"])),
        ("omega:0.5:inf", input(&["--x", "finite"])),
        ("fm:1e300:1e301", input(&["fm"])),
        ("b:-1:1", input(&["`b`"])),
        ("omega:1", input(&["--x", "NAME:FROM:TO"])),
    ] {
        rows.push(chart(
            &format!("x_{x}"),
            x,
            "eps:0:0.2",
            &["--grid", "3:2"],
            want,
        ));
    }
    for (g, want) in [
        ("0:0", input(&["--grid"])),
        ("2001:2", input(&["--grid"])),
        ("18446744073709551616:2", input(&["--grid"])),
        ("-1:2", usage(&["'-1'"])),
        ("2", input(&["--grid"])),
    ] {
        rows.push(chart(
            &format!("grid_{g}"),
            "omega:0.5:1",
            "eps:0:0.2",
            &["--grid", g],
            want,
        ));
    }
    for s in ["0/3", "4/3", "1/0", "x/y"] {
        rows.push(chart(
            &format!("shard_{s}"),
            "omega:0.5:1",
            "eps:0:0.2",
            &["--grid", "2:2", "--shard", s],
            input(&["--shard"]),
        ));
    }
    rows.push(chart(
        "svg_is_input",
        "omega:0.5:1",
        "eps:0:0.2",
        &["--grid", "2:2", "--svg", c],
        input(&["--svg", "is the input"]),
    ));
    rows.push(chart(
        "svg_is_folder",
        "omega:0.5:1",
        "eps:0:0.2",
        &["--grid", "2:2", "--svg", "/tmp"],
        input(&["--svg", "is a folder"]),
    ));
    let out = scratch_dir().display().to_string();
    let paper = |name: &str, args: &[&str], want: Want| {
        let mut a = vec!["paper"];
        a.extend(args);
        row(format!("paper_{name}"), &a, want)
    };
    for (fig, want) in [
        ("0", input(&["0"])),
        ("99", input(&["99"])),
        ("abc", input(&["abc"])),
        ("", input(&["figure"])),
    ] {
        rows.push(paper(&format!("fig_{fig}"), &[fig, "--out", &out], want));
    }
    for (flag, v) in [
        ("--step", "0"),
        ("--step", "nan"),
        ("--step", "-1"),
        ("--step", "1e-21"),
        ("--tol", "nan"),
        ("--steady-tol", "-1"),
        ("--max-periods", "0"),
        ("--max-steps", "0"),
    ] {
        let arg = format!("{flag}={v}");
        let field = flag.trim_start_matches("--").replace('-', "_");
        let field = match field.as_str() {
            "steady_tol" => "steady.tol".to_string(),
            "max_periods" => "steady.max_periods".to_string(),
            "max_steps" => "--max-steps".to_string(),
            _ => field,
        };
        rows.push(paper(&arg, &["4", "--out", &out, &arg], input(&[&field])));
    }
    rows.push(paper(
        "data_missing",
        &["4", "--out", &out, "--data", "/nonexistent"],
        input(&["/nonexistent"]),
    ));
    rows.push(paper("out_is_file", &["4", "--out", c], input(&["--out"])));
    for spec in ["nan:1:0.1", "1:0.5:0.1", "1:2:0", "1:2:1e-21", "1:2"] {
        rows.push(paper(
            &format!("bifurcation_{spec}"),
            &["11", "--out", &out, "--bifurcation", spec],
            input(&["--bifurcation"]),
        ));
    }
    rows
}

/// Small real shard sets: (chart shards, map shards, sweep shards).
struct Shards {
    chart: [Value; 2],
    map: [Value; 2],
    sweep: [Value; 2],
}

fn run_ok(args: &[&str]) -> Value {
    let out = Command::new(env!("CARGO_BIN_EXE_geardyn"))
        .args(args)
        .output()
        .expect("the binary runs");
    assert_eq!(
        out.status.code(),
        Some(0),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("a JSON shard")
}

fn shards() -> &'static Shards {
    static SHARDS: OnceLock<Shards> = OnceLock::new();
    SHARDS.get_or_init(|| {
        let c = shipped("fig04.json");
        let chart = |k: &str| {
            run_ok(&[
                "chart",
                &c,
                "--x",
                "omega:0.8:1",
                "--y",
                "eps:0:0.2",
                "--grid",
                "3:2",
                "--no-curves",
                "--shard",
                k,
            ])
        };
        let map = |k: &str| {
            run_ok(&[
                "floquet-map",
                &c,
                "--omega",
                "0.5:1:3",
                "--eps",
                "0:0.2:3",
                "--shard",
                k,
            ])
        };
        let sweep = |k: &str| run_ok(&["sweep", &c, "--from", "1", "--to", "1.02", "--shard", k]);
        Shards {
            chart: [chart("1/2"), chart("2/2")],
            map: [map("1/2"), map("2/2")],
            sweep: [sweep("1/2"), sweep("2/2")],
        }
    })
}

/// An edit of a shard's JSON.
type Edit = Box<dyn Fn(&mut Value)>;

/// Crafted shards: each row is shard 1 edited, with the real shard 2.
fn merge_rows() -> Vec<Row> {
    // built once: the tests run in parallel and must not rewrite each other's files
    static ROWS: OnceLock<Vec<Row>> = OnceLock::new();
    ROWS.get_or_init(build_merge_rows).clone()
}

fn build_merge_rows() -> Vec<Row> {
    let s = shards();
    let mut rows = Vec::new();
    let write = |name: &str, v: &Value| scratch(&format!("{name}.json"), v.to_string().as_bytes());
    for (kind, pair) in [("chart", &s.chart), ("map", &s.map), ("sweep", &s.sweep)] {
        let good2 = write(&format!("{kind}-2of2"), &pair[1]);
        let good1 = write(&format!("{kind}-1of2"), &pair[0]);
        rows.push(row(
            format!("merge_{kind}_good"),
            &["merge", &good1, &good2],
            Want::Runs,
        ));
        rows.push(row(
            format!("merge_{kind}_out_is_input"),
            &["merge", &good1, &good2, "--out", &good1],
            input(&["--out", "is the input"]),
        ));
        let mut edits: Vec<(&str, Edit, Want)> = vec![
            (
                "n_0",
                Box::new(|v| v["shard"]["n"] = json!(0)),
                input(&["field `shard`", "n = 0"]),
            ),
            (
                "k_0",
                Box::new(|v| v["shard"]["k"] = json!(0)),
                input(&["field `shard`", "k = 0"]),
            ),
            (
                "k_gt_n",
                Box::new(|v| v["shard"]["k"] = json!(3)),
                input(&["field `shard`", "k = 3"]),
            ),
            (
                "n_huge",
                Box::new(|v| v["shard"]["n"] = json!(u64::MAX)),
                input(&["field `shard`"]),
            ),
            (
                "n_negative",
                Box::new(|v| v["shard"]["n"] = json!(-2)),
                input(&["not a shard"]),
            ),
            (
                "no_shard",
                Box::new(|v| {
                    v.as_object_mut().expect("object").remove("shard");
                }),
                input(&["not a shard"]),
            ),
            (
                "status_failed",
                Box::new(|v| v["status"] = json!("failed")),
                input(&["status"]),
            ),
            (
                "params_zeta_negative",
                Box::new(|v| v["params"]["mesh"]["zeta"] = json!(-1)),
                input(&["field `params`", "`zeta`"]),
            ),
            (
                "params_kappa_huge",
                Box::new(|v| v["params"]["mesh"]["fm"] = json!(1e300)),
                input(&["field `params`", "`fm`"]),
            ),
            (
                "solver_tol",
                Box::new(|v| v["solver"]["flow"]["tol"] = json!(-1)),
                input(&["field `solver.flow`"]),
            ),
            (
                "solver_periods",
                Box::new(|v| v["solver"]["steady"]["max_periods"] = json!(0)),
                input(&["field `solver.steady`"]),
            ),
            (
                "other_case",
                Box::new(|v| v["case"] = json!("other")),
                input(&["differ in `case`"]),
            ),
            (
                "schema",
                Box::new(|v| v["schema"]["version"] = json!(9)),
                input(&["not shards of one run"]),
            ),
        ];
        match kind {
            "chart" => {
                edits.push((
                    "y_n_huge",
                    Box::new(|v| v["y"]["n"] = json!(1_000_000_000_000u64)),
                    input(&["field `y.n`"]),
                ));
                edits.push((
                    "x_n_1",
                    Box::new(|v| v["x"]["n"] = json!(1)),
                    input(&["field `x.n`"]),
                ));
                edits.push((
                    "x_nan",
                    Box::new(|v| v["x"]["from"] = json!("NaN")),
                    input(&["field `x`"]),
                ));
                edits.push((
                    "x_name",
                    Box::new(|v| v["x"]["name"] = json!("nosuch")),
                    input(&["field `x.name`"]),
                ));
                edits.push((
                    "cells_short",
                    Box::new(|v| {
                        v["rows"][0]["cells"].as_array_mut().expect("cells").pop();
                    }),
                    input(&["cells"]),
                ));
                edits.push((
                    "rows_overlap",
                    Box::new(|v| v["rows"][0]["j"] = json!(1)),
                    input(&["rows"]),
                ));
                edits.push((
                    "rows_empty",
                    Box::new(|v| v["rows"] = json!([])),
                    input(&["rows"]),
                ));
            }
            "map" => {
                edits.push((
                    "y_n_huge",
                    Box::new(|v| v["y_axis"]["n"] = json!(100_000_000)),
                    input(&["field `y_axis"]),
                ));
                edits.push((
                    "x_n_huge",
                    Box::new(|v| v["x_axis"]["n"] = json!(u64::MAX)),
                    input(&["field `x_axis"]),
                ));
                edits.push((
                    "x_reversed",
                    Box::new(|v| v["x_axis"]["from"] = json!(5)),
                    input(&["field `x_axis`"]),
                ));
                edits.push((
                    "radius_short",
                    Box::new(|v| {
                        v["lines"][0]["radius"]
                            .as_array_mut()
                            .expect("radius")
                            .pop();
                    }),
                    input(&["lines"]),
                ));
                edits.push((
                    "lines_overlap",
                    Box::new(|v| v["lines"][0]["i"] = json!(1)),
                    input(&["x lines"]),
                ));
            }
            _ => {
                edits.push((
                    "step_tiny",
                    Box::new(|v| v["grid"]["step"] = json!(1e-21)),
                    input(&["field `grid`", "step 1e-21"]),
                ));
                edits.push((
                    "step_zero",
                    Box::new(|v| v["grid"]["step"] = json!(0)),
                    input(&["field `grid`", "`step`"]),
                ));
                edits.push((
                    "grid_missing",
                    Box::new(|v| v["grid"] = json!(null)),
                    input(&["field `grid`"]),
                ));
                edits.push((
                    "up_short",
                    Box::new(|v| {
                        for key in ["up", "down"] {
                            if let Some(a) = v[key].as_array_mut().filter(|a| !a.is_empty()) {
                                a.pop();
                            }
                        }
                    }),
                    input(&["points, expected"]),
                ));
            }
        }
        for (name, edit, want) in edits {
            let mut v = pair[0].clone();
            edit(&mut v);
            let f = write(&format!("{kind}-{name}"), &v);
            rows.push(row(
                format!("merge_{kind}_{name}"),
                &["merge", &f, &good2],
                want,
            ));
        }
        rows.push(row(
            format!("merge_{kind}_twice"),
            &["merge", &good1, &good1],
            input(&["given twice"]),
        ));
        rows.push(row(
            format!("merge_{kind}_missing"),
            &["merge", &good2],
            input(&["1/2 is missing"]),
        ));
    }
    let (c1, c2) = (
        scratch("chart-1of2.json", s.chart[0].to_string().as_bytes()),
        scratch("chart-2of2.json", s.chart[1].to_string().as_bytes()),
    );
    let (s1, s2) = (
        scratch("sweep-1of2.json", s.sweep[0].to_string().as_bytes()),
        scratch("sweep-2of2.json", s.sweep[1].to_string().as_bytes()),
    );
    let (m1, m2) = (
        scratch("map-1of2.json", s.map[0].to_string().as_bytes()),
        scratch("map-2of2.json", s.map[1].to_string().as_bytes()),
    );
    let svg = scratch_dir().join("merged.svg").display().to_string();
    rows.push(row(
        "merge_map_svg",
        &["merge", &m1, &m2, "--svg", &svg],
        Want::Runs,
    ));
    rows.push(row(
        "merge_chart_svg_is_input",
        &["merge", &c1, &c2, "--svg", &c2],
        input(&["--svg", "is the input"]),
    ));
    rows.push(row(
        "merge_sweep_svg",
        &["merge", &s1, &s2, "--svg", &svg],
        input(&["--svg", "sweep"]),
    ));
    rows.push(row(
        "merge_mixed",
        &["merge", &c1, &s2],
        input(&["not shards of one run"]),
    ));
    rows.push(row(
        "merge_dev_zero",
        &["merge", "/dev/zero", &c2],
        input(&["/dev/zero", "not a regular file"]),
    ));
    rows.push(row(
        "merge_folder",
        &["merge", &scratch_dir().display().to_string(), &c2],
        input(&["is a directory"]),
    ));
    // sparse: 300 MiB that take no disk
    let big = scratch_dir().join("chart-big.json");
    std::fs::File::create(&big)
        .and_then(|f| f.set_len(300 << 20))
        .expect("sparse file");
    let big = big.display().to_string();
    rows.push(row(
        "merge_too_big",
        &["merge", &big, &c2],
        input(&["chart-big.json", "larger than the limit"]),
    ));
    rows.push(row(
        "merge_case_file",
        &["merge", &shipped("fig04.json")],
        input(&["not a chart, floquet-map, sweep or basins output"]),
    ));
    rows.push(row(
        "merge_not_json",
        &["merge", &scratch("x.json", b"nope")],
        input(&["not JSON"]),
    ));
    rows
}

/// A closed stdout pipe (`| head`) ends the run quietly.
#[test]
fn hostile_closed_pipe_is_quiet() {
    let mut child = Command::new(env!("CARGO_BIN_EXE_geardyn"))
        .args([
            "simulate",
            &shipped("fig04.json"),
            "--periods",
            "2000",
            "--samples",
            "500",
        ])
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("starts");
    let mut head = [0u8; 16];
    use std::io::Read;
    child
        .stdout
        .take()
        .expect("stdout")
        .read_exact(&mut head)
        .expect("some output");
    // stdout is closed here, with most of the output unwritten
    let start = Instant::now();
    while child.try_wait().expect("wait").is_none() {
        assert!(start.elapsed() < LIMIT, "no end after the pipe closed");
        std::thread::sleep(Duration::from_millis(5));
    }
    let out = child.wait_with_output().expect("ends");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{err}");
    assert!(err.is_empty(), "{err}");
}

/// An output that cannot be written is found before the computation, and the old file
/// (here: the case file given as the output) is intact.
#[test]
fn hostile_output_over_input_keeps_the_input() {
    let case = edited("fig04.json", "keep-me", |_| {});
    let before = std::fs::read(&case).expect("reads");
    let r = row(
        "out_is_case",
        &["sweep", &case, "--out", &case],
        input(&["--out", "is the input"]),
    );
    check(&r).expect("refused as bad input");
    // a second name for the same file is the same file
    let alias = format!("{}/./keep-me.json", scratch_dir().display());
    let r = row(
        "out_alias",
        &["simulate", &case, "--out", &alias],
        input(&["--out", "is the input"]),
    );
    check(&r).expect("refused as bad input");
    assert_eq!(std::fs::read(&case).expect("reads"), before);
}

#[test]
fn hostile_table_has_200_rows() {
    let n = case_file_rows().len() + set_rows().len() + flag_rows().len() + merge_rows().len();
    assert!(n >= 200, "only {n} rows");
    let docs =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/bad-input.md"))
            .expect("docs/bad-input.md");
    assert!(
        docs.contains(&format!("a table of {n} hostile inputs")),
        "docs/bad-input.md does not state the {n} rows"
    );
}

#[test]
fn hostile_case_files() {
    run_all("case files", &case_file_rows());
}

#[test]
fn hostile_set_values() {
    run_all("--set", &set_rows());
}

#[test]
fn hostile_flags() {
    run_all("flags", &flag_rows());
}

#[test]
fn hostile_merge() {
    run_all("merge", &merge_rows());
}

/// `&lt;` and friends back to text, `\|` to `|`.
fn unescape(s: &str) -> String {
    s.replace("&lt;", "<")
        .replace("&gt;", ">")
        .replace("&amp;", "&")
        .replace("\\|", "|")
}

/// The rows of docs/bad-input.md whose input is a whole command line on a shipped case
/// (`sweep --step 0`, `fig11: --set kappa22=0`), with the message and exit code shown.
fn doc_rows() -> Vec<(Vec<String>, String, i32)> {
    let text =
        std::fs::read_to_string(Path::new(env!("CARGO_MANIFEST_DIR")).join("docs/bad-input.md"))
            .expect("docs/bad-input.md");
    let mut rows = Vec::new();
    for line in text.lines() {
        let cols: Vec<&str> = line.split(" | ").collect();
        if cols.len() != 3 || !line.starts_with("| ") || !line.ends_with(" |") {
            continue;
        }
        let (input, msg) = (cols[0].trim_start_matches("| "), cols[1]);
        let Ok(code) = cols[2].trim_end_matches(" |").trim().parse::<i32>() else {
            continue;
        };
        let (case, cmd) = match input.split_once(": ") {
            Some((c @ ("fig04" | "fig11"), rest)) => (c, rest),
            _ => ("fig04", input),
        };
        let Some(cmd) = cmd.strip_prefix('`').and_then(|c| c.strip_suffix('`')) else {
            continue;
        };
        let words: Vec<&str> = cmd.split_whitespace().collect();
        let sub = words.first().copied().unwrap_or("");
        let known = [
            "simulate",
            "sweep",
            "branch",
            "jumps",
            "floquet-map",
            "chart",
        ];
        let (sub, rest) = if known.contains(&sub) {
            (sub, &words[1..])
        } else {
            ("simulate", &words[..])
        };
        if cmd.contains("...")
            || cmd.contains('`')
            || (!rest.is_empty() && !rest[0].starts_with("--"))
        {
            continue;
        }
        let msg = msg
            .strip_prefix("<code>")
            .and_then(|m| m.strip_suffix("</code>"))
            .or_else(|| msg.strip_prefix('`').and_then(|m| m.strip_suffix('`')));
        let Some(msg) = msg else { continue };
        let mut args = vec![sub.to_string()];
        if words.len() > 1 || !known.contains(&words[0]) {
            args.push(shipped(&format!("{case}.json")));
        }
        args.extend(rest.iter().map(|s| s.to_string()));
        rows.push((args, unescape(msg), code));
    }
    rows
}

/// The messages of docs/bad-input.md are the binary's: every row that is a whole command
/// line gives exactly the message and exit code shown (its first line, for clap's).
#[test]
fn hostile_docs_messages_are_the_binarys() {
    let rows = doc_rows();
    assert!(
        rows.len() >= 40,
        "only {} command rows found in the docs",
        rows.len()
    );
    let mut stale = Vec::new();
    for (args, msg, code) in &rows {
        let out = Command::new(env!("CARGO_BIN_EXE_geardyn"))
            .args(args)
            .current_dir(env!("CARGO_MANIFEST_DIR"))
            .output()
            .expect("runs");
        let err = String::from_utf8_lossy(&out.stderr);
        let first = err.lines().next().unwrap_or("");
        if out.status.code() != Some(*code) || first != msg {
            stale.push(format!(
                "{:?}\n    docs:   {msg} (exit {code})\n    binary: {first} (exit {:?})",
                &args[2..],
                out.status.code()
            ));
        }
    }
    assert!(
        stale.is_empty(),
        "{} stale rows in docs/bad-input.md:\n{}",
        stale.len(),
        stale.join("\n")
    );
}
