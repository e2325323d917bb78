//! Continuation through a corner: where a fold or period-doubling curve meets a grazing
//! (a margin of its orbit through zero), the orbit's crossing sequence changes and the
//! period map is only continuous there (its monodromy changes like the square root of
//! the penetration). The tracer creeps towards such a point and stops. Then:
//!
//! 1. the corner is estimated by extrapolating the vanishing margin along the curve
//!    (the last point itself when the last steps are too short for a secant);
//! 2. the test function `g` and the margin are sampled on a circle around it (orbits by
//!    Newton on the period map at each sample's parameters, the curve's borders);
//! 3. a *smooth* continuation is a sign change of `g` between neighbouring samples on one
//!    side of the grazing (away from the incoming curve): the trace resumes there, with
//!    the crossing sequence of that side;
//! 4. otherwise a sign change of `g` *across* the grazing (neighbouring samples with
//!    opposite margins) means the curve runs along the grazing curve: the multiplier
//!    passes `-1` (or `+1`) as the orbit starts to impact, within the square-root layer
//!    beside the grazing. The grazing curve is followed while `g` still changes sign
//!    across it; where it stops, the circle is searched again for the smooth curve that
//!    leaves the grazing curve there.
//!
//! Along a grazing segment the curve lies within the circle's radius of the grazing
//! curve (the sign change across it is tested at that offset); its points there are the
//! grazing orbits (margin zero). Each corner is reported as a `fold_grazing` /
//! `pd_grazing` point: where the curve meets the grazing curve at an angle (of the two
//! ends of a segment, the one whose angle is clearly the larger; the other end is where
//! the curve leaves the layer beside the grazing curve, not a special point). A curve
//! that stopped on one side with no sign change across the grazing nearby resumes on
//! that side, past the stretch its differences could not pass, with no corner.

use super::system::{bordered, margin_of, shifted, Eval, PlaneProblem};
use super::tracer::{CPt, Tracer};
use super::{Codim2Kind, Codim2Point, CurveKind};
use crate::linalg::{amax, solve};
use nalgebra::{DMatrix, DVector};
use std::f64::consts::{PI, TAU};

/// A stopped curve whose last point has a margin this small (state units) is tried for a
/// corner.
const CORNER_MARGIN: f64 = 1e-4;

/// Test-function samples on the circle around a corner.
const CIRCLE_SAMPLES: usize = 48;

/// The circle's radius in scaled units, as a fraction of the initial step `ds` (and at
/// least [`LAYER_STENCILS`] difference steps); also the step along a grazing segment and
/// the offset of the samples beside it.
const CIRCLE_RADIUS: f64 = 0.1;

/// At the end of a grazing segment, directions within this angle of the way back along
/// the grazing curve are not continuations.
const BACK_ANGLE: f64 = PI / 6.0;

/// Of the two ends of a grazing segment, the corner is the one where the curve meets the
/// grazing curve at a sine of the angle this many times the other end's.
const CORNER_CONTRAST: f64 = 2.0;

/// A crossing of the grazing curve this close to straight behind is the trail of a curve
/// that arrived inside the layer beside it.
const TRAIL_ANGLE: f64 = PI / 18.0;

/// Most steps along one grazing segment.
const MAX_GRAZING_STEPS: usize = 4000;

/// Steps along a grazing segment before the sign change across it must have begun.
const LEAD_STEPS: usize = 3;

/// The circle's radius is at least this many of the tracer's difference steps.
const LAYER_STENCILS: f64 = 20.0;

/// A corner passed: the points beyond it and the corner itself.
pub(crate) struct Corner {
    /// Grazing orbits along the segment where the curve runs beside the grazing curve
    /// (empty for a direct restart), then the first point of the resumed curve, its
    /// tangent pointing on.
    pub(crate) path: Vec<CPt>,
    /// The corner (`fold_grazing` or `pd_grazing`): `test_value` is the margin at the
    /// point it was estimated from, `bracket` the scaled distance from there; `None`
    /// where the curve only passed a stretch its differences could not.
    pub(crate) point: Option<Codim2Point>,
}

/// Which sign changes of the circle are a continuation ([`Tracer::smooth_exit`]).
#[derive(Clone, Copy)]
enum Exit {
    /// On the far side of the grazing from a curve that arrived with this margin sign.
    Far(f64),
    /// On the side of the arriving curve (this margin sign), the arriving curve itself
    /// (the crossing nearest straight behind) left out.
    Same(f64),
    /// Any, except within [`BACK_ANGLE`] of straight behind.
    Any,
}

/// One sample on the circle: angle, scaled point, test function, margin.
struct Sample {
    theta: f64,
    z: DVector<f64>,
    g: f64,
    margin: f64,
}

/// The parameter-plane part of a scaled vector, as a unit direction.
fn plane_dir(v: &DVector<f64>, n: usize) -> Option<[f64; 2]> {
    let norm = v[n].hypot(v[n + 1]);
    (norm > 0.0 && norm.is_finite()).then(|| [v[n] / norm, v[n + 1] / norm])
}

/// The scaled vector of the parameter-plane direction `d` (zero state part).
fn plane_vec(d: [f64; 2], n: usize) -> DVector<f64> {
    let mut v = DVector::zeros(n + 2);
    v[n] = d[0];
    v[n + 1] = d[1];
    v
}

impl<P: PlaneProblem> Tracer<'_, P> {
    /// The corner ahead of the last two points `pts` of a stopped fold or period-doubling
    /// curve, and the way beyond it; `None` when the last point is not near a grazing or
    /// no continuation is found.
    pub(crate) fn corner(&mut self, pts: &[CPt]) -> Option<Corner> {
        let kind = self.sys.kind;
        if !matches!(kind, CurveKind::Fold | CurveKind::PeriodDoubling) || pts.len() < 2 {
            return None;
        }
        let (prev, a) = (&pts[pts.len() - 2], &pts[pts.len() - 1]);
        let n = self.n();
        let (k, m_a) = a
            .margins
            .iter()
            .copied()
            .enumerate()
            .min_by(|x, y| x.1.abs().total_cmp(&y.1.abs()))?;
        let m_p = *prev.margins.get(k)?;
        if m_a.abs() > CORNER_MARGIN {
            return None;
        }
        // the circle must be wide against the differences of the tracer (which must not
        // straddle the grazing)
        let stencil = (n..n + 2)
            .map(|j| self.sys.opts.fd_step * (1.0 + a.u[j].abs()) / self.sys.scale[j])
            .fold(0.0, f64::max);
        let r = (CIRCLE_RADIUS * self.sys.opts.ds).max(LAYER_STENCILS * stencil);
        let za = self.z(&a.u);
        // the way the curve arrived: the secant from a point at least r back (a creeping
        // curve's own tangents come from differences that straddle the grazing)
        let back = pts
            .iter()
            .rev()
            .map(|p| self.z(&p.u))
            .find(|z| (z - &za).norm() >= r)
            .unwrap_or_else(|| self.z(&pts[0].u));
        let chord = &za - &back;
        let len = chord.norm();
        if len.is_nan() || len <= 0.0 {
            return None;
        }
        let dir = chord / len;
        let zp = self.z(&prev.u);
        let s_ab = (&za - &zp).dot(&dir);
        // the margin is smooth on this side: its zero by the secant along the tangent
        // (a creeping curve's steps may be too short for it: then the last point)
        let s_c = Some(-m_a * s_ab / (m_a - m_p))
            .filter(|s| s_ab > 0.0 && s.is_finite() && (0.0..=4.0 * r).contains(s))
            .unwrap_or(0.0);
        let zc = &za + &dir * s_c;
        let ahead = plane_dir(&dir, n)?;
        let samples = self.circle(&zc, ahead, r, k);
        let side = m_a.signum();
        // across the grazing at once: a corner at zc
        if let Some(start) = self.smooth_exit(&samples, &zc, ahead, (r, k), Exit::Far(side)) {
            return Some(Corner {
                path: vec![start],
                point: Some(self.located(&zc, &dir, (r, k), (m_a, s_c))),
            });
        }
        // along the grazing curve, then off it where the sign change across it ends
        let Some((zg, along)) = self.across_exit(&samples, &zc, ahead) else {
            // on this side past a point the differences could not pass: no corner
            let start = self.smooth_exit(&samples, &zc, ahead, (r, k), Exit::Same(side))?;
            return Some(Corner {
                path: vec![start],
                point: None,
            });
        };
        let (mut path, zend, tend) = self.along_grazing(zg, along, r, k)?;
        let end_samples = self.circle(&zend, along, r, k);
        let start = match self.smooth_exit(&end_samples, &zend, along, (r, k), Exit::Any) {
            Some(start) => start,
            None => self.layer_exit(&zend, &tend, r, k)?,
        };
        // the corner is the segment's end where a curve meets the grazing curve at an
        // angle; at the other end the curve leaves (or came out of) the layer beside it
        let sin = |t: &DVector<f64>, d: [f64; 2]| {
            plane_dir(t, n).map_or(0.0, |e| (e[0] * d[1] - e[1] * d[0]).abs())
        };
        let tend_dir = plane_dir(&tend, n)?;
        let (sin0, sin1) = (sin(&dir, along), sin(&start.t, tend_dir));
        let point = if sin0 > CORNER_CONTRAST * sin1 {
            Some(self.located(&zc, &dir, (r, k), (m_a, s_c)))
        } else if sin1 > CORNER_CONTRAST * sin0 {
            let m_end = margin_of(
                &self
                    .sys
                    .plane
                    .margins(&zend.component_mul(&self.sys.scale))
                    .ok()?,
                k,
            )
            .ok()?;
            let gap = (self.z(&start.u) - &zend).norm();
            Some(self.located(&zend, &start.t, (r, k), (m_end, gap)))
        } else {
            // both ends in the layer: a stretch beside the grazing curve, no corner
            None
        };
        path.push(start);
        Some(Corner { path, point })
    }

    /// The corner near the estimate `z`, located exactly where it can be: on the grazing
    /// curve of margin `k` (corrected onto it on the hyperplane through `z` normal to
    /// `normal`, the tangent of a curve that meets it at an angle), the zero of the
    /// curve's test function at the grazing orbits (continuous there: the monodromy is),
    /// bracketed within `4 r` along the grazing curve and located by Illinois on its
    /// arclength. Else the estimate, with its margin and distance `(margin, bracket)`.
    fn located(
        &mut self,
        z: &DVector<f64>,
        normal: &DVector<f64>,
        (r, k): (f64, usize),
        (margin, bracket): (f64, f64),
    ) -> Codim2Point {
        let found = self.on_grazing(k, |tr, kind| tr.on_grazing_zero(z, normal, (r, k), kind));
        match found {
            Some((zk, g, width)) => self.corner_point(&zk, k, g, width),
            None => self.corner_point(z, k, margin, bracket),
        }
    }

    /// `f` run with the system switched to the grazing curve of margin `k`, given the
    /// curve's own kind; the system switched back after.
    fn on_grazing<T>(&mut self, k: usize, f: impl FnOnce(&mut Self, CurveKind) -> T) -> T {
        let (kind, margin) = (self.sys.kind, self.sys.margin);
        self.sys.kind = CurveKind::Grazing;
        self.sys.margin = Some(k);
        let out = f(self, kind);
        self.sys.kind = kind;
        self.sys.margin = margin;
        out
    }

    /// See [`Tracer::located`] (with the system switched to the grazing curve): the
    /// point, the test function there and the final bracket's width.
    fn on_grazing_zero(
        &mut self,
        z: &DVector<f64>,
        normal: &DVector<f64>,
        (r, k): (f64, usize),
        kind: CurveKind,
    ) -> Option<(DVector<f64>, f64, f64)> {
        let n = self.n();
        let d = plane_dir(normal, n)?;
        let (u0, ev0, _) = self.sys.correct(z, &plane_vec(d, n)).ok()?;
        let z0 = self.z(&u0);
        // the grazing curve's tangent, either orientation
        let t = self.sys.tangent(&ev0, &plane_vec([-d[1], d[0]], n)).ok()?;
        let at = |tr: &mut Self, s: f64| -> Result<f64, crate::ContError> {
            let (u, _, _) = tr.sys.correct(&(&z0 + &t * s), &t)?;
            let g = tr
                .sample_of(kind, tr.z(&u), 0.0, k)
                .map(|p| p.g)
                .ok_or(crate::ContError::Singular { param: u[n] })?;
            Ok(g)
        };
        // the nearest sign change within 4 r each way, in steps of r / 8 (where a walk
        // along the layer stopped, the corner can be a step or two of r further on)
        let h = r / 8.0;
        let g0 = at(self, 0.0).ok()?;
        let mut prev = [(0.0, g0), (0.0, g0)];
        let mut bracket = None;
        'search: for i in 1..=32 {
            for (side, sign) in [1.0, -1.0].into_iter().enumerate() {
                let s1 = sign * h * i as f64;
                let g1 = at(self, s1).ok()?;
                let (s0, g_0) = prev[side];
                if (g_0 > 0.0) != (g1 > 0.0) {
                    bracket = Some(((s0, g_0), (s1, g1)));
                    break 'search;
                }
                prev[side] = (s1, g1);
            }
        }
        let (lo, hi) = bracket?;
        let mut last = None;
        let settings = geardyn_flow::root::Settings {
            method: geardyn_flow::root::Method::Illinois,
            max_iter: 80,
        };
        let br = geardyn_flow::root::find(
            |s| {
                let g = at(self, s)?;
                last = Some((s, g));
                Ok::<f64, crate::ContError>(g)
            },
            lo,
            hi,
            &settings,
            |br| br.width() <= 1e-12,
        )
        .ok()?;
        let (s, g) = last?;
        let (u, _, _) = self.sys.correct(&(&z0 + &t * s), &t).ok()?;
        let mut zk = self.z(&u);
        let orbit = self.sample_of(kind, zk.clone(), 0.0, k)?;
        zk.rows_mut(0, n).copy_from(&orbit.z.rows(0, n));
        Some((zk, g, br.width()))
    }

    fn corner_point(&self, z: &DVector<f64>, k: usize, margin: f64, bracket: f64) -> Codim2Point {
        let n = self.n();
        let u = z.component_mul(&self.sys.scale);
        Codim2Point {
            kind: if self.sys.kind == CurveKind::Fold {
                Codim2Kind::FoldGrazing
            } else {
                Codim2Kind::PdGrazing
            },
            x: u[n],
            y: u[n + 1],
            curve: 0,
            state: u.rows(0, n).iter().copied().collect(),
            index: Some(k),
            test_value: margin,
            bracket,
        }
    }

    /// The samples on the circle of radius `r` around `zc`, angles from `ahead`.
    fn circle(&mut self, zc: &DVector<f64>, ahead: [f64; 2], r: f64, k: usize) -> Vec<Sample> {
        let n = self.n();
        let across = [-ahead[1], ahead[0]];
        (0..CIRCLE_SAMPLES)
            .filter_map(|j| {
                let theta = TAU * j as f64 / CIRCLE_SAMPLES as f64;
                let (c, s) = (theta.cos(), theta.sin());
                let mut z = zc.clone();
                z[n] += r * (c * ahead[0] + s * across[0]);
                z[n + 1] += r * (c * ahead[1] + s * across[1]);
                self.sample(z, theta, k)
            })
            .collect()
    }

    /// Neighbouring samples `(p, q)` of the circle, neither within `cone` of straight
    /// behind.
    fn pairs(samples: &[Sample], cone: f64) -> impl Iterator<Item = (&Sample, &Sample)> {
        let step = TAU / CIRCLE_SAMPLES as f64;
        (0..samples.len()).filter_map(move |i| {
            let (p, q) = (&samples[i], &samples[(i + 1) % samples.len()]);
            let adjacent = (q.theta - p.theta).rem_euclid(TAU) < 1.5 * step;
            let behind = |t: f64| (t - PI).abs() < cone;
            (adjacent && !behind(p.theta) && !behind(q.theta)).then_some((p, q))
        })
    }

    /// The smooth continuation from the circle around `zc`: a sign change of `g` between
    /// neighbouring samples on one side of the grazing, corrected onto the curve; the one
    /// nearest straight ahead, its tangent pointing away from `zc` (accepted: the
    /// borders and the discretisation move there); `exit` says which count.
    fn smooth_exit(
        &mut self,
        samples: &[Sample],
        zc: &DVector<f64>,
        ahead: [f64; 2],
        (r, k): (f64, usize),
        exit: Exit,
    ) -> Option<CPt> {
        let n = self.n();
        let cone = if matches!(exit, Exit::Any) {
            BACK_ANGLE
        } else {
            0.0
        };
        // (the guess between the two samples, its angle, the side of the grazing)
        let mut found: Vec<(DVector<f64>, f64, f64)> = Self::pairs(samples, cone)
            .filter(|(p, q)| (p.g > 0.0) != (q.g > 0.0) && p.margin * q.margin > 0.0)
            .map(|(p, q)| {
                let w = p.g / (p.g - q.g);
                (
                    &p.z + (&q.z - &p.z) * w,
                    p.theta + w * (q.theta - p.theta),
                    p.margin,
                )
            })
            .collect();
        if let Exit::Far(side) = exit {
            found.retain(|c| c.2 * side < 0.0);
        }
        if let Exit::Same(side) = exit {
            found.retain(|c| c.2 * side > 0.0);
            let arriving = found
                .iter()
                .enumerate()
                .filter(|(_, c)| c.2 * side > 0.0)
                .min_by(|a, b| (a.1 .1 - PI).abs().total_cmp(&(b.1 .1 - PI).abs()))
                .map(|(i, _)| i);
            if let Some(i) = arriving {
                found.remove(i);
            }
        }
        let mut best: Option<(f64, CPt, Eval)> = None;
        for (zg, _, side) in found {
            let Some(normal) = self.radial(&zg, zc) else {
                continue;
            };
            let Ok((u, ev, _)) = self.sys.correct(&zg, &normal) else {
                continue;
            };
            let zb = self.z(&u);
            let mb = self
                .sys
                .plane
                .margins(&u)
                .ok()
                .and_then(|m| m.get(k).copied());
            // still on the samples' side of the grazing, and near the circle
            if !((&zb - zc).norm() <= 2.0 * r && mb.is_some_and(|m| m * side > 0.0)) {
                continue;
            }
            let Ok(t) = self.sys.null_vector(&ev) else {
                continue;
            };
            let away = (t[n] * (zb[n] - zc[n]) + t[n + 1] * (zb[n + 1] - zc[n + 1])).signum();
            let Ok(start) = self.point(u, &ev, t * away) else {
                continue;
            };
            let turn = (zb[n] - zc[n]) * ahead[0] + (zb[n + 1] - zc[n + 1]) * ahead[1];
            if best.as_ref().is_none_or(|(b, _, _)| turn > *b) {
                best = Some((turn, start, ev));
            }
        }
        let (_, start, ev) = best?;
        self.sys.accept(&ev, &start.u).ok()?;
        Some(start)
    }

    /// The curve leaving the layer beside the grazing curve at `zend` (nearly parallel
    /// to it, where the circle cannot tell it from the grazing): corrected from the points
    /// `+-offset` across the grazing curve (`r`, the distance at which the walk lost it), on
    /// the hyperplane normal to the grazing tangent `tend`; the nearest that converges,
    /// its tangent along `tend`.
    fn layer_exit(
        &mut self,
        zend: &DVector<f64>,
        tend: &DVector<f64>,
        offset: f64,
        k: usize,
    ) -> Option<CPt> {
        let n = self.n();
        let d = plane_dir(tend, n)?;
        let t = plane_vec(d, n);
        let mut best: Option<(f64, CPt, Eval)> = None;
        for sign in [1.0, -1.0] {
            let mut zp = zend.clone();
            zp[n] -= sign * offset * d[1];
            zp[n + 1] += sign * offset * d[0];
            let Ok((u, ev, _)) = self.sys.correct(&zp, &t) else {
                continue;
            };
            let dist = (self.z(&u) - zend).norm();
            let off_grazing = self
                .sys
                .plane
                .margins(&u)
                .ok()
                .and_then(|m| m.get(k).copied())
                .is_some_and(|m| m != 0.0);
            if !(dist <= 3.0 * offset && off_grazing) {
                continue;
            }
            let Ok(tan) = self.sys.tangent(&ev, &t) else {
                continue;
            };
            let Ok(start) = self.point(u, &ev, tan) else {
                continue;
            };
            if best.as_ref().is_none_or(|(b, _, _)| dist < *b) {
                best = Some((dist, start, ev));
            }
        }
        let (_, start, ev) = best?;
        self.sys.accept(&ev, &start.u).ok()?;
        Some(start)
    }

    /// The way along the grazing from the circle around `zc`: neighbouring samples with
    /// opposite margins and opposite `g`, nearest straight ahead; the point between them
    /// and the unit direction from `zc` to it. A crossing within [`TRAIL_ANGLE`] of
    /// straight behind is the trail of a curve that arrived inside the layer beside the
    /// grazing curve, and does not count.
    fn across_exit(
        &self,
        samples: &[Sample],
        zc: &DVector<f64>,
        ahead: [f64; 2],
    ) -> Option<(DVector<f64>, [f64; 2])> {
        let n = self.n();
        Self::pairs(samples, 0.0)
            .filter(|(p, q)| (p.g > 0.0) != (q.g > 0.0) && p.margin * q.margin < 0.0)
            .map(|(p, q)| {
                let w = p.margin / (p.margin - q.margin);
                &p.z + (&q.z - &p.z) * w
            })
            .filter_map(|z| {
                let d = plane_dir(&(&z - zc), n)?;
                Some((d[0] * ahead[0] + d[1] * ahead[1], z, d))
            })
            .filter(|c| c.0 > -TRAIL_ANGLE.cos())
            .max_by(|a, b| a.0.total_cmp(&b.0))
            .map(|(_, z, d)| (z, d))
    }

    /// The unit radial direction from `zc` to `z` in the parameter plane, as a scaled
    /// vector (zero state part).
    fn radial(&self, z: &DVector<f64>, zc: &DVector<f64>) -> Option<DVector<f64>> {
        let n = self.n();
        Some(plane_vec(plane_dir(&(z - zc), n)?, n))
    }

    /// Follow the grazing curve of margin `k` from near `z0` in the direction `dir`
    /// (steps `r`) while the curve's test function changes sign across it (samples at
    /// `+-r` across); the grazing orbits passed, the last point where it still does
    /// (located to `r / 1000` by bisection along the grazing curve) and the grazing
    /// curve's tangent there.
    fn along_grazing(
        &mut self,
        z0: DVector<f64>,
        dir: [f64; 2],
        r: f64,
        k: usize,
    ) -> Option<(Vec<CPt>, DVector<f64>, DVector<f64>)> {
        // the curve is followed along the grazing curve until it is `r` from it, far
        // enough for the tracer's differences
        let (zs, zend, tend) = self.on_grazing(k, |tr, kind| tr.walk(z0, dir, r, k, kind))?;
        // the points passed as curve points of this curve (margins from the problem)
        let mut path = Vec::with_capacity(zs.len());
        for (z, t) in zs {
            let u = z.component_mul(&self.sys.scale);
            let margins = self.sys.plane.margins(&u).ok()?;
            path.push(CPt {
                u,
                t,
                quadratic: f64::NAN,
                margins,
            });
        }
        Some((path, zend, tend))
    }

    /// See [`Tracer::along_grazing`]: the scaled points and tangents passed, and the end.
    /// Within the first [`LEAD_STEPS`] steps the sign change may be missing (the samples
    /// beside the grazing curve still feel the corner's own curve).
    #[allow(clippy::type_complexity)]
    fn walk(
        &mut self,
        z0: DVector<f64>,
        dir: [f64; 2],
        r: f64,
        k: usize,
        kind: CurveKind,
    ) -> Option<(
        Vec<(DVector<f64>, DVector<f64>)>,
        DVector<f64>,
        DVector<f64>,
    )> {
        let n = self.n();
        let t = plane_vec(dir, n);
        let (u, ev, _) = self.sys.correct(&z0, &t).ok()?;
        let mut t = self.sys.tangent(&ev, &t).ok()?;
        let mut z = self.z(&u);
        let mut passed: Vec<(DVector<f64>, DVector<f64>)> = Vec::new();
        let mut flipped = false;
        for step in 0..MAX_GRAZING_STEPS {
            if self.flips(&z, &t, r, k, kind)? {
                flipped = true;
            } else if flipped {
                // the sign change across ends between the last point and z: bisect
                let (z0, t0) = passed.last().expect("a flipping point").clone();
                let (mut lo, mut hi) = (0.0, r);
                let (mut zlo, mut tlo) = (z0.clone(), t0.clone());
                while hi - lo > 1e-3 * r {
                    let mid = 0.5 * (lo + hi);
                    let (um, evm, _) = self.sys.correct(&(&z0 + &t0 * mid), &t0).ok()?;
                    let tm = self.sys.tangent(&evm, &t0).ok()?;
                    let zm = self.z(&um);
                    if self.flips(&zm, &tm, r, k, kind)? {
                        (lo, zlo, tlo) = (mid, zm, tm);
                    } else {
                        hi = mid;
                    }
                }
                return Some((passed, zlo, tlo));
            } else if step >= LEAD_STEPS {
                return None;
            }
            passed.push((z.clone(), t.clone()));
            let zp = &z + &t * r;
            let (u, ev, _) = self.sys.correct(&zp, &t).ok()?;
            if !self.inside(&u) {
                return None;
            }
            t = self.sys.tangent(&ev, &t).ok()?;
            z = self.z(&u);
        }
        None
    }

    /// Whether the test function of `kind` changes sign across the grazing curve at `z`
    /// (tangent `t`): samples at `+-r` along the normal in the parameter plane.
    fn flips(
        &mut self,
        z: &DVector<f64>,
        t: &DVector<f64>,
        r: f64,
        k: usize,
        kind: CurveKind,
    ) -> Option<bool> {
        let n = self.n();
        let d = plane_dir(t, n)?;
        let normal = [-d[1], d[0]];
        let mut g = [0.0; 2];
        for (i, sign) in [1.0, -1.0].into_iter().enumerate() {
            let mut zs = z.clone();
            zs[n] += sign * r * normal[0];
            zs[n + 1] += sign * r * normal[1];
            g[i] = self.sample_of(kind, zs, 0.0, k)?.g;
        }
        Some((g[0] > 0.0) != (g[1] > 0.0))
    }

    fn sample(&mut self, z: DVector<f64>, theta: f64, k: usize) -> Option<Sample> {
        self.sample_of(self.sys.kind, z, theta, k)
    }

    /// The orbit at the parameters of the scaled point `z` (Newton on the period map from
    /// `z`'s state), the test function of `kind` with the current borders, margin `k`.
    fn sample_of(
        &mut self,
        kind: CurveKind,
        mut z: DVector<f64>,
        theta: f64,
        k: usize,
    ) -> Option<Sample> {
        let n = self.n();
        let u = z.component_mul(&self.sys.scale);
        let ab = [u[n], u[n + 1]];
        let mut x = u.rows(0, n).into_owned();
        let newton = &self.sys.opts.newton;
        for _ in 0..=newton.max_iter {
            let mut res = self
                .sys
                .plane
                .propagate_states(ab, std::slice::from_ref(&x), true)
                .ok()?;
            self.sys.propagations += 1;
            let (phi, mono) = std::mem::take(&mut res[0]);
            let mono = mono?;
            let res = &phi - &x;
            if amax(&res) <= newton.tol * (1.0 + amax(&x)) {
                let (bb, cc) = self.sys.borders.as_ref()?;
                let (_, g, _) = bordered(&shifted(kind, &mono), bb, cc)?;
                z.rows_mut(0, n).copy_from(&x);
                let mut uz = u.clone();
                uz.rows_mut(0, n).copy_from(&x);
                let margin = margin_of(&self.sys.plane.margins(&uz).ok()?, k).ok()?;
                return Some(Sample {
                    theta,
                    z,
                    g,
                    margin,
                });
            }
            let dx = solve(&(mono - DMatrix::identity(n, n)), &res)?;
            x -= dx;
        }
        None
    }
}
