//! The event-driven engine: per-region cell propagators reused every period, boundary
//! crossings detected with an interior-extremum guard and located with `roots`, region
//! switches, saltation, and the monodromy matrix.

use crate::count::{ceil_count, ceil_count_capped};
use crate::expm::{expm, expmv, ExpmvWork};
use crate::kernel::{affine_kernel, CellKernel};
use crate::magnus::{omega, MagnusOrder, MagnusWork};
use crate::options::FlowOptions;
use crate::system::{state_of, with_state, PwlSystem, Region, BACK, DRIVE, FREE};
use crate::FlowError;
use nalgebra::{DMatrix, DMatrixView, DVector};
use serde::{Deserialize, Serialize};

/// The state of a trajectory on the Poincaré section `t = period_index * T`.
#[derive(Debug, Clone, PartialEq)]
pub struct FlowState {
    /// Augmented state `[x; aux]`.
    pub z: DVector<f64>,
    /// The region the state is in.
    pub region: Region,
    /// Which period starts here: `t = period_index * T`.
    pub period_index: i64,
}

/// One boundary crossing.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Crossing {
    /// Absolute time.
    pub t: f64,
    /// Index of the clearance.
    pub clearance: usize,
    /// Contact state before (-1 back, 0 separated, +1 drive).
    pub from: i8,
    /// Contact state after.
    pub to: i8,
    /// Velocity of the clearance coordinate at the crossing.
    pub velocity: f64,
}

/// A piece of trajectory inside one region and one cell: `z(t0 + s)` for `s` in `[0, tau]`.
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    /// Region of the piece.
    pub region: Region,
    /// Absolute start time.
    pub t0: f64,
    /// Start time within the period.
    pub phase0: f64,
    /// Length.
    pub tau: f64,
    /// State at the start.
    pub z0: DVector<f64>,
}

/// What to record while advancing.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Record {
    /// Keep every [`Segment`] (for measures and time histories).
    pub segments: bool,
    /// Accumulate the augmented monodromy matrix.
    pub monodromy: bool,
}

/// What one call to [`Engine::advance`] produced.
#[derive(Debug, Clone, Default)]
pub struct Advance {
    /// Every crossing, in time order.
    pub crossings: Vec<Crossing>,
    /// The segments, when asked for.
    pub segments: Vec<Segment>,
    /// The augmented state-transition matrix over the advance, when asked for.
    pub monodromy: Option<DMatrix<f64>>,
}

/// Counters.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct FlowStats {
    /// Periods advanced.
    pub periods: u64,
    /// Crossings located.
    pub crossings: u64,
    /// In-cell propagations (root-finder evaluations and partial cells).
    pub in_cell_evals: u64,
    /// Cell propagators computed (cache fills).
    pub propagators: u64,
}

/// Cell propagators detached from an engine ([`Engine::take_propagators`]), to be
/// handed to a later engine of the same system and options
/// ([`Engine::reuse_propagators`]) instead of being computed again.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Propagators {
    n_cells: usize,
    dim: usize,
    cells: Vec<Option<RegionCells>>,
}

/// The cell propagators of one region, each computed on first use (a trajectory that
/// spends part of the period in another region never pays for the cells it skips),
/// stored contiguously (column-major, cell after cell) so that no cell allocates.
#[derive(Debug, Clone, PartialEq)]
struct RegionCells {
    /// Up to `n * m * m` entries, or `m * m` for a time-invariant region (every cell
    /// equal); grown to the highest cell computed (cells never used are never written).
    data: Vec<f64>,
    /// Per cell (one flag when `shared`).
    filled: Vec<bool>,
    /// One matrix stands for every cell.
    shared: bool,
}

impl RegionCells {
    fn cell(&self, k: usize, mm: usize) -> &[f64] {
        let k = if self.shared { 0 } else { k };
        &self.data[k * mm..(k + 1) * mm]
    }
    fn is_filled(&self, k: usize) -> bool {
        self.filled[if self.shared { 0 } else { k }]
    }
    /// The storage of cell `k` (`k = 0` when shared), grown to hold it.
    fn slot_mut(&mut self, k: usize, mm: usize) -> &mut [f64] {
        if self.data.len() < (k + 1) * mm {
            self.data.resize((k + 1) * mm, 0.0);
        }
        &mut self.data[k * mm..(k + 1) * mm]
    }
}

impl Propagators {
    /// Cells per period they were computed for.
    pub fn n_cells(&self) -> usize {
        self.n_cells
    }
}

/// The integrator for one system and one set of options.
pub struct Engine<'s, S: PwlSystem + ?Sized> {
    sys: &'s S,
    opts: FlowOptions,
    n_cells: usize,
    h: f64,
    period: f64,
    cache: Vec<Option<RegionCells>>,
    mw: MagnusWork,
    om: DMatrix<f64>,
    ev: ExpmvWork,
    stats: FlowStats,
    /// Bound on `|A_s(t)|_inf` over regions and phases: sizes the Hermite guard margin.
    a_max: f64,
    /// The boundaries of each region.
    bounds: Vec<Vec<Boundary>>,
    /// Scratch state for the crossing search.
    scratch: DVector<f64>,
    /// Fixed-size one-commutator kernels of the regions of an affine system (order 6).
    kernels: Vec<Option<Box<dyn CellKernel>>>,
    /// Scratch matrices: a cell exponential and a monodromy product.
    cell: DMatrix<f64>,
    prod: DMatrix<f64>,
    salt: Salt,
}

/// Scratch of the saltation: a region matrix (then the saltation matrix) and the two
/// fields.
struct Salt {
    a: DMatrix<f64>,
    f_from: DVector<f64>,
    jump: DVector<f64>,
}

/// One boundary of one clearance, as seen from a region: `d(z) >= 0` inside.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Boundary {
    clearance: usize,
    pos: usize,
    vel: usize,
    /// `d = sign * (q - level)`.
    sign: f64,
    level: f64,
    to: i8,
}

impl Boundary {
    fn d(&self, z: &DVector<f64>) -> f64 {
        self.sign * (z[self.pos] - self.level)
    }
    fn dd(&self, z: &DVector<f64>) -> f64 {
        self.sign * z[self.vel]
    }
}

struct Convergence {
    x_tol: f64,
    max_iter: usize,
}

impl roots::Convergency<f64> for Convergence {
    fn is_root_found(&mut self, y: f64) -> bool {
        y == 0.0
    }
    fn is_converged(&mut self, x1: f64, x2: f64) -> bool {
        (x1 - x2).abs() <= self.x_tol
    }
    fn is_iteration_limit_reached(&mut self, iter: usize) -> bool {
        iter >= self.max_iter
    }
}

/// Factor on the Richardson estimate of the one-period error: room for a ratio of
/// successive errors below `2^p` before the asymptotic range (measured ratios 52-76
/// for order 6 in the tests).
const RICHARDSON_SAFETY: f64 = 4.0;

impl<'s, S: PwlSystem + ?Sized> Engine<'s, S> {
    /// An engine for `sys`; chooses the cell count from `opts.tol`.
    ///
    /// # Errors
    /// Invalid options, or a tolerance that no allowed cell count reaches.
    pub fn new(sys: &'s S, opts: FlowOptions) -> Result<Self, FlowError> {
        let mut e = Self::uncelled(sys, opts)?;
        let n = match e.opts.cells {
            Some(n) => n,
            None => e.choose_cells(None, None)?,
        };
        e.set_cells(n);
        e.stats = FlowStats::default();
        Ok(e)
    }

    /// An engine like [`Engine::new`] whose cell-count search starts from `hint` (the count
    /// chosen at a nearby parameter value) instead of the oscillation floor, and whose
    /// Richardson fine product takes the cells of `held` (propagators of this system and
    /// options at the hinted count, e.g. of the last propagation at this parameter value)
    /// instead of computing them again. The count it returns meets `opts.tol` by the same
    /// estimate as `new`; a hint that over-resolves (by more than 10%) is lowered once to
    /// the count the estimate predicts, kept only if it verifies. Unlike `new`, the engine
    /// keeps the drive-contact cells of the verified product (and `held`'s other regions).
    ///
    /// # Errors
    /// As [`Engine::new`].
    pub fn new_near(
        sys: &'s S,
        opts: FlowOptions,
        hint: usize,
        held: Option<Propagators>,
    ) -> Result<Self, FlowError> {
        let mut e = Self::uncelled(sys, opts)?;
        match e.opts.cells {
            Some(n) => e.set_cells(n),
            None => {
                let n = e.choose_cells(Some(hint), held)?;
                if n != e.n_cells {
                    e.set_cells(n);
                }
            }
        }
        Ok(e)
    }

    /// Everything of an engine but its cell count (one cell per period, no cache).
    fn uncelled(sys: &'s S, opts: FlowOptions) -> Result<Self, FlowError> {
        opts.validate()?;
        let m = sys.dim();
        let period = sys.period();
        if !(period.is_finite() && period > 0.0) {
            return Err(FlowError::InvalidOption {
                name: "period",
                why: format!("period must be finite and > 0, got {period}"),
            });
        }
        let mut e = Self {
            sys,
            n_cells: 1,
            h: period,
            period,
            cache: vec![None; sys.n_regions()],
            mw: MagnusWork::new(m),
            om: DMatrix::zeros(m, m),
            ev: ExpmvWork::new(m),
            opts,
            stats: FlowStats::default(),
            a_max: 0.0,
            bounds: Vec::new(),
            scratch: DVector::zeros(m),
            kernels: Vec::new(),
            cell: DMatrix::zeros(m, m),
            prod: DMatrix::zeros(m, m),
            salt: Salt {
                a: DMatrix::zeros(m, m),
                f_from: DVector::zeros(m),
                jump: DVector::zeros(m),
            },
        };
        e.kernels = (0..sys.n_regions()).map(|r| e.region_kernel(r)).collect();
        e.a_max = e.matrix_bound();
        e.bounds = (0..sys.n_regions())
            .map(|r| e.region_boundaries(r))
            .collect();
        Ok(e)
    }

    /// The affine kernel of `region` when the system offers a split that reproduces
    /// [`PwlSystem::matrix`] (checked at 3 phases to 1e-13 relative) and the order is 6.
    fn region_kernel(&self, region: Region) -> Option<Box<dyn CellKernel>> {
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
    fn node_coefficients(&self, t0: f64, h: f64) -> [f64; 3] {
        let s = 15f64.sqrt() / 10.0;
        [t0 + (0.5 - s) * h, t0 + 0.5 * h, t0 + (0.5 + s) * h]
            .map(|t| self.sys.affine_coefficient(t))
    }

    /// `self.cell = exp(Omega)` of one step `[t0, t0 + h]` in `region`.
    fn step_exp(&mut self, region: Region, t0: f64, h: f64) -> Result<(), FlowError> {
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
    fn left_multiply(&mut self, mono: &mut DMatrix<f64>) {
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

    /// `max |A_s(t)|_inf` over the regions and 16 phases; from the affine split (checked
    /// against [`PwlSystem::matrix`] in [`Self::region_kernel`]) when every region has a
    /// kernel, which saves evaluating the system's matrices.
    fn matrix_bound(&self) -> f64 {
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
    fn may_dip(
        &self,
        tau: f64,
        (d0, d1): (f64, f64),
        (v0, v1): (f64, f64),
        z0: &DVector<f64>,
    ) -> bool {
        let margin = 4.0 * tau.powi(4) / 384.0 * self.a_max.powi(4) * z0.amax().max(1.0);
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
        lowest.is_nan() || lowest <= margin
    }

    fn set_cells(&mut self, n: usize) {
        self.n_cells = n;
        self.h = self.period / n as f64;
        self.cache.iter_mut().for_each(|c| *c = None);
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
    fn choose_cells(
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
                if h.n_cells == n {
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
            let rounding = 4.0 * f64::EPSILON * ((n + n / 2) as f64).sqrt();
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
    fn cached_period_product(&mut self, region: Region) -> Result<DMatrix<f64>, FlowError> {
        let m = self.sys.dim();
        let mm = m * m;
        let mut mono = DMatrix::identity(m, m);
        for k in 0..self.n_cells {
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
    fn period_product(&mut self, region: Region, n: usize) -> Result<DMatrix<f64>, FlowError> {
        let m = self.sys.dim();
        let h = self.period / n as f64;
        let mut mono = DMatrix::identity(m, m);
        for k in 0..n {
            self.step_exp(region, k as f64 * h, h)?;
            self.left_multiply(&mut mono);
        }
        Ok(mono)
    }

    /// Detach the cell propagators computed so far; the engine computes them again on
    /// demand.
    pub fn take_propagators(&mut self) -> Propagators {
        let empty = vec![None; self.cache.len()];
        Propagators {
            n_cells: self.n_cells,
            dim: self.sys.dim(),
            cells: std::mem::replace(&mut self.cache, empty),
        }
    }

    /// Use propagators detached from an engine of the same system and options (the
    /// caller's promise: they are not checked entry by entry). Returns false, and
    /// changes nothing, when their cell count, dimension or region count differs.
    pub fn reuse_propagators(&mut self, p: Propagators) -> bool {
        if p.n_cells != self.n_cells || p.dim != self.sys.dim() || p.cells.len() != self.cache.len()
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

    /// Cells per period.
    pub fn n_cells(&self) -> usize {
        self.n_cells
    }

    /// The options in force.
    pub fn options(&self) -> &FlowOptions {
        &self.opts
    }

    /// Counters so far.
    pub fn stats(&self) -> FlowStats {
        self.stats
    }

    /// The system.
    pub fn system(&self) -> &'s S {
        self.sys
    }

    /// A state on the section `t = period_index * T` from a physical state `x`.
    ///
    /// # Errors
    /// [`FlowError::DimensionMismatch`] or [`FlowError::NonFinite`].
    pub fn state(&self, x: &[f64], period_index: i64) -> Result<FlowState, FlowError> {
        let n = self.sys.n_phys();
        if x.len() != n {
            return Err(FlowError::DimensionMismatch {
                expected: n,
                found: x.len(),
            });
        }
        if x.iter().any(|v| !v.is_finite()) {
            return Err(FlowError::NonFinite {
                t: period_index as f64 * self.period,
            });
        }
        let mut z = DVector::zeros(self.sys.dim());
        z.rows_mut(0, n).copy_from_slice(x);
        self.sys.set_aux(period_index as f64 * self.period, &mut z);
        Ok(FlowState {
            z,
            region: self.sys.region_of(x),
            period_index,
        })
    }

    /// Compute the propagator of cell `k` of `region` unless it is there.
    fn ensure_cell(&mut self, region: Region, k: usize) -> Result<(), FlowError> {
        if self.cache[region].as_ref().is_some_and(|c| c.is_filled(k)) {
            return Ok(());
        }
        let (m, n) = (self.sys.dim(), self.n_cells);
        let mm = m * m;
        // a time-invariant region: every cell has the same propagator
        let shared = self.kernels[region]
            .as_ref()
            .is_some_and(|k| k.is_constant());
        let (t0, slot) = if shared {
            (0.0, 0)
        } else {
            (k as f64 * self.h, k)
        };
        let h = self.h;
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
        for k in 0..self.n_cells {
            self.ensure_cell(region, k)?;
        }
        let m = self.sys.dim();
        Ok(self.cache[region].as_ref().map_or_else(Vec::new, |c| {
            (0..self.n_cells)
                .map(|k| DMatrix::from_column_slice(m, m, c.cell(k, m * m)))
                .collect()
        }))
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

    fn region_boundaries(&self, region: Region) -> Vec<Boundary> {
        let mut out = Vec::new();
        let n = self.sys.n_phys() / 2;
        for (j, c) in self.sys.clearances().iter().enumerate() {
            let (pos, vel, b) = (c.coord, n + c.coord, c.half_gap);
            let mk = |sign, level, to| Boundary {
                clearance: j,
                pos,
                vel,
                sign,
                level,
                to,
            };
            match state_of(region, j) {
                DRIVE => out.push(mk(1.0, b, FREE)),
                BACK => out.push(mk(-1.0, -b, FREE)),
                _ => {
                    out.push(mk(-1.0, b, DRIVE));
                    out.push(mk(1.0, -b, BACK));
                }
            }
        }
        out
    }

    /// Root of `g(s)` on `[a, b]` (`g(a)`, `g(b)` of opposite signs or zero), with `g`
    /// evaluated on the exact in-cell propagation.
    #[allow(clippy::too_many_arguments)]
    fn locate(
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
    fn earliest_crossing(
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
    fn earliest_into(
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
    fn extremum(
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

    /// `mono = S mono` with the saltation matrix at a switch `from -> to` at
    /// `(phase, z)`: `S = I + (f_to - f_from) n^T / (n^T f_from)`, the identity (left
    /// out) for a continuous field. Works in the engine's scratch buffers.
    #[allow(clippy::too_many_arguments)]
    fn apply_saltation(
        &mut self,
        from: Region,
        to: Region,
        phase: f64,
        z: &DVector<f64>,
        bd: &Boundary,
        t_abs: f64,
        mono: &mut DMatrix<f64>,
    ) -> Result<(), FlowError> {
        let Salt { a, f_from, jump } = &mut self.salt;
        self.sys.matrix(from, phase, a);
        f_from.gemv(1.0, a, z, 0.0);
        self.sys.matrix(to, phase, a);
        jump.gemv(1.0, a, z, 0.0);
        *jump -= &*f_from;
        if jump.amax() <= 1e-13 * f_from.amax().max(1.0) {
            return Ok(());
        }
        let v = f_from[bd.pos];
        if v.abs() < 1e-300 {
            return Err(FlowError::TangentialSaltation {
                clearance: bd.clearance,
                t: t_abs,
            });
        }
        a.fill_with_identity();
        for i in 0..a.nrows() {
            a[(i, bd.pos)] += jump[i] / v;
        }
        self.prod.gemm(1.0, a, mono, 0.0);
        std::mem::swap(mono, &mut self.prod);
        Ok(())
    }

    /// Advance `st` by `periods` whole periods.
    ///
    /// # Errors
    /// Non-finite states, a crossing that cannot be located, chattering, exponential
    /// overflow.
    pub fn advance(
        &mut self,
        st: &mut FlowState,
        periods: usize,
        rec: Record,
    ) -> Result<Advance, FlowError> {
        if st.z.len() != self.sys.dim() {
            return Err(FlowError::DimensionMismatch {
                expected: self.sys.dim(),
                found: st.z.len(),
            });
        }
        let m = self.sys.dim();
        let mm = m * m;
        let mut out = Advance {
            monodromy: rec.monodromy.then(|| DMatrix::identity(m, m)),
            ..Advance::default()
        };
        let mut z1 = DVector::zeros(m);
        let mut zc = DVector::zeros(m);
        for _ in 0..periods {
            let base = st.period_index as f64 * self.period;
            let crossings_at_start = out.crossings.len();
            for k in 0..self.n_cells {
                let cell_start = k as f64 * self.h;
                let cell_end = if k + 1 == self.n_cells {
                    self.period
                } else {
                    (k + 1) as f64 * self.h
                };
                let mut phase = cell_start;
                let mut just_crossed = None;
                loop {
                    let tau = cell_end - phase;
                    let full = phase == cell_start;
                    if full {
                        self.ensure_cell(st.region, k)?;
                        let p = self.cache[st.region].as_ref().expect("cached").cell(k, mm);
                        match &self.kernels[st.region] {
                            Some(kern) => kern.mul_vec(p, st.z.as_slice(), z1.as_mut_slice()),
                            None => z1.gemv(1.0, &DMatrixView::from_slice(p, m, m), &st.z, 0.0),
                        }
                    } else {
                        self.eval(st.region, phase, tau, &st.z, &mut z1)?;
                    }
                    let hit = if self.bounds[st.region].is_empty() {
                        None
                    } else {
                        self.earliest_crossing(
                            st.region,
                            phase,
                            base + phase,
                            tau,
                            &st.z,
                            &z1,
                            just_crossed,
                        )?
                    };
                    let step = hit.map_or(tau, |(s, _)| s);
                    if rec.segments && step > 0.0 {
                        out.segments.push(Segment {
                            region: st.region,
                            t0: base + phase,
                            phase0: phase,
                            tau: step,
                            z0: st.z.clone(),
                        });
                    }
                    let Some((s, bd)) = hit else {
                        if let Some(mono) = out.monodromy.as_mut() {
                            if full {
                                let p = self.cache[st.region].as_ref().expect("cached").cell(k, mm);
                                match &self.kernels[st.region] {
                                    Some(kern) => {
                                        kern.mul_mat(p, mono.as_slice(), self.prod.as_mut_slice())
                                    }
                                    None => self.prod.gemm(
                                        1.0,
                                        &DMatrixView::from_slice(p, m, m),
                                        mono,
                                        0.0,
                                    ),
                                }
                                std::mem::swap(mono, &mut self.prod);
                            } else {
                                self.step_exp(st.region, phase, tau)?;
                                self.left_multiply(mono);
                            }
                        }
                        std::mem::swap(&mut st.z, &mut z1);
                        break;
                    };
                    // move to the crossing
                    self.eval(st.region, phase, s, &st.z, &mut zc)?;
                    if let Some(mono) = out.monodromy.as_mut() {
                        if s > 0.0 {
                            self.step_exp(st.region, phase, s)?;
                            self.left_multiply(mono);
                        }
                    }
                    let from = st.region;
                    let to = with_state(from, bd.clearance, bd.to);
                    let t_cross = base + phase + s;
                    if let Some(mono) = out.monodromy.as_mut() {
                        self.apply_saltation(from, to, phase + s, &zc, &bd, t_cross, mono)?;
                    }
                    out.crossings.push(Crossing {
                        t: t_cross,
                        clearance: bd.clearance,
                        from: state_of(from, bd.clearance),
                        to: bd.to,
                        velocity: zc[bd.vel],
                    });
                    self.stats.crossings += 1;
                    if out.crossings.len() - crossings_at_start > self.opts.max_crossings_per_period
                    {
                        return Err(FlowError::TooManyCrossings {
                            max: self.opts.max_crossings_per_period,
                            t: base,
                        });
                    }
                    st.region = to;
                    std::mem::swap(&mut st.z, &mut zc);
                    phase += s;
                    just_crossed = Some((bd.clearance, bd.level));
                }
            }
            st.period_index += 1;
            self.sys
                .set_aux(st.period_index as f64 * self.period, &mut st.z);
            if st.z.iter().any(|v| !v.is_finite()) {
                return Err(FlowError::NonFinite {
                    t: st.period_index as f64 * self.period,
                });
            }
            self.stats.periods += 1;
        }
        Ok(out)
    }

    /// The physical block `dx(T)/dx(0)` of an augmented monodromy matrix.
    pub fn physical_block(&self, mono: &DMatrix<f64>) -> DMatrix<f64> {
        let n = self.sys.n_phys();
        mono.view((0, 0), (n, n)).into_owned()
    }
}
