//! Guards against stepping over a pair of special points.
//!
//! A test function evaluated only at accepted points misses two sign changes inside one
//! step (a multiplier that goes through -1 and comes back, a margin that dips below zero
//! and back). Two guards watch the signed distances of the multipliers from the critical
//! values (and the grazing margins):
//!
//! ```text
//! d_fold = sign(det(Phi - I)) min_i |mu_i - 1|
//! d_pd   = sign(det(Phi + I)) min_i |mu_i + 1|
//! d_ns   = sign(det(Phi (.) Phi - I)) min_{complex i} | |mu_i| - 1 |     (n >= 3)
//! ```
//!
//! - **step control**: a distance that shrank by the fraction `r` over the last step
//!   (no sign change) asks for the step factor `sqrt(approach / r)`
//!   ([`ContOptions::approach`](super::ContOptions::approach)); with `approach` below
//!   0.25 a step cannot jump over the closest approach of a quadratic dip, and with it
//!   above 0.148 a straight approach still crosses in a few steps;
//! - **dip check**: the parabola through the last three values `(s, d)` (the accepted
//!   point before `a`, `a`, the trial `b`) with its extremum of `|d|` strictly inside
//!   `(s_a, s_b)` at a value of the other sign, or less than half of `min(|d_a|, |d_b|)`,
//!   sends the trial back to end at the extremum (once per step). There the test
//!   functions are sampled where the dip is deepest, so the two sign changes fall into
//!   two steps and are located as any other.

use super::Point;

/// The signed distances `[d_fold, d_pd, d_ns]` of a point (infinite where there is no
/// multiplier to watch).
pub(super) fn distances<S>(pt: &Point<S>) -> [f64; 3] {
    let mu = &pt.multipliers;
    let min = |f: &dyn Fn(&[f64; 2]) -> f64| mu.iter().map(f).fold(f64::INFINITY, f64::min);
    let fold = min(&|m| (m[0] - 1.0).hypot(m[1]));
    let pd = min(&|m| (m[0] + 1.0).hypot(m[1]));
    let ns = if pt.x.len() >= 3 {
        min(&|m| {
            if m[1] != 0.0 {
                (m[0].hypot(m[1]) - 1.0).abs()
            } else {
                f64::INFINITY
            }
        })
    } else {
        f64::INFINITY
    };
    let signed = |d: f64, t: f64| if t < 0.0 { -d } else { d };
    [
        signed(fold, pt.tests[0]),
        signed(pd, pt.tests[1]),
        signed(ns, pt.tests[2]),
    ]
}

/// The step factor asked for by the approach of the distances from `a` to `b`
/// (infinite when none approaches).
pub(super) fn approach_factor(da: &[f64; 3], db: &[f64; 3], approach: f64) -> f64 {
    let mut f = f64::INFINITY;
    for (&x, &y) in da.iter().zip(db) {
        if x.is_finite() && y.is_finite() && (x < 0.0) == (y < 0.0) && y.abs() < x.abs() {
            let r = (x.abs() - y.abs()) / x.abs();
            f = f.min((approach / r).sqrt());
        }
    }
    f
}

/// The arclength past `s_a` of a dip towards zero of the function through `(s, g)` at
/// the three points `p`, `a`, `b` (`s_p < s_a < s_b`) strictly inside `(s_a, s_b)`, by
/// the parabola through them: its extremum of `|g|` is at least 5 % of the step away
/// from both ends, and its value has the other sign than `g_a`, or is less than half of
/// `min(|g_a|, |g_b|)`. `None` for a sign change between `a` and `b` (located as it is).
pub(super) fn dip((sp, gp): (f64, f64), (sa, ga): (f64, f64), (sb, gb): (f64, f64)) -> Option<f64> {
    if !(gp.is_finite() && ga.is_finite() && gb.is_finite()) || (ga < 0.0) != (gb < 0.0) {
        return None;
    }
    if !(sp < sa && sa < sb) {
        return None;
    }
    let d1 = (ga - gp) / (sa - sp);
    let d2 = (gb - ga) / (sb - sa);
    let c2 = (d2 - d1) / (sb - sp);
    // the parabola bends towards zero: a minimum of |g|
    if c2 * ga <= 0.0 {
        return None;
    }
    let sv = 0.5 * (sp + sa) - d1 / (2.0 * c2);
    let h = sb - sa;
    if !(sv > sa + 0.05 * h && sv < sb - 0.05 * h) {
        return None;
    }
    let qv = gp + d1 * (sv - sp) + c2 * (sv - sp) * (sv - sa);
    let deep = (qv < 0.0) != (ga < 0.0) || qv.abs() < 0.5 * ga.abs().min(gb.abs());
    deep.then_some(sv - sa)
}

/// The shortest step past `a` that ends at a dip ([`dip`]) of a distance or a grazing
/// margin between `a` and `b`, with `p` the accepted point before `a`.
pub(super) fn dip_step<S>(p: &Point<S>, a: &Point<S>, b: &Point<S>) -> Option<f64> {
    let (dp, da, db) = (distances(p), distances(a), distances(b));
    let mut best: Option<f64> = None;
    let mut take = |h: Option<f64>| {
        if let Some(h) = h {
            best = Some(best.map_or(h, |x: f64| x.min(h)));
        }
    };
    for k in 0..3 {
        take(dip((p.s, dp[k]), (a.s, da[k]), (b.s, db[k])));
    }
    let margins = p
        .info
        .margins
        .len()
        .min(a.info.margins.len())
        .min(b.info.margins.len());
    for k in 0..margins {
        take(dip(
            (p.s, p.info.margins[k]),
            (a.s, a.info.margins[k]),
            (b.s, b.info.margins[k]),
        ));
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A sign change between `a` and `b` is located as a crossing, not as a dip, even
    /// where the parabola through the three points bends back inside the step: through
    /// (0, 3), (1, 0.5), (2, -0.01) it has its minimum at s = 1.756 with value -0.069
    /// (a dip by the depth rule, were the sign change not excluded first).
    #[test]
    fn a_sign_change_within_the_step_is_not_a_dip() {
        assert_eq!(dip((0.0, 3.0), (1.0, 0.5), (2.0, -0.01)), None);
        // the same bend ending at zero instead (no sign change) is a dip: the parabola
        // through (0, 3), (1, 0.5), (2, 0) is 3 - 3.5 s + s^2, its minimum at s = 1.75
        let got = dip((0.0, 3.0), (1.0, 0.5), (2.0, 0.0));
        assert!(
            got.is_some_and(|s| (s - 0.75).abs() < 1e-12),
            "{got:?}: the minimum is 0.75 past a"
        );
    }

    #[test]
    fn dip_of_a_parabola_crossing_zero_inside_the_step() {
        // g = (s - 1)^2 - 0.01: zeros at 0.9 and 1.1, sampled at 0, 0.5, 1.6
        let g = |s: f64| (s - 1.0).powi(2) - 0.01;
        let h = dip((0.0, g(0.0)), (0.5, g(0.5)), (1.6, g(1.6))).unwrap();
        assert!((h - 0.5).abs() < 1e-12, "{h}");
        // both ends barely above zero, the dip far below it (|q| = 0.01 > half of
        // min(g_a, g_b) = 0.0048): deep because of its sign alone
        let h = dip((0.5, g(0.5)), (0.85, g(0.85)), (1.14, g(1.14))).unwrap();
        assert!((h - 0.15).abs() < 1e-12, "{h}");
        // the same samples shifted up: a dip that stays far from zero is left alone
        let far = |s: f64| (s - 1.0).powi(2) + 1.0;
        assert_eq!(dip((0.0, far(0.0)), (0.5, far(0.5)), (1.6, far(1.6))), None);
        // a straight approach has no dip
        let line = |s: f64| 2.0 - s;
        assert_eq!(
            dip((0.0, line(0.0)), (0.5, line(0.5)), (1.6, line(1.6))),
            None
        );
        // a sign change inside the step is located as it is
        assert_eq!(dip((0.0, g(0.0)), (0.5, g(0.5)), (1.0, g(1.0))), None);
        // the extremum at an end of the step: nothing to refine
        assert_eq!(dip((0.0, g(0.0)), (0.5, g(0.5)), (1.02, g(1.02))), None);
    }

    #[test]
    fn approach_factor_of_shrinking_distances() {
        let f = approach_factor(&[1.0, -0.5, f64::INFINITY], &[0.5, -0.45, 2.0], 0.2);
        // the first shrinks by half, the second by a tenth: the first decides
        assert!((f - (0.2f64 / 0.5).sqrt()).abs() < 1e-15);
        assert!(approach_factor(&[0.1, 1.0, 1.0], &[0.2, 1.0, 1.0], 0.2).is_infinite());
        // a sign change is not an approach
        assert!(approach_factor(&[0.1, 1.0, 1.0], &[-0.01, 1.0, 1.0], 0.2).is_infinite());
    }
}
