//! Property tests of the engine on random valid gear pairs (proptest, deterministic
//! seed; `PROPTEST_CASES` sets the case count of each property, default 24):
//!
//! - (a) no panic, no NaN, every crossing on its boundary and consistent with the
//!   regions before and after it, every segment inside its region;
//! - (b) odd symmetry: flipping `F_m` and every `F_ah` mirrors the steady state, `-p`;
//! - (c) energy balance over a steady-state orbit, eq. (5) times `p'`:
//!   `∮ F p' = ∮ 2 zeta p'^2 - ∮ kappa'(t) V(p)`, `V(p) = f(p)^2 / 2` (with the
//!   damping of eq. 12 when the case has time-varying mesh damping);
//! - (d) time-shift invariance: the system with its time origin moved by `tau` (all
//!   phases advanced by `r W tau`) has the steady orbit `p(t + tau)`.
//!
//! Each property prints its case count and worst error (run with `--nocapture`).

use geardyn_analysis::response::steady_response;
use geardyn_flow::measures::sample;
use geardyn_flow::{
    march_to_steady, state_of, Engine, FlowOptions, FlowState, Periodicity, Record, Segment,
    SteadyOptions, BACK, DRIVE, FREE,
};
use geardyn_model::{dead_zone, GearSystem, Mesh, MeshDamping, Params};
use nalgebra::DVector;
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestCaseError, TestRng, TestRunner};
use std::cell::Cell;
use std::f64::consts::PI;

/// Random valid gear-pair parameters in the paper's ranges.
#[derive(Debug, Clone, Copy)]
struct Pair {
    eps: f64,
    zeta: f64,
    fm: f64,
    fah: f64,
    omega: f64,
    b: f64,
    /// Time-varying mesh damping, eq. (12), instead of constant, eq. (5).
    tv: bool,
}

fn pair() -> impl Strategy<Value = Pair> {
    (
        0.0..0.4f64,
        0.03..0.1f64,
        0.05..0.3f64,
        0.005..0.1f64,
        0.3..1.8f64,
        any::<bool>(),
        any::<bool>(),
    )
        .prop_map(|(eps, zeta, fm, fah, omega, backlash, tv)| Pair {
            eps,
            zeta,
            fm,
            fah,
            omega,
            b: if backlash { 1.0 } else { 0.0 },
            tv,
        })
}

impl Pair {
    /// The parameters with the forcing signs `sign` and the time origin moved by `tau`
    /// (every harmonic phase advanced by `r W tau`).
    fn params(&self, sign: f64, tau: f64) -> Params {
        let wt = self.omega * tau;
        Params {
            mesh: Mesh {
                omega: self.omega,
                eps: self.eps,
                eps_ratios: vec![1.0],
                eps_phases: vec![PI + wt],
                fm: sign * self.fm,
                fah: vec![sign * self.fah],
                fah_phases: vec![wt],
                zeta: self.zeta,
                b: self.b,
                mesh_damping: if self.tv {
                    MeshDamping::TimeVarying
                } else {
                    MeshDamping::Constant
                },
            },
            bearings: None,
        }
    }
}

fn case_count() -> u32 {
    std::env::var("PROPTEST_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(24)
}

/// Run `body` on `case_count()` accepted cases (deterministic seed); `body` returns the
/// case's error measure. Prints and returns (cases run, worst error).
fn check<S: Strategy>(
    name: &str,
    strategy: S,
    body: impl Fn(S::Value) -> Result<f64, TestCaseError>,
) -> (u32, f64)
where
    S::Value: std::fmt::Debug,
{
    let config = Config {
        cases: case_count(),
        failure_persistence: None,
        max_shrink_iters: 64,
        ..Config::default()
    };
    let mut runner =
        TestRunner::new_with_rng(config, TestRng::deterministic_rng(RngAlgorithm::ChaCha));
    let worst = Cell::new(0.0f64);
    let ran = Cell::new(0u32);
    let rejected = Cell::new(0u32);
    let result = runner.run(&strategy, |v| {
        let r = body(v);
        match &r {
            Ok(e) => {
                worst.set(worst.get().max(*e));
                ran.set(ran.get() + 1);
            }
            Err(TestCaseError::Reject(_)) => rejected.set(rejected.get() + 1),
            Err(_) => {}
        }
        r.map(|_| ())
    });
    if let Err(e) = result {
        panic!("{name}: {e}");
    }
    println!(
        "props::{name}: {} cases passed ({} rejected), worst error {:.3e}",
        ran.get(),
        rejected.get(),
        worst.get()
    );
    assert!(ran.get() >= case_count(), "{name}: too few cases ran");
    (ran.get(), worst.get())
}

fn fail(e: impl std::fmt::Display) -> TestCaseError {
    TestCaseError::fail(e.to_string())
}

/// Steady-state options of the properties: the section samples repeat to 1e-11.
fn steady_opts() -> SteadyOptions {
    SteadyOptions {
        tol: 1e-11,
        ..SteadyOptions::default()
    }
}

/// March to a periodic steady state; cases that do not reach one (a parametrically
/// unstable LTV pair, chaos) are rejected.
fn steady(
    engine: &mut Engine<'_, GearSystem>,
    x0: &[f64],
) -> Result<(FlowState, usize), TestCaseError> {
    let st = engine.state(x0, 0).map_err(fail)?;
    let end = match march_to_steady(engine, st, &steady_opts()) {
        Ok(end) => end,
        Err(geardyn_flow::FlowError::NonFinite { .. }) => {
            return Err(TestCaseError::reject("diverging (parametric instability)"))
        }
        Err(e) => return Err(fail(e)),
    };
    match end.periodicity {
        Periodicity::Periodic { period } => Ok((end.state, period)),
        Periodicity::NotPeriodic => Err(TestCaseError::reject("no periodic steady state")),
    }
}

/// `z` at the end of a segment.
fn end_of(
    engine: &mut Engine<'_, GearSystem>,
    seg: &Segment,
) -> Result<DVector<f64>, TestCaseError> {
    let mut z = DVector::zeros(seg.z0.len());
    engine
        .eval(seg.region, seg.phase0, seg.tau, &seg.z0, &mut z)
        .map_err(fail)?;
    Ok(z)
}

/// (a) Random initial states, 40 periods of transient and steady motion.
#[test]
fn engine_no_nan_and_consistent_crossings() {
    let strategy = (pair(), -3.0..3.0f64, -2.0..2.0f64);
    let impacting = Cell::new(0u32);
    check("crossings", strategy, |(pair, p0, v0)| {
        let sys = GearSystem::new(&pair.params(1.0, 0.0).clone().into()).map_err(fail)?;
        let mut engine = Engine::new(&sys, FlowOptions::default()).map_err(fail)?;
        let mut st = engine.state(&[p0, v0], 0).map_err(fail)?;
        let adv = engine
            .advance(
                &mut st,
                40,
                Record {
                    segments: true,
                    monodromy: false,
                },
            )
            .map_err(fail)?;
        prop_assert!(st.z.iter().all(|v| v.is_finite()));
        let segs = &adv.segments;
        let b = pair.b;
        // every segment inside its region (start, middle, end), its states finite
        let mut worst: f64 = 0.0;
        for seg in segs {
            prop_assert!(seg.z0.iter().all(|v| v.is_finite()), "non-finite {seg:?}");
            if b == 0.0 {
                continue;
            }
            let mut mid = DVector::zeros(seg.z0.len());
            engine
                .eval(seg.region, seg.phase0, seg.tau / 2.0, &seg.z0, &mut mid)
                .map_err(fail)?;
            let end = end_of(&mut engine, seg)?;
            for z in [&seg.z0, &mid, &end] {
                let p = z[0];
                let outside = match state_of(seg.region, 0) {
                    DRIVE => b - p,
                    BACK => p + b,
                    _ => p.abs() - b,
                };
                prop_assert!(outside <= 1e-9, "p = {p} outside region of {seg:?}");
                prop_assert!(z.iter().all(|v| v.is_finite()));
            }
        }
        // every crossing on its boundary, between the regions it names
        let mut last_t = f64::NEG_INFINITY;
        for c in &adv.crossings {
            prop_assert!(b > 0.0, "a crossing without backlash");
            prop_assert!(c.t >= last_t, "crossings out of order");
            last_t = c.t;
            prop_assert!((c.to - c.from).abs() == 1, "jump {} -> {}", c.from, c.to);
            let after = segs
                .iter()
                .position(|s| s.t0 >= c.t - 1e-12 * (1.0 + c.t.abs()))
                .ok_or_else(|| fail(format!("no segment after the crossing at {}", c.t)))?;
            prop_assert!(after > 0, "no segment before the crossing at {}", c.t);
            let before = &segs[after - 1];
            prop_assert!(
                (before.t0 + before.tau - c.t).abs() <= 1e-12 * (1.0 + c.t.abs()),
                "segment before the crossing ends at {}, crossing at {}",
                before.t0 + before.tau,
                c.t
            );
            prop_assert_eq!(state_of(before.region, c.clearance), c.from);
            prop_assert_eq!(state_of(segs[after].region, c.clearance), c.to);
            let level = if c.from == DRIVE || c.to == DRIVE {
                b
            } else {
                -b
            };
            let z = end_of(&mut engine, before)?;
            let miss = (z[0] - level).abs();
            prop_assert!(miss <= 1e-9, "p = {} at a crossing of {level}", z[0]);
            prop_assert!((z[1] - c.velocity).abs() <= 1e-9 * (1.0 + z[1].abs()));
            // the side after is the side the velocity points to
            prop_assert!(
                f64::from(c.to - c.from) * c.velocity >= -1e-12,
                "{} -> {} with velocity {}",
                c.from,
                c.to,
                c.velocity
            );
            prop_assert!(c.from == FREE || c.to == FREE);
            worst = worst.max(miss);
        }
        if !adv.crossings.is_empty() {
            impacting.set(impacting.get() + 1);
        }
        Ok(worst)
    });
    println!("props::crossings: {} cases with crossings", impacting.get());
    assert!(impacting.get() > 0, "no case crossed a boundary");
}

/// (b) Flipping the sign of F_m and F_ah mirrors the steady state.
#[test]
fn odd_symmetry_of_the_forcing() {
    let (_, worst) = check("symmetry", pair(), |pair| {
        let sys = GearSystem::new(&pair.params(1.0, 0.0).clone().into()).map_err(fail)?;
        let mir = GearSystem::new(&pair.params(-1.0, 0.0).clone().into()).map_err(fail)?;
        let x0 = sys.static_state();
        let xm: Vec<f64> = x0.iter().map(|v| -v).collect();
        let flow = FlowOptions::default();
        let a = steady_response(&sys, &x0, &flow, &steady_opts()).map_err(fail)?;
        let m = steady_response(&mir, &xm, &flow, &steady_opts()).map_err(fail)?;
        prop_assume!(matches!(a.periodicity, Periodicity::Periodic { .. }));
        prop_assert_eq!(a.periodicity, m.periodicity);
        let scale = 1.0 + a.p_max.abs().max(a.p_min.abs());
        let mut err = (a.p_max + m.p_min).abs().max((a.p_min + m.p_max).abs());
        if a.periods_run == m.periods_run {
            for (u, w) in a.state.iter().zip(&m.state) {
                err = err.max((u + w).abs());
            }
        }
        err /= scale;
        prop_assert!(err <= 1e-9, "mirror error {err:e}: {a:?} vs {m:?}");
        Ok(err)
    });
    assert!(worst.is_finite());
}

/// Gauss–Legendre nodes and weights on [-1, 1] (Newton on the Legendre recurrence).
fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    (0..n)
        .map(|i| {
            let mut x = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
            let mut dp = 0.0;
            for _ in 0..100 {
                let (mut p0, mut p1) = (1.0, x);
                for k in 2..=n {
                    let p2 = ((2 * k - 1) as f64 * x * p1 - (k - 1) as f64 * p0) / k as f64;
                    p0 = p1;
                    p1 = p2;
                }
                dp = n as f64 * (x * p1 - p0) / (x * x - 1.0);
                let dx = p1 / dp;
                x -= dx;
                if dx.abs() < 1e-16 {
                    break;
                }
            }
            (x, 2.0 / ((1.0 - x * x) * dp * dp))
        })
        .collect()
}

fn sys_dim(segments: &[Segment]) -> usize {
    segments.first().map_or(0, |s| s.z0.len())
}

/// (c) Energy balance over the steady orbit, integrated on the exact flow (Gauss–Legendre
/// nodes on every segment, each evaluated by one in-cell Magnus step from the segment
/// start). The damping work uses the mesh damping of the case: `2 zeta p'^2` (eq. 5) or
/// `2 zeta kappa(t) p'^2` in contact and none apart (eq. 12).
#[test]
fn energy_balance_over_a_steady_orbit() {
    let nodes = gauss_legendre(10);
    let impacting = Cell::new(0u32);
    let (_, worst) = check("energy", pair(), |pair| {
        let params = pair.params(1.0, 0.0);
        let sys = GearSystem::new(&params.clone().into()).map_err(fail)?;
        let mut engine = Engine::new(&sys, FlowOptions::default()).map_err(fail)?;
        let (mut st, k) = steady(&mut engine, &sys.static_state())?;
        let adv = engine
            .advance(
                &mut st,
                k,
                Record {
                    segments: true,
                    monodromy: false,
                },
            )
            .map_err(fail)?;
        let (w, b, zeta) = (pair.omega, pair.b, pair.zeta);
        let (mut work, mut dissipation, mut stiffness, mut scale) = (0.0, 0.0, 0.0, 0.0);
        let mut z = DVector::zeros(sys_dim(&adv.segments));
        for seg in &adv.segments {
            // mesh damping factor: 1 (eq. 5), or kappa(t) in contact and 0 apart (eq. 12)
            let contact = b == 0.0 || state_of(seg.region, 0) != FREE;
            for (x, wt) in &nodes {
                let s = seg.tau * (1.0 + x) / 2.0;
                let h = seg.tau / 2.0 * wt;
                engine
                    .eval(seg.region, seg.phase0, s, &seg.z0, &mut z)
                    .map_err(fail)?;
                let t = seg.t0 + s;
                let (p, v) = (z[0], z[1]);
                let force = pair.fm + pair.fah * w * w * (w * t).cos();
                // kappa = 1 - eps cos W t
                let kappa = 1.0 - pair.eps * (w * t).cos();
                let dkappa = pair.eps * w * (w * t).sin();
                let damping = match (pair.tv, contact) {
                    (false, _) => 1.0,
                    (true, true) => kappa,
                    (true, false) => 0.0,
                };
                let potential = dead_zone(p, b).powi(2) / 2.0;
                work += h * force * v;
                dissipation += h * 2.0 * zeta * damping * v * v;
                stiffness += h * dkappa * potential;
                scale += h
                    * ((force * v).abs()
                        + 2.0 * zeta * damping * v * v
                        + (dkappa * potential).abs());
            }
        }
        prop_assert!(
            (params.kappa(1.234) - (1.0 - pair.eps * (w * 1.234).cos())).abs() < 1e-14,
            "kappa convention"
        );
        if !adv.crossings.is_empty() {
            impacting.set(impacting.get() + 1);
        }
        let residual = (work - dissipation + stiffness).abs() / scale;
        prop_assert!(
            residual <= 1e-9,
            "work {work} dissipation {dissipation} stiffness {stiffness}: residual {residual:e}"
        );
        Ok(residual)
    });
    println!("props::energy: {} impacting orbits", impacting.get());
    assert!(worst.is_finite() && impacting.get() > 0);
}

/// `p` at `t0 + i T / per` for `i` in `0..count`, from `periods` periods of motion.
fn p_samples(
    engine: &mut Engine<'_, GearSystem>,
    st: &FlowState,
    periods: usize,
    offset: f64,
    per: usize,
    count: usize,
) -> Result<Vec<f64>, TestCaseError> {
    let t_period = 2.0 * PI / engine.system().omega();
    let t0 = st.period_index as f64 * t_period + offset;
    let mut s = st.clone();
    let adv = engine
        .advance(
            &mut s,
            periods,
            Record {
                segments: true,
                monodromy: false,
            },
        )
        .map_err(fail)?;
    let times: Vec<f64> = (0..count)
        .map(|i| t0 + i as f64 * t_period / per as f64)
        .collect();
    Ok(sample(engine, &adv.segments, &times)
        .map_err(fail)?
        .iter()
        .map(|z| z[0])
        .collect())
}

/// (d) The system with its time origin moved by `tau` has the orbit `p(t + tau)`.
#[test]
fn time_shift_invariance_of_the_steady_orbit() {
    const PER: usize = 16;
    let strategy = (pair(), 0.05..0.95f64);
    let (_, worst) = check("time_shift", strategy, |(pair, theta)| {
        let t_period = 2.0 * PI / pair.omega;
        let tau = theta * t_period;
        let sys = GearSystem::new(&pair.params(1.0, 0.0).clone().into()).map_err(fail)?;
        let shifted = GearSystem::new(&pair.params(1.0, tau).clone().into()).map_err(fail)?;
        let mut e0 = Engine::new(&sys, FlowOptions::default()).map_err(fail)?;
        let mut e1 = Engine::new(&shifted, FlowOptions::default()).map_err(fail)?;
        let (st0, k) = steady(&mut e0, &sys.static_state())?;
        // the original orbit from tau on, over 2k periods (all k shifts by whole periods)
        let p0 = p_samples(&mut e0, &st0, 2 * k + 1, tau, PER, 2 * k * PER)?;
        // the shifted system: with backlash (several attractors may coexist) start from
        // the original orbit's state at tau; the LTV pair from its static state
        let x1 = if pair.b > 0.0 {
            let mut s = st0.clone();
            let adv = e0
                .advance(
                    &mut s,
                    1,
                    Record {
                        segments: true,
                        monodromy: false,
                    },
                )
                .map_err(fail)?;
            let t = st0.period_index as f64 * t_period + tau;
            sample(&mut e0, &adv.segments, &[t]).map_err(fail)?[0].as_slice()[..2].to_vec()
        } else {
            shifted.static_state()
        };
        let (st1, k1) = steady(&mut e1, &x1)?;
        prop_assert_eq!(k1, k, "period of the shifted orbit");
        let p1 = p_samples(&mut e1, &st1, k, 0.0, PER, k * PER)?;
        let scale = 1.0 + p0.iter().fold(0.0f64, |m, p| m.max(p.abs()));
        let err = (0..k)
            .map(|j| {
                p1.iter()
                    .zip(&p0[j * PER..])
                    .fold(0.0f64, |m, (a, b)| m.max((a - b).abs()))
            })
            .fold(f64::INFINITY, f64::min)
            / scale;
        prop_assert!(err <= 1e-9, "shifted orbit differs by {err:e}");
        Ok(err)
    });
    assert!(worst.is_finite());
}

/// A random JSON value: numbers of every size and sign, strings, literals, containers.
fn json_value() -> impl Strategy<Value = serde_json::Value> {
    use serde_json::Value;
    let leaf = prop_oneof![
        Just(Value::Null),
        any::<bool>().prop_map(Value::Bool),
        (-3.0..3.0f64).prop_map(Value::from),
        prop::sample::select(vec![0.0, -0.0, 1e-300, -1.0, 1e4, 2e4, 1e300, -1e300])
            .prop_map(Value::from),
        any::<i64>().prop_map(Value::from),
        "[a-z_]{0,8}".prop_map(Value::String),
    ];
    leaf.prop_recursive(3, 24, 6, |inner| {
        prop_oneof![
            prop::collection::vec(inner.clone(), 0..6).prop_map(serde_json::Value::Array),
            prop::collection::btree_map("[a-z_]{1,8}", inner, 0..4)
                .prop_map(|m| serde_json::Value::Object(m.into_iter().collect())),
        ]
    })
}

/// One edit of a JSON tree.
#[derive(Debug, Clone)]
enum Mutation {
    /// Replace the value at the path picked by the index.
    Replace(usize, serde_json::Value),
    /// Remove an object key or array element.
    Remove(usize),
    /// Add a key (maybe unknown) to an object.
    Insert(usize, String, serde_json::Value),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    let key = prop_oneof![
        prop::sample::select(vec![
            "omega",
            "eps",
            "fm",
            "fah",
            "fah_phases",
            "eps_ratios",
            "eps_phases",
            "zeta",
            "b",
            "mesh_damping",
            "bearings",
            "kappa11",
            "fat",
            "omega_t",
            "bb1",
            "figure",
            "schema",
        ])
        .prop_map(String::from),
        "[a-z_]{1,8}",
    ];
    prop_oneof![
        (any::<usize>(), json_value()).prop_map(|(i, v)| Mutation::Replace(i, v)),
        any::<usize>().prop_map(Mutation::Remove),
        (any::<usize>(), key, json_value()).prop_map(|(i, k, v)| Mutation::Insert(i, k, v)),
    ]
}

/// Every node of a JSON tree in pre-order, as JSON pointers.
fn pointers(v: &serde_json::Value, at: String, out: &mut Vec<String>) {
    out.push(at.clone());
    match v {
        serde_json::Value::Object(m) => {
            for (k, c) in m {
                pointers(c, format!("{at}/{k}"), out);
            }
        }
        serde_json::Value::Array(a) => {
            for (i, c) in a.iter().enumerate() {
                pointers(c, format!("{at}/{i}"), out);
            }
        }
        _ => {}
    }
}

fn apply(v: &mut serde_json::Value, m: &Mutation) {
    let mut all = Vec::new();
    pointers(v, String::new(), &mut all);
    let pick = |i: usize| all[i % all.len()].clone();
    match m {
        Mutation::Replace(i, new) => {
            if let Some(node) = v.pointer_mut(&pick(*i)) {
                *node = new.clone();
            }
        }
        Mutation::Remove(i) => {
            let p = pick(*i);
            if let Some((parent, last)) = p.rsplit_once('/') {
                match v.pointer_mut(parent) {
                    Some(serde_json::Value::Object(o)) => {
                        o.remove(last);
                    }
                    Some(serde_json::Value::Array(a)) => {
                        if let Ok(j) = last.parse::<usize>() {
                            if j < a.len() {
                                a.remove(j);
                            }
                        }
                    }
                    _ => {}
                }
            }
        }
        Mutation::Insert(i, k, new) => {
            if let Some(serde_json::Value::Object(o)) = v.pointer_mut(&pick(*i)) {
                o.insert(k.clone(), new.clone());
            }
        }
    }
}

/// A text-level edit after serializing: none, cut, or one byte overwritten.
fn text_edit() -> impl Strategy<Value = Option<(usize, Option<u8>)>> {
    prop_oneof![
        3 => Just(None),
        1 => (any::<usize>(), Just(None)).prop_map(Some),
        1 => (any::<usize>(), any::<u8>().prop_map(Some)).prop_map(Some),
    ]
}

/// Fuzz-style: random mutations of the shipped cases never panic the parser; each gives
/// a validated case (which builds a system and round-trips through JSON) or a
/// `ModelError`. `PROPTEST_FUZZ_CASES` sets the count (default 2000).
#[test]
fn case_parser_on_mutated_cases() {
    let fuzz_cases: u32 = std::env::var("PROPTEST_FUZZ_CASES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(2000);
    let bases: Vec<serde_json::Value> = ["fig04.json", "fig07.json", "fig11.json", "fig13.json"]
        .iter()
        .map(|f| {
            let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR"))
                .join("data/paper")
                .join(f);
            serde_json::from_str(&std::fs::read_to_string(path).expect("reads")).expect("parses")
        })
        .collect();
    let strategy = (
        0..bases.len(),
        prop::collection::vec(mutation(), 1..4),
        text_edit(),
    );
    let accepted = Cell::new(0u32);
    let config = Config {
        cases: fuzz_cases,
        failure_persistence: None,
        ..Config::default()
    };
    let mut runner =
        TestRunner::new_with_rng(config, TestRng::deterministic_rng(RngAlgorithm::ChaCha));
    let ran = Cell::new(0u32);
    let result = runner.run(&strategy, |(base, muts, edit)| {
        let mut v = bases[base].clone();
        for m in &muts {
            apply(&mut v, m);
        }
        let mut bytes = serde_json::to_vec_pretty(&v).map_err(fail)?;
        match edit {
            Some((i, None)) => bytes.truncate(i % (bytes.len() + 1)),
            Some((i, Some(byte))) => {
                let n = bytes.len();
                bytes[i % n] = byte;
            }
            None => {}
        }
        let text = String::from_utf8_lossy(&bytes);
        let parsed = std::panic::catch_unwind(|| geardyn_model::Case::from_json(&text));
        let parsed = parsed.map_err(|_| fail(format!("panic on {text}")))?;
        if let Ok(case) = parsed {
            accepted.set(accepted.get() + 1);
            GearSystem::new(&case.params).map_err(fail)?;
            let again = serde_json::to_string(&case).map_err(fail)?;
            let back = geardyn_model::Case::from_json(&again).map_err(fail)?;
            prop_assert_eq!(back, case);
        } else if let Err(e) = parsed {
            prop_assert!(!e.to_string().is_empty());
            prop_assert!(!e.to_string().contains('\n'), "multi-line message {e}");
        }
        ran.set(ran.get() + 1);
        Ok(())
    });
    if let Err(e) = result {
        panic!("parser fuzz: {e}");
    }
    println!(
        "props::parser_fuzz: {} mutated cases, {} accepted as valid, the rest a ModelError",
        ran.get(),
        accepted.get()
    );
    assert!(ran.get() >= fuzz_cases);
}
