//! Fuzzing that reaches the engine: random mutations of the shipped case files, random
//! `--set` overrides and solver options go through the case parser and the parameter
//! rules and, when accepted, a short steady-state run (a small period budget). Every
//! outcome must be an error with a one-line message or a result whose measures are
//! finite; a panic anywhere fails.
//!
//! The test runs a CI-sized number of cases; `cargo run --release --example fuzz -- N`
//! runs N (the figure in docs/bad-input.md is from that example).

use geardyn_analysis::response::steady_response;
use geardyn_flow::{FlowOptions, SteadyOptions};
use geardyn_model::{Case, GearSystem};
use proptest::prelude::*;
use proptest::strategy::ValueTree;
use proptest::test_runner::{TestCaseError, TestRunner};
use serde_json::Value;
use std::collections::BTreeMap;

/// Cases of the test (the example takes any number).
pub const CI_CASES: u32 = 2000;

/// A cap on the engine work of an accepted case, so that a run of 10^6 cases fits in
/// minutes: the same parser, rules and checks of the outcome, with fewer cells allowed
/// (a larger count or tolerance is then refused or fails, and says so) and fewer periods
/// marched.
#[derive(Debug, Clone, Copy)]
pub struct Budget {
    /// `FlowOptions::max_cells`.
    pub max_cells: usize,
    /// At most this many periods to a steady state (a budget of 0 stays 0, refused).
    pub max_periods: usize,
}

/// How one fuzz case ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Outcome {
    /// Refused by the parser (not JSON, wrong schema).
    Parse,
    /// Refused by a parameter or option rule.
    Rule,
    /// Accepted; the engine failed and said why.
    SolverFailure,
    /// Accepted and ran: every measure finite.
    Finite,
}

/// Numbers a hostile user tries: specials, extremes, and ordinary values.
fn number() -> impl Strategy<Value = f64> {
    prop_oneof![
        Just(0.0),
        Just(-0.0),
        Just(f64::NAN),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(f64::MAX),
        Just(f64::MIN_POSITIVE),
        Just(5e-324),
        Just(1e-300),
        Just(1e300),
        Just(1e6),
        Just(1e7),
        Just(-1.0),
        -10.0..10.0f64,
        0.0..2.0f64,
        (-320i32..310).prop_map(|e| 10f64.powi(e)),
    ]
}

/// Every field name a mutation or `--set` may touch.
const NAMES: [&str; 30] = [
    "omega",
    "eps",
    "fm",
    "fah",
    "fah2",
    "fah33",
    "eps2",
    "zeta",
    "b",
    "load_ratio",
    "zeta11",
    "zeta22",
    "zeta13",
    "zeta23",
    "kappa11",
    "kappa22",
    "kappa13",
    "kappa23",
    "fb1",
    "fb2",
    "bb1",
    "bb2",
    "omega_t",
    "fat1",
    "fat3",
    "nosuch",
    "w",
    "zeta33",
    "eps_ratios",
    "fah0",
];

/// One mutation of a case's JSON.
#[derive(Debug, Clone)]
enum Edit {
    /// Set `params.<section>.<key>` to a number (JSON has no NaN or infinities: those
    /// become null).
    Number(usize, f64),
    /// Remove a key.
    Remove(usize),
    /// Replace a value by a string, a list or null.
    Retype(usize, u8),
    /// Cut the text after this fraction of it.
    Truncate(f64),
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        4 => (0..NAMES.len(), number()).prop_map(|(i, v)| Edit::Number(i, v)),
        1 => (0..NAMES.len()).prop_map(Edit::Remove),
        1 => (0..NAMES.len(), 0u8..3).prop_map(|(i, k)| Edit::Retype(i, k)),
        1 => (0.0..1.0f64).prop_map(Edit::Truncate),
    ]
}

/// The value of a name in the case JSON, if the case has it (a new key would only make a
/// section the parser refuses).
fn slot<'a>(case: &'a mut Value, name: &str) -> Option<&'a mut Value> {
    let section = if name.starts_with("zeta1")
        || name.starts_with("zeta2")
        || name.starts_with("kappa")
        || name.starts_with("fb")
        || name.starts_with("bb")
        || name.starts_with("fat")
        || name == "omega_t"
    {
        "bearings"
    } else {
        "mesh"
    };
    case.pointer_mut(&format!("/params/{section}/{name}"))
}

/// A fuzz input: base case, edits, `--set` overrides, solver options.
#[derive(Debug, Clone)]
pub struct Input {
    rotor: bool,
    edits: Vec<Edit>,
    sets: Vec<(usize, f64)>,
    tol: f64,
    cells: Option<usize>,
    steady_tol: f64,
    max_periods: usize,
}

fn input() -> impl Strategy<Value = Input> {
    (
        any::<bool>(),
        prop::collection::vec(edit(), 0..4),
        prop::collection::vec((0..NAMES.len(), number()), 0..3),
        prop_oneof![Just(1e-12), Just(1e-300), Just(0.5), number()],
        prop_oneof![
            Just(None),
            (0usize..2000).prop_map(Some),
            Just(Some(70_000))
        ],
        prop_oneof![Just(1e-10), number()],
        0usize..40,
    )
        .prop_map(
            |(rotor, edits, sets, tol, cells, steady_tol, max_periods)| Input {
                rotor,
                edits,
                sets,
                tol,
                cells,
                steady_tol,
                max_periods,
            },
        )
}

fn base(rotor: bool) -> Value {
    let name = if rotor { "fig11.json" } else { "fig04.json" };
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("data/paper")
        .join(name);
    serde_json::from_str(&std::fs::read_to_string(path).expect("shipped case")).expect("parses")
}

/// An error's message must be one non-empty line.
fn one_line(e: &dyn std::fmt::Display) -> Result<(), TestCaseError> {
    let m = e.to_string();
    prop_assert!(!m.is_empty() && !m.contains('\n'), "message {m:?}");
    Ok(())
}

/// Run one input through parser, rules and engine.
///
/// # Errors
/// A broken contract (a panic is caught by the runner).
pub fn run_one(inp: &Input, budget: Option<Budget>) -> Result<Outcome, TestCaseError> {
    let mut v = base(inp.rotor);
    let mut cut = None;
    for e in &inp.edits {
        match e {
            // only fields the base case has: a new one would just be a missing section
            Edit::Number(i, x) => match slot(&mut v, NAMES[*i]) {
                Some(Value::Array(a)) if !a.is_empty() => a[0] = serde_json::json!(x),
                Some(s) => *s = serde_json::json!(x),
                None => {}
            },
            Edit::Remove(i) => {
                for s in ["mesh", "bearings"] {
                    if let Some(o) = v["params"][s].as_object_mut() {
                        o.remove(NAMES[*i]);
                    }
                }
            }
            Edit::Retype(i, k) => {
                let Some(s) = slot(&mut v, NAMES[*i]) else {
                    continue;
                };
                *s = match k {
                    0 => Value::String("1".into()),
                    1 => serde_json::json!([1, 2]),
                    _ => Value::Null,
                }
            }
            Edit::Truncate(f) => cut = Some(*f),
        }
    }
    let mut text = v.to_string();
    if let Some(f) = cut {
        let mut at = (text.len() as f64 * f) as usize;
        while !text.is_char_boundary(at) {
            at -= 1;
        }
        text.truncate(at);
    }
    let mut case = match Case::from_json(&text) {
        Ok(c) => c,
        Err(e) => {
            one_line(&e)?;
            return Ok(Outcome::Parse);
        }
    };
    let sets: Vec<(String, f64)> = inp
        .sets
        .iter()
        .map(|(i, x)| (NAMES[*i].to_string(), *x))
        .collect();
    if let Err(e) = case.apply_sets(&sets) {
        one_line(&e)?;
        return Ok(Outcome::Rule);
    }
    let mut flow = FlowOptions {
        tol: inp.tol,
        cells: inp.cells,
        ..FlowOptions::default()
    };
    let mut steady = SteadyOptions {
        tol: inp.steady_tol,
        max_periods: inp.max_periods,
        ..SteadyOptions::default()
    };
    if let Some(b) = budget {
        flow.max_cells = b.max_cells;
        steady.max_periods = steady.max_periods.min(b.max_periods);
    }
    if let Err(e) = flow.validate().and_then(|()| steady.validate()) {
        one_line(&e)?;
        return Ok(Outcome::Rule);
    }
    let sys = match GearSystem::new(&case.params) {
        Ok(s) => s,
        Err(e) => {
            one_line(&e)?;
            return Ok(Outcome::Rule);
        }
    };
    match steady_response(&sys, &sys.static_state(), &flow, &steady) {
        Err(e) => {
            one_line(&e)?;
            Ok(Outcome::SolverFailure)
        }
        Ok(r) => {
            let measures = [
                r.p_a,
                r.p_m,
                r.p_max,
                r.p_min,
                r.p_rms,
                r.residual,
                r.crossings_per_period,
            ];
            prop_assert!(
                measures.iter().all(|x| x.is_finite()),
                "non-finite measure in {r:?}"
            );
            prop_assert!(
                r.state.iter().all(|x| x.is_finite()),
                "non-finite state in {r:?}"
            );
            if case.params.get("fm").unwrap() != 0.0 {
                prop_assert!(
                    r.dynamic_factor.is_some_and(f64::is_finite),
                    "dynamic factor {:?}",
                    r.dynamic_factor
                );
            }
            Ok(Outcome::Finite)
        }
    }
}

/// The outcome counts of a fuzz run, and its broken cases by class (message with the
/// digits taken out): how many, and the first input.
#[derive(Debug, Default)]
pub struct Report {
    /// Cases by outcome.
    pub counts: BTreeMap<Outcome, u64>,
    /// Broken cases by class: count and the first input with its message.
    pub broken: BTreeMap<String, (u64, String)>,
    /// Cases run (fewer than asked when a time limit ended the run).
    pub ran: u64,
}

/// Run `cases` random inputs (a fixed seed), every one of them: a broken case is counted
/// in its class and the run goes on, so one run shows every class it meets.
/// `quiet` silences the panic messages (the example; a test keeps them); `budget` caps
/// the engine work of each accepted case; the run stops early at `until` (the example's
/// wall-clock limit; [`Report::ran`] says how many ran).
pub fn fuzz(
    cases: u32,
    quiet: bool,
    budget: Option<Budget>,
    until: Option<std::time::Instant>,
) -> Report {
    let mut runner = TestRunner::deterministic();
    let strategy = input();
    let mut report = Report::default();
    let hook = quiet.then(|| {
        let old = std::panic::take_hook();
        std::panic::set_hook(Box::new(|_| {}));
        old
    });
    for _ in 0..cases {
        if until.is_some_and(|t| std::time::Instant::now() >= t) {
            break;
        }
        report.ran += 1;
        let Ok(tree) = strategy.new_tree(&mut runner) else {
            continue;
        };
        let inp = tree.current();
        let why = match std::panic::catch_unwind(|| run_one(&inp, budget)) {
            Ok(Ok(o)) => {
                *report.counts.entry(o).or_insert(0) += 1;
                continue;
            }
            Ok(Err(e)) => e.to_string(),
            Err(p) => format!(
                "panic: {}",
                p.downcast_ref::<String>()
                    .cloned()
                    .or_else(|| p.downcast_ref::<&str>().map(|s| s.to_string()))
                    .unwrap_or_default()
            ),
        };
        let class: String = why
            .chars()
            .filter(|c| !c.is_ascii_digit())
            .take(100)
            .collect();
        let e = report
            .broken
            .entry(class)
            .or_insert_with(|| (0, format!("{inp:?}: {why}")));
        e.0 += 1;
    }
    if let Some(old) = hook {
        std::panic::set_hook(old);
    }
    report
}

#[test]
fn fuzz_cases_reach_the_engine_and_end_cleanly() {
    let report = fuzz(CI_CASES, false, None, None);
    assert_eq!(report.ran, u64::from(CI_CASES));
    let broken: Vec<String> = report
        .broken
        .values()
        .map(|(n, first)| format!("{n} cases, first: {first}"))
        .collect();
    assert!(
        broken.is_empty(),
        "{} broken classes:\n{}",
        broken.len(),
        broken.join("\n")
    );
    let counts = report.counts;
    // the mutations are not all refused at the parser: the engine is reached
    assert!(
        counts.get(&Outcome::Finite).copied().unwrap_or(0) > 0,
        "{counts:?}"
    );
    assert!(
        counts.get(&Outcome::Rule).copied().unwrap_or(0) > 0,
        "{counts:?}"
    );
}
