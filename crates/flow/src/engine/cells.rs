//! The cells of one period: the cell count chosen from the tolerance, each region's
//! cell propagators (computed on first use, cached, handed on as [`Propagators`]), and
//! evaluation of the exact in-cell flow.

use super::*;

impl<'s, S: PwlSystem + ?Sized> Engine<'s, S> {
    /// The affine kernel of `region` when the system offers a split that reproduces
    /// [`PwlSystem::matrix`] (checked at 3 phases to 1e-13 relative) and the order is 6.
    pub(super) fn region_kernel(&self, region: Region) -> Option<Box<dyn CellKernel>> {
        if self.opts.order != MagnusOrder::Six {
            return None;
        }
        let m = self.sys.dim();
        let (mut a0, mut a1, mut a) = (
            DMatrix::zeros(m, m),
            DMatrix::zeros(m, m),
            DMatrix::zeros(m, m),
        );
        if !self.sys.affine_parts(region, &mut a0, &mut a1) {
            return None;
        }
        for i in 0..3 {
            let t = self.period * (i as f64 + 0.37) / 3.0;
            self.sys.matrix(region, t, &mut a);
            let c = self.sys.affine_coefficient(t);
            let off = a0
                .iter()
                .zip(a1.iter())
                .zip(a.iter())
                .map(|((x0, x1), x)| (x0 + x1 * c - x).abs())
                .fold(0.0, f64::max);
            if off > 1e-13 * (1.0 + a.amax()) {
                return None;
            }
        }
        affine_kernel(&a0, &a1)
    }

    /// The Gauss nodes' coefficients of the affine split on `[t0, t0 + h]`.
    pub(super) fn node_coefficients(&self, t0: f64, h: f64) -> [f64; 3] {
        let s = 15f64.sqrt() / 10.0;
        [t0 + (0.5 - s) * h, t0 + 0.5 * h, t0 + (0.5 + s) * h]
            .map(|t| self.sys.affine_coefficient(t))
    }

    /// `self.cell = exp(Omega)` of one step `[t0, t0 + h]` in `region`.
    pub(super) fn step_exp(&mut self, region: Region, t0: f64, h: f64) -> Result<(), FlowError> {
        if let Some(k) = &self.kernels[region] {
            return k.propagator(h, self.node_coefficients(t0, h), self.cell.as_mut_slice());
        }
        omega(
            self.sys,
            region,
            t0,
            h,
            self.opts.order,
            &mut self.mw,
            &mut self.om,
        );
        self.cell = expm(&self.om)?;
        Ok(())
    }

    /// `mono = self.cell * mono` without allocating.
    pub(super) fn left_multiply(&mut self, mono: &mut DMatrix<f64>) {
        match &self.kernels[0] {
            Some(k) => k.mul_mat(
                self.cell.as_slice(),
                mono.as_slice(),
                self.prod.as_mut_slice(),
            ),
            None => self.prod.gemm(1.0, &self.cell, mono, 0.0),
        }
        std::mem::swap(mono, &mut self.prod);
    }

    pub(super) fn set_cells(&mut self, n: usize) {
        self.n_cells = n;
        self.h = self.period / n as f64;
        self.grid = self.grid_of(n, 1);
        self.cache.iter_mut().for_each(|c| *c = None);
    }

    /// The cell boundaries for the count parameter `n` with breakpoints (empty without):
    /// each piece between breakpoints (cyclically, so the period's start is one) is cut
    /// into `2 max(1, ceil(n L / 2T)) / halve` equal cells, so that `halve = 2` gives
    /// exactly every other boundary of `halve = 1` (the Richardson pair).
    pub(super) fn grid_of(&self, n: usize, halve: usize) -> Vec<f64> {
        if self.breaks.is_empty() {
            return Vec::new();
        }
        let mut edges = Vec::with_capacity(self.breaks.len() + 2);
        if self.breaks[0] > 0.0 {
            edges.push(0.0);
        }
        edges.extend_from_slice(&self.breaks);
        edges.push(self.period);
        let mut grid = Vec::new();
        for w in edges.windows(2) {
            let (a, b) = (w[0], w[1]);
            let share = (n as f64 * (b - a) / (2.0 * self.period)).ceil().max(1.0) as usize;
            let cells = 2 * share / halve;
            let h = (b - a) / cells as f64;
            grid.extend((0..cells).map(|i| a + i as f64 * h));
        }
        grid.push(self.period);
        grid
    }

    /// The cell count for `tol`: at least the oscillation floor, and enough that the
    /// estimated error of the one-period propagator of the region where every clearance
    /// is in drive contact (the time-varying one) is below `tol`. The estimate is global:
    /// the products over `n` and over `n / 2` cells differ by `(2^p - 1)` times the error
    /// at `n` in the asymptotic range (order `p`); [`RICHARDSON_SAFETY`] times that
    /// Richardson estimate must be below `tol`. The count is predicted from the order,
    /// then verified. The search starts at `hint` when given (see [`Engine::new_near`]),
    /// else at the floor; the `n`-cell product is taken from the cache (with `held`'s
    /// cells at that count), so the engine is left at the returned count with those cells.
    pub(super) fn choose_cells(
        &mut self,
        hint: Option<usize>,
        mut held: Option<Propagators>,
    ) -> Result<usize, FlowError> {
        let osc = self.period * self.sys.max_frequency() / (2.0 * std::f64::consts::PI);
        let floor = osc * self.opts.cells_per_oscillation as f64;
        if self.sys.is_time_invariant() {
            let floor = ceil_count_capped(
                floor,
                "cells per period (oscillation floor)",
                self.opts.max_cells,
            )?;
            return Ok(floor.max(8).min(self.opts.max_cells));
        }
        let floor = ceil_count(
            floor,
            "cells per period (oscillation floor)",
            self.opts.max_cells,
        )?
        .max(8);
        let region = crate::system::uniform_region(self.sys.clearances().len(), DRIVE);
        let p = self.opts.order.as_u32() as f64;
        let even = |n: usize| n.saturating_add(n % 2);
        let max = self.opts.max_cells - self.opts.max_cells % 2;
        let mut n = even(hint.unwrap_or(floor).max(floor)).min(max);
        // a verified count above the hint's prediction, with its cells, to fall back to
        let mut verified: Option<(usize, Propagators)> = None;
        for _ in 0..32 {
            self.set_cells(n);
            if let Some(h) = held.take() {
                if h.n_cells == self.grid_cells() {
                    self.reuse_propagators(h);
                } else {
                    held = Some(h);
                }
            }
            let fine = self.cached_period_product(region)?;
            let coarse = self.period_product(region, n / 2)?;
            let scale = fine.amax().max(1.0);
            // Both products carry rounding that grows like a random walk over the cell
            // products; a difference at that level resolves no truncation error.
            let cells = self.grid_cells();
            let rounding = 4.0 * f64::EPSILON * ((cells + cells / 2) as f64).sqrt();
            let diff = ((&fine - &coarse).amax() / scale - rounding).max(0.0);
            let err = RICHARDSON_SAFETY * diff / (2f64.powf(p) - 1.0);
            // global error ~ n^-p: aim 20% below the tolerance
            let predicted = n as f64 * (err / (0.8 * self.opts.tol)).powf(1.0 / p);
            if err <= self.opts.tol {
                let lower = ceil_count_capped(predicted, "cells per period", max)?;
                let lower = even(lower.max(floor)).min(max);
                if hint.is_some() && verified.is_none() && 10 * lower < 9 * n {
                    verified = Some((n, self.take_propagators()));
                    n = lower;
                    continue;
                }
                return Ok(n);
            }
            if let Some((nv, props)) = verified.take() {
                self.set_cells(nv);
                self.reuse_propagators(props);
                return Ok(nv);
            }
            if n >= max {
                return Err(FlowError::ToleranceNotReached {
                    tol: self.opts.tol,
                    cells: n,
                    change: err,
                });
            }
            // at least 10% more cells
            let predicted = ceil_count_capped(predicted, "cells per period", max)?;
            n = even(predicted.max(n + n / 10 + 1)).min(max);
        }
        Ok(n)
    }

    /// The one-period propagator of `region` from the engine's cells, computing (and
    /// caching) those not there; the same products as [`Engine::period_product`] at the
    /// engine's count.
    pub(super) fn cached_period_product(
        &mut self,
        region: Region,
    ) -> Result<DMatrix<f64>, FlowError> {
        let m = self.sys.dim();
        let mm = m * m;
        let mut mono = DMatrix::identity(m, m);
        for k in 0..self.grid_cells() {
            self.ensure_cell(region, k)?;
            let p = self.cache[region].as_ref().expect("cached").cell(k, mm);
            match &self.kernels[region] {
                Some(kern) => kern.mul_mat(p, mono.as_slice(), self.prod.as_mut_slice()),
                None => self
                    .prod
                    .gemm(1.0, &DMatrixView::from_slice(p, m, m), &mono, 0.0),
            }
            std::mem::swap(&mut mono, &mut self.prod);
        }
        Ok(mono)
    }

    /// The one-period propagator of `region` from `n` equal cells (not cached).
    pub(super) fn period_product(
        &mut self,
        region: Region,
        n: usize,
    ) -> Result<DMatrix<f64>, FlowError> {
        let m = self.sys.dim();
        let mut mono = DMatrix::identity(m, m);
        if self.breaks.is_empty() {
            let h = self.period / n as f64;
            for k in 0..n {
                self.step_exp(region, k as f64 * h, h)?;
                self.left_multiply(&mut mono);
            }
        } else {
            // the coarse half of the engine's grid (made for `2 n`)
            let grid = self.grid_of(2 * n, 2);
            for w in grid.windows(2) {
                self.step_exp(region, w[0], w[1] - w[0])?;
                self.left_multiply(&mut mono);
            }
        }
        Ok(mono)
    }

    /// Detach the cell propagators computed so far; the engine computes them again on
    /// demand.
    pub fn take_propagators(&mut self) -> Propagators {
        let empty = vec![None; self.cache.len()];
        Propagators {
            n_cells: self.grid_cells(),
            dim: self.sys.dim(),
            cells: std::mem::replace(&mut self.cache, empty),
        }
    }

    /// Use propagators detached from an engine of the same system and options (the
    /// caller's promise: they are not checked entry by entry). Returns false, and
    /// changes nothing, when their cell count, dimension or region count differs.
    pub fn reuse_propagators(&mut self, p: Propagators) -> bool {
        if p.n_cells != self.grid_cells()
            || p.dim != self.sys.dim()
            || p.cells.len() != self.cache.len()
        {
            return false;
        }
        let mm = p.dim * p.dim;
        for (mine, theirs) in self.cache.iter_mut().zip(p.cells) {
            match (mine.as_mut(), theirs) {
                (None, theirs) => *mine = theirs,
                // a shared region is complete on either side
                (Some(m), Some(t)) if !m.shared && !t.shared => {
                    for (k, &filled) in t.filled.iter().enumerate() {
                        if filled && !m.filled[k] {
                            m.slot_mut(k, mm).copy_from_slice(t.cell(k, mm));
                            m.filled[k] = true;
                        }
                    }
                }
                _ => {}
            }
        }
        true
    }

    /// Compute the propagator of cell `k` of `region` unless it is there.
    pub(super) fn ensure_cell(&mut self, region: Region, k: usize) -> Result<(), FlowError> {
        if self.cache[region].as_ref().is_some_and(|c| c.is_filled(k)) {
            return Ok(());
        }
        let (m, n) = (self.sys.dim(), self.grid_cells());
        let mm = m * m;
        // a time-invariant region of equal cells: every cell has the same propagator
        let shared = self.grid.is_empty()
            && self.kernels[region]
                .as_ref()
                .is_some_and(|k| k.is_constant());
        let (t0, h) = self.cell_span(k);
        let (t0, slot) = if shared { (0.0, 0) } else { (t0, k) };
        let c = self.kernels[region]
            .as_ref()
            .map(|_| self.node_coefficients(t0, h));
        if c.is_none() {
            self.step_exp(region, t0, h)?;
        }
        let rc = self.cache[region].get_or_insert_with(|| RegionCells {
            data: Vec::with_capacity(if shared { mm } else { n * mm }),
            filled: vec![false; if shared { 1 } else { n }],
            shared,
        });
        let out = rc.slot_mut(slot, mm);
        match (&self.kernels[region], c) {
            (Some(kern), Some(c)) => kern.propagator(h, c, out)?,
            _ => out.copy_from_slice(self.cell.as_slice()),
        }
        rc.filled[slot] = true;
        self.stats.propagators += 1;
        Ok(())
    }

    /// The cell propagators of `region` (augmented), computed on first use; owned
    /// copies (an inspection interface).
    ///
    /// # Errors
    /// A failed matrix exponential.
    pub fn cell_propagators(&mut self, region: Region) -> Result<Vec<DMatrix<f64>>, FlowError> {
        for k in 0..self.grid_cells() {
            self.ensure_cell(region, k)?;
        }
        let m = self.sys.dim();
        Ok(self.cache[region].as_ref().map_or_else(Vec::new, |c| {
            (0..self.grid_cells())
                .map(|k| DMatrix::from_column_slice(m, m, c.cell(k, m * m)))
                .collect()
        }))
    }

    /// Whether `region` runs on a fixed-size affine kernel (its matrix is
    /// `A0 + c(t) A1` with the system's checked [`PwlSystem::affine_parts`]).
    pub fn is_affine(&self, region: Region) -> bool {
        self.kernels[region].is_some()
    }

    /// `z(phase0 + tau)` from `z0` at `phase0`, staying in `region` (one Magnus step).
    ///
    /// # Errors
    /// A failed exponential.
    pub fn eval(
        &mut self,
        region: Region,
        phase0: f64,
        tau: f64,
        z0: &DVector<f64>,
        out: &mut DVector<f64>,
    ) -> Result<(), FlowError> {
        self.stats.in_cell_evals += 1;
        if tau == 0.0 {
            out.copy_from(z0);
            return Ok(());
        }
        if let Some(k) = &self.kernels[region] {
            return k.apply(
                tau,
                self.node_coefficients(phase0, tau),
                z0.as_slice(),
                out.as_mut_slice(),
            );
        }
        omega(
            self.sys,
            region,
            phase0,
            tau,
            self.opts.order,
            &mut self.mw,
            &mut self.om,
        );
        expmv(&self.om, z0, out, &mut self.ev)
    }
}
