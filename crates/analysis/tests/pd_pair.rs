//! Fig. 4 at eps = 0.2: the chart's period-doubling curve turns at (W, eps) =
//! (1.99626, 0.19997), so the eps = 0.2 branch crosses two period doublings a few
//! thousandths apart near W = 2 (the multiplier dips below -1 by about 2.4e-5). The
//! branch from W = 0.2 finds both; each is checked by Newton at fixed W (a fine scan of
//! the multiplier, independent of the continuation), and their midpoint against the
//! turn of the chart's curve.

mod common;

use geardyn_analysis::{BranchOptions, GearProblem};
use geardyn_cont::floquet::multipliers;
use geardyn_cont::palc::solve_at;
use geardyn_cont::{PeriodicProblem, SpecialKind};

#[test]
fn fig04_eps02_period_doubling_pair_near_w2() {
    let params = common::fig04(0.2);
    let br = common::w_branch(&params, 0.2, 2.0);
    let pd = common::kinds(&br, SpecialKind::PeriodDoubling);
    assert_eq!(pd.len(), 2, "{pd:?}");
    let (w1, w2) = (pd[0], pd[1]);
    assert!(1.99 < w1 && w1 < w2 && w2 < 2.0, "{pd:?}");
    // the turn of the chart's PD curve lies between them
    assert!((0.5 * (w1 + w2) - 1.99626).abs() < 5e-5, "{pd:?}");
    for sp in br
        .specials
        .iter()
        .filter(|s| s.kind == SpecialKind::PeriodDoubling)
    {
        assert!(sp.param_bracket <= 1e-10);
    }

    // the multiplier nearest -1 by Newton at fixed W, continued in small W steps
    let opts = BranchOptions::default();
    let mut prob = GearProblem::new(&params.clone().into(), "omega", opts.flow.clone()).unwrap();
    let near = br
        .points
        .iter()
        .min_by(|a, b| (a.param - 1.99).abs().total_cmp(&(b.param - 1.99).abs()))
        .unwrap();
    let mut x = near.x.clone();
    let mut mu_at = |w: f64| {
        prob.set_param(w).unwrap();
        let sol = solve_at(&mut prob, &x, 1, &opts.cont.newton).unwrap();
        x = sol.x.clone();
        let mu = multipliers(&sol.monodromy, w).unwrap().pairs();
        mu.iter()
            .filter(|m| m[1] == 0.0)
            .map(|m| m[0])
            .min_by(|a, b| (a + 1.0).abs().total_cmp(&(b + 1.0).abs()))
            .unwrap()
    };
    // the scan W = 1.99 .. 2 in steps of 2.5e-4: above -1 outside [w1, w2], below inside
    let mut deepest = 0.0f64;
    for i in 0..=40 {
        let w = 1.99 + 2.5e-4 * f64::from(i);
        let m = mu_at(w);
        deepest = deepest.min(m + 1.0);
        if w < w1 - 1e-6 || w > w2 + 1e-6 {
            assert!(m > -1.0, "W = {w}: {m}");
        } else if w > w1 + 1e-6 && w < w2 - 1e-6 {
            assert!(m < -1.0, "W = {w}: {m}");
        }
    }
    assert!(deepest < -1e-5 && deepest > -1e-4, "{deepest:e}");
    // each located point is a root of mu + 1: mu at W -+ 1e-6 brackets -1
    for w in [w1, w2] {
        let (lo, hi) = (mu_at(w - 1e-6) + 1.0, mu_at(w + 1e-6) + 1.0);
        assert!(lo * hi < 0.0, "W = {w}: {lo:e}, {hi:e}");
    }
}
