//! The affine period map: a period that stays in one region is the exact affine map
//! `z -> Phi z` of the augmented state (`Phi` the product of the region's cell
//! propagators), so it is marched with one mat-vec once it is proved crossing-free.
//!
//! The proof, per boundary `d(z) = sign * (q - level) >= 0` of the region:
//! - a *reference* start state `z*` is checked over the whole period from the prefix
//!   products `P_k` (the propagators from the period start to the cell ends): the end
//!   values `d_k = d(P_k z*)` and slopes `sign * q'(P_k z*)` of every cell, their cubic
//!   Hermite interpolant's minimum and the interpolation error bound of the engine's
//!   crossing guard (`tau^4 / 384 max|d''''|`, with the largest `|z|` over the cell
//!   bounded by `|P_k|_inf |z*|_inf e^{a tau}`) give a lower bound `L > 0` on `d` over
//!   the period;
//! - any later start `z` in the region then has `d(t; z) >= L - C |z - z*|_inf`, with
//!   `C = max_k (|e_q^T P_k|_1 + (e^{a tau_k} - 1) |P_k|_inf)` bounding the row of the
//!   state-transition matrix over each cell, so `C |z - z*|_inf < L` proves the period
//!   crossing-free at the cost of one norm.
//!
//! `a` is the engine's matrix bound `a_max` times [`BOUND_SAFETY`] (the bound is sampled
//! at 16 phases). The map is built once per engine and region, and only after
//! [`CLEAN_BEFORE_BUILD`] consecutive crossing-free periods (a march through an impacting
//! orbit never pays for it); a failed reference check backs off exponentially. Periods
//! that record segments are always marched cell by cell.

use super::*;

/// Consecutive crossing-free periods before a region's map is built and tried.
const CLEAN_BEFORE_BUILD: u64 = 2;
/// Factor on the sampled matrix bound `a_max` in the deviation bounds.
const BOUND_SAFETY: f64 = 2.0;
/// Largest number of periods between two reference checks after failures.
const MAX_BACKOFF: u32 = 64;

/// The period maps of an engine's regions and the bookkeeping of when to try them.
#[derive(Debug, Clone, Default)]
pub(super) struct PeriodMaps {
    maps: Vec<Option<PeriodMap>>,
    /// `stats.crossings` at the last period start seen.
    seen_crossings: u64,
    /// Crossing-free periods in a row before this one.
    clean: u64,
    /// Periods to wait before the next reference check.
    wait: u32,
    backoff: u32,
    /// Periods marched by a map (diagnostics for tests and benches).
    mapped: u64,
}

impl PeriodMaps {
    /// Periods marched by a map so far.
    pub(super) fn mapped(&self) -> u64 {
        self.mapped
    }
}

/// One region's map at one cell count.
#[derive(Debug, Clone)]
struct PeriodMap {
    /// The engine's cell-count parameter the map was built at.
    n_cells: usize,
    /// Cells in the period (breakpoints included).
    cells: usize,
    /// `Phi`, column-major `m x m`.
    phi: Vec<f64>,
    /// Per boundary of the region: the position row `e_q^T P_k` for `k = 0..=n`, `m` each.
    pos: Vec<Vec<f64>>,
    /// Per boundary: the velocity rows `e_q'^T P_k`.
    vel: Vec<Vec<f64>>,
    /// `|P_k|_inf`, `k = 0..=n`.
    norm: Vec<f64>,
    /// Per boundary: `C`.
    lip: Vec<f64>,
    /// `z*` and the lower bound `L` of every boundary over its period.
    reference: Option<(DVector<f64>, Vec<f64>)>,
}

/// The lowest value on `[0, tau]` of the cubic Hermite interpolant of the end values
/// `d0, d1` and slopes `v0, v1` (the crossing guard's cubic; NaN input may give NaN).
pub(super) fn hermite_lowest(tau: f64, (d0, d1): (f64, f64), (v0, v1): (f64, f64)) -> f64 {
    // H(s) = d0 + v0 s + c2 s^2 + c3 s^3 on [0, tau]
    let c2 = (3.0 * (d1 - d0) / tau - 2.0 * v0 - v1) / tau;
    let c3 = (v0 + v1 - 2.0 * (d1 - d0) / tau) / (tau * tau);
    let h = |s: f64| d0 + s * (v0 + s * (c2 + s * c3));
    let mut lowest = d0.min(d1);
    let mut consider = |s: f64| {
        if s > 0.0 && s < tau {
            lowest = lowest.min(h(s));
        }
    };
    // critical points of H: v0 + 2 c2 s + 3 c3 s^2 = 0
    let (qa, qb, qc) = (3.0 * c3, 2.0 * c2, v0);
    if qa.abs() < 1e-300 {
        if qb != 0.0 {
            consider(-qc / qb);
        }
    } else {
        let disc = qb * qb - 4.0 * qa * qc;
        if disc >= 0.0 {
            let r = disc.sqrt();
            consider((-qb + r) / (2.0 * qa));
            consider((-qb - r) / (2.0 * qa));
        }
    }
    lowest
}

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

fn row_into(p: &[f64], m: usize, i: usize, out: &mut Vec<f64>) {
    out.extend((0..m).map(|j| p[i + j * m]));
}

fn norm_inf(p: &[f64], m: usize) -> f64 {
    (0..m)
        .map(|i| (0..m).map(|j| p[i + j * m].abs()).sum::<f64>())
        .fold(0.0, f64::max)
}

impl<'s, S: PwlSystem + ?Sized> Engine<'s, S> {
    /// Periods marched by the affine period map so far.
    pub fn mapped_periods(&self) -> u64 {
        self.pmaps.mapped()
    }

    /// `out = p q` (column-major `m x m`) with the region's kernel when it has one.
    fn mat_mul(&self, region: Region, p: &[f64], q: &[f64], out: &mut [f64]) {
        let m = self.sys.dim();
        match &self.kernels[region] {
            Some(kern) => kern.mul_mat(p, q, out),
            None => {
                let r = DMatrixView::from_slice(p, m, m) * DMatrixView::from_slice(q, m, m);
                out.copy_from_slice(r.as_slice());
            }
        }
    }

    /// Build `region`'s map at the current cell count.
    fn build_period_map(&mut self, region: Region) -> Result<PeriodMap, FlowError> {
        let (m, n) = (self.sys.dim(), self.grid_cells());
        let mm = m * m;
        for k in 0..n {
            self.ensure_cell(region, k)?;
        }
        let bounds = self.bounds[region].clone();
        let mut p: Vec<f64> = DMatrix::<f64>::identity(m, m).as_slice().to_vec();
        let mut next = vec![0.0; mm];
        let mut pos = vec![Vec::with_capacity((n + 1) * m); bounds.len()];
        let mut vel = vec![Vec::with_capacity((n + 1) * m); bounds.len()];
        let mut norm = Vec::with_capacity(n + 1);
        let a = BOUND_SAFETY * self.a_max;
        let mut lip = vec![0.0f64; bounds.len()];
        for k in 0..=n {
            for (b, bd) in bounds.iter().enumerate() {
                row_into(&p, m, bd.pos, &mut pos[b]);
                row_into(&p, m, bd.vel, &mut vel[b]);
            }
            norm.push(norm_inf(&p, m));
            if k == n {
                for (b, c) in lip.iter_mut().enumerate() {
                    *c = c.max(pos[b][k * m..].iter().map(|x| x.abs()).sum());
                }
                break;
            }
            let (_, tau) = self.cell_span(k);
            let grow = (a * tau).exp_m1() * norm[k];
            for (b, c) in lip.iter_mut().enumerate() {
                let row: f64 = pos[b][k * m..(k + 1) * m].iter().map(|x| x.abs()).sum();
                *c = c.max(row + grow);
            }
            let cell = self.cache[region].as_ref().expect("cached").cell(k, mm);
            self.mat_mul(region, cell, &p, &mut next);
            std::mem::swap(&mut p, &mut next);
        }
        Ok(PeriodMap {
            n_cells: self.n_cells,
            cells: n,
            phi: p,
            pos,
            vel,
            norm,
            lip,
            reference: None,
        })
    }

    /// The lower bound `L` of every boundary of `region` over the period from `z`, or
    /// `None` when some boundary's bound is not positive (a crossing is not excluded).
    fn period_lower_bounds(&self, region: Region, map: &PeriodMap, z: &[f64]) -> Option<Vec<f64>> {
        let m = z.len();
        if z.iter().any(|x| !x.is_finite()) {
            return None;
        }
        let a = BOUND_SAFETY * self.a_max;
        let z_max = z.iter().fold(0.0f64, |s, x| s.max(x.abs()));
        let mut out = Vec::with_capacity(self.bounds[region].len());
        for (b, bd) in self.bounds[region].iter().enumerate() {
            let (pos, vel) = (&map.pos[b], &map.vel[b]);
            let at = |k: usize| {
                (
                    bd.sign * (dot(&pos[k * m..(k + 1) * m], z) - bd.level),
                    bd.sign * dot(&vel[k * m..(k + 1) * m], z),
                )
            };
            let (mut d0, mut v0) = at(0);
            let mut lowest = f64::INFINITY;
            for k in 0..map.cells {
                let (d1, v1) = at(k + 1);
                let (_, tau) = self.cell_span(k);
                let zc = (map.norm[k].max(map.norm[k + 1]) * z_max * (a * tau).exp()).max(1.0);
                let margin = 4.0 * tau.powi(4) / 384.0 * a.powi(4) * zc;
                let low = hermite_lowest(tau, (d0, d1), (v0, v1)) - margin;
                if low.is_nan() || low <= 0.0 {
                    return None;
                }
                lowest = lowest.min(low);
                (d0, v0) = (d1, v1);
            }
            out.push(lowest);
        }
        Some(out)
    }

    /// March the period starting at `st` by the region's map when it is proved
    /// crossing-free (then the period is finished: `st` is on the next section, the
    /// monodromy multiplied by `Phi`), and say whether it did.
    pub(super) fn period_by_map(
        &mut self,
        st: &mut FlowState,
        mono: Option<&mut DMatrix<f64>>,
    ) -> Result<bool, FlowError> {
        let region = st.region;
        let clean = self.stats.crossings == self.pmaps.seen_crossings;
        self.pmaps.seen_crossings = self.stats.crossings;
        if !clean {
            self.pmaps.clean = 0;
            return Ok(false);
        }
        self.pmaps.clean += 1;
        if self.pmaps.maps.len() != self.sys.n_regions() {
            self.pmaps.maps = vec![None; self.sys.n_regions()];
        }
        let n = self.n_cells;
        let mut map = match self.pmaps.maps[region].take() {
            Some(map) if map.n_cells == n => map,
            _ => {
                if self.pmaps.clean <= CLEAN_BEFORE_BUILD {
                    return Ok(false);
                }
                self.build_period_map(region)?
            }
        };
        let proved = match &map.reference {
            Some((z_ref, lows)) => {
                let dz = (&st.z - z_ref).amax();
                map.lip.iter().zip(lows).all(|(c, l)| c * dz < *l)
            }
            None => false,
        };
        let proved = proved || {
            if self.pmaps.wait > 0 {
                self.pmaps.wait -= 1;
                false
            } else {
                match self.period_lower_bounds(region, &map, st.z.as_slice()) {
                    Some(lows) => {
                        map.reference = Some((st.z.clone(), lows));
                        self.pmaps.backoff = 0;
                        true
                    }
                    None => {
                        self.pmaps.backoff = (2 * self.pmaps.backoff).clamp(1, MAX_BACKOFF);
                        self.pmaps.wait = self.pmaps.backoff;
                        false
                    }
                }
            }
        };
        if proved {
            let m = self.sys.dim();
            let mut z1 = DVector::zeros(m);
            match &self.kernels[region] {
                Some(kern) => kern.mul_vec(&map.phi, st.z.as_slice(), z1.as_mut_slice()),
                None => z1.gemv(1.0, &DMatrixView::from_slice(&map.phi, m, m), &st.z, 0.0),
            }
            st.z = z1;
            if let Some(mono) = mono {
                let mut prod = vec![0.0; m * m];
                self.mat_mul(region, &map.phi, mono.as_slice(), &mut prod);
                mono.as_mut_slice().copy_from_slice(&prod);
            }
            st.period_index += 1;
            self.sys
                .set_aux(st.period_index as f64 * self.period, &mut st.z);
            if st.z.iter().any(|v| !v.is_finite()) {
                self.pmaps.maps[region] = Some(map);
                return Err(FlowError::NonFinite {
                    t: st.period_index as f64 * self.period,
                });
            }
            self.stats.periods += 1;
            self.pmaps.mapped += 1;
        }
        self.pmaps.maps[region] = Some(map);
        Ok(proved)
    }
}

#[cfg(test)]
mod tests {
    use super::hermite_lowest;

    /// End values and slopes of `d` on `[0, tau]`.
    fn ends(d: impl Fn(f64) -> f64, v: impl Fn(f64) -> f64, tau: f64) -> ((f64, f64), (f64, f64)) {
        ((d(0.0), d(tau)), (v(0.0), v(tau)))
    }

    #[test]
    fn the_lowest_value_of_a_cubic_is_its_interior_minimum() {
        // a cubic is its own Hermite interpolant: s^3 - s on [0, 1.5] has its minimum
        // -2 / (3 sqrt 3) at s = 1 / sqrt 3
        let (d, v) = ends(|s| s * s * s - s, |s| 3.0 * s * s - 1.0, 1.5);
        let want = -2.0 / (3.0 * 3f64.sqrt());
        assert!((hermite_lowest(1.5, d, v) - want).abs() < 1e-14);
        // a parabola dipping below zero inside [0, 0.8]: (s - 0.4)^2 - 0.01
        let (d, v) = ends(|s| (s - 0.4).powi(2) - 0.01, |s| 2.0 * (s - 0.4), 0.8);
        assert!((hermite_lowest(0.8, d, v) + 0.01).abs() < 1e-14);
        // monotone: the lower end
        let (d, v) = ends(|s| 2.0 - s * s, |s| -2.0 * s, 1.2);
        assert!((hermite_lowest(1.2, d, v) - (2.0 - 1.44)).abs() < 1e-14);
    }
}
