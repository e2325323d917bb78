//! The `geardyn` binary end to end: every row of the bad-input tour (docs/bad-input.md)
//! exits with code 2 and a one-line message naming the field and the rule, never a
//! panic; a smoke run of every subcommand writes JSON with a schema; the same command
//! twice writes byte-identical JSON.

use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// Run the real binary.
fn geardyn(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_geardyn"))
        .args(args)
        .output()
        .expect("the geardyn binary runs")
}

/// Path of a shipped case file as a string.
fn shipped(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("data/paper")
        .join(name)
        .display()
        .to_string()
}

/// A scratch directory of this test process.
fn scratch_dir() -> PathBuf {
    let dir = std::env::temp_dir().join(format!("geardyn-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch directory");
    dir
}

/// A scratch file with `bytes`, named after the test row.
fn scratch(name: &str, bytes: &[u8]) -> String {
    let path = scratch_dir().join(name);
    std::fs::write(&path, bytes).expect("scratch file written");
    path.display().to_string()
}

/// A shipped case with one edit to its JSON, written to a scratch file.
fn mutated(base: &str, name: &str, edit: impl FnOnce(&mut Value)) -> String {
    let text = std::fs::read_to_string(shipped(base)).expect("shipped case reads");
    let mut v: Value = serde_json::from_str(&text).expect("shipped case parses");
    edit(&mut v);
    scratch(
        &format!("{name}.json"),
        serde_json::to_string_pretty(&v)
            .expect("serializes")
            .as_bytes(),
    )
}

/// fig04 (gear pair) with `params.mesh.<key>` set to `value`.
fn mesh(name: &str, key: &str, value: Value) -> String {
    mutated("fig04.json", name, |v| v["params"]["mesh"][key] = value)
}

/// fig11 (rotor-bearing) with `params.bearings.<key>` set to `value`.
fn bearing(name: &str, key: &str, value: Value) -> String {
    mutated("fig11.json", name, |v| v["params"]["bearings"][key] = value)
}

/// Exit code 2, nothing on stdout, a one-line message on stderr containing every needle.
fn assert_bad(args: &[&str], needles: &[&str]) {
    let out = geardyn(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: stderr {err}");
    assert!(out.stdout.is_empty(), "{args:?}: wrote output");
    assert_eq!(err.lines().count(), 1, "{args:?}: not one line: {err}");
    assert!(err.starts_with("error: "), "{err}");
    assert!(!err.contains("panicked"), "{err}");
    for n in needles {
        assert!(err.contains(n), "{args:?}: {err:?} lacks {n:?}");
    }
}

/// Exit code 2 from the argument parser (clap's message is several lines: usage, hint).
fn assert_bad_usage(args: &[&str], needles: &[&str]) {
    let out = geardyn(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{args:?}: stderr {err}");
    assert!(out.stdout.is_empty());
    assert!(
        err.lines().next().unwrap_or("").starts_with("error: "),
        "{err}"
    );
    for n in needles {
        assert!(err.contains(n), "{args:?}: {err:?} lacks {n:?}");
    }
}

/// The case file rows: `simulate CASE` on a bad file.
macro_rules! bad_case {
    ($($test:ident: $file:expr => [$($needle:expr),+];)+) => {$(
        #[test]
        fn $test() {
            let file: String = $file;
            assert_bad(&["simulate", &file], &[$($needle),+]);
        }
    )+};
}

bad_case! {
    case_unknown_field: mesh("unknown_field", "omgea", 1.0.into())
        => ["field `params.mesh.omgea`", "unknown field `omgea`"];
    case_unknown_top_field: mutated("fig04.json", "unknown_top", |v| v["colour"] = "red".into())
        => ["unknown field `colour`", "expected one of"];
    case_missing_field: mutated("fig04.json", "missing_zeta", |v| {
        v["params"]["mesh"].as_object_mut().expect("object").remove("zeta");
    }) => ["field `params.mesh`", "missing field `zeta`"];
    case_missing_name: mutated("fig04.json", "missing_name", |v| {
        v.as_object_mut().expect("object").remove("name");
    }) => ["missing field `name`"];
    case_missing_bearing_field: mutated("fig11.json", "missing_kappa11", |v| {
        v["params"]["bearings"].as_object_mut().expect("object").remove("kappa11");
    }) => ["field `params.bearings`", "missing field `kappa11`"];
    case_string_for_number: mesh("string_eps", "eps", "0.2".into())
        => ["field `params.mesh.eps`", "invalid type: string \"0.2\", expected f64"];
    case_number_for_list: mesh("scalar_fah", "fah", 0.05.into())
        => ["field `params.mesh.fah`", "expected a sequence"];
    case_wrong_list_item: mesh("fah_item", "fah", serde_json::json!([0.05, "x"]))
        => ["field `params.mesh.fah[1]`", "invalid type: string \"x\""];
    case_unknown_model: mutated("fig04.json", "bad_model", |v| v["model"] = "planetary".into())
        => ["field `model`", "unknown variant `planetary`"];
    case_negative_figure_number: mutated("fig04.json", "fig_number", |v| v["figure"]["number"] = (-4).into())
        => ["field `figure.number`", "invalid value"];
    case_infinity_literal: scratch("infinity.json", fig04_text("1", "Infinity").as_bytes())
        => ["field `params.mesh.eps`", "JSON has no NaN or Infinity"];
    case_nan_literal: scratch("nan.json", fig04_text("NaN", "0.2").as_bytes())
        => ["field `params.mesh.omega`", "JSON has no NaN or Infinity"];
    case_number_out_of_range: scratch("1e400.json", fig04_text("1e400", "0.2").as_bytes())
        => ["field `params.mesh.omega`", "number out of range"];
    case_negative_damping: mesh("neg_zeta", "zeta", (-0.05).into())
        => ["`zeta` = -0.05", "damping must be >= 0"];
    case_zero_damping: mesh("zero_zeta", "zeta", 0.0.into())
        => ["`zeta` = 0", "must be > 0 for a steady state"];
    case_negative_bearing_damping: bearing("neg_zeta11", "zeta11", (-0.01).into())
        => ["`zeta11` = -0.01", "must be >= 0"];
    case_negative_coupling_damping: bearing("neg_zeta23", "zeta23", (-0.01).into())
        => ["`zeta23` = -0.01", "must be >= 0"];
    case_negative_backlash: mesh("neg_b", "b", (-1.0).into())
        => ["`b` = -1", "the half backlash must be >= 0"];
    case_negative_bearing_clearance: bearing("neg_bb1", "bb1", (-0.5).into())
        => ["`bb1` = -0.5", "must be >= 0"];
    case_zero_frequency: mesh("zero_omega", "omega", 0.0.into())
        => ["`omega` = 0", "the mesh frequency must be > 0"];
    case_negative_frequency: mesh("neg_omega", "omega", (-1.0).into())
        => ["`omega` = -1", "the mesh frequency must be > 0"];
    case_absurd_frequency: mesh("huge_omega", "omega", 2e4.into())
        => ["`omega` = 20000", "must be <= 1e4"];
    case_stiffness_not_positive: mesh("eps_big", "eps", 1.2.into())
        => ["`eps` = 1.2", "the mesh stiffness must stay positive"];
    case_harmonics_not_positive: mutated("fig04.json", "eps_ratios", |v| {
        v["params"]["mesh"]["eps_ratios"] = serde_json::json!([1.0, 4.0]);
        v["params"]["mesh"]["eps_phases"] = serde_json::json!([0.0, 0.0]);
    }) => ["`eps` = 0.2", "the mesh stiffness must stay positive: sum |eps_r| ="];
    case_zero_bearing_stiffness: bearing("zero_kappa22", "kappa22", 0.0.into())
        => ["`kappa22` = 0", "bearing stiffness must be > 0"];
    case_negative_bearing_stiffness: bearing("neg_kappa13", "kappa13", (-0.25).into())
        => ["`kappa13` = -0.25", "must be >= 0"];
    case_fah_phases_length: mutated("fig04.json", "fah_phases", |v| {
        v["params"]["mesh"]["fah"] = serde_json::json!([0.05, 0.01]);
        v["params"]["mesh"]["fah_phases"] = serde_json::json!([0.0]);
    }) => ["`fah_phases` = 1 entries", "must have one phase per fah harmonic (2)"];
    case_eps_phases_length: mesh("eps_phases", "eps_ratios", serde_json::json!([1.0, 0.5]))
        => ["`eps_phases` = 1 entries", "must have one phase per eps_ratios entry (2)"];
    case_fat_phases_length: mutated("fig11.json", "fat_phases", |v| {
        v["params"]["bearings"]["fat"] = serde_json::json!([0.1]);
        v["params"]["bearings"]["fat_phases"] = serde_json::json!([0.0, 1.0]);
        v["params"]["bearings"]["omega_t"] = 0.3.into();
    }) => ["`fat_phases` = 2 entries", "must have one phase per fat harmonic (1)"];
    case_fat_without_frequency: bearing("fat_no_omega_t", "fat", serde_json::json!([0.1]))
        => ["`omega_t` = 0", "must be > 0 when fat is set"];
    case_empty_fah: mesh("empty_fah", "fah", serde_json::json!([]))
        => ["`fah` = []", "give at least the first harmonic"];
    case_too_many_harmonics: mesh("long_fah", "fah", serde_json::json!(vec![0.001; 100]))
        => ["`fah` = 100 entries", "at most 32 harmonics"];
    case_reversed_figure_range: mutated("fig04.json", "range", |v| {
        v["figure"]["omega_range"] = serde_json::json!([2.0, 0.2]);
    }) => ["`figure.omega_range` = [2, 0.2]", "0 < from < to"];
    case_bad_figure_eps: mutated("fig04.json", "fig_eps", |v| {
        v["figure"]["eps_values"] = serde_json::json!([0.0, 1.5]);
    }) => ["`figure.eps_values[1]` = 1.5", "each figure eps must be a valid eps", "must be < 1"];
    case_short_figure_range: mutated("fig04.json", "range1", |v| {
        v["figure"]["omega_range"] = serde_json::json!([2.0]);
    }) => ["field `figure.omega_range`", "invalid length 1"];
    case_wrong_schema: mutated("fig04.json", "schema", |v| v["schema"] = "geardyn.case/9".into())
        => ["`schema` = geardyn.case/9", "must be geardyn.case/1"];
    case_bearings_on_gear_pair: mutated("fig04.json", "pair_bearings", |v| {
        let br = serde_json::from_str::<Value>(&std::fs::read_to_string(shipped("fig11.json")).expect("reads"))
            .expect("parses")["params"]["bearings"].clone();
        v["params"]["bearings"] = br;
    }) => ["`params.bearings` = present", "only the rotor_bearing model has bearings"];
    case_rotor_without_bearings: mutated("fig11.json", "rb_no_bearings", |v| {
        v["params"].as_object_mut().expect("object").remove("bearings");
    }) => ["`params.bearings` = missing", "needs its bearing parameters"];
    case_missing_file: scratch_dir().join("nonexistent.json").display().to_string()
        => ["cannot read case file", "nonexistent.json", "No such file"];
    case_directory: scratch_dir().display().to_string()
        => ["cannot read case file", "is a directory"];
    case_not_utf8: scratch("binary.json", &[0xff, 0xfe, 0x00, 0x7b, 0x80])
        => ["cannot read case file", "valid UTF-8"];
    case_not_json: scratch("not_json.json", b"this is not json\n")
        => ["not a JSON object: a case file starts with `{`"];
    case_top_level_array: scratch("array.json", b"[1, 2, 3]")
        => ["not a JSON object"];
    case_empty_file: scratch("empty.json", b"  \n")
        => ["the file is empty"];
    case_truncated_json: scratch("truncated.json", &fig04_text("1", "0.2").as_bytes()[..90])
        => ["EOF while parsing"];
}

/// A minimal gear-pair case with `omega` and `eps` written verbatim (to try non-JSON
/// number literals).
fn fig04_text(omega: &str, eps: &str) -> String {
    format!(
        r#"{{"schema":"geardyn.case/1","name":"x","model":"gear_pair","params":{{"mesh":{{"omega":{omega},"eps":{eps},"fm":0.1,"fah":[0.05],"zeta":0.05,"b":1}}}}}}"#
    )
}

/// The `--set` rows: `simulate CASE --set ...`.
macro_rules! bad_set {
    ($($test:ident: $case:literal $set:literal => [$($needle:expr),+];)+) => {$(
        #[test]
        fn $test() {
            assert_bad(&["simulate", &shipped($case), "--set", $set], &[$($needle),+]);
        }
    )+};
}

bad_set! {
    set_nan: "fig04.json" "eps=nan" => ["`eps` = NaN", "must be a finite number"];
    set_inf: "fig04.json" "omega=inf" => ["`omega` = inf", "must be a finite number"];
    set_minus_inf: "fig04.json" "fm=-inf" => ["`fm` = -inf", "must be a finite number"];
    set_nan_harmonic: "fig04.json" "fah2=NaN" => ["`fah2` = NaN", "must be a finite number"];
    set_nan_bearing: "fig11.json" "kappa13=nan" => ["`kappa13` = NaN", "must be a finite number"];
    set_negative_damping: "fig04.json" "zeta=-1" => ["`zeta` = -1", "damping must be >= 0"];
    set_zero_damping: "fig04.json" "zeta=0" => ["`zeta` = 0", "must be > 0 for a steady state"];
    set_negative_bearing_damping: "fig11.json" "zeta22=-1" => ["`zeta22` = -1", "must be >= 0"];
    set_negative_backlash: "fig04.json" "b=-0.1" => ["`b` = -0.1", "the half backlash must be >= 0"];
    set_zero_frequency: "fig04.json" "omega=0" => ["`omega` = 0", "the mesh frequency must be > 0"];
    set_absurd_frequency: "fig04.json" "omega=1e5" => ["`omega` = 100000", "must be <= 1e4"];
    set_stiffness_not_positive: "fig04.json" "eps=1" => ["`eps` = 1", "must be < 1"];
    set_zero_bearing_stiffness: "fig11.json" "kappa22=0" => ["`kappa22` = 0", "bearing stiffness must be > 0"];
    set_fat_without_frequency: "fig11.json" "fat3=0.1" => ["`omega_t` = 0", "must be > 0 when fat is set"];
    set_absurd_harmonic: "fig04.json" "fah100000000=0.01" => ["`fah100000000`", "harmonic index of fahN must be between 1 and 32"];
    set_absurd_stiffness_harmonic: "fig04.json" "eps40=0.01" => ["`eps40`", "between 1 and 32"];
    set_unknown_name: "fig04.json" "kappa11=1" => ["unknown parameter `kappa11` for model gear_pair", "known: omega"];
    set_no_equals: "fig04.json" "eps" => ["--set \"eps\"", "expected NAME=VALUE"];
    set_empty_name: "fig04.json" "=0.3" => ["--set \"=0.3\"", "expected NAME=VALUE"];
    set_not_a_number: "fig04.json" "eps=abc" => ["--set eps", "\"abc\" is not a number"];
    set_empty_value: "fig04.json" "eps=" => ["--set eps", "\"\" is not a number"];
}

/// Rows on other options: `geardyn ARGS...` with the shipped fig04 case first.
macro_rules! bad_args {
    ($($test:ident: $cmd:literal [$($arg:literal),*] => [$($needle:expr),+];)+) => {$(
        #[test]
        fn $test() {
            let case = shipped("fig04.json");
            assert_bad(&[$cmd, &case, $($arg),*], &[$($needle),+]);
        }
    )+};
}

bad_args! {
    sweep_zero_step: "sweep" ["--step", "0"] => ["`step` = 0", "must be > 0"];
    sweep_negative_step: "sweep" ["--step=-0.01"] => ["`step` = -0.01", "must be > 0"];
    sweep_negative_step_spaced: "sweep" ["--step", "-0.01"] => ["`step` = -0.01", "must be > 0"];
    sweep_nan_step: "sweep" ["--step", "nan"] => ["`step` = NaN", "must be a finite number"];
    sweep_reversed_range: "sweep" ["--from", "2", "--to", "1"] => ["`to` = 1", "must be >= from (the direction is chosen by --direction)"];
    sweep_zero_from: "sweep" ["--from", "0", "--to", "1"] => ["`from` = 0", "the mesh frequency must be > 0"];
    sweep_negative_from: "sweep" ["--from=-1", "--to", "1"] => ["`from` = -1", "the mesh frequency must be > 0"];
    sweep_nan_from: "sweep" ["--from", "nan"] => ["`from` = NaN", "must be a finite number"];
    sweep_absurd_grid: "sweep" ["--from", "1", "--to", "1.1", "--step", "1e-9"] => ["`step` = 1e-9", "gives more than 10^6 points"];
    sweep_absurd_frequency: "sweep" ["--from", "1", "--to", "1e5", "--step", "1000"] => ["`to` = 100000", "must be <= 1e4"];
    solver_zero_tol: "simulate" ["--tol", "0"] => ["solver option `tol`", "must be a finite number > 0"];
    solver_nan_tol: "simulate" ["--tol", "nan"] => ["solver option `tol`", "must be a finite number > 0"];
    solver_zero_cells: "simulate" ["--cells", "0"] => ["solver option `cells`", "must be between 1 and max_cells"];
    solver_absurd_cells: "simulate" ["--cells", "100000000"] => ["solver option `cells`", "must be between 1 and max_cells"];
    solver_negative_steady_tol: "simulate" ["--steady-tol=-1"] => ["solver option `steady.tol`", "must be a finite number > 0"];
    solver_zero_max_periods: "simulate" ["--max-periods", "0"] => ["solver option `steady.max_periods`", "between 1 and 10^7"];
    solver_absurd_max_periods: "simulate" ["--max-periods", "100000000"] => ["solver option `steady.max_periods`", "between 1 and 10^7"];
    simulate_zero_periods: "simulate" ["--periods", "0"] => ["--periods and --samples must be between 1 and 100000"];
    simulate_absurd_samples: "simulate" ["--samples", "1000000000"] => ["--periods and --samples must be between 1 and 100000"];
    simulate_x0_length: "simulate" ["--x0", "1,2,3"] => ["--x0", "expected 2 finite numbers"];
    simulate_x0_nan: "simulate" ["--x0", "nan,0"] => ["--x0: NaN is not finite", "expected 2 finite numbers"];
    simulate_x0_text: "simulate" ["--x0", "a,b"] => ["--x0 \"a,b\"", "expected 2 comma-separated numbers"];
    branch_unknown_param: "branch" ["--param", "kappa11"] => ["--param", "unknown parameter `kappa11`"];
    branch_equal_ends: "branch" ["--from", "1", "--to", "1"] => ["--from 1 --to 1", "need two different finite values"];
    branch_invalid_end: "branch" ["--from=-1", "--to", "1"] => ["--from -1", "`omega` = -1", "the mesh frequency must be > 0"];
    branch_end_beyond_rule: "branch" ["--param", "eps", "--from", "0", "--to", "2"] => ["--to 2", "`eps` = 2", "the mesh stiffness must stay positive"];
    branch_zero_period: "branch" ["--period", "0"] => ["--period 0", "must be between 1 and 16"];
    branch_zero_ds_max: "branch" ["--ds-max", "0"] => ["continuation option `ds`", "ds <= ds_max"];
    map_reversed_axis: "floquet-map" ["--omega", "2.5:0.5:20"] => ["axis `omega` range 2.5:0.5 must increase (from < to)"];
    map_empty_axis: "floquet-map" ["--omega", "0.5:2.5:0"] => ["axis `omega` has 0 points", "at least 2 per axis"];
    map_absurd_axis: "floquet-map" ["--omega", "0.5:2.5:100000000"] => ["axis `omega` has 100000000 points", "at most 4000 per axis"];
    map_unknown_param: "floquet-map" ["--x", "nosuch:0:1:10"] => ["unknown parameter `nosuch` for model gear_pair"];
    map_invalid_point: "floquet-map" ["--x", "omega:0:1:10"] => ["--x: at omega = 0", "`omega` = 0: the mesh frequency must be > 0"];
    map_axis_syntax: "floquet-map" ["--omega", "0.5:2.5"] => ["`omega` range `0.5:2.5` must be FROM:TO:N"];
    map_nan_axis: "floquet-map" ["--omega", "nan:2:10"] => ["axis `omega` range NaN:2 must be finite"];
    map_same_axes: "floquet-map" ["--x", "eps:0:0.5:10", "--y", "eps:0:0.5:10"] => ["both axes are `eps`"];
    branch_zero_max_steps: "branch" ["--max-steps", "0"] => ["continuation option `max_steps`", "must be >= 1"];
    chart_unknown_param: "chart" ["--x", "nosuch:0:1", "--y", "eps:0:0.5"] => ["--x", "unknown parameter `nosuch` for model gear_pair"];
    chart_reversed_axis: "chart" ["--x", "omega:2:1", "--y", "eps:0:0.5"] => ["--x \"omega:2:1\"", "FROM = 2 must be < TO = 1"];
    chart_equal_ends: "chart" ["--x", "omega:0.2:2", "--y", "eps:0.5:0.5"] => ["--y \"eps:0.5:0.5\"", "must be < TO"];
    chart_axis_syntax: "chart" ["--x", "omega:0.2", "--y", "eps:0:0.5"] => ["--x \"omega:0.2\"", "expected NAME:FROM:TO"];
    chart_axis_not_a_number: "chart" ["--x", "omega:a:2", "--y", "eps:0:0.5"] => ["--x \"omega:a:2\"", "\"a\" is not a number"];
    chart_nan_axis: "chart" ["--x", "omega:nan:2", "--y", "eps:0:0.5"] => ["--x \"omega:nan:2\"", "must be finite"];
    chart_same_axes: "chart" ["--x", "eps:0:0.2", "--y", "eps:0:0.5"] => ["--x and --y are both `eps`"];
    chart_invalid_point: "chart" ["--x", "omega:0:2", "--y", "eps:0:0.5"] => ["--x omega:0:2: at omega = 0", "the mesh frequency must be > 0"];
    chart_invalid_y_point: "chart" ["--x", "omega:0.2:2", "--y", "eps:0:1.5"] => ["--y eps:0:1.5", "the mesh stiffness must stay positive"];
    chart_grid_too_small: "chart" ["--x", "omega:0.2:2", "--y", "eps:0:0.5", "--grid", "1:5"] => ["--grid \"1:5\"", "NX = 1 must be between 2 and 2000"];
    chart_grid_too_big: "chart" ["--x", "omega:0.2:2", "--y", "eps:0:0.5", "--grid", "5:100000"] => ["--grid \"5:100000\"", "NY = 100000 must be between 2 and 2000"];
    chart_starts_too_many: "chart" ["--x", "omega:0.2:2", "--y", "eps:0:0.5", "--starts", "65"] => ["--starts 65", "at most 64 starting states per cell"];
    chart_grid_syntax: "chart" ["--x", "omega:0.2:2", "--y", "eps:0:0.5", "--grid", "46"] => ["--grid \"46\"", "expected NX:NY"];
    chart_grid_not_a_number: "chart" ["--x", "omega:0.2:2", "--y", "eps:0:0.5", "--grid", "a:5"] => ["--grid \"a:5\"", "NX must be a whole number"];
    chart_shard_zero: "chart" ["--x", "omega:0.2:2", "--y", "eps:0:0.5", "--shard", "0/3"] => ["--shard \"0/3\"", "K must be between 1 and N"];
    chart_shard_beyond: "chart" ["--x", "omega:0.2:2", "--y", "eps:0:0.5", "--shard", "4/3"] => ["--shard \"4/3\"", "K must be between 1 and N"];
    chart_shard_syntax: "chart" ["--x", "omega:0.2:2", "--y", "eps:0:0.5", "--shard", "2"] => ["--shard \"2\"", "expected K/N"];
    chart_shard_zero_n: "chart" ["--x", "omega:0.2:2", "--y", "eps:0:0.5", "--shard", "0/0"] => ["--shard \"0/0\"", "N must be between 1 and 100000"];
    chart_basin_starts_too_many: "chart" ["--x", "omega:0.2:2", "--y", "eps:0:0.5", "--basin-starts", "9"] => ["--basin-starts 9", "at most a 8 x 8 grid"];
    chart_max_period_not_a_cascade_period: "chart" ["--x", "omega:0.2:2", "--y", "eps:0:0.5", "--max-period", "3"] => ["`max_period`: 3", "must be 1, 2, 4, 8 or 16"];
    chart_svg_with_shard: "chart" ["--x", "omega:0.2:2", "--y", "eps:0:0.5", "--shard", "1/2", "--svg", "x.svg"] => ["--svg with --shard", "geardyn merge --svg"];
    sweep_bad_shard: "sweep" ["--shard", "3/2"] => ["--shard \"3/2\"", "K must be between 1 and N"];
    sweep_shard_not_a_number: "sweep" ["--shard", "a/2"] => ["--shard \"a/2\"", "K must be a whole number"];
}

#[test]
fn merge_not_a_shard_output() {
    assert_bad(
        &["merge", &shipped("fig04.json")],
        &[
            "merge:",
            "fig04.json",
            "not a chart, floquet-map, sweep or basins output",
        ],
    );
}

#[test]
fn merge_missing_file() {
    let missing = scratch_dir().join("no-shard.json").display().to_string();
    assert_bad(
        &["merge", &missing],
        &["merge: cannot read", "no-shard.json", "No such file"],
    );
}

#[test]
fn merge_not_json() {
    let file = scratch("shard_text.json", b"not json");
    assert_bad(
        &["merge", &file],
        &["merge:", "shard_text.json", "not JSON"],
    );
}

#[test]
fn usage_merge_without_files() {
    assert_bad_usage(&["merge"], &["<FILE>"]);
}

#[test]
fn usage_unknown_order() {
    assert_bad_usage(
        &["simulate", &shipped("fig04.json"), "--order", "5"],
        &[
            "invalid value '5' for '--order <ORDER>'",
            "possible values: 4, 6",
        ],
    );
}

#[test]
fn usage_unknown_direction() {
    assert_bad_usage(
        &["sweep", &shipped("fig04.json"), "--direction", "sideways"],
        &["invalid value 'sideways' for '--direction <DIRECTION>'"],
    );
}

#[test]
fn usage_step_not_a_number() {
    assert_bad_usage(
        &["sweep", &shipped("fig04.json"), "--step", "abc"],
        &["invalid value 'abc' for '--step <STEP>'"],
    );
}

#[test]
fn usage_starts_negative() {
    assert_bad_usage(
        &[
            "chart",
            &shipped("fig04.json"),
            "--x",
            "omega:0.2:2",
            "--y",
            "eps:0:0.5",
            "--starts=-1",
        ],
        &["invalid value '-1' for '--starts <N>'"],
    );
}

#[test]
fn usage_missing_case() {
    assert_bad_usage(&["simulate"], &["<CASE>"]);
}

/// Exit code 1, one line on stderr containing every needle.
fn assert_failure(args: &[&str], needles: &[&str]) {
    let out = geardyn(args);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{args:?}: stderr {err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    for n in needles {
        assert!(err.contains(n), "{args:?}: {err:?} lacks {n:?}");
    }
}

#[test]
fn solver_failure_exponential_overflow() {
    assert_failure(
        &["simulate", &shipped("fig04.json"), "--set", "zeta=1e6"],
        &[
            "solver failure at omega = 1",
            "matrix exponential scaling overflow",
        ],
    );
}

#[test]
fn unwritable_output_file() {
    let out = scratch_dir()
        .join("no/such/dir/x.json")
        .display()
        .to_string();
    // found before any computation: bad input
    assert_bad(
        &["simulate", &shipped("fig04.json"), "--out", &out],
        &["--out", "No such file or directory"],
    );
}

/// A solver failure (not bad input) exits with 1 and states its cause once: at
/// W = 0.001 a tolerance of 1e-15 cannot be met within the cell budget (the default
/// 1e-12 can, and gives p_a to 1.4e-15 of a run with twice the cells).
#[test]
fn solver_failure_exits_1_with_the_cause_once() {
    let out = geardyn(&[
        "simulate",
        &shipped("fig04.json"),
        "--set",
        "omega=0.001",
        "--tol",
        "1e-15",
    ]);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(1), "{err}");
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("solver failure at omega = 0.001"), "{err}");
    assert_eq!(err.matches("not reached").count(), 1, "{err}");
}

/// Parse stdout as JSON, check its exit code and schema name.
fn run_json(args: &[&str], schema: &str) -> (Value, Vec<u8>) {
    let out = geardyn(args);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: Value = serde_json::from_slice(&out.stdout).expect("stdout is JSON");
    assert_eq!(v["schema"]["name"], schema, "{args:?}");
    assert!(v["schema"]["version"].as_u64().is_some());
    (v, out.stdout)
}

#[test]
fn smoke_simulate() {
    for case in ["fig04.json", "fig11.json"] {
        let (v, _) = run_json(
            &[
                "simulate",
                &shipped(case),
                "--periods",
                "1",
                "--samples",
                "16",
            ],
            "geardyn.simulate",
        );
        assert_eq!(v["history"]["t"].as_array().map(Vec::len), Some(17));
        assert!(v["steady"]["p_a"].as_f64().is_some_and(f64::is_finite));
    }
}

#[test]
fn smoke_sweep() {
    let (v, _) = run_json(
        &[
            "sweep",
            &shipped("fig04.json"),
            "--from",
            "0.5",
            "--to",
            "0.6",
            "--step",
            "0.05",
        ],
        "geardyn.sweep",
    );
    assert_eq!(v["status"], "ok");
    assert_eq!(v["up"].as_array().map(Vec::len), Some(3));
    assert_eq!(v["down"].as_array().map(Vec::len), Some(3));
}

#[test]
fn smoke_branch() {
    let (v, _) = run_json(
        &[
            "branch",
            &shipped("fig04.json"),
            "--from",
            "0.8",
            "--to",
            "1.0",
        ],
        "geardyn.branch",
    );
    assert!(v.as_object().is_some_and(|o| o.len() > 5), "{v}");
}

#[test]
fn smoke_jumps() {
    run_json(&["jumps", &shipped("fig04.json")], "geardyn.jumps");
}

/// The README table's format: one row per eps with the located jump frequencies (those
/// of the JSON output), and
/// no footnote mark when every landing attractor is periodic.
#[test]
fn jumps_markdown_row() {
    let fig04 = shipped("fig04.json");
    let out = geardyn(&["jumps", &fig04, "--set", "eps=0.2", "--markdown"]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).expect("utf-8");
    let row = text
        .lines()
        .find(|l| l.starts_with("| fig04 | 0.2 |"))
        .unwrap_or_else(|| panic!("no eps = 0.2 row in\n{text}"));
    let cells: Vec<&str> = row.split('|').map(str::trim).collect();
    // the values themselves are checked against a brute-force sweep
    // (cli_values::jumps_against_brute_force_sweep); here: the row prints the JSON's
    let (v, _) = run_json(&["jumps", &fig04, "--set", "eps=0.2"], "geardyn.jumps");
    let at = |k: &str| {
        let j = v["jumps"]
            .as_array()
            .unwrap()
            .iter()
            .find(|j| j["kind"] == k)
            .unwrap();
        format!("{:.10}", j["omega"].as_f64().unwrap())
    };
    assert_eq!(cells[3], at("up_sweep"), "{row}");
    assert_eq!(cells[5], at("down_sweep"), "{row}");
    assert!(!text.contains('*'), "{text}");
}

#[test]
fn smoke_floquet_map() {
    let (v, _) = run_json(
        &[
            "floquet-map",
            &shipped("fig04.json"),
            "--omega",
            "0.5:2.5:12",
            "--eps",
            "0:0.8:6",
        ],
        "geardyn.floquet_map",
    );
    assert!(v.as_object().is_some_and(|o| o.len() > 5), "{v}");
}

/// The rayon-parallel Floquet map gives the same bytes on 1 and 4 threads.
#[test]
fn determinism_across_thread_counts() {
    let case = shipped("fig04.json");
    let args = [
        "floquet-map",
        &case,
        "--omega",
        "0.5:2.5:24",
        "--eps",
        "0:0.8:12",
    ];
    let run = |threads: &str| {
        let out = Command::new(env!("CARGO_BIN_EXE_geardyn"))
            .args(args)
            .env("RAYON_NUM_THREADS", threads)
            .output()
            .expect("runs");
        assert_eq!(out.status.code(), Some(0));
        out.stdout
    };
    let one = run("1");
    assert!(serde_json::from_slice::<Value>(&one).is_ok());
    assert!(one == run("4"), "1 and 4 threads differ");
}

/// The same command twice gives byte-identical JSON.
#[test]
fn determinism() {
    let f04 = shipped("fig04.json");
    let f11 = shipped("fig11.json");
    let commands: [(&[&str], &str); 4] = [
        (
            &["simulate", &f04, "--set", "omega=0.7"],
            "geardyn.simulate",
        ),
        (&["simulate", &f11, "--periods", "1"], "geardyn.simulate"),
        (
            &[
                "sweep", &f04, "--from", "0.5", "--to", "0.7", "--step", "0.05",
            ],
            "geardyn.sweep",
        ),
        (
            &["branch", &f04, "--from", "0.8", "--to", "1.0"],
            "geardyn.branch",
        ),
    ];
    for (args, schema) in commands {
        let (_, a) = run_json(args, schema);
        let (_, b) = run_json(args, schema);
        assert!(a == b, "{args:?}: two runs differ");
    }
}
