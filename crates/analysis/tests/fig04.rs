//! Fig. 4's case (eps = 0 and eps = 0.2): the folds found by continuation lie inside the
//! W interval where a fine brute-force sweep jumps, and the stability of the branch
//! changes exactly at them; Liouville and a recomputed residual at every point.

mod common;

use geardyn_analysis::sweep::{sweep, SweepSpec};
use geardyn_analysis::{jumps_of, BranchOptions, GearSummary, JumpKind};
use geardyn_cont::{CoreBranch, SpecialKind};
use geardyn_flow::{Engine, FlowOptions, PwlSystem, Record, SteadyOptions};
use geardyn_model::{GearSystem, Params};

/// Sweep from the branch's stable state at `w0` in steps of `step` over `n` points and
/// return the bracket `[W_k, W_k+1]` of the largest jump in p_a.
fn sweep_jump(params: &Params, x0: &[f64], w0: f64, step: f64, n: usize) -> (f64, f64, f64) {
    let omegas: Vec<f64> = (0..n).map(|i| w0 + step * i as f64).collect();
    let steady = SteadyOptions {
        max_periods: 20_000,
        ..SteadyOptions::default()
    };
    let model = params.clone().into();
    let spec = SweepSpec {
        params: &model,
        param: "omega",
        flow: &FlowOptions::default(),
        steady: &steady,
    };
    let pts = sweep(&spec, &omegas, Some(x0), &mut || {}).expect("sweep");
    let (k, d) = pts
        .windows(2)
        .enumerate()
        .map(|(k, w)| (k, (w[1].p_a - w[0].p_a).abs()))
        .fold((0, 0.0), |b, c| if c.1 > b.1 { c } else { b });
    let (a, b) = (pts[k].omega, pts[k + 1].omega);
    (a.min(b), a.max(b), d)
}

/// The state of the branch point closest to `w` on the stable stretch that ends at the
/// fold located at `w_fold`.
fn stable_state_near(br: &CoreBranch<GearSummary>, w_fold: f64, w: f64) -> Vec<f64> {
    let sp = br
        .specials
        .iter()
        .find(|s| s.kind == SpecialKind::Fold && s.point.param == w_fold)
        .expect("the fold");
    let stretch: Vec<_> = if br.points[sp.after].stable {
        br.points[..=sp.after]
            .iter()
            .rev()
            .take_while(|p| p.stable)
            .collect()
    } else {
        br.points[sp.after + 1..]
            .iter()
            .take_while(|p| p.stable)
            .collect()
    };
    let pt = stretch
        .into_iter()
        .min_by(|a, b| (a.param - w).abs().total_cmp(&(b.param - w).abs()))
        .expect("a stable point");
    assert!(
        (pt.param - w).abs() < 0.03,
        "stable point near {w}: {}",
        pt.param
    );
    pt.x.as_slice().to_vec()
}

fn check_case(eps: f64, expect_folds: usize) {
    let params = common::fig04(eps);
    let br = common::w_branch(&params, 0.2, 2.0);
    assert_eq!(br.stop, geardyn_cont::Stop::Completed, "eps = {eps}");
    let folds = common::kinds(&br, SpecialKind::Fold);
    assert_eq!(folds.len(), expect_folds, "eps = {eps}: folds {folds:?}");

    // stability changes exactly at folds (or other multiplier crossings), nowhere else
    for (i, w) in br.points.windows(2).enumerate() {
        if w[0].stable != w[1].stable {
            let sp: Vec<_> = br.specials.iter().filter(|s| s.after == i).collect();
            assert!(
                sp.iter().any(|s| matches!(
                    s.kind,
                    SpecialKind::Fold | SpecialKind::PeriodDoubling | SpecialKind::NeimarkSacker
                )),
                "eps = {eps}: stability changes between W = {} and {} without a special point",
                w[0].param,
                w[1].param
            );
        }
    }
    for sp in br.specials.iter().filter(|s| s.kind == SpecialKind::Fold) {
        let (a, b) = (&br.points[sp.after], &br.points[sp.after + 1]);
        assert_ne!(a.stable, b.stable, "a fold of this case swaps stability");
        let d = sp
            .point
            .multipliers
            .iter()
            .map(|m| (m[0] - 1.0).hypot(m[1]))
            .fold(f64::INFINITY, f64::min);
        assert!(d < 1e-7, "fold multiplier distance from +1: {d:e}");
        assert!(
            sp.param_bracket <= 1e-10,
            "fold bracket {}",
            sp.param_bracket
        );
    }

    // the jumps of a fine brute-force sweep straddle the folds
    let opts = BranchOptions::default();
    let jumps = jumps_of(&params.clone().into(), &br, &opts).expect("jumps");
    assert_eq!(jumps.len(), 2, "eps = {eps}: {jumps:?}");
    for j in &jumps {
        let step = 2e-3;
        let (w0, dir) = match j.kind {
            JumpKind::UpSweep => (j.omega - 0.01, step),
            JumpKind::DownSweep => (j.omega + 0.01, -step),
        };
        let x0 = stable_state_near(&br, j.omega, w0);
        let (lo, hi, d) = sweep_jump(&params, &x0, w0, dir, 11);
        assert!(d > 0.05, "the sweep jumps ({d})");
        assert!(
            lo <= j.omega && j.omega <= hi,
            "eps = {eps}: {:?} fold at {} outside the sweep's jump [{lo}, {hi}]",
            j.kind,
            j.omega
        );
        assert!((j.p_a_after - j.p_a_before).abs() > 0.05, "{j:?}");
    }
    let up = jumps.iter().find(|j| j.kind == JumpKind::UpSweep).unwrap();
    let down = jumps
        .iter()
        .find(|j| j.kind == JumpKind::DownSweep)
        .unwrap();
    assert!(
        down.omega < up.omega,
        "softening: the down jump is below the up jump"
    );

    // every point: residual recomputed with a fresh system and engine (cell count chosen
    // afresh), Liouville det = exp(-2 zeta T)
    let tol = opts.cont.newton.tol;
    let zeta = params.mesh.zeta;
    for pt in br.points.iter().chain(br.specials.iter().map(|s| &s.point)) {
        let mut p = params.clone();
        p.mesh.omega = pt.param;
        let sys = GearSystem::new(&p.clone().into()).unwrap();
        let mut e = Engine::new(&sys, FlowOptions::default()).unwrap();
        let mut st = e.state(pt.x.as_slice(), 0).unwrap();
        let adv = e
            .advance(
                &mut st,
                1,
                Record {
                    segments: false,
                    monodromy: true,
                },
            )
            .unwrap();
        let r = (0..2)
            .map(|i| (st.z[i] - pt.x[i]).abs())
            .fold(0.0, f64::max);
        let xmax = pt.x.amax();
        assert!(r <= tol * (1.0 + xmax), "W = {}: residual {r:e}", pt.param);
        let det: f64 = e.physical_block(&adv.monodromy.unwrap()).determinant();
        let want = (-2.0 * zeta * sys.period()).exp();
        assert!(
            (det - want).abs() <= 1e-10 * want,
            "Liouville at W = {}",
            pt.param
        );
        let prod = pt.multipliers[0][0].hypot(pt.multipliers[0][1])
            * pt.multipliers[1][0].hypot(pt.multipliers[1][1]);
        assert!(
            (prod - want).abs() <= 1e-9 * want,
            "multipliers at W = {}",
            pt.param
        );
    }
}

#[test]
fn fig04_eps_0_folds_bracketed_by_sweep() {
    check_case(0.0, 2);
}

#[test]
fn fig04_eps_02_folds_bracketed_by_sweep() {
    check_case(0.2, 2);
}
