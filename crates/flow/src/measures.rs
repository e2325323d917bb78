//! Exact steady-state measures from recorded segments: extrema located where the
//! velocity vanishes (on the exact flow), time averages by 5-point Gauss–Legendre
//! quadrature per segment, and time histories sampled on the exact flow.

use crate::engine::{Engine, Segment};
use crate::root::{self, Method, Settings};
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

/// A scalar function of time and augmented state whose maximum is wanted.
pub type Scalar<'a> = &'a dyn Fn(f64, &DVector<f64>) -> f64;

const GAUSS5: [(f64, f64); 5] = [
    (-0.906_179_845_938_664, 0.236_926_885_056_189_1),
    (-0.538_469_310_105_683, 0.478_628_670_499_366_5),
    (0.0, 0.568_888_888_888_888_9),
    (0.538_469_310_105_683, 0.478_628_670_499_366_5),
    (0.906_179_845_938_664, 0.236_926_885_056_189_1),
];

/// Statistics of the position coordinates `coords` over the segments, plus the maximum
/// of `extra(t, z)` when given (sampled at 17 points per segment, the best sample then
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
    let mut extra_best: Option<(usize, usize, f64)> = None;
    let mut series = SegmentSeries::new(engine);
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
        for (c, st) in coords.iter().zip(stats.iter_mut()) {
            for zz in [&seg.z0, &z1] {
                st.max = st.max.max(zz[*c]);
                st.min = st.min.min(zz[*c]);
            }
            let (v0, v1) = (seg.z0[n + c], z1[n + c]);
            if v0 * v1 < 0.0 {
                let s = segment_root(engine, seg, |z| z[n + c], v0, v1)?;
                engine.eval(seg.region, seg.phase0, s, &seg.z0, &mut z)?;
                st.max = st.max.max(z[*c]);
                st.min = st.min.min(z[*c]);
            }
        }
        let fast = series.build(engine, seg);
        for (ig, &(x, w)) in GAUSS5.iter().enumerate() {
            let s = 0.5 * seg.tau * (1.0 + x);
            if fast {
                series.at(&powers[ig], &mut z);
            } else {
                engine.eval(seg.region, seg.phase0, s, &seg.z0, &mut z)?;
            }
            for (c, st) in coords.iter().zip(stats.iter_mut()) {
                st.mean += 0.5 * seg.tau * w * z[*c];
                st.rms += 0.5 * seg.tau * w * z[*c] * z[*c];
            }
        }
        total += seg.tau;
        if let Some(f) = extra {
            for i in 0..=EXTRA_SAMPLES {
                let s = seg.tau * i as f64 / EXTRA_SAMPLES as f64;
                if i == 0 {
                    z.copy_from(&seg.z0);
                } else if i == EXTRA_SAMPLES {
                    z.copy_from(&z1);
                } else if fast {
                    series.at(&powers[GAUSS5.len() + i - 1], &mut z);
                } else {
                    engine.eval(seg.region, seg.phase0, s, &seg.z0, &mut z)?;
                }
                let v = f(seg.t0 + s, &z);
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

/// Longest Taylor series of a segment's flow; a segment whose terms have not fallen
/// below [`SERIES_TOL`] by then is evaluated by Magnus steps.
const SERIES_MAX: usize = 40;
/// Relative size of the last two terms that ends a series (far below rounding).
const SERIES_TOL: f64 = 1e-18;

/// The flow of one segment of an affine region as a Taylor series in `u = s / tau`,
/// `z(u) = sum_k b_k u^k`: with `c(u) = sum_j g_j u^j` from
/// [`PwlSystem::affine_coefficient_taylor`] the equation `dz/du = tau (A0 + c A1) z`
/// gives `(k + 1) b_(k+1) = tau (A0 b_k + A1 sum_j g_j b_(k-j))`. One series serves all
/// the quadrature nodes and samples of the segment (one exponential each before); its
/// terms are summed until far below rounding, so it is the exact flow to rounding, and
/// differs from the engine's Magnus step by that step's own error (within `tol`).
struct SegmentSeries {
    /// `A0`, `A1` of each region (column-major), `None` when the region has no kernel.
    parts: Vec<Option<(Vec<f64>, Vec<f64>)>>,
    dim: usize,
    g: Vec<f64>,
    b: Vec<f64>,
    conv: Vec<f64>,
    len: usize,
}

impl SegmentSeries {
    fn new<S: PwlSystem + ?Sized>(engine: &Engine<'_, S>) -> Self {
        let sys = engine.system();
        let dim = sys.dim();
        let mut a0 = nalgebra::DMatrix::zeros(dim, dim);
        let mut a1 = nalgebra::DMatrix::zeros(dim, dim);
        let mut probe = [0.0; 2];
        let taylor = sys.affine_coefficient_taylor(0.0, 1.0, &mut probe);
        let parts = (0..sys.n_regions())
            .map(|r| {
                (taylor && engine.is_affine(r) && sys.affine_parts(r, &mut a0, &mut a1))
                    .then(|| (a0.as_slice().to_vec(), a1.as_slice().to_vec()))
            })
            .collect();
        Self {
            parts,
            dim,
            g: vec![0.0; SERIES_MAX + 1],
            b: vec![0.0; (SERIES_MAX + 1) * dim],
            conv: vec![0.0; dim],
            len: 0,
        }
    }

    /// Builds the series of `seg`; false when the region has no closed-form
    /// coefficient or the series does not converge within [`SERIES_MAX`] terms.
    fn build<S: PwlSystem + ?Sized>(&mut self, engine: &Engine<'_, S>, seg: &Segment) -> bool {
        let Some(Some((a0, a1))) = self.parts.get(seg.region) else {
            return false;
        };
        let d = self.dim;
        if !engine
            .system()
            .affine_coefficient_taylor(seg.phase0, seg.tau, &mut self.g)
        {
            return false;
        }
        // the coefficient's terms past those below rounding of its size add nothing
        let gmax = self.g.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let glen = self
            .g
            .iter()
            .rposition(|x| x.abs() > 1e-20 * gmax)
            .map_or(0, |j| j + 1);
        self.b[..d].copy_from_slice(seg.z0.as_slice());
        let scale = seg.z0.amax().max(f64::MIN_POSITIVE);
        let mut small = 0;
        for k in 0..SERIES_MAX {
            // conv = sum_j g_j b_(k-j)
            self.conv.fill(0.0);
            for j in 0..=k.min(glen.saturating_sub(1)) {
                let gj = self.g[j];
                if gj != 0.0 {
                    let bk = &self.b[(k - j) * d..(k - j + 1) * d];
                    for (c, x) in self.conv.iter_mut().zip(bk) {
                        *c += gj * x;
                    }
                }
            }
            let f = seg.tau / (k + 1) as f64;
            let (head, tail) = self.b.split_at_mut((k + 1) * d);
            let bk = &head[k * d..];
            let next = &mut tail[..d];
            next.fill(0.0);
            for col in 0..d {
                let (x, c) = (bk[col], self.conv[col]);
                if x == 0.0 && c == 0.0 {
                    continue;
                }
                let (p0, p1) = (&a0[col * d..(col + 1) * d], &a1[col * d..(col + 1) * d]);
                for i in 0..d {
                    next[i] += p0[i] * x + p1[i] * c;
                }
            }
            let mut size = 0.0f64;
            for v in next.iter_mut() {
                *v *= f;
                size = size.max(v.abs());
            }
            small = if size <= SERIES_TOL * scale {
                small + 1
            } else {
                0
            };
            if small == 2 {
                self.len = k + 2;
                return true;
            }
        }
        false
    }

    /// `out = z(u) = sum_k b_k u^k`, given the powers `pw[k] = u^k` (independent
    /// products instead of Horner's chain of dependent ones).
    fn at(&self, pw: &[f64], out: &mut DVector<f64>) {
        let d = self.dim;
        out.fill(0.0);
        for (bk, p) in self.b[..self.len * d].chunks_exact(d).zip(pw) {
            for (o, x) in out.iter_mut().zip(bk) {
                *o += p * x;
            }
        }
    }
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

const EXTRA_SAMPLES: usize = 16;

/// Golden-section refinement of a sampled maximum of `f` around sample `i` of `seg`.
fn refine_max<S: PwlSystem + ?Sized>(
    engine: &mut Engine<'_, S>,
    seg: &Segment,
    i: usize,
    sampled: f64,
    f: Scalar<'_>,
) -> Result<f64, FlowError> {
    const N: usize = EXTRA_SAMPLES;
    let mut z = seg.z0.clone();
    let mut eval = |engine: &mut Engine<'_, S>, s: f64| -> Result<f64, FlowError> {
        engine.eval(seg.region, seg.phase0, s, &seg.z0, &mut z)?;
        Ok(f(seg.t0 + s, &z))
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

/// The augmented state at each of `times` (absolute, ascending, inside the segments).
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
    for &t in times {
        while i + 1 < segments.len() && t > segments[i].t0 + segments[i].tau {
            i += 1;
        }
        let seg = &segments[i];
        let s = (t - seg.t0).clamp(0.0, seg.tau);
        let mut z = DVector::zeros(m);
        engine.eval(seg.region, seg.phase0, s, &seg.z0, &mut z)?;
        out.push(z);
    }
    Ok(out)
}
