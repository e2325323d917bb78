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

    /// Root of `g(s)` on `[a, b]` (`g(a)`, `g(b)` of opposite signs or zero), with `g`
    /// evaluated on the exact in-cell propagation.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn locate(
        &mut self,
        region: Region,
        phase0: f64,
        z0: &DVector<f64>,
        (a, ga): (f64, f64),
        (b, gb): (f64, f64),
        g: impl Fn(&DVector<f64>) -> f64,
        clearance: usize,
        t_abs: f64,
    ) -> Result<f64, FlowError> {
        if ga == 0.0 {
            return Ok(a);
        }
        if gb == 0.0 {
            return Ok(b);
        }
        let mut zs = z0.clone();
        let mut err = None;
        let mut conv = Convergence {
            x_tol: self.opts.time_tol,
            max_iter: 200,
        };
        // the `roots` crate's regula falsi, not [`crate::root`]: the crossing times of
        // every output were computed with it, and its iterates differ from Illinois'
        let found = roots::find_root_regula_falsi(
            a,
            b,
            |s: f64| {
                if s == a {
                    return ga;
                }
                if s == b {
                    return gb;
                }
                match self.eval(region, phase0, s, z0, &mut zs) {
                    Ok(()) => g(&zs),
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
            clearance,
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
            const NOW: Option<((f64, f64), (f64, f64))> = Some(((0.0, 0.0), (0.0, 0.0)));
            // The cells are short against the fastest oscillation, so d has at most one
            // interior extremum in a cell; where the end velocities say it has one, it is
            // located on the exact flow and its value decides (no shallow excursion is lost).
            let bracket = if on_start {
                // d(0) = 0 and the motion should head inside (v0 > 0)
                if d1 < 0.0 {
                    match self.extremum(region, phase0, t_abs, tau, z0, &bd, v0, v1, zt)? {
                        Some((s, de)) if v0 > 0.0 && de > 0.0 => Some(((s, de), (tau, d1))),
                        _ => NOW, // tangential touch: undo the switch
                    }
                } else if v0 < 0.0 && v1 > 0.0 {
                    match self.extremum(region, phase0, t_abs, tau, z0, &bd, v0, v1, zt)? {
                        Some((_, de)) if de < 0.0 => NOW,
                        _ => None,
                    }
                } else {
                    None
                }
            } else if d0 < 0.0 || (d0 == 0.0 && v0 < 0.0) {
                NOW // starts outside, or on the boundary heading out
            } else if d1 < 0.0 {
                if d0 > 0.0 {
                    Some(((0.0, d0), (tau, d1)))
                } else {
                    match self.extremum(region, phase0, t_abs, tau, z0, &bd, v0, v1, zt)? {
                        Some((s, de)) if de > 0.0 => Some(((s, de), (tau, d1))),
                        _ => NOW,
                    }
                }
            } else if v0 < 0.0 && v1 > 0.0 && self.may_dip(tau, (d0, d1), (v0, v1), z0) {
                match self.extremum(region, phase0, t_abs, tau, z0, &bd, v0, v1, zt)? {
                    Some((s, de)) if de < 0.0 => Some(((0.0, d0), (s, de))),
                    _ => None,
                }
            } else {
                None
            };
            let Some(((a, ga), (b, gb))) = bracket else {
                continue;
            };
            if a >= limit {
                continue;
            }
            let s = if b == 0.0 {
                0.0
            } else {
                self.locate(
                    region,
                    phase0,
                    z0,
                    (a, ga),
                    (b, gb),
                    |z| bd.d(z),
                    bd.clearance,
                    t_abs,
                )?
            };
            if s < limit || best.is_none() {
                *best = Some((s, bd));
            }
        }
        Ok(())
    }

    /// The interior extremum of `d` where `d'` changes sign between the cell ends:
    /// `(s, d(s))`, or `None` when the end velocities do not bracket one.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn extremum(
        &mut self,
        region: Region,
        phase0: f64,
        t_abs: f64,
        tau: f64,
        z0: &DVector<f64>,
        bd: &Boundary,
        v0: f64,
        v1: f64,
        zt: &mut DVector<f64>,
    ) -> Result<Option<(f64, f64)>, FlowError> {
        if v0 * v1 >= 0.0 {
            return Ok(None);
        }
        let s = self.locate(
            region,
            phase0,
            z0,
            (0.0, v0),
            (tau, v1),
            |z| bd.dd(z),
            bd.clearance,
            t_abs,
        )?;
        self.eval(region, phase0, s, z0, zt)?;
        Ok(Some((s, bd.d(zt))))
    }
}
