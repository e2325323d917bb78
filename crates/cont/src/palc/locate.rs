//! Detection and location of the special points between two accepted branch points.

use super::{make_point, point_u, ContOptions, CoreBranch, Point, Special, SpecialKind};
use crate::floquet::{of_pairs, test_functions};
use crate::problem::PeriodicProblem;
use crate::shooting::{corrector, fixed_normal, g_lambda_forward, pack, tangent, Solution};
use crate::ContError;
use geardyn_flow::root;
use nalgebra::DVector;

/// Detect the special points between accepted points `a` and `b` and locate them.
pub(super) fn detect<P: PeriodicProblem + ?Sized>(
    p: &mut P,
    br: &mut CoreBranch<P::Summary>,
    a: &Point<P::Summary>,
    b: &Point<P::Summary>,
    ds: f64,
    m: usize,
    opts: &ContOptions,
) -> Result<(), ContError> {
    let n = a.x.len();
    let after = br.points.len() - 1;
    let mut found: Vec<Special<P::Summary>> = Vec::new();
    let changed = |fa: f64, fb: f64| (fa > 0.0) != (fb > 0.0);
    // fold: the parameter component of the tangent changes sign
    if changed(a.tangent[n], b.tangent[n]) {
        let f = |_: &mut P, s: &Solution, t: Option<&DVector<f64>>| {
            t.map(|t| t[n])
                .ok_or(ContError::Singular { param: s.param })
        };
        let (pt, w) = locate(
            p,
            (a, b, ds),
            (a.tangent[n], b.tangent[n]),
            m,
            opts,
            true,
            f,
            false,
        )?;
        found.push(special(SpecialKind::Fold, pt, after, w, None, a, b));
    }
    if changed(a.tests[1], b.tests[1]) {
        let f =
            |_: &mut P, s: &Solution, _: Option<&DVector<f64>>| Ok(test_functions(&s.monodromy)[1]);
        let (pt, w) = locate(
            p,
            (a, b, ds),
            (a.tests[1], b.tests[1]),
            m,
            opts,
            false,
            f,
            false,
        )?;
        found.push(special(
            SpecialKind::PeriodDoubling,
            pt,
            after,
            w,
            None,
            a,
            b,
        ));
    }
    if n >= 3 && changed(a.tests[2], b.tests[2]) {
        let f =
            |_: &mut P, s: &Solution, _: Option<&DVector<f64>>| Ok(test_functions(&s.monodromy)[2]);
        let (pt, w) = locate(
            p,
            (a, b, ds),
            (a.tests[2], b.tests[2]),
            m,
            opts,
            false,
            f,
            false,
        )?;
        if of_pairs(&pt.multipliers).has_unit_complex_pair(1e-6) {
            found.push(special(
                SpecialKind::NeimarkSacker,
                pt,
                after,
                w,
                None,
                a,
                b,
            ));
        }
    }
    if a.crossings != b.crossings {
        let mut any = false;
        for k in 0..a.info.margins.len().min(b.info.margins.len()) {
            let (fa, fb) = (a.info.margins[k], b.info.margins[k]);
            if changed(fa, fb) {
                any = true;
                let f = move |p: &mut P, s: &Solution, _: Option<&DVector<f64>>| {
                    Ok(p.orbit_info(&s.x, m)?.margins[k])
                };
                let (pt, w) = locate(p, (a, b, ds), (fa, fb), m, opts, false, f, false)?;
                found.push(special(SpecialKind::Grazing, pt, after, w, Some(k), a, b));
            }
        }
        if !any {
            let ca = a.crossings;
            let f = move |_: &mut P, s: &Solution, _: Option<&DVector<f64>>| {
                Ok(if s.crossings == ca { -1.0 } else { 1.0 })
            };
            let (pt, w) = locate(p, (a, b, ds), (-1.0, 1.0), m, opts, false, f, true)?;
            found.push(special(SpecialKind::Grazing, pt, after, w, None, a, b));
        }
    }
    found.sort_by(|x, y| x.point.s.total_cmp(&y.point.s));
    br.stats.locate_solves += found.len();
    br.specials.extend(found);
    Ok(())
}

pub(super) fn special<S>(
    kind: SpecialKind,
    point: Point<S>,
    after: usize,
    w: f64,
    margin: Option<usize>,
    a: &Point<S>,
    b: &Point<S>,
) -> Special<S> {
    Special {
        kind,
        point,
        after,
        param_bracket: w,
        margin,
        crossings: [a.crossings, b.crossings],
    }
}

/// Locate a sign change of `f` between accepted points `a` and `b` (`ds` apart along
/// `a`'s tangent), by Illinois, or bisection for a discrete `f` (`geardyn_flow::root`), correcting every probe
/// onto the branch: at arclength `s in (0, ds)` along `a`'s tangent by pseudo-arclength,
/// or — when `a` is a natural-parameter point ([`ContOptions::natural_min`]; never the
/// bracket of a fold) and `f` needs no tangent — at the parameter a fraction `s / ds` of
/// the way from `a` to `b`, with the parameter fixed. `f` gets the probe's tangent when
/// `needs_tangent` (only then is the probe's `G_lambda` computed). Stops when the
/// parameter bracket is narrower than `locate_tol` and the `s` bracket narrower than
/// `1e-7`. Returns the best point and the final parameter bracket width.
#[allow(clippy::too_many_arguments)]
pub(super) fn locate<P, F>(
    p: &mut P,
    (a, b, ds): (&Point<P::Summary>, &Point<P::Summary>, f64),
    (fa, fb): (f64, f64),
    m: usize,
    opts: &ContOptions,
    needs_tangent: bool,
    mut f: F,
    discrete: bool,
) -> Result<(Point<P::Summary>, f64), ContError>
where
    P: PeriodicProblem + ?Sized,
    F: FnMut(&mut P, &Solution, Option<&DVector<f64>>) -> Result<f64, ContError>,
{
    let n = a.x.len();
    let (ua, ub) = (point_u(a), point_u(b));
    let natural = !needs_tangent && a.tangent[n].abs() >= opts.natural_min;
    let fixed = fixed_normal(n);
    type Probe = (Solution, Option<DVector<f64>>);
    // the predictor at `s` interpolates the solutions at the bracket's ends `(s0, u0)`,
    // `(s1, u1)`: on the probe's hyperplane (both modes), and within the bracket's
    // curvature error of the branch, so late probes converge in one Newton step
    let eval = |p: &mut P,
                s: f64,
                (s0, u0): (f64, &DVector<f64>),
                (s1, u1): (f64, &DVector<f64>)|
     -> Result<Probe, ContError> {
        // G_lambda interpolated between the bracketing branch points
        let guess = &a.g_lambda + (&b.g_lambda - &a.g_lambda) * (s / ds);
        // a bracket of zero width is a root at one end (a test function exactly zero
        // there): its own solution, not 0 / 0
        let w = if s1 == s0 { 0.0 } else { (s - s0) / (s1 - s0) };
        let up = u0 + (u1 - u0) * w;
        let sol = if natural {
            corrector(p, &up, &fixed, m, &opts.newton, Some(&guess), false)?
        } else {
            let newton = &opts.newton;
            corrector(p, &up, &a.tangent, m, newton, Some(&guess), needs_tangent)?
        };
        let t = if needs_tangent {
            Some(tangent(&sol, &a.tangent)?)
        } else {
            None
        };
        Ok((sol, t))
    };
    if (fa > 0.0) == (fb > 0.0) {
        return Err(ContError::InvalidOption {
            name: "locate",
            why: format!("no sign change to locate ({fa:e}, {fb:e})"),
        });
    }
    // `(s, param, u)` of `a`, `b` and every probe: the bracket's ends are among them
    let mut ends: Vec<(f64, f64, DVector<f64>)> =
        vec![(0.0, a.param, ua.clone()), (ds, b.param, ub.clone())];
    let mut last: Option<(Probe, f64)> = None;
    let find = |s: f64, ends: &[(f64, f64, DVector<f64>)]| {
        ends.iter()
            .rev()
            .find(|e| e.0 == s)
            .map(|e| (e.1, e.2.clone()))
            .expect("a bracket end is a probe")
    };
    let settings = root::Settings {
        method: if discrete {
            root::Method::Bisection
        } else {
            root::Method::Illinois
        },
        max_iter: 200,
    };
    let ends_cell = std::cell::RefCell::new(&mut ends);
    // the bracket before each probe (the predictor interpolates its ends)
    let bracket_cell = std::cell::Cell::new((0.0, ds));
    let br = root::find(
        |s| {
            let (s0, s1) = bracket_cell.get();
            let (u0, u1) = {
                let e = ends_cell.borrow();
                (find(s0, &e).1, find(s1, &e).1)
            };
            let (sol, t) = eval(p, s, (s0, &u0), (s1, &u1))?;
            let fs = f(p, &sol, t.as_ref())?;
            ends_cell.borrow_mut().push((s, sol.param, pack(&sol)));
            last = Some(((sol, t), s));
            Ok(fs)
        },
        (0.0, fa),
        (ds, fb),
        &settings,
        |br| {
            bracket_cell.set((br.a, br.b));
            let e = ends_cell.borrow();
            let (l0, l1) = (find(br.a, &e).0, find(br.b, &e).0);
            (l1 - l0).abs() <= opts.locate_tol && br.width() <= 1e-7
        },
    )?;
    if br.status == root::Status::NotBracketed {
        return Err(ContError::InvalidOption {
            name: "locate",
            why: format!("values that do not bracket a sign change ({fa:e}, {fb:e})"),
        });
    }
    let bracket = (br.a, br.b);
    let (l0, l1) = (find(bracket.0, &ends).0, find(bracket.1, &ends).0);
    let width = (l1 - l0).abs();
    let ((mut sol, t), s) = match last {
        Some(b) => b,
        None => {
            let (u0, u1) = (find(bracket.0, &ends).1, find(bracket.1, &ends).1);
            (
                eval(p, bracket.1, (bracket.0, &u0), (bracket.1, &u1))?,
                bracket.1,
            )
        }
    };
    let t = match t {
        Some(t) => t,
        None => {
            // the probe's G_lambda (a forward difference) and tangent, for the point
            p.set_param(sol.param)?;
            let phi = p.propagate(&sol.x, m, false)?.x;
            let step = opts.newton.fd_forward;
            sol.g_lambda = Some(g_lambda_forward(p, &sol.x, &phi, m, step)?);
            tangent(&sol, &a.tangent)?
        }
    };
    let along = if natural {
        a.tangent.dot(&(pack(&sol) - &ua))
    } else {
        s
    };
    let pt = make_point(p, &sol, t, a.s + along, m)?;
    Ok((pt, width))
}
