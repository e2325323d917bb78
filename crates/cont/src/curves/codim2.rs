//! Codimension-two points on a curve: detection between accepted points by sign changes
//! of their test functions, location by Illinois on the arclength (`geardyn_flow::root`).

use super::system::{margin_of, Eval, PlaneProblem, System};
use super::tracer::{CPt, Tracer};
use super::{Codim2Kind, Codim2Point, CurveKind};
use crate::ContError;
use geardyn_flow::root;
use nalgebra::DVector;

impl<'a, P: PlaneProblem> Tracer<'a, P> {
    pub(crate) fn codim2_between(
        &mut self,
        a: &CPt,
        b: &CPt,
        out: &mut Vec<Codim2Point>,
    ) -> Result<(), ContError> {
        let n = self.n();
        let changed =
            |fa: f64, fb: f64| fa.is_finite() && fb.is_finite() && (fa > 0.0) != (fb > 0.0);
        match self.sys.kind {
            CurveKind::Fold => {
                if changed(a.quadratic, b.quadratic) {
                    let p = self.locate(a, b, (a.quadratic, b.quadratic), |_, _, ev, _| {
                        Ok(ev.quadratic(n))
                    })?;
                    out.push(Codim2Point {
                        kind: Codim2Kind::Cusp,
                        index: None,
                        ..p
                    });
                }
                for k in 0..a.margins.len().min(b.margins.len()) {
                    if changed(a.margins[k], b.margins[k]) {
                        let p = self.locate(a, b, (a.margins[k], b.margins[k]), |s, u, _, _| {
                            margin_of(&s.plane.margins(u)?, k)
                        })?;
                        out.push(Codim2Point {
                            kind: Codim2Kind::FoldGrazing,
                            index: Some(k),
                            ..p
                        });
                    }
                }
            }
            CurveKind::PeriodDoubling => {
                for k in 0..a.margins.len().min(b.margins.len()) {
                    if changed(a.margins[k], b.margins[k]) {
                        let p = self.locate(a, b, (a.margins[k], b.margins[k]), |s, u, _, _| {
                            margin_of(&s.plane.margins(u)?, k)
                        })?;
                        out.push(Codim2Point {
                            kind: Codim2Kind::PdGrazing,
                            index: Some(k),
                            ..p
                        });
                    }
                }
                for k in 0..2 {
                    let (fa, fb) = (a.t[n + k], b.t[n + k]);
                    if changed(fa, fb) {
                        let tref = a.t.clone();
                        let p = self.locate(a, b, (fa, fb), move |s, _, ev, _| {
                            Ok(s.tangent(ev, &tref)?[n + k])
                        })?;
                        out.push(Codim2Point {
                            kind: Codim2Kind::PdTurning,
                            index: Some(k),
                            ..p
                        });
                    }
                }
            }
            CurveKind::NeimarkSacker | CurveKind::Grazing => {}
        }
        Ok(())
    }

    /// Illinois on the arclength `s` along `a`'s tangent between `a` and `b`, every trial
    /// corrected onto the curve with the hyperplane normal to `a.t`.
    fn locate<F>(
        &mut self,
        a: &CPt,
        b: &CPt,
        (fa, fb): (f64, f64),
        mut f: F,
    ) -> Result<Codim2Point, ContError>
    where
        F: FnMut(&mut System<'a, P>, &DVector<f64>, &Eval, &DVector<f64>) -> Result<f64, ContError>,
    {
        let n = self.n();
        let za = self.z(&a.u);
        let sb = (self.z(&b.u) - &za).dot(&a.t);
        let mut best: Option<(DVector<f64>, f64)> = None;
        let settings = root::Settings {
            method: root::Method::Illinois,
            max_iter: 80,
        };
        let sys = &mut self.sys;
        let br = root::find(
            |s| {
                let zp = &za + &a.t * s;
                let (u, ev, _) = sys.correct(&zp, &a.t)?;
                let fs = f(sys, &u, &ev, &a.t)?;
                best = Some((u, fs));
                Ok(fs)
            },
            (0.0, fa),
            (sb, fb),
            &settings,
            |br| br.width() <= 1e-11,
        )?;
        let (u, value) = best.ok_or(ContError::InvalidOption {
            name: "locate",
            why: "no trial point".into(),
        })?;
        Ok(Codim2Point {
            kind: Codim2Kind::Cusp,
            x: u[n],
            y: u[n + 1],
            curve: 0,
            state: u.rows(0, n).iter().copied().collect(),
            index: None,
            test_value: value,
            bracket: br.width(),
        })
    }
}
