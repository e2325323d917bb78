//! The parameter plane of a map: the monodromy at any point, its cell count, and the
//! test function along one grid edge with its zero.

use super::*;

/// Evaluates the monodromy at any point of the plane.
pub(super) struct Plane<'a> {
    pub(super) family: &'a dyn LtvFamily,
    pub(super) names: [&'a str; 2],
    pub(super) opts: &'a MapOptions,
    /// `Some` when neither parameter changes `A0`, `A1`.
    pub(super) fixed: Option<Homogeneous>,
    /// The family integrates itself ([`LtvFamily::integrates_itself`]).
    pub(super) own: bool,
    /// The system is undamped (multipliers in pairs `l, 1/l`).
    pub(super) undamped: bool,
}

impl<'a> Plane<'a> {
    /// The excitation at `(x, y)`, checked: `W` finite and positive, finite harmonics.
    pub(super) fn excitation_at(&self, x: f64, y: f64) -> Result<Excitation, StabilityError> {
        let ex = self.family.excitation(x, y)?;
        if !(ex.omega.is_finite() && ex.omega > 0.0) {
            return Err(StabilityError::BadValue {
                name: "omega".into(),
                value: ex.omega,
                rule: "the mesh frequency must be finite and > 0".into(),
            });
        }
        if let Some(e) = ex.e.iter().find(|e| !e.is_finite()) {
            return Err(StabilityError::BadValue {
                name: "eps".into(),
                value: *e,
                rule: "must be finite".into(),
            });
        }
        if ex.phases.len() != ex.e.len() {
            return Err(StabilityError::BadValue {
                name: "phases".into(),
                value: ex.phases.len() as f64,
                rule: format!("one phase per harmonic ({})", ex.e.len()),
            });
        }
        Ok(ex)
    }

    pub(super) fn system(&self, x: f64, y: f64) -> Result<Homogeneous, StabilityError> {
        match &self.fixed {
            Some(h) => Ok(h.clone()),
            None => Homogeneous::new(&self.family.matrices(x, y)?),
        }
    }

    pub(super) fn cells(
        &self,
        sys: &Homogeneous,
        ex: &Excitation,
        tol: f64,
        at: (f64, f64),
    ) -> Result<usize, StabilityError> {
        choose_cells(sys, ex, tol, self.opts.min_cells, self.opts.max_cells).map_err(
            |(cells, change)| StabilityError::ToleranceNotReached {
                tol,
                cells,
                change,
                x_name: self.names[0].into(),
                x: at.0,
                y_name: self.names[1].into(),
                y: at.1,
            },
        )
    }

    pub(super) fn non_finite(&self, x: f64, y: f64) -> StabilityError {
        StabilityError::NonFinite {
            x_name: self.names[0].into(),
            x,
            y_name: self.names[1].into(),
            y,
        }
    }

    /// The monodromy of a family that integrates itself, checked finite.
    pub(super) fn own_monodromy(
        &self,
        x: f64,
        y: f64,
        tol: f64,
    ) -> Result<(DMatrix<f64>, usize), StabilityError> {
        let (m, cells) = self.family.own_monodromy(x, y, tol)?;
        if m.iter().any(|v| !v.is_finite()) {
            return Err(self.non_finite(x, y));
        }
        Ok((m, cells))
    }

    /// The natural frequencies at `(x, y)` (the tongue labels).
    pub(super) fn natural_frequencies(&self, x: f64, y: f64) -> Result<Vec<f64>, StabilityError> {
        match &self.fixed {
            Some(h) => Ok(h.natural_frequencies.clone()),
            None if self.own => Ok(self.family.matrices(x, y)?.natural_frequencies),
            None => Ok(self.system(x, y)?.natural_frequencies),
        }
    }

    /// One grid line `x = x_i`, all `y_j`: values and (cells, monodromy count).
    pub(super) fn line(
        &self,
        x: f64,
        ys: &[f64],
    ) -> Result<(Vec<PointValues>, usize, u64), StabilityError> {
        if self.own {
            let mut out = Vec::with_capacity(ys.len());
            let mut cells = 0;
            for &y in ys {
                let (m, n) = self.own_monodromy(x, y, self.opts.tol)?;
                cells = cells.max(n);
                out.push(point_values(&m, self.undamped).ok_or_else(|| self.non_finite(x, y))?);
            }
            return Ok((out, cells, ys.len() as u64));
        }
        let exs: Vec<Excitation> = ys
            .iter()
            .map(|&y| self.excitation_at(x, y))
            .collect::<Result<_, _>>()?;
        let systems: Vec<Homogeneous> = match &self.fixed {
            Some(_) => Vec::new(),
            None => ys
                .iter()
                .map(|&y| self.system(x, y))
                .collect::<Result<_, _>>()?,
        };
        let sys_at = |j: usize| self.fixed.as_ref().unwrap_or_else(|| &systems[j]);
        // the point with the largest T |A| sets the cells of the line
        let cost = |j: usize| {
            let (lo, hi) = exs[j].kappa_bounds();
            exs[j].period() * sys_at(j).norm_bound(lo, hi)
        };
        let worst = (0..ys.len())
            .max_by(|&a, &b| cost(a).total_cmp(&cost(b)))
            .unwrap_or(0);
        let n = self.cells(sys_at(worst), &exs[worst], self.opts.tol, (x, ys[worst]))?;
        let mut count = 3;
        let mut out = Vec::with_capacity(ys.len());
        // one shared cell table: the 2 x 2 kernel runs LANES points at once
        let shared = exs
            .iter()
            .all(|e| e.omega == exs[0].omega && e.phases == exs[0].phases);
        if let (Some(Kernel::Pair(k)), true) = (self.fixed.as_ref().map(|h| &h.kernel), shared) {
            let table = NodeTable::new(exs[0].omega, n, &exs[0].phases);
            let undamped = k.traceless();
            for start in (0..ys.len()).step_by(LANES) {
                let idx: [usize; LANES] = std::array::from_fn(|l| (start + l).min(ys.len() - 1));
                let ms = k.monodromy_lanes(&table, idx.map(|j| exs[j].e.as_slice()));
                for (l, m) in ms.iter().enumerate().take(ys.len() - start) {
                    let m = DMatrix::from_fn(2, 2, |i, j| m[(i, j)]);
                    count += 1;
                    let v = point_values(&m, undamped)
                        .ok_or_else(|| self.non_finite(x, ys[start + l]))?;
                    out.push(v);
                }
            }
            return Ok((out, n, count));
        }
        let mut table: Option<NodeTable> = None;
        for (j, ex) in exs.iter().enumerate() {
            if !table
                .as_ref()
                .is_some_and(|t| t.matches(ex.omega, n, &ex.phases))
            {
                table = Some(NodeTable::new(ex.omega, n, &ex.phases));
            }
            let t = table.as_ref().expect("just set");
            let sys = sys_at(j);
            let m = sys.monodromy_with(t, &ex.e);
            count += 1;
            let v = point_values(&m, sys.undamped()).ok_or_else(|| self.non_finite(x, ys[j]))?;
            out.push(v);
        }
        Ok((out, n, count))
    }

    /// The test function along a segment, with cells fixed at the segment's midpoint.
    pub(super) fn segment_fn(
        &self,
        p0: (f64, f64),
        p1: (f64, f64),
        test: BoundaryTest,
    ) -> Result<SegmentFn<'_>, StabilityError> {
        let mid = (0.5 * (p0.0 + p1.0), 0.5 * (p0.1 + p1.1));
        if self.own {
            return Ok(SegmentFn {
                plane: self,
                p0,
                p1,
                test,
                n: 0,
                sys: None,
                evals: 0,
                table: None,
            });
        }
        self.excitation_at(mid.0, mid.1)?;
        let sys = self.system(mid.0, mid.1)?;
        // cells for the worse end of the segment
        let ends = [
            self.excitation_at(p0.0, p0.1)?,
            self.excitation_at(p1.0, p1.1)?,
        ];
        let ex = ends
            .into_iter()
            .max_by(|a, b| {
                let ca = a.period() * sys.norm_bound(a.kappa_bounds().0, a.kappa_bounds().1);
                let cb = b.period() * sys.norm_bound(b.kappa_bounds().0, b.kappa_bounds().1);
                ca.total_cmp(&cb)
            })
            .expect("two ends");
        let n = self.cells(&sys, &ex, self.opts.boundary_tol, mid)?;
        Ok(SegmentFn {
            plane: self,
            p0,
            p1,
            test,
            n,
            sys: if self.fixed.is_some() {
                Some(sys)
            } else {
                None
            },
            evals: 3,
            table: None,
        })
    }
}

pub(super) struct SegmentFn<'p> {
    pub(super) plane: &'p Plane<'p>,
    p0: (f64, f64),
    p1: (f64, f64),
    pub(super) test: BoundaryTest,
    pub(super) n: usize,
    pub(super) sys: Option<Homogeneous>,
    pub(super) evals: u64,
    /// Node values of the last evaluation (reused while W and the phases stay).
    pub(super) table: Option<NodeTable>,
}

impl SegmentFn<'_> {
    pub(super) fn point(&self, s: f64) -> (f64, f64) {
        if s == 1.0 {
            return self.p1;
        }
        (
            self.p0.0 + s * (self.p1.0 - self.p0.0),
            self.p0.1 + s * (self.p1.1 - self.p0.1),
        )
    }

    pub(super) fn monodromy(&mut self, s: f64) -> Result<DMatrix<f64>, StabilityError> {
        let (x, y) = self.point(s);
        if self.plane.own {
            self.evals += 1;
            let (m, n) = self
                .plane
                .own_monodromy(x, y, self.plane.opts.boundary_tol)?;
            self.n = self.n.max(n);
            return Ok(m);
        }
        let ex = self.plane.excitation_at(x, y)?;
        let owned;
        let sys = match &self.sys {
            Some(s) => s,
            None => {
                owned = self.plane.system(x, y)?;
                &owned
            }
        };
        self.evals += 1;
        if !self
            .table
            .as_ref()
            .is_some_and(|t| t.matches(ex.omega, self.n, &ex.phases))
        {
            self.table = Some(NodeTable::new(ex.omega, self.n, &ex.phases));
        }
        let m = sys.monodromy_with(self.table.as_ref().expect("just set"), &ex.e);
        if m.iter().any(|v| !v.is_finite()) {
            return Err(self.plane.non_finite(x, y));
        }
        Ok(m)
    }

    pub(super) fn value(&mut self, s: f64) -> Result<f64, StabilityError> {
        let m = self.monodromy(s)?;
        Ok(test_value(&m, self.test))
    }
}

/// A zero of `f` on `[0, 1]` given a sign change of the (grid) end values:
/// [`root::find`] (Illinois, bisection when the step leaves the bracket) to
/// `|b - a| <= 1e-14`, then the end of smaller `|f|`. If the refined end values do not
/// bracket (a grid value within the tolerance of zero), that is the end taken.
pub(super) fn illinois(
    f: &mut impl FnMut(f64) -> Result<f64, StabilityError>,
) -> Result<f64, StabilityError> {
    let (fa, fb) = (f(0.0)?, f(1.0)?);
    let settings = Settings {
        method: Method::IllinoisSymmetric,
        max_iter: 200,
    };
    let br = root::find(f, (0.0, fa), (1.0, fb), &settings, |b| b.width() <= 1e-14)?;
    Ok(br.best())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Mathieu;

    /// "Cells for the worse end of the segment": the edge's cell count meets
    /// `boundary_tol` at both ends (doubling it changes neither end's monodromy by more,
    /// relative to `max(|M|, 1)`). The ends of a vertical edge at W = 4 differ only in
    /// eps: the end eps = 0.6 (`T |A|_1 = (pi / 2) 1.6`) is the harder one, eps = 0
    /// (constant stiffness, exact at any count) the easy one; either order.
    #[test]
    fn a_segment_has_the_cells_of_its_harder_end() {
        let fam = Mathieu { zeta: 0.05 };
        let opts = MapOptions::default();
        let plane = Plane {
            family: &fam,
            names: ["omega", "eps"],
            opts: &opts,
            fixed: Some(Homogeneous::new(&fam.parts()).unwrap()),
            own: false,
            undamped: false,
        };
        let sys = Homogeneous::new(&fam.parts()).unwrap();
        let (hard, easy) = ((4.0, 0.6), (4.0, 0.0));
        for (p0, p1) in [(hard, easy), (easy, hard)] {
            let n = plane.segment_fn(p0, p1, BoundaryTest::PlusOne).unwrap().n;
            for (w, eps) in [p0, p1] {
                let ex = Mathieu::excitation(w, eps);
                let m = sys.monodromy_cells(&ex, n);
                let m2 = sys.monodromy_cells(&ex, 2 * n);
                let change = (&m2 - &m).amax() / m2.amax().max(1.0);
                assert!(
                    change <= opts.boundary_tol,
                    "{p0:?} -> {p1:?}: {n} cells, at eps {eps} the change is {change:e}"
                );
            }
        }
    }
}
