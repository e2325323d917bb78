//! Boundary crossings inside a cell: the boundaries of a region, the interior-extremum
//! guard that finds a double crossing hidden between two samples, and the crossing time.

use super::*;

impl<'s, S: PwlSystem + ?Sized> Engine<'s, S> {
    /// `max |A_s(t)|_inf` over the regions and 16 phases; from the affine split (checked
    /// against [`PwlSystem::matrix`] in [`Self::region_kernel`]) when every region has a
    /// kernel, which saves evaluating the system's matrices.
    pub(super) fn matrix_bound(&self) -> f64 {
        let phase = |i: usize| self.period * i as f64 / 16.0;
        if self.kernels.iter().all(Option::is_some) {
            let c: [f64; 16] = std::array::from_fn(|i| self.sys.affine_coefficient(phase(i)));
            return self
                .kernels
                .iter()
                .flatten()
                .flat_map(|k| c.iter().map(|&c| k.row_bound(c)))
                .fold(0.0, f64::max);
        }
        let m = self.sys.dim();
        let mut a = DMatrix::zeros(m, m);
        let mut bound = 0.0f64;
        for r in 0..self.sys.n_regions() {
            for i in 0..16 {
                self.sys.matrix(r, phase(i), &mut a);
                let row_max = a
                    .row_iter()
                    .map(|row| row.iter().map(|x| x.abs()).sum::<f64>())
                    .fold(0.0, f64::max);
                bound = bound.max(row_max);
            }
        }
        bound
    }

    /// Can `d` dip below zero inside `[0, tau]`? The cubic Hermite interpolant of the end
    /// values and slopes differs from `d` by at most `tau^4 / 384 max|d''''|`; with
    /// `|z''''| <= |A|^4 |z|` (times 4 for the slow time variation of `A`), a cubic
    /// minimum above that margin proves there is no crossing, and saves locating the
    /// extremum on the exact flow.
    pub(super) fn may_dip(
        &self,
        tau: f64,
        (d0, d1): (f64, f64),
        (v0, v1): (f64, f64),
        z0: &DVector<f64>,
    ) -> bool {
        let margin = 4.0 * tau.powi(4) / 384.0 * self.a_max.powi(4) * z0.amax().max(1.0);
        let lowest = period_map::hermite_lowest(tau, (d0, d1), (v0, v1));
        lowest.is_nan() || lowest <= margin
    }

    pub(super) fn region_boundaries(&self, region: Region) -> Vec<Boundary> {
        let mut out = Vec::new();
        let n = self.sys.n_phys() / 2;
        for (j, c) in self.sys.clearances().iter().enumerate() {
            let (pos, vel) = (c.coord, n + c.coord);
            let mk = |sign, level, to| Boundary {
                clearance: j,
                pos,
                vel,
                sign,
                level,
                to,
            };
            match state_of(region, j) {
                DRIVE => out.push(mk(1.0, c.upper(), FREE)),
                BACK => out.push(mk(-1.0, c.lower(), FREE)),
                _ => {
                    out.push(mk(-1.0, c.upper(), DRIVE));
                    out.push(mk(1.0, c.lower(), BACK));
                }
            }
        }
        out
    }

    /// `d''` of boundary `bd` at state `z`, phase `phase` in `region`: the slope of
    /// the rate `d'` that the extremum search drives to zero.
    pub(super) fn rate_slope(
        &mut self,
        region: Region,
        phase: f64,
        bd: &Boundary,
        z: &DVector<f64>,
    ) -> f64 {
        self.sys.matrix(region, phase, &mut self.slope_a);
        let row = self.slope_a.row(bd.vel);
        bd.sign * row.iter().zip(z.iter()).map(|(a, x)| a * x).sum::<f64>()
    }

    /// Root on `[a, b]` of the boundary distance `d` or its rate `d'` (`root`) along the
    /// exact in-cell propagation from `z0`, given the end values (of opposite signs, or
    /// zero) and slopes. Newton steps from the root of the ends' cubic Hermite
    /// interpolant (each evaluation gives the value and its slope: `d'` is a state
    /// component, `d''` a row of the region matrix), stopped when a step is below
    /// `time_tol`; where a step leaves the bracket, `roots`' regula falsi on what is
    /// left of it. The state at the root is kept in `located` when it was evaluated.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn locate(
        &mut self,
        region: Region,
        phase0: f64,
        z0: &DVector<f64>,
        (a, ga, sa): (f64, f64, f64),
        (b, gb, sb): (f64, f64, f64),
        bd: &Boundary,
        root: Root,
        t_abs: f64,
    ) -> Result<f64, FlowError> {
        self.located_at = None;
        if ga == 0.0 {
            return Ok(a);
        }
        if gb == 0.0 {
            return Ok(b);
        }
        let value = |z: &DVector<f64>| match root {
            Root::Distance => bd.d(z),
            Root::Rate => bd.dd(z),
        };
        let ((mut left, mut gl), (mut right, mut gr)) = ((a, ga), (b, gb));
        let mut s = hermite_root((a, ga, sa), (b, gb, sb));
        let mut zs = std::mem::take(&mut self.located);
        let mut found = None;
        for _ in 0..NEWTON_STEPS {
            if let Err(e) = self.eval(region, phase0, s, z0, &mut zs) {
                self.located = zs;
                return Err(e);
            }
            let g = value(&zs);
            if g == 0.0 {
                found = Some(s);
                break;
            }
            let slope = match root {
                Root::Distance => bd.dd(&zs),
                Root::Rate => self.rate_slope(region, phase0 + s, bd, &zs),
            };
            if (g < 0.0) == (gl < 0.0) {
                (left, gl) = (s, g);
            } else {
                (right, gr) = (s, g);
            }
            let step = -g / slope;
            let next = s + step;
            // also false for a step that is not finite (a zero slope)
            let inside = next > left && next < right;
            let small = step.abs() <= self.opts.time_tol;
            // The last step is taken on the state to first order (`z' = A z`): the root
            // then moves smoothly with `z0`, whatever the number of steps that found it.
            // A crossing's step may be last before it is below `time_tol`: when its
            // first-order state is exact to rounding (`|A| |step| <= 1e-8`, error
            // `step^2 |z''| / 2`) and Newton's next error `|d''| step^2 / (2 |d'|)` is
            // below `time_tol` (one evaluation fewer per crossing).
            let near =
                !small && root == Root::Distance && inside && self.a_max * step.abs() <= 1e-8;
            if (small || near) && inside {
                // the extremum search's slope assembled this matrix at `s` already
                if root == Root::Distance {
                    self.sys.matrix(region, phase0 + s, &mut self.slope_a);
                }
                self.at_step.gemv(1.0, &self.slope_a, &zs, 0.0);
                let next_error = (bd.sign * self.at_step[bd.vel]).abs() * step * step;
                if small || next_error <= 2.0 * slope.abs() * self.opts.time_tol {
                    zs.axpy(step, &self.at_step, 1.0);
                    found = Some(next);
                    break;
                }
            } else if small {
                found = Some(s);
                break;
            }
            if !inside {
                break;
            }
            s = next;
        }
        self.located = zs;
        if let Some(s) = found {
            self.located_at = Some(s);
            return Ok(s);
        }
        let mut zs = z0.clone();
        let mut err = None;
        let mut conv = Convergence {
            x_tol: self.opts.time_tol,
            max_iter: 200,
        };
        let found = roots::find_root_regula_falsi(
            left,
            right,
            |s: f64| {
                if s == left {
                    return gl;
                }
                if s == right {
                    return gr;
                }
                match self.eval(region, phase0, s, z0, &mut zs) {
                    Ok(()) => value(&zs),
                    Err(e) => {
                        err = Some(e);
                        0.0
                    }
                }
            },
            &mut conv,
        );
        if let Some(e) = err {
            return Err(e);
        }
        found.map_err(|_| FlowError::CrossingNotLocated {
            clearance: bd.clearance,
            t_lo: t_abs + a,
            t_hi: t_abs + b,
        })
    }

    /// The earliest crossing out of `region` in `[0, tau]` from `z0` (`z1` at `tau`), with
    /// the interior-extremum guard; `just_crossed` is the boundary entered at `s = 0`.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn earliest_crossing(
        &mut self,
        region: Region,
        phase0: f64,
        t_abs: f64,
        tau: f64,
        z0: &DVector<f64>,
        z1: &DVector<f64>,
        just_crossed: Option<(usize, f64)>,
    ) -> Result<Option<(f64, Boundary)>, FlowError> {
        let mut best: Option<(f64, Boundary)> = None;
        self.hit_at = None;
        let mut zt = std::mem::take(&mut self.scratch);
        let result = self.earliest_into(
            region,
            phase0,
            t_abs,
            tau,
            z0,
            z1,
            just_crossed,
            &mut best,
            &mut zt,
        );
        self.scratch = zt;
        result.map(|()| best)
    }

    #[allow(clippy::too_many_arguments)]
    pub(super) fn earliest_into(
        &mut self,
        region: Region,
        phase0: f64,
        t_abs: f64,
        tau: f64,
        z0: &DVector<f64>,
        z1: &DVector<f64>,
        just_crossed: Option<(usize, f64)>,
        best: &mut Option<(f64, Boundary)>,
        zt: &mut DVector<f64>,
    ) -> Result<(), FlowError> {
        for bi in 0..self.bounds[region].len() {
            let bd = self.bounds[region][bi];
            let on_start =
                just_crossed.is_some_and(|(c, level)| c == bd.clearance && level == bd.level);
            let (d0, d1) = (if on_start { 0.0 } else { bd.d(z0) }, bd.d(z1));
            let (v0, v1) = (bd.dd(z0), bd.dd(z1));
            let limit = best.map_or(tau, |(s, _)| s);
            type Ends = ((f64, f64, f64), (f64, f64, f64));
            const NOW: Option<Ends> = Some(((0.0, 0.0, 0.0), (0.0, 0.0, 0.0)));
            // The cells are short against the fastest oscillation, so d has at most one
            // interior extremum in a cell; where the end velocities say it has one, it is
            // located on the exact flow and its value decides (no shallow excursion is lost).
            let bracket: Option<Ends> = if on_start {
                // d(0) = 0 and the motion should head inside (v0 > 0)
                if d1 < 0.0 {
                    match self.extremum(region, phase0, t_abs, tau, (z0, z1), &bd, v0, v1, zt)? {
                        Some(e) if v0 > 0.0 && e.1 > 0.0 => Some((e, (tau, d1, v1))),
                        _ => NOW, // tangential touch: undo the switch
                    }
                } else if v0 < 0.0 && v1 > 0.0 {
                    match self.extremum(region, phase0, t_abs, tau, (z0, z1), &bd, v0, v1, zt)? {
                        Some((_, de, _)) if de < 0.0 => NOW,
                        _ => None,
                    }
                } else {
                    None
                }
            } else if d0 < 0.0 || (d0 == 0.0 && v0 < 0.0) {
                NOW // starts outside, or on the boundary heading out
            } else if d1 < 0.0 {
                if d0 > 0.0 {
                    Some(((0.0, d0, v0), (tau, d1, v1)))
                } else {
                    match self.extremum(region, phase0, t_abs, tau, (z0, z1), &bd, v0, v1, zt)? {
                        Some(e) if e.1 > 0.0 => Some((e, (tau, d1, v1))),
                        _ => NOW,
                    }
                }
            } else if v0 < 0.0 && v1 > 0.0 && self.may_dip(tau, (d0, d1), (v0, v1), z0) {
                match self.extremum(region, phase0, t_abs, tau, (z0, z1), &bd, v0, v1, zt)? {
                    Some(e) if e.1 < 0.0 => Some(((0.0, d0, v0), e)),
                    _ => None,
                }
            } else {
                None
            };
            let Some((lo, hi)) = bracket else {
                continue;
            };
            if lo.0 >= limit {
                continue;
            }
            let s = if hi.0 == 0.0 {
                self.located_at = None;
                0.0
            } else {
                self.locate(region, phase0, z0, lo, hi, &bd, Root::Distance, t_abs)?
            };
            if s < limit || best.is_none() {
                *best = Some((s, bd));
                // the crossing state, when the search evaluated it
                self.hit_at = self.located_at.filter(|&at| at == s);
                if self.hit_at.is_some() {
                    self.hit.copy_from(&self.located);
                }
            }
        }
        Ok(())
    }

    /// The interior extremum of `d` where `d'` changes sign between the cell ends
    /// (states `z0`, `z1`): `(s, d(s), d'(s))`, or `None` when the end velocities do not
    /// bracket one.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn extremum(
        &mut self,
        region: Region,
        phase0: f64,
        t_abs: f64,
        tau: f64,
        (z0, z1): (&DVector<f64>, &DVector<f64>),
        bd: &Boundary,
        v0: f64,
        v1: f64,
        zt: &mut DVector<f64>,
    ) -> Result<Option<(f64, f64, f64)>, FlowError> {
        if v0 * v1 >= 0.0 {
            return Ok(None);
        }
        let (a0, a1) = (
            self.rate_slope(region, phase0, bd, z0),
            self.rate_slope(region, phase0 + tau, bd, z1),
        );
        let s = self.locate(
            region,
            phase0,
            z0,
            (0.0, v0, a0),
            (tau, v1, a1),
            bd,
            Root::Rate,
            t_abs,
        )?;
        if self.located_at == Some(s) {
            zt.copy_from(&self.located);
        } else {
            self.eval(region, phase0, s, z0, zt)?;
        }
        Ok(Some((s, bd.d(zt), bd.dd(zt))))
    }
}

/// What [`Engine::locate`] finds the root of.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(super) enum Root {
    /// The distance `d` to the boundary: a crossing.
    Distance,
    /// Its rate `d'`: an interior extremum.
    Rate,
}

/// Newton steps of [`Engine::locate`] before its regula falsi takes over (from the
/// Hermite start two or three reach `time_tol`: 375 evaluations for 135 crossings on
/// Fig. 4 at W = 0.9, partial cells included).
const NEWTON_STEPS: usize = 8;

/// The root in `[a, b]` of the cubic Hermite interpolant of the end values `ga`, `gb`
/// (opposite signs) and slopes `sa`, `sb`: Newton on the cubic from the secant root,
/// which is also the answer where the cubic's Newton leaves the bracket.
fn hermite_root((a, ga, sa): (f64, f64, f64), (b, gb, sb): (f64, f64, f64)) -> f64 {
    let h = b - a;
    let secant = ga / (ga - gb);
    let mut u = secant;
    for _ in 0..8 {
        let (u2, u3) = (u * u, u * u * u);
        let p = (2.0 * u3 - 3.0 * u2 + 1.0) * ga
            + (u3 - 2.0 * u2 + u) * h * sa
            + (-2.0 * u3 + 3.0 * u2) * gb
            + (u3 - u2) * h * sb;
        let dp = (6.0 * u2 - 6.0 * u) * (ga - gb)
            + (3.0 * u2 - 4.0 * u + 1.0) * h * sa
            + (3.0 * u2 - 2.0 * u) * h * sb;
        let next = u - p / dp;
        if !(next > 0.0 && next < 1.0) {
            u = secant;
            break;
        }
        let done = (next - u).abs() <= 1e-15;
        u = next;
        if done {
            break;
        }
    }
    let s = a + u * h;
    if s > a && s < b {
        s
    } else {
        0.5 * (a + b)
    }
}

#[cfg(test)]
mod tests {
    use super::hermite_root;
    use crate::{state_of, Clearance, Engine, FlowOptions, PwlSystem, Region, FREE};
    use nalgebra::{DMatrix, DVector};

    /// `x'' + k(t) g(x) = 0`, `g` the dead zone of half gap 1, `k(t) = 2 - cos(2 pi t / T)`
    /// (largest, 3, at `t = T / 2`); state `[x, v, 1]`, with or without the affine split.
    struct Peaked {
        affine: bool,
    }

    impl Peaked {
        const T: f64 = 2.0;
        fn at(region: Region, k: f64, a: &mut DMatrix<f64>) {
            a.fill(0.0);
            a[(0, 1)] = 1.0;
            let s = state_of(region, 0);
            if s != FREE {
                a[(1, 0)] = -k;
                a[(1, 2)] = k * f64::from(s);
            }
        }
    }

    impl PwlSystem for Peaked {
        fn dim(&self) -> usize {
            3
        }
        fn n_phys(&self) -> usize {
            2
        }
        fn period(&self) -> f64 {
            Self::T
        }
        fn clearances(&self) -> &[Clearance] {
            const C: [Clearance; 1] = [Clearance {
                coord: 0,
                half_gap: 1.0,
                center: 0.0,
            }];
            &C
        }
        fn matrix(&self, region: Region, t: f64, a: &mut DMatrix<f64>) {
            Self::at(region, self.affine_coefficient(t), a);
        }
        fn affine_parts(
            &self,
            region: Region,
            a0: &mut DMatrix<f64>,
            a1: &mut DMatrix<f64>,
        ) -> bool {
            Self::at(region, 0.0, a0);
            Self::at(region, 1.0, a1);
            *a1 -= &*a0;
            self.affine
        }
        fn affine_coefficient(&self, t: f64) -> f64 {
            2.0 - (2.0 * std::f64::consts::PI * t / Self::T).cos()
        }
        fn set_aux(&self, _: f64, z: &mut DVector<f64>) {
            z[2] = 1.0;
        }
        fn max_frequency(&self) -> f64 {
            3f64.sqrt()
        }
        fn is_time_invariant(&self) -> bool {
            false
        }
    }

    /// The matrix bound is the largest row sum of `|A_s(t)|` over the regions and the 16
    /// phases `i T / 16`: here at the stiffness peak `t = T / 2`, in contact, `k + k = 6`
    /// (from the affine split or from the matrices).
    #[test]
    fn the_matrix_bound_is_the_largest_row_sum_over_the_period() {
        for affine in [true, false] {
            let sys = Peaked { affine };
            let opts = FlowOptions {
                cells: Some(32),
                ..FlowOptions::default()
            };
            let engine = Engine::new(&sys, opts).unwrap();
            assert_eq!(engine.kernels.iter().all(Option::is_some), affine);
            assert_eq!(engine.a_max, 6.0, "affine {affine}");
            assert_eq!(engine.matrix_bound(), 6.0, "affine {affine}");
        }
    }

    /// The Hermite interpolant of a cubic's end values and slopes is the cubic: its root
    /// is the cubic's, to rounding; a bracket whose cubic leaves it falls back inside.
    #[test]
    fn hermite_root_of_a_cubic_is_its_root() {
        // g(s) = (s - 0.3)(s^2 + 1) on [0, 1]: one real root, 0.3
        let g = |s: f64| (s - 0.3) * (s * s + 1.0);
        let dg = |s: f64| 3.0 * s * s - 0.6 * s + 1.0;
        let r = hermite_root((0.0, g(0.0), dg(0.0)), (1.0, g(1.0), dg(1.0)));
        assert!((r - 0.3).abs() < 1e-15, "{r}");
        // shifted and scaled bracket [2, 2.5], root 2.4
        let g = |s: f64| 8.0 * (s - 2.4) * ((s - 2.0).powi(2) + 0.5);
        let dg = |s: f64| 8.0 * ((s - 2.0).powi(2) + 0.5) + 16.0 * (s - 2.4) * (s - 2.0);
        let r = hermite_root((2.0, g(2.0), dg(2.0)), (2.5, g(2.5), dg(2.5)));
        assert!((r - 2.4).abs() < 1e-14, "{r}");
        // slopes that send the cubic's Newton out of the bracket: still inside it
        let r = hermite_root((0.0, 1.0, 1e6), (1.0, -1.0, 1e6));
        assert!(r > 0.0 && r < 1.0, "{r}");
    }
}
