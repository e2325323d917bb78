//! Floquet stability maps on a grid of two named parameters, and tongue boundaries
//! traced as polylines.
//!
//! 1. **Grid.** For every grid point, the monodromy `M` of the homogeneous system over one
//!    mesh period ([`crate::Homogeneous`]), its spectral radius and the test functions of
//!    [`crate::BoundaryTest`]. Lines of constant `x` run in parallel (rayon); each line
//!    chooses its cell count once, at its point with the largest `T |A|`, by doubling to
//!    `tol`, and reuses the stiffness values at the Gauss nodes along the line. Every
//!    value depends only on its own inputs, so the output does not depend on the thread
//!    count.
//! 2. **Boundaries.** For each test function, every grid edge whose end values differ in
//!    sign holds a zero; it is refined by a safeguarded Illinois iteration on the test
//!    function along the edge, with cells chosen to `boundary_tol`. The zeros are linked
//!    cell by cell (marching squares, saddles resolved by the value at the cell centre)
//!    into polylines: the zero set of a smooth function, followed as a curve.
//! 3. **Labels.** Each polyline is named by the resonance it approaches most closely:
//!    `2 w_i / k` (k even for `det(M - I)`, odd for `det(M + I)`) or `(w_i + w_j) / k` for
//!    complex-pair and Krein boundaries, with `w_i` the LTI natural frequencies.

mod plane;
mod trace;

use plane::{illinois, Plane};
use trace::{label, trace};

use crate::kernel::{NodeTable, LANES};
use crate::ltv::{choose_cells, Excitation, Homogeneous, Kernel, LtvFamily, LtvMatrices};
use crate::tests_fn::{
    complex_on_circle, point_values, slot, test_value, BoundaryTest, PointValues,
};
use crate::{Axis, StabilityError, MAX_AXIS_POINTS};
use geardyn_flow::floquet::Multipliers;
use geardyn_flow::root::{self, Method, Settings};
use geardyn_flow::Region;
use nalgebra::DMatrix;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Schema name of the map output.
pub const MAP_SCHEMA: &str = "geardyn.floquet_map/1";

/// Options of [`floquet_map`], with their defaults.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MapOptions {
    /// The region (contact state) of a piecewise-linear system whose linear time-varying
    /// system is mapped, for the caller's [`LtvFamily`] (default: its choice; the gear
    /// models take every clearance in drive contact, for b = 0 the only region). The
    /// map itself does not read it; it is recorded with the settings.
    pub region: Option<Region>,
    /// Tolerance on the grid monodromies: largest entry change, relative to
    /// `max(|M|, 1)`, when the cells are doubled (default 1e-10).
    pub tol: f64,
    /// The same tolerance for the monodromies used to refine boundaries (default 1e-12).
    pub boundary_tol: f64,
    /// Fewest cells per period (default 8).
    pub min_cells: usize,
    /// Most cells per period (default 65536).
    pub max_cells: usize,
    /// Trace the tongue boundaries (default true).
    pub boundaries: bool,
    /// Highest resonance order k considered for labels (default 40).
    pub max_order: usize,
}

impl Default for MapOptions {
    fn default() -> Self {
        Self {
            region: None,
            tol: 1e-10,
            boundary_tol: 1e-12,
            min_cells: 8,
            max_cells: 1 << 16,
            boundaries: true,
            max_order: 40,
        }
    }
}

impl MapOptions {
    /// Check every option.
    ///
    /// # Errors
    /// [`StabilityError::InvalidOption`] naming the option.
    pub fn validate(&self) -> Result<(), StabilityError> {
        let bad = |name, why: &str| {
            Err(StabilityError::InvalidOption {
                name,
                why: why.to_string(),
            })
        };
        for (name, v) in [("tol", self.tol), ("boundary_tol", self.boundary_tol)] {
            if !(v.is_finite() && v > 0.0 && v < 1.0) {
                return bad(name, "must be a number in (0, 1)");
            }
        }
        if self.min_cells == 0 || self.min_cells > self.max_cells {
            return bad("min_cells", "must be >= 1 and <= max_cells");
        }
        if self.max_order == 0 {
            return bad("max_order", "must be >= 1");
        }
        Ok(())
    }
}

/// A traced tongue boundary.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Boundary {
    /// The resonance, e.g. `2w1/1` (W = 2 w_1 / 1) or `(w1+w2)/1`.
    pub tongue: String,
    /// `principal` (2 w_i / k) or `combination` ((w_i + w_j) / k).
    pub kind: String,
    /// The modes (1-based, ascending natural frequency): `[i]` or `[i, j]`.
    pub modes: Vec<usize>,
    /// The order k.
    pub order: usize,
    /// The resonance frequency of the label at the base parameters, in the family's
    /// [`Excitation::omega`](crate::Excitation).
    pub center: f64,
    /// The test function whose zero set this is.
    pub test: BoundaryTest,
    /// How close the curve comes to its label's resonance: `min |ln(W / W_res)|` over
    /// the points (0 when it reaches the resonance, as an undamped tongue tip does).
    pub label_mismatch: f64,
    /// True for a closed curve (first point repeated at the end).
    pub closed: bool,
    /// The points `[x, y]` (e.g. `[omega, eps]`), each on a grid edge, refined.
    pub points: Vec<[f64; 2]>,
}

/// Counters of a map.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq, Serialize, Deserialize)]
pub struct MapStats {
    /// Monodromy matrices computed (grid, cell selection, root finding).
    pub monodromies: u64,
    /// Fewest and most cells per period used on the grid.
    pub cells_min: usize,
    /// See `cells_min`.
    pub cells_max: usize,
    /// Magnus cells integrated on the grid (sum over points of the cells per period).
    pub grid_cells: u64,
    /// Grid edges whose test function changes sign (refined zeros).
    pub edge_zeros: usize,
    /// Zeros dropped by the complex-pair check (real reciprocal pairs).
    pub dropped_zeros: usize,
}

/// A Floquet stability map.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FloquetMap {
    /// `geardyn.floquet_map/1`.
    pub schema: String,
    /// Name of the x parameter (columns of `spectral_radius`).
    pub x_param: String,
    /// Name of the y parameter (rows of `spectral_radius`).
    pub y_param: String,
    /// The axis values under their parameter names, e.g. `"omega": [...]`, `"eps": [...]`.
    #[serde(flatten)]
    pub axes: BTreeMap<String, Vec<f64>>,
    /// `spectral_radius[j][i]`: spectral radius of the monodromy at `(x_i, y_j)`.
    pub spectral_radius: Vec<Vec<f64>>,
    /// LTI natural frequencies at the base parameters, ascending (`w1`, `w2`, ...).
    pub natural_frequencies: Vec<f64>,
    /// True when the system is undamped (multipliers in pairs `l, 1/l`).
    pub undamped: bool,
    /// The test functions traced.
    pub tests: Vec<BoundaryTest>,
    /// The tongue boundaries.
    pub boundaries: Vec<Boundary>,
    /// The options used.
    pub settings: MapOptions,
    /// Counters.
    pub stats: MapStats,
}

/// A grid edge: horizontal `(i, j)-(i+1, j)` or vertical `(i, j)-(i, j+1)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Edge {
    H(usize, usize),
    V(usize, usize),
}

/// The Floquet stability map of `family` over the plane `x` × `y` (the axes' names are
/// the family's parameters, e.g. `omega` × `eps`), with the tongue boundaries traced as
/// polylines.
///
/// # Errors
/// Bad axes ([`StabilityError::Axis`], [`StabilityError::SameParameter`]), a point where
/// the family fails or gives a bad excitation ([`StabilityError::BadValue`]), invalid
/// options, a tolerance no allowed cell count reaches, overflow.
pub fn floquet_map(
    family: &dyn LtvFamily,
    x: &Axis,
    y: &Axis,
    opts: &MapOptions,
) -> Result<FloquetMap, StabilityError> {
    let all: Vec<usize> = (0..x.n).collect();
    let lines = floquet_map_lines(family, x, y, opts, &all)?;
    floquet_map_from_lines(family, x, y, opts, lines)
}

/// One computed grid line `x = x_i` of a map (all `y_j`): the part of [`floquet_map`]
/// that a shard of a split run computes ([`floquet_map_lines`]); each line depends only
/// on its own inputs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MapLine {
    /// The index i of the x value.
    pub i: usize,
    /// Cells per period of the line.
    pub cells: usize,
    /// Monodromies computed for it (cell selection included).
    pub monodromies: u64,
    /// Spectral radius at `(x_i, y_j)`.
    pub radius: Vec<f64>,
    /// Test-function values at `(x_i, y_j)`, by slot (`null` where a test does not apply).
    pub g: Vec<[Option<f64>; 3]>,
}

/// What a map needs of the system at the base parameters.
struct Base {
    dof: usize,
    natural_frequencies: Vec<f64>,
}

/// The validated plane of a map, and the system at the base parameters.
fn plane_of<'a>(
    family: &'a dyn LtvFamily,
    x: &'a Axis,
    y: &'a Axis,
    opts: &'a MapOptions,
) -> Result<(Plane<'a>, Base), StabilityError> {
    x.validate("x axis", MAX_AXIS_POINTS)?;
    y.validate("y axis", MAX_AXIS_POINTS)?;
    opts.validate()?;
    if x.name == y.name {
        return Err(StabilityError::SameParameter {
            name: x.name.clone(),
        });
    }
    let parts = family.base()?;
    let own = family.integrates_itself();
    let (fixed, undamped) = if own {
        (None, parts.a0.trace() == 0.0 && parts.a1.trace() == 0.0)
    } else {
        let base_sys = Homogeneous::new(&parts)?;
        let undamped = base_sys.undamped();
        (family.fixed_matrices().then_some(base_sys), undamped)
    };
    let plane = Plane {
        family,
        names: [&x.name, &y.name],
        opts,
        fixed,
        own,
        undamped,
    };
    let base = Base {
        dof: parts.a0.nrows() / 2,
        natural_frequencies: parts.natural_frequencies,
    };
    Ok((plane, base))
}

/// The grid lines `lines` (indices of x values) of the map [`floquet_map`] computes, in
/// parallel (rayon), in the order given.
///
/// # Errors
/// As [`floquet_map`]; an index beyond the x axis is [`StabilityError::InvalidOption`].
pub fn floquet_map_lines(
    family: &dyn LtvFamily,
    x: &Axis,
    y: &Axis,
    opts: &MapOptions,
    lines: &[usize],
) -> Result<Vec<MapLine>, StabilityError> {
    let (plane, _) = plane_of(family, x, y, opts)?;
    if let Some(&i) = lines.iter().find(|&&i| i >= x.n) {
        return Err(StabilityError::InvalidOption {
            name: "lines",
            why: format!("line {i} is beyond the {} x values", x.n),
        });
    }
    let xs = x.values();
    let ys = y.values();
    let done: Vec<Result<MapLine, StabilityError>> = lines
        .par_iter()
        .map(|&i| {
            let (vals, cells, monodromies) = plane.line(xs[i], &ys)?;
            Ok(MapLine {
                i,
                cells,
                monodromies,
                radius: vals.iter().map(|v| v.radius).collect(),
                g: vals
                    .iter()
                    .map(|v| v.g.map(|g| (!g.is_nan()).then_some(g)))
                    .collect(),
            })
        })
        .collect();
    // the first failure in line order, whatever the thread count
    done.into_iter().collect()
}

/// The map from all its grid lines (as [`floquet_map_lines`] computes them, in any
/// order): assembles the grid and traces the boundaries. `floquet_map` is exactly this
/// on the lines of one run.
///
/// # Errors
/// As [`floquet_map`]; lines that are not every x index once, or of the wrong length,
/// are [`StabilityError::InvalidOption`].
pub fn floquet_map_from_lines(
    family: &dyn LtvFamily,
    x: &Axis,
    y: &Axis,
    opts: &MapOptions,
    mut lines: Vec<MapLine>,
) -> Result<FloquetMap, StabilityError> {
    let (plane, base_sys) = plane_of(family, x, y, opts)?;
    let xs = x.values();
    let ys = y.values();
    lines.sort_by_key(|l| l.i);
    let complete = lines.len() == xs.len()
        && lines
            .iter()
            .enumerate()
            .all(|(i, l)| l.i == i && l.radius.len() == ys.len() && l.g.len() == ys.len());
    if !complete {
        return Err(StabilityError::InvalidOption {
            name: "lines",
            why: format!(
                "need every x line 0..{} once, each with {} values",
                xs.len(),
                ys.len()
            ),
        });
    }
    let mut cols = Vec::with_capacity(xs.len());
    let mut stats = MapStats {
        cells_min: usize::MAX,
        ..MapStats::default()
    };
    for l in lines {
        stats.cells_min = stats.cells_min.min(l.cells);
        stats.cells_max = stats.cells_max.max(l.cells);
        stats.monodromies += l.monodromies;
        stats.grid_cells += (l.cells * ys.len()) as u64;
        let vals: Vec<PointValues> = l
            .radius
            .iter()
            .zip(&l.g)
            .map(|(&radius, g)| PointValues {
                radius,
                g: g.map(|v| v.unwrap_or(f64::NAN)),
            })
            .collect();
        cols.push(vals);
    }
    let (nx, ny) = (xs.len(), ys.len());
    let spectral_radius: Vec<Vec<f64>> = (0..ny)
        .map(|j| (0..nx).map(|i| cols[i][j].radius).collect())
        .collect();
    let undamped = plane.undamped;
    let mut tests = vec![BoundaryTest::PlusOne, BoundaryTest::MinusOne];
    if base_sys.dof > 1 {
        tests.push(if undamped {
            BoundaryTest::KreinCollision
        } else {
            BoundaryTest::ComplexPair
        });
    }
    let mut boundaries = Vec::new();
    if opts.boundaries {
        for &test in &tests {
            let g = |i: usize, j: usize| cols[i][j].g[slot(test)];
            let traced = trace(&plane, &xs, &ys, test, &g, &mut stats)?;
            for points in traced {
                if let Some(b) = label(&plane, &base_sys.natural_frequencies, test, points)? {
                    boundaries.push(b);
                }
            }
        }
    }
    let mut axes = BTreeMap::new();
    axes.insert(x.name.clone(), xs);
    axes.insert(y.name.clone(), ys);
    Ok(FloquetMap {
        schema: MAP_SCHEMA.to_string(),
        x_param: x.name.clone(),
        y_param: y.name.clone(),
        axes,
        spectral_radius,
        natural_frequencies: base_sys.natural_frequencies.clone(),
        undamped,
        tests,
        boundaries,
        settings: opts.clone(),
        stats,
    })
}

/// The monodromy of one homogeneous system, with its cell count chosen to `tol` as on
/// the map grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Monodromy {
    /// `M`, `2 n x 2 n`.
    pub matrix: DMatrix<f64>,
    /// Cells per period.
    pub cells: usize,
    /// Spectral radius.
    pub spectral_radius: f64,
}

/// The monodromy over one period `2 pi / W` of `x' = (A0 + kappa(t) A1) x` (`parts`)
/// under `ex`, cells chosen to `tol`.
///
/// # Errors
/// A bad tolerance, size or excitation, tolerance not reached, non-finite result.
pub fn monodromy(
    parts: &LtvMatrices,
    ex: &Excitation,
    tol: f64,
) -> Result<Monodromy, StabilityError> {
    let opts = MapOptions {
        tol,
        ..MapOptions::default()
    };
    opts.validate()?;
    let sys = Homogeneous::new(parts)?;
    let one = One(parts, ex);
    let plane = Plane {
        family: &one,
        names: ["omega", "eps"],
        opts: &opts,
        fixed: None,
        own: false,
        undamped: sys.undamped(),
    };
    let (x, y) = (ex.omega, ex.e.first().copied().unwrap_or(0.0));
    let ex = plane.excitation_at(x, y)?;
    let n = plane.cells(&sys, &ex, tol, (x, y))?;
    let matrix = sys.monodromy_with(&NodeTable::new(ex.omega, n, &ex.phases), &ex.e);
    let l = Multipliers::from_monodromy(&matrix).map_err(|_| plane.non_finite(x, y))?;
    Ok(Monodromy {
        spectral_radius: l.spectral_radius(),
        matrix,
        cells: n,
    })
}

/// One system as a family (every point the same).
struct One<'a>(&'a LtvMatrices, &'a Excitation);

impl LtvFamily for One<'_> {
    fn matrices(&self, _: f64, _: f64) -> Result<LtvMatrices, StabilityError> {
        Ok(self.0.clone())
    }
    fn excitation(&self, _: f64, _: f64) -> Result<Excitation, StabilityError> {
        Ok(self.1.clone())
    }
    fn base(&self) -> Result<LtvMatrices, StabilityError> {
        Ok(self.0.clone())
    }
    fn fixed_matrices(&self) -> bool {
        true
    }
}
