//! Exact steady-state measures from recorded segments: extrema located where the
//! velocity vanishes (on the exact flow), time averages by 5-point Gauss–Legendre
//! quadrature per segment, and time histories sampled on the exact flow.

use crate::engine::{Engine, Segment};
use crate::root::{self, Method, Settings};
use crate::series::{FlowSeries, SERIES_MAX};
use crate::system::PwlSystem;
use crate::FlowError;
use nalgebra::DVector;
use serde::{Deserialize, Serialize};

/// Extremes and averages of one coordinate over a time window.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CoordStats {
    /// Largest value.
    pub max: f64,
    /// Smallest value.
    pub min: f64,
    /// Time average.
    pub mean: f64,
    /// Root mean square.
    pub rms: f64,
}

impl CoordStats {
    /// Half the peak-to-peak value, `(max - min) / 2`.
    pub fn amplitude(&self) -> f64 {
        0.5 * (self.max - self.min)
    }
}

/// A scalar function of time and the coordinates `q` (the first `n_phys / 2` state
/// components) whose maximum is wanted (a mesh force: the measures then evaluate the
/// coordinates only).
pub type Scalar<'a> = &'a dyn Fn(f64, &[f64]) -> f64;

const GAUSS5: [(f64, f64); 5] = [
    (-0.906_179_845_938_664, 0.236_926_885_056_189_1),
    (-0.538_469_310_105_683, 0.478_628_670_499_366_5),
    (0.0, 0.568_888_888_888_888_9),
    (0.538_469_310_105_683, 0.478_628_670_499_366_5),
    (0.906_179_845_938_664, 0.236_926_885_056_189_1),
];

/// Statistics of the position coordinates `coords` over the segments, plus the maximum
/// of `extra(t, q)` when given (sampled at 5 points per segment, the best sample then
/// refined by golden section).
///
/// # Errors
/// A failed in-cell evaluation.
pub fn coordinate_stats<S: PwlSystem + ?Sized>(
    engine: &mut Engine<'_, S>,
    segments: &[Segment],
    coords: &[usize],
    extra: Option<Scalar<'_>>,
) -> Result<(Vec<CoordStats>, Option<f64>), FlowError> {
    let n = engine.system().n_phys() / 2;
    let m = engine.system().dim();
    let mut stats: Vec<CoordStats> = coords
        .iter()
        .map(|_| CoordStats {
            max: f64::NEG_INFINITY,
            min: f64::INFINITY,
            mean: 0.0,
            rms: 0.0,
        })
        .collect();
    let mut total = 0.0;
    let mut z = DVector::zeros(m);
    let mut z1 = DVector::zeros(m);
    let mut q = vec![0.0; n];
    let mut extra_best: Option<(usize, usize, f64)> = None;
    let mut series = FlowSeries::new(engine.system(), |r| engine.is_affine(r));
    let powers = node_powers();
    for (iseg, seg) in segments.iter().enumerate() {
        // the segment's end is where the next one starts (the engine's own end state);
        // only the last is propagated here
        let end = seg.t0 + seg.tau;
        match segments.get(iseg + 1) {
            Some(next) if (next.t0 - end).abs() <= 1e-12 * (1.0 + end.abs()) => {
                z1.copy_from(&next.z0)
            }
            _ => engine.eval(seg.region, seg.phase0, seg.tau, &seg.z0, &mut z1)?,
        }
        let fast = series.build(engine.system(), seg.region, seg.phase0, seg.tau, &seg.z0);
        for (c, st) in coords.iter().zip(stats.iter_mut()) {
            for zz in [&seg.z0, &z1] {
                st.max = st.max.max(zz[*c]);
                st.min = st.min.min(zz[*c]);
            }
            let (v0, v1) = (seg.z0[n + c], z1[n + c]);
            if v0 * v1 < 0.0 {
                let at_root = if fast {
                    let u = series_root(&series, n + c, v0, v1)?;
                    series.component_at_u(u, *c)
                } else {
                    let s = segment_root(engine, seg, |z| z[n + c], v0, v1)?;
                    engine.eval(seg.region, seg.phase0, s, &seg.z0, &mut z)?;
                    z[*c]
                };
                st.max = st.max.max(at_root);
                st.min = st.min.min(at_root);
            }
        }
        for (ig, &(x, w)) in GAUSS5.iter().enumerate() {
            let s = 0.5 * seg.tau * (1.0 + x);
            if fast {
                series.head_at(&powers[ig], &mut q);
            } else {
                engine.eval(seg.region, seg.phase0, s, &seg.z0, &mut z)?;
                q.copy_from_slice(&z.as_slice()[..n]);
            }
            for (c, st) in coords.iter().zip(stats.iter_mut()) {
                st.mean += 0.5 * seg.tau * w * q[*c];
                st.rms += 0.5 * seg.tau * w * q[*c] * q[*c];
            }
        }
        total += seg.tau;
        if let Some(f) = extra {
            for i in 0..=EXTRA_SAMPLES {
                let s = seg.tau * i as f64 / EXTRA_SAMPLES as f64;
                if i == 0 {
                    q.copy_from_slice(&seg.z0.as_slice()[..n]);
                } else if i == EXTRA_SAMPLES {
                    q.copy_from_slice(&z1.as_slice()[..n]);
                } else if fast {
                    series.head_at(&powers[GAUSS5.len() + i - 1], &mut q);
                } else {
                    engine.eval(seg.region, seg.phase0, s, &seg.z0, &mut z)?;
                    q.copy_from_slice(&z.as_slice()[..n]);
                }
                let v = f(seg.t0 + s, &q);
                if extra_best.is_none_or(|(_, _, b)| v > b) {
                    extra_best = Some((iseg, i, v));
                }
            }
        }
    }
    for st in &mut stats {
        st.mean /= total;
        st.rms = (st.rms / total).sqrt();
    }
    let extra_max = match (extra, extra_best) {
        (Some(f), Some((iseg, i, v))) => {
            let mut best = refine_max(engine, &segments[iseg], i, v, f)?;
            // a best sample at a segment end may sit beside a maximum just inside the
            // neighbouring segment: refine there too
            if i == EXTRA_SAMPLES && iseg + 1 < segments.len() {
                best = best.max(refine_max(engine, &segments[iseg + 1], 0, v, f)?);
            }
            if i == 0 && iseg > 0 {
                best = best.max(refine_max(
                    engine,
                    &segments[iseg - 1],
                    EXTRA_SAMPLES,
                    v,
                    f,
                )?);
            }
            Some(best)
        }
        _ => None,
    };
    Ok((stats, extra_max))
}

/// The powers `u^k`, `k <= SERIES_MAX`, of the fixed points of a segment where the
/// measures evaluate the flow: the Gauss nodes, then the interior samples of `extra`.
fn node_powers() -> Vec<[f64; SERIES_MAX + 1]> {
    let gauss = GAUSS5.iter().map(|&(x, _)| 0.5 * (1.0 + x));
    let samples = (1..EXTRA_SAMPLES).map(|i| i as f64 / EXTRA_SAMPLES as f64);
    gauss
        .chain(samples)
        .map(|u| {
            let mut pw = [1.0; SERIES_MAX + 1];
            for k in 1..=SERIES_MAX {
                pw[k] = pw[k - 1] * u;
            }
            pw
        })
        .collect()
}

/// Root in `[0, seg.tau]` of `g(z(s))` on the exact in-segment flow, given the end
/// values `g0`, `g1` of opposite signs ([`root::find`], Illinois, to a bracket of
/// `1e-15 (1 + tau)`; the midpoint).
///
/// # Errors
/// A failed in-cell evaluation.
pub fn segment_root<S: PwlSystem + ?Sized>(
    engine: &mut Engine<'_, S>,
    seg: &Segment,
    g: impl Fn(&DVector<f64>) -> f64,
    g0: f64,
    g1: f64,
) -> Result<f64, FlowError> {
    let mut z = seg.z0.clone();
    let settings = Settings {
        method: Method::IllinoisSymmetric,
        max_iter: 200,
    };
    let tol = 1e-15 * (1.0 + seg.tau);
    let br = root::find(
        |s| {
            engine.eval(seg.region, seg.phase0, s, &seg.z0, &mut z)?;
            Ok(g(&z))
        },
        (0.0, g0),
        (seg.tau, g1),
        &settings,
        |b| b.width() <= tol,
    )?;
    Ok(br.midpoint())
}

/// Root in `u` in `[0, 1]` of component `i` of a segment's series, given its end values
/// `g0`, `g1` of opposite signs (as [`segment_root`], to a bracket of `1e-15` in `u`).
fn series_root(series: &FlowSeries, i: usize, g0: f64, g1: f64) -> Result<f64, FlowError> {
    let settings = Settings {
        method: Method::IllinoisSymmetric,
        max_iter: 200,
    };
    let br = root::find(
        |u| Ok::<_, FlowError>(series.component_at_u(u, i)),
        (0.0, g0),
        (1.0, g1),
        &settings,
        |b| b.width() <= 1e-15,
    )?;
    Ok(br.midpoint())
}

const EXTRA_SAMPLES: usize = 4;

/// Golden-section refinement of a sampled maximum of `f` around sample `i` of `seg`.
fn refine_max<S: PwlSystem + ?Sized>(
    engine: &mut Engine<'_, S>,
    seg: &Segment,
    i: usize,
    sampled: f64,
    f: Scalar<'_>,
) -> Result<f64, FlowError> {
    const N: usize = EXTRA_SAMPLES;
    let n = engine.system().n_phys() / 2;
    let mut z = seg.z0.clone();
    let mut eval = |engine: &mut Engine<'_, S>, s: f64| -> Result<f64, FlowError> {
        engine.eval(seg.region, seg.phase0, s, &seg.z0, &mut z)?;
        Ok(f(seg.t0 + s, &z.as_slice()[..n]))
    };
    let h = seg.tau / N as f64;
    let (mut a, mut b) = (
        (i as f64 - 1.0).max(0.0) * h,
        (i as f64 + 1.0).min(N as f64) * h,
    );
    let g = 0.5 * (5f64.sqrt() - 1.0);
    let (mut c, mut d) = (b - g * (b - a), a + g * (b - a));
    let (mut fc, mut fd) = (eval(engine, c)?, eval(engine, d)?);
    while (b - a) > 1e-10 * seg.tau.max(1e-300) {
        if fc > fd {
            b = d;
            d = c;
            fd = fc;
            c = b - g * (b - a);
            fc = eval(engine, c)?;
        } else {
            a = c;
            c = d;
            fc = fd;
            d = a + g * (b - a);
            fd = eval(engine, d)?;
        }
    }
    Ok(sampled.max(fc).max(fd))
}

/// The augmented state at each of `times` (absolute, ascending, inside the segments),
/// from one Taylor series per segment of an affine region (as the measures'
/// quadrature nodes), else one Magnus step per sample.
///
/// # Errors
/// A failed in-cell evaluation.
pub fn sample<S: PwlSystem + ?Sized>(
    engine: &mut Engine<'_, S>,
    segments: &[Segment],
    times: &[f64],
) -> Result<Vec<DVector<f64>>, FlowError> {
    let mut out = Vec::with_capacity(times.len());
    let mut i = 0;
    let m = engine.system().dim();
    let mut series = FlowSeries::new(engine.system(), |r| engine.is_affine(r));
    // the segment whose series is built, and whether it could be
    let mut built: Option<(usize, bool)> = None;
    for &t in times {
        while i + 1 < segments.len() && t > segments[i].t0 + segments[i].tau {
            i += 1;
        }
        let seg = &segments[i];
        let s = (t - seg.t0).clamp(0.0, seg.tau);
        let mut z = DVector::zeros(m);
        let fast = match built {
            Some((j, fast)) if j == i => fast,
            _ => {
                let fast = seg.tau > 0.0
                    && series.build(engine.system(), seg.region, seg.phase0, seg.tau, &seg.z0);
                built = Some((i, fast));
                fast
            }
        };
        if fast {
            series.at_u(s / seg.tau, &mut z);
        } else {
            engine.eval(seg.region, seg.phase0, s, &seg.z0, &mut z)?;
        }
        out.push(z);
    }
    Ok(out)
}
