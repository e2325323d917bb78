//! The event-driven engine: per-region cell propagators reused every period, boundary
//! crossings detected with an interior-extremum guard and located by Newton steps on the
//! exact in-cell flow (`roots`' regula falsi where they leave the bracket), region
//! switches, saltation, and the monodromy matrix.

mod cells;
mod crossing;
mod period_map;
mod saltation;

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
    /// The cell-count parameter (the `cells` option that reproduces this engine).
    n_cells: usize,
    h: f64,
    period: f64,
    /// The system's breakpoints in `[0, period)` (empty: equal cells `k h`).
    breaks: Vec<f64>,
    /// With breakpoints, the start of each cell and the period at the end
    /// (`grid.len()` = cells + 1); empty for equal cells.
    grid: Vec<f64>,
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
    /// The state at the last point where [`Self::locate`] evaluated the flow, and that
    /// point (`None` when the root returned was not evaluated).
    located: DVector<f64>,
    located_at: Option<f64>,
    /// The state at the earliest crossing of the last [`Self::earliest_crossing`], when
    /// its search evaluated it (`None` otherwise): the crossing state is not computed twice.
    hit: DVector<f64>,
    hit_at: Option<f64>,
    /// A region matrix, for the slope of a velocity (the extremum search's Newton steps)
    /// and the first-order last step of a search.
    slope_a: DMatrix<f64>,
    /// The state before that last step.
    at_step: DVector<f64>,
    /// Fixed-size one-commutator kernels of the regions of an affine system (order 6).
    kernels: Vec<Option<Box<dyn CellKernel>>>,
    /// Scratch matrices: a cell exponential and a monodromy product.
    cell: DMatrix<f64>,
    prod: DMatrix<f64>,
    salt: Salt,
    /// The affine period maps of the regions ([`period_map`]).
    pmaps: period_map::PeriodMaps,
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
    // evaluated for every boundary of every cell: inlined (6% of a 3-DOF sweep's time
    // was in their calls)
    #[inline]
    fn d(&self, z: &DVector<f64>) -> f64 {
        self.sign * (z[self.pos] - self.level)
    }
    #[inline]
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
        let breaks = sys.breakpoints();
        let ordered = breaks.windows(2).all(|w| w[0] < w[1]);
        if !ordered
            || breaks
                .iter()
                .any(|&b| !(b.is_finite() && (0.0..period).contains(&b)))
        {
            return Err(FlowError::InvalidOption {
                name: "breakpoints",
                why: format!(
                    "the system's breakpoints must be sorted, distinct and in [0, {period}), got {breaks:?}"
                ),
            });
        }
        let mut e = Self {
            sys,
            n_cells: 1,
            h: period,
            period,
            breaks,
            grid: Vec::new(),
            cache: vec![None; sys.n_regions()],
            mw: MagnusWork::new(m),
            om: DMatrix::zeros(m, m),
            ev: ExpmvWork::new(m),
            opts,
            stats: FlowStats::default(),
            a_max: 0.0,
            bounds: Vec::new(),
            scratch: DVector::zeros(m),
            located: DVector::zeros(m),
            located_at: None,
            hit: DVector::zeros(m),
            hit_at: None,
            slope_a: DMatrix::zeros(m, m),
            at_step: DVector::zeros(m),
            kernels: Vec::new(),
            cell: DMatrix::zeros(m, m),
            prod: DMatrix::zeros(m, m),
            salt: Salt {
                a: DMatrix::zeros(m, m),
                f_from: DVector::zeros(m),
                jump: DVector::zeros(m),
            },
            pmaps: period_map::PeriodMaps::default(),
        };
        e.kernels = (0..sys.n_regions()).map(|r| e.region_kernel(r)).collect();
        e.a_max = e.matrix_bound();
        e.bounds = (0..sys.n_regions())
            .map(|r| e.region_boundaries(r))
            .collect();
        Ok(e)
    }

    /// The cell-count parameter: the number of equal cells per period, or, for a system
    /// with breakpoints, the count the grid is made from (each piece between breakpoints
    /// gets its share, rounded up to an even number >= 2; [`Engine::grid_cells`]). Passed
    /// back as the `cells` option it rebuilds the same cells.
    pub fn n_cells(&self) -> usize {
        self.n_cells
    }

    /// The number of cells in one period (equal to [`Engine::n_cells`] without
    /// breakpoints).
    pub fn grid_cells(&self) -> usize {
        if self.grid.is_empty() {
            self.n_cells
        } else {
            self.grid.len() - 1
        }
    }

    /// Start and length of cell `k`.
    fn cell_span(&self, k: usize) -> (f64, f64) {
        if self.grid.is_empty() {
            (k as f64 * self.h, self.h)
        } else {
            (self.grid[k], self.grid[k + 1] - self.grid[k])
        }
    }

    /// End of cell `k` (the period for the last).
    fn cell_end(&self, k: usize) -> f64 {
        if !self.grid.is_empty() {
            self.grid[k + 1]
        } else if k + 1 == self.n_cells {
            self.period
        } else {
            (k + 1) as f64 * self.h
        }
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
            if !rec.segments && self.period_by_map(st, out.monodromy.as_mut())? {
                continue;
            }
            let base = st.period_index as f64 * self.period;
            let crossings_at_start = out.crossings.len();
            for k in 0..self.grid_cells() {
                let cell_start = self.cell_span(k).0;
                let cell_end = self.cell_end(k);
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
                    // move to the crossing (the search's own evaluation there, if it made one)
                    if self.hit_at == Some(s) {
                        zc.copy_from(&self.hit);
                    } else {
                        self.eval(st.region, phase, s, &st.z, &mut zc)?;
                    }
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
