//! Independent reference solutions of eq. (5), written without the engine or the model's
//! matrices: the closed form of the damped, forced oscillator (constant stiffness) with
//! crossings found by bisection, and a brute-force fixed-step RK4 integrator with
//! crossings located by bisection on the step length.
//!
//! Eq. (5): `p'' + 2 zeta p' + kappa(t) f(p) = Fm + Fah W^2 cos(W t)`, with
//! `kappa(t) = 1 - eps cos(W t)` and the dead zone `f` of half clearance `b`.

use geardyn_model::Params;
use nalgebra::Complex;

/// Contact state of the backlash: +1 drive, 0 separated, -1 back.
pub type Side = i8;

/// The scalar parameters of eq. (5), read from a case (single harmonic, paper phases).
#[derive(Debug, Clone, Copy)]
pub struct Eq5 {
    pub w: f64,
    pub eps: f64,
    pub fm: f64,
    pub force: f64,
    pub zeta: f64,
    pub b: f64,
}

impl Eq5 {
    /// From a gear-pair case; panics on anything eq. (5) does not cover.
    pub fn of(p: &Params) -> Self {
        let m = &p.mesh;
        assert!(p.bearings.is_none(), "eq. (5) is the 1-DOF gear pair");
        assert_eq!(m.fah.len(), 1, "one transmission-error harmonic");
        assert!(m.fah_phases.iter().all(|&x| x == 0.0));
        assert!(m.eps_ratios == [1.0] && m.eps_phases == [std::f64::consts::PI]);
        assert_eq!(m.mesh_damping, geardyn_model::MeshDamping::Constant);
        Self {
            w: m.omega,
            eps: m.eps,
            fm: m.fm,
            force: m.fah[0] * m.omega * m.omega,
            zeta: m.zeta,
            b: m.b,
        }
    }

    /// The period `2 pi / W`.
    pub fn period(&self) -> f64 {
        2.0 * std::f64::consts::PI / self.w
    }

    /// The side of `(p, v)` (a point on a boundary goes where its velocity points).
    pub fn side_of(&self, p: f64, v: f64) -> Side {
        if self.b == 0.0 {
            return 1;
        }
        if p > self.b || (p == self.b && v > 0.0) {
            1
        } else if p < -self.b || (p == -self.b && v < 0.0) {
            -1
        } else {
            0
        }
    }

    /// `p''` in region `side`, extended smoothly beyond its boundaries.
    pub fn accel(&self, side: Side, t: f64, p: f64, v: f64) -> f64 {
        let kappa = 1.0 - self.eps * (self.w * t).cos();
        let f = match side {
            1 => p - self.b,
            -1 => p + self.b,
            _ => 0.0,
        };
        self.fm + self.force * (self.w * t).cos() - 2.0 * self.zeta * v - kappa * f
    }

    /// The boundaries of region `side`: `(level, sign, to)` with `sign (p - level) >= 0`
    /// inside.
    pub fn boundaries(&self, side: Side) -> Vec<(f64, f64, Side)> {
        if self.b == 0.0 {
            return vec![];
        }
        match side {
            1 => vec![(self.b, 1.0, 0)],
            -1 => vec![(-self.b, -1.0, 0)],
            _ => vec![(self.b, -1.0, 1), (-self.b, 1.0, -1)],
        }
    }
}

/// The closed-form flow of `p'' + 2 zeta p' + k p = c + f cos(W t)` (k = 0, or
/// k > zeta^2), from `(p0, v0)` at `t0` to `t`.
#[derive(Debug, Clone, Copy)]
pub struct Oscillator {
    pub zeta: f64,
    pub k: f64,
    pub c: f64,
    pub f: f64,
    pub w: f64,
}

impl Oscillator {
    /// Region `side` of eq. (5) with eps = 0.
    pub fn region(e: &Eq5, side: Side) -> Self {
        assert_eq!(e.eps, 0.0, "closed form needs constant stiffness");
        let (k, c) = match side {
            1 => (1.0, e.fm + e.b),
            -1 => (1.0, e.fm - e.b),
            _ => (0.0, e.fm),
        };
        Self {
            zeta: e.zeta,
            k,
            c,
            f: e.force,
            w: e.w,
        }
    }

    /// Particular solution and its derivative at `t`.
    fn particular(&self, t: f64) -> (f64, f64) {
        let den = Complex::new(self.k - self.w * self.w, 2.0 * self.zeta * self.w);
        let g = Complex::new(self.f, 0.0) / den;
        let e = Complex::new((self.w * t).cos(), (self.w * t).sin());
        let ge = g * e;
        let dge = Complex::new(0.0, self.w) * ge;
        if self.k > 0.0 {
            (self.c / self.k + ge.re, dge.re)
        } else {
            let drift = self.c / (2.0 * self.zeta);
            (drift * t + ge.re, drift + dge.re)
        }
    }

    /// `(p, v)` at `t` from `(p0, v0)` at `t0`.
    pub fn state(&self, t0: f64, (p0, v0): (f64, f64), t: f64) -> (f64, f64) {
        let (pp0, pv0) = self.particular(t0);
        let (pp, pv) = self.particular(t);
        let (h0, g0) = (p0 - pp0, v0 - pv0);
        let s = t - t0;
        let z = self.zeta;
        let (h, g) = if self.k > 0.0 {
            let wd = (self.k - z * z).sqrt();
            let (c, sn, ex) = ((wd * s).cos(), (wd * s).sin(), (-z * s).exp());
            (
                ex * (h0 * c + (g0 + z * h0) / wd * sn),
                ex * (g0 * c - (z * g0 + self.k * h0) / wd * sn),
            )
        } else {
            let ex = (-2.0 * z * s).exp();
            (h0 + g0 * (-(-2.0 * z * s).exp_m1()) / (2.0 * z), g0 * ex)
        };
        (pp + h, pv + g)
    }
}

/// Bisection to the last bit of `g(t) = 0` on `[a, b]`, `g(a) > 0 >= g(b)` or the
/// reverse.
pub fn bisect(mut a: f64, mut b: f64, g: impl Fn(f64) -> f64) -> f64 {
    let ga = g(a);
    assert!(ga * g(b) <= 0.0, "bisection needs a bracket");
    loop {
        let m = 0.5 * (a + b);
        if m <= a || m >= b {
            return b;
        }
        let gm = g(m);
        if gm == 0.0 {
            return m;
        }
        if (gm > 0.0) == (ga > 0.0) {
            a = m;
        } else {
            b = m;
        }
    }
}

/// A reference crossing: time, from, to.
pub type RefCrossing = (f64, Side, Side);

/// The closed-form piecewise flow of eq. (5) with eps = 0 from `(p0, v0)` at t = 0 to
/// `t_end`: crossings found by scanning at `scan` steps (with an extremum check per
/// step, so an excursion deeper than rounding is not lost) and bisection.
pub fn closed_form_flow(
    e: &Eq5,
    x0: (f64, f64),
    t_end: f64,
    scan: f64,
) -> ((f64, f64), Vec<RefCrossing>) {
    let mut side = e.side_of(x0.0, x0.1);
    let (mut t0, mut x) = (0.0, x0);
    let mut out = Vec::new();
    let mut t = 0.0;
    while t < t_end {
        let osc = Oscillator::region(e, side);
        let t1 = (t + scan).min(t_end);
        let mut hit: Option<(f64, Side)> = None;
        for (level, sign, to) in e.boundaries(side) {
            let d = |s: f64| sign * (osc.state(t0, x, s).0 - level);
            let vel = |s: f64| sign * osc.state(t0, x, s).1;
            // an interior minimum of d inside the step
            let (lo, hi) = if d(t1) < 0.0 {
                (t, t1)
            } else if vel(t) < 0.0 && vel(t1) > 0.0 {
                let sm = bisect(t, t1, |s| -vel(s));
                if d(sm) < 0.0 {
                    (t, sm)
                } else {
                    continue;
                }
            } else {
                continue;
            };
            // the start may sit on the boundary just entered: d(t) = 0 there
            if d(lo) < 0.0 {
                continue;
            }
            let tc = bisect(lo, hi, d);
            if hit.is_none_or(|(th, _)| tc < th) {
                hit = Some((tc, to));
            }
        }
        if let Some((tc, to)) = hit {
            x = osc.state(t0, x, tc);
            out.push((tc, side, to));
            side = to;
            t0 = tc;
            t = tc;
        } else {
            t = t1;
        }
    }
    let osc = Oscillator::region(e, side);
    (osc.state(t0, x, t_end), out)
}

/// Brute-force integration of eq. (5): classic RK4 with `steps` fixed steps per period,
/// each region's smooth field used up to the crossing, crossings (also a double crossing
/// inside one step, from the sign of the velocity at its ends) located by bisection on
/// the step length. Returns the state at the end of every period and the crossings.
pub fn brute_force(
    e: &Eq5,
    x0: (f64, f64),
    periods: usize,
    steps: usize,
) -> (Vec<(f64, f64)>, Vec<RefCrossing>) {
    let period = e.period();
    let h = period / steps as f64;
    let rk4 = |side: Side, t: f64, (p, v): (f64, f64), h: f64| -> (f64, f64) {
        let f = |t: f64, p: f64, v: f64| (v, e.accel(side, t, p, v));
        let k1 = f(t, p, v);
        let k2 = f(t + 0.5 * h, p + 0.5 * h * k1.0, v + 0.5 * h * k1.1);
        let k3 = f(t + 0.5 * h, p + 0.5 * h * k2.0, v + 0.5 * h * k2.1);
        let k4 = f(t + h, p + h * k3.0, v + h * k3.1);
        (
            p + h / 6.0 * (k1.0 + 2.0 * k2.0 + 2.0 * k3.0 + k4.0),
            v + h / 6.0 * (k1.1 + 2.0 * k2.1 + 2.0 * k3.1 + k4.1),
        )
    };
    let mut x = x0;
    let mut side = e.side_of(x0.0, x0.1);
    let mut ends = Vec::with_capacity(periods);
    let mut crossings = Vec::new();
    for n in 0..periods {
        let base = n as f64 * period;
        for k in 0..steps {
            let t_end = base + (k + 1) as f64 * h;
            let mut t = base + k as f64 * h;
            let mut entered: Option<f64> = None;
            loop {
                let tau = t_end - t;
                let x1 = rk4(side, t, x, tau);
                let mut hit: Option<(f64, Side, f64)> = None;
                for (level, sign, to) in e.boundaries(side) {
                    let on_start = entered == Some(level);
                    let d = |s: f64| {
                        if s == 0.0 && on_start {
                            0.0
                        } else {
                            sign * (rk4(side, t, x, s).0 - level)
                        }
                    };
                    let vel = |s: f64| sign * rk4(side, t, x, s).1;
                    let bracket = if d(tau) < 0.0 {
                        if on_start {
                            // left the region it just entered: split at the turn
                            if vel(0.0) > 0.0 && vel(tau) < 0.0 {
                                let sm = bisect(0.0, tau, vel);
                                Some((sm, tau))
                            } else {
                                None
                            }
                        } else {
                            Some((0.0, tau))
                        }
                    } else if vel(0.0) < 0.0 && vel(tau) > 0.0 {
                        let sm = bisect(0.0, tau, |s| -vel(s));
                        (d(sm) < 0.0 && !on_start).then_some((0.0, sm))
                    } else {
                        None
                    };
                    if let Some((lo, hi)) = bracket {
                        let s = bisect(lo, hi, d);
                        if hit.is_none_or(|(sh, _, _)| s < sh) {
                            hit = Some((s, to, level));
                        }
                    }
                }
                match hit {
                    Some((s, to, level)) => {
                        x = rk4(side, t, x, s);
                        t += s;
                        crossings.push((t, side, to));
                        side = to;
                        // the level of the boundary just crossed, seen from the new side
                        entered = Some(level);
                    }
                    None => {
                        x = x1;
                        break;
                    }
                }
            }
        }
        ends.push(x);
    }
    (ends, crossings)
}
