//! Measures of a gear orbit over its period: the margins to every clearance boundary
//! and the [`GearSummary`] (extremes located on the exact in-segment flow, the mean by
//! a Hermite quintic rule per segment).

use crate::problem::GearSummary;
use geardyn_cont::OrbitInfo;
use geardyn_flow::measures::segment_root;
use geardyn_flow::{Engine, PwlSystem, Record, Segment};
use geardyn_model::contact_of;
use geardyn_model::GearSystem;
use nalgebra::{DMatrix, DVector};

/// The orbit from `st` over `periods` periods: its margins and [`GearSummary`].
pub(crate) fn measure(
    engine: &mut Engine<'_, GearSystem>,
    mut st: geardyn_flow::FlowState,
    periods: usize,
) -> Result<OrbitInfo<GearSummary>, geardyn_flow::FlowError> {
    let sys = engine.system();
    let rec = Record {
        segments: true,
        monodromy: false,
    };
    let adv = engine.advance(&mut st, periods, rec)?;
    let stats = orbit_stats(engine, &adv.segments, &st.z, sys.mesh_coord())?;
    let mut margins = Vec::new();
    for c in sys.clearances() {
        let (lo, hi) = stats.range[c.coord];
        let (upper, lower) = (c.upper(), c.lower());
        margins.extend([lo - upper, hi - upper, lo - lower, hi - lower]);
    }
    let (p_min, p_max) = stats.range[sys.mesh_coord()];
    let mesh_crossings = adv
        .crossings
        .iter()
        .filter(|c| Some(c.clearance) == sys.mesh_clearance())
        .count();
    Ok(OrbitInfo {
        margins,
        summary: GearSummary {
            p_a: 0.5 * (p_max - p_min),
            p_m: stats.mean,
            p_max,
            p_min,
            contact: contact_of(sys, adv.segments.iter().map(|s| s.region)),
            crossings_per_period: mesh_crossings as f64 / periods as f64,
        },
    })
}

/// Extremes of every position coordinate and the mean of one.
struct OrbitStats {
    range: Vec<(f64, f64)>,
    mean: f64,
}

/// Extremes (at the segment ends and where the velocity changes sign inside a segment,
/// located by [`segment_root`] on the exact in-segment flow) and the time average of coordinate
/// `mean_coord` by the two-point Hermite quintic rule per segment,
/// `int_0^h f = h (f0 + f1) / 2 + h^2 (f0' - f1') / 10 + h^3 (f0'' + f1'') / 120 + O(h^7)`,
/// with `f' ` the velocity and `f''` the acceleration `(A z)` of the state.
fn orbit_stats(
    engine: &mut Engine<'_, GearSystem>,
    segs: &[Segment],
    z_final: &DVector<f64>,
    mean_coord: usize,
) -> Result<OrbitStats, geardyn_flow::FlowError> {
    let sys = engine.system();
    let (m, n) = (sys.dim(), sys.n_phys() / 2);
    let mut range = vec![(f64::INFINITY, f64::NEG_INFINITY); n];
    let mut a = DMatrix::zeros(m, m);
    let mut z = DVector::zeros(m);
    // the acceleration row of each region, split `A0 + c(t) A1` when the system offers
    // it (one coefficient per call instead of a whole matrix)
    let (mut a0, mut a1) = (DMatrix::zeros(m, m), DMatrix::zeros(m, m));
    let rows: Vec<Option<(DVector<f64>, DVector<f64>)>> = (0..sys.n_regions())
        .map(|r| {
            sys.affine_parts(r, &mut a0, &mut a1).then(|| {
                let row = |x: &DMatrix<f64>| x.row(n + mean_coord).transpose();
                (row(&a0), row(&a1))
            })
        })
        .collect();
    let accel = |a: &mut DMatrix<f64>, region: usize, phase, z: &DVector<f64>, c: usize| match &rows
        [region]
    {
        Some((r0, r1)) if c == mean_coord => r0.dot(z) + sys.affine_coefficient(phase) * r1.dot(z),
        _ => {
            sys.matrix(region, phase, a);
            a.row(n + c).dot(&z.transpose())
        }
    };
    let (mut integral, mut total) = (0.0, 0.0);
    // the acceleration at a segment's end, kept for the next segment when it starts
    // there in the same region
    let mut acc_next: Option<f64> = None;
    for (i, seg) in segs.iter().enumerate() {
        let next = segs.get(i + 1);
        let z1 = next.map_or(z_final, |s| &s.z0);
        let (h, c) = (seg.tau, mean_coord);
        let ph1 = seg.phase0 + h;
        let acc0 = match acc_next.take() {
            Some(acc) => acc,
            None => accel(&mut a, seg.region, seg.phase0, &seg.z0, c),
        };
        let acc1 = accel(&mut a, seg.region, ph1, z1, c);
        if next.is_some_and(|s| s.region == seg.region) {
            acc_next = Some(acc1);
        }
        integral += h * (seg.z0[c] + z1[c]) / 2.0
            + h * h * (seg.z0[n + c] - z1[n + c]) / 10.0
            + h * h * h * (acc0 + acc1) / 120.0;
        total += h;
        for (q, r) in range.iter_mut().enumerate() {
            for zz in [&seg.z0, z1] {
                r.0 = r.0.min(zz[q]);
                r.1 = r.1.max(zz[q]);
            }
            let (v0, v1) = (seg.z0[n + q], z1[n + q]);
            if v0 * v1 < 0.0 {
                let s1 = segment_root(engine, seg, |z| z[n + q], v0, v1)?;
                engine.eval(seg.region, seg.phase0, s1, &seg.z0, &mut z)?;
                r.0 = r.0.min(z[q]);
                r.1 = r.1.max(z[q]);
            }
        }
    }
    Ok(OrbitStats {
        range,
        mean: integral / total,
    })
}
