//! Pseudo-arclength continuation of one curve in the scaled unknowns: steps with
//! rejection and adaptation, the boundary point where the curve leaves the rectangle,
//! exact level crossings, and the join of the two directions from a seed.

use super::system::{Eval, PlaneProblem, System};
use super::{Codim2Point, Curve, CurveEnd, CurveKind, LevelCrossing, Traced};
use crate::floquet::multipliers;
use crate::{ContError, Progress};
use nalgebra::{DMatrix, DVector};

/// An accepted curve point.
#[derive(Debug, Clone)]
pub(crate) struct CPt {
    pub(crate) u: DVector<f64>,
    /// Scaled unit tangent.
    pub(crate) t: DVector<f64>,
    pub(crate) quadratic: f64,
    pub(crate) margins: Vec<f64>,
}

/// Corners passed at most per direction ([`Tracer::corner`]).
const MAX_CORNERS: usize = 8;

struct Half {
    pts: Vec<CPt>,
    end: CurveEnd,
    codim2: Vec<Codim2Point>,
    crossings: Vec<LevelCrossing>,
    rejected: usize,
}

/// Follows one curve: its system, the rectangle and the levels `y = const`.
pub(crate) struct Tracer<'a, P> {
    pub(crate) sys: System<'a, P>,
    pub(crate) rect: [(f64, f64); 2],
    pub(crate) levels: Vec<f64>,
}

impl<'a, P: PlaneProblem> Tracer<'a, P> {
    pub(crate) fn n(&self) -> usize {
        self.sys.n()
    }

    pub(crate) fn point(
        &mut self,
        u: DVector<f64>,
        ev: &Eval,
        t: DVector<f64>,
    ) -> Result<CPt, ContError> {
        let n = self.n();
        let margins = if matches!(self.sys.kind, CurveKind::Fold | CurveKind::PeriodDoubling) {
            self.sys.plane.margins(&u)?
        } else {
            Vec::new()
        };
        Ok(CPt {
            quadratic: ev.quadratic(n),
            u,
            t,
            margins,
        })
    }

    pub(crate) fn xy(&self, u: &DVector<f64>) -> [f64; 2] {
        let n = self.n();
        [u[n], u[n + 1]]
    }

    pub(crate) fn z(&self, u: &DVector<f64>) -> DVector<f64> {
        u.component_div(&self.sys.scale)
    }

    pub(crate) fn inside(&self, u: &DVector<f64>) -> bool {
        let [x, y] = self.xy(u);
        let [(x0, x1), (y0, y1)] = self.rect;
        x >= x0 && x <= x1 && y >= y0 && y <= y1
    }

    /// Follow the curve from `start` along `start.t` until it leaves the rectangle,
    /// closes, runs out of points or fails.
    fn half(&mut self, start: CPt, borders: Option<(DVector<f64>, DVector<f64>)>) -> Half {
        self.sys.borders = borders;
        let opts = self.sys.opts;
        let z0 = self.z(&start.u);
        let mut out = Half {
            pts: vec![start],
            end: CurveEnd::MaxPoints,
            codim2: Vec::new(),
            crossings: Vec::new(),
            rejected: 0,
        };
        let mut ds = opts.ds;
        let (mut creeping, mut corners) = (0, 0);
        while out.pts.len() < opts.max_points {
            let a = out.pts.last().expect("a point").clone();
            let za = self.z(&a.u);
            let zp = &za + &a.t * ds;
            let trial = self.sys.correct(&zp, &a.t).and_then(|(u, ev, it)| {
                let t = self.sys.tangent(&ev, &a.t)?;
                Ok((u, ev, it, t))
            });
            let ok = match &trial {
                Ok((u, _, _, t)) => {
                    let dev = (self.z(u) - &zp).norm();
                    t.dot(&a.t) >= opts.min_cos && dev <= 0.5 * ds
                }
                Err(_) => false,
            };
            if !ok {
                out.rejected += 1;
                ds *= 0.5;
                if ds < opts.ds_min {
                    if let Some(c) = self.pass_corner(&mut out, &mut corners) {
                        (ds, creeping) = (opts.ds, 0);
                        if let Err(e) = c {
                            out.end = e;
                            return out;
                        }
                        continue;
                    }
                    let reason = match trial {
                        Err(e) => e.to_string(),
                        Ok(_) => "the step fell below ds_min: the tangent turns too fast or \
                                  the corrector leaves the predictor"
                            .into(),
                    };
                    out.end = CurveEnd::Failed {
                        reason,
                        at: self.xy(&a.u),
                    };
                    return out;
                }
                continue;
            }
            let (u, ev, iters, t) = trial.expect("checked");
            let step = (|| -> Result<(CPt, bool), ContError> {
                if self.sys.kind == CurveKind::NeimarkSacker {
                    // the bialternate g also vanishes at a neutral saddle (real mu_i mu_j = 1)
                    let k = ev.jac.nrows() - 1;
                    let m = ev.jac.view((0, 0), (k, k)) + DMatrix::identity(k, k);
                    let mu = multipliers(&m, u[k])?;
                    if !mu.has_unit_complex_pair(1e-6) {
                        return Err(ContError::InvalidOption {
                            name: "neimark_sacker",
                            why: format!(
                                "no complex pair on the unit circle (multipliers {mu:?}): \
                                 a neutral saddle, not a Neimark-Sacker point"
                            ),
                        });
                    }
                }
                let mut b = self.point(u, &ev, t)?;
                let outside = !self.inside(&b.u);
                if outside && self.on_boundary_towards(&a, &b) {
                    return Ok((a.clone(), true));
                }
                if outside {
                    b = self.boundary_point(&a, &b)?;
                }
                self.levels_between(&a, &b, &mut out.crossings)?;
                self.codim2_between(&a, &b, &mut out.codim2)?;
                Ok((b, outside))
            })();
            let (b, outside) = match step {
                Ok((b, true)) if b.u == a.u => {
                    // `a` lies on the boundary and the curve leaves through it
                    out.end = CurveEnd::Boundary;
                    return out;
                }
                Ok(s) => s,
                Err(e) => {
                    out.end = CurveEnd::Failed {
                        reason: e.to_string(),
                        at: self.xy(&a.u),
                    };
                    return out;
                }
            };
            if let Err(e) = self.sys.accept(&ev, &b.u) {
                out.end = CurveEnd::Failed {
                    reason: e.to_string(),
                    at: self.xy(&b.u),
                };
                out.pts.push(b);
                return out;
            }
            let zb = self.z(&b.u);
            let cos = b.t.dot(&a.t);
            out.pts.push(b);
            opts.observer.notify(Progress::CurvePoint {
                points: out.pts.len(),
            });
            if outside {
                out.end = CurveEnd::Boundary;
                return out;
            }
            if out.pts.len() > 3 && (&zb - &z0).norm() < ds.max(opts.ds) {
                let first = out.pts[0].clone();
                out.pts.push(first);
                out.end = CurveEnd::Closed;
                return out;
            }
            creeping = if ds < opts.creep_ds { creeping + 1 } else { 0 };
            if creeping >= opts.creep_steps {
                if let Some(c) = self.pass_corner(&mut out, &mut corners) {
                    (ds, creeping) = (opts.ds, 0);
                    if let Err(e) = c {
                        out.end = e;
                        return out;
                    }
                    continue;
                }
                let last = out.pts.last().expect("pushed");
                let closest = last
                    .margins
                    .iter()
                    .map(|m| m.abs())
                    .fold(f64::INFINITY, f64::min);
                out.end = CurveEnd::Failed {
                    reason: format!(
                        "the curve creeps: {} steps below {:e} (a non-smooth point, e.g. the \
                         orbit grazing a boundary: smallest |margin| here {closest:e})",
                        opts.creep_steps, opts.creep_ds
                    ),
                    at: self.xy(&last.u),
                };
                return out;
            }
            let angle = cos.clamp(-1.0, 1.0).acos().max(1e-6);
            let mut factor = (opts.target_angle / angle).sqrt().clamp(0.5, 1.6);
            if iters >= 5 {
                factor = factor.min(0.6);
            }
            ds = (ds * factor).clamp(opts.ds_min, opts.ds_max);
        }
        out
    }

    /// Past a corner ahead of a stopped curve ([`Tracer::corner`], at most
    /// [`MAX_CORNERS`] per direction): the corner recorded, the point beyond it appended
    /// (with the level crossings between); `None` when there is no corner to pass,
    /// `Some(Err(end))` when a level crossing in the gap could not be located.
    fn pass_corner(&mut self, out: &mut Half, corners: &mut usize) -> Option<Result<(), CurveEnd>> {
        if *corners >= MAX_CORNERS {
            return None;
        }
        let c = self.corner(&out.pts)?;
        *corners += 1;
        out.codim2.extend(c.point);
        for p in c.path {
            let a = out.pts.last().expect("a point").clone();
            if let Err(e) = self.levels_between(&a, &p, &mut out.crossings) {
                return Some(Err(CurveEnd::Failed {
                    reason: e.to_string(),
                    at: self.xy(&a.u),
                }));
            }
            out.pts.push(p);
        }
        Some(Ok(()))
    }

    /// `a` lies on a side of the rectangle that `b` is beyond.
    fn on_boundary_towards(&self, a: &CPt, b: &CPt) -> bool {
        let (pa, pb) = (self.xy(&a.u), self.xy(&b.u));
        (0..2).any(|k| {
            let (lo, hi) = self.rect[k];
            (pa[k] == lo && pb[k] < lo) || (pa[k] == hi && pb[k] > hi)
        })
    }

    /// The point where the segment `a -> b` leaves the rectangle, corrected there.
    fn boundary_point(&mut self, a: &CPt, b: &CPt) -> Result<CPt, ContError> {
        let n = self.n();
        let (pa, pb) = (self.xy(&a.u), self.xy(&b.u));
        let mut best: Option<(f64, usize, f64)> = None;
        for k in 0..2 {
            let (lo, hi) = self.rect[k];
            for bound in [lo, hi] {
                let cross = (pa[k] - bound) * (pb[k] - bound) < 0.0 || pb[k] == bound;
                let beyond = if bound == lo { pb[k] < lo } else { pb[k] > hi };
                if cross && beyond {
                    let theta = (bound - pa[k]) / (pb[k] - pa[k]);
                    if best.is_none_or(|(t, _, _)| theta < t) {
                        best = Some((theta, k, bound));
                    }
                }
            }
        }
        let (theta, k, bound) = best.ok_or(ContError::InvalidOption {
            name: "rectangle",
            why: "the curve left the rectangle without crossing its boundary".into(),
        })?;
        let (za, zb) = (self.z(&a.u), self.z(&b.u));
        let guess = &za + (&zb - &za) * theta;
        let (u, ev, _) = self.sys.correct_at(&guess, n + k, bound)?;
        let t = self.sys.tangent(&ev, &a.t)?;
        self.point(u, &ev, t)
    }

    fn levels_between(
        &mut self,
        a: &CPt,
        b: &CPt,
        out: &mut Vec<LevelCrossing>,
    ) -> Result<(), ContError> {
        let n = self.n();
        let (ya, yb) = (a.u[n + 1], b.u[n + 1]);
        for y in self.levels.clone() {
            let hit_b = y == yb;
            let strictly = (ya - y) * (yb - y) < 0.0;
            if !(hit_b || strictly) {
                continue;
            }
            let u = if hit_b {
                b.u.clone()
            } else {
                let (za, zb) = (self.z(&a.u), self.z(&b.u));
                let theta = (y - ya) / (yb - ya);
                let guess = &za + (&zb - &za) * theta;
                self.sys.correct_at(&guess, n + 1, y)?.0
            };
            out.push(LevelCrossing {
                y,
                x: u[n],
                state: u.rows(0, n).iter().copied().collect(),
            });
        }
        Ok(())
    }
}

/// Start at the seed `u0`, trace both directions and join them.
pub(crate) fn trace_from<R, P: PlaneProblem>(
    tr: &mut Tracer<'_, P>,
    u0: &DVector<f64>,
) -> Result<Traced<R>, ContError> {
    let n = tr.n();
    let kind = tr.sys.kind;
    tr.sys.plane.adapt([u0[n], u0[n + 1]])?;
    let z0 = tr.z(u0);
    let (u, ev, _) = tr.sys.correct_at(&z0, n + 1, u0[n + 1])?;
    let t = tr.sys.null_vector(&ev)?;
    tr.sys.accept(&ev, &u)?;
    let borders = tr.sys.borders.clone();
    let start = tr.point(u.clone(), &ev, t.clone())?;
    let seed_crossing = LevelCrossing {
        y: u[n + 1],
        x: u[n],
        state: u.rows(0, n).iter().copied().collect(),
    };
    let fwd = tr.half(start.clone(), borders.clone());
    let mut rejected = fwd.rejected;
    let mut crossings = vec![seed_crossing];
    crossings.extend(fwd.crossings.iter().cloned());
    let mut codim2 = fwd.codim2;
    let (pts, ends) = if fwd.end == CurveEnd::Closed {
        (fwd.pts, [CurveEnd::Closed, CurveEnd::Closed])
    } else {
        let back_start = CPt {
            t: -&start.t,
            ..start.clone()
        };
        tr.sys.plane.adapt([u[n], u[n + 1]])?;
        let back = tr.half(back_start, borders);
        rejected += back.rejected;
        crossings.extend(back.crossings);
        codim2.extend(back.codim2);
        let mut pts: Vec<CPt> = back.pts.into_iter().rev().collect();
        pts.pop();
        pts.extend(fwd.pts);
        (pts, [back.end, fwd.end])
    };
    let curve = Curve {
        kind,
        period: tr.sys.plane.period(),
        points: pts.iter().map(|p| [p.u[n], p.u[n + 1]]).collect(),
        sides: [String::new(), String::new()],
        side_regimes: Vec::new(),
        states: pts
            .iter()
            .map(|p| p.u.rows(0, n).iter().copied().collect())
            .collect(),
        margin: tr.sys.margin,
        seed: [u0[n], u0[n + 1]],
        crossings,
        ends,
    };
    Ok(Traced {
        curve,
        codim2,
        rejected,
    })
}
