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

use crate::kernel::{NodeTable, LANES};
use crate::ltv::{choose_cells, keeps_matrices, Excitation, Homogeneous, Kernel};
use crate::tests_fn::{
    complex_on_circle, point_values, slot, test_value, BoundaryTest, PointValues,
};
use crate::{Axis, StabilityError, MAX_AXIS_POINTS};
use geardyn_flow::floquet::Multipliers;
use geardyn_flow::root::{self, Method, Settings};
use geardyn_flow::Region;
use geardyn_model::Params;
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
    /// The region (contact state) whose linear time-varying system is mapped (default:
    /// every clearance in drive contact; for b = 0 the only region).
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
    /// The resonance W of the label at the base parameters.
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

/// Evaluates the monodromy at any point of the plane.
struct Plane<'a> {
    base: &'a Params,
    names: [&'a str; 2],
    opts: &'a MapOptions,
    /// `Some` when neither parameter changes `A0`, `A1`.
    fixed: Option<Homogeneous>,
}

impl<'a> Plane<'a> {
    fn params_at(&self, x: f64, y: f64) -> Result<Params, StabilityError> {
        let mut p = self.base.clone();
        p.set(self.names[0], x)?;
        p.set(self.names[1], y)?;
        let ex = Excitation::of(&p);
        if !(ex.omega.is_finite() && ex.omega > 0.0) {
            return Err(StabilityError::BadValue {
                name: "omega".into(),
                value: ex.omega,
                rule: "the mesh frequency must be finite and > 0".into(),
            });
        }
        if let Some(e) = ex.e.iter().find(|e| !e.is_finite()) {
            return Err(StabilityError::BadValue {
                name: "eps".into(),
                value: *e,
                rule: "must be finite".into(),
            });
        }
        Ok(p)
    }

    fn system(&self, p: &Params) -> Result<Homogeneous, StabilityError> {
        match &self.fixed {
            Some(h) => Ok(h.clone()),
            None => Homogeneous::new(p, self.opts.region),
        }
    }

    fn cells(
        &self,
        sys: &Homogeneous,
        ex: &Excitation,
        tol: f64,
        at: (f64, f64),
    ) -> Result<usize, StabilityError> {
        choose_cells(sys, ex, tol, self.opts.min_cells, self.opts.max_cells).map_err(
            |(cells, change)| StabilityError::ToleranceNotReached {
                tol,
                cells,
                change,
                x_name: self.names[0].into(),
                x: at.0,
                y_name: self.names[1].into(),
                y: at.1,
            },
        )
    }

    fn non_finite(&self, x: f64, y: f64) -> StabilityError {
        StabilityError::NonFinite {
            x_name: self.names[0].into(),
            x,
            y_name: self.names[1].into(),
            y,
        }
    }

    /// One grid line `x = x_i`, all `y_j`: values and (cells, monodromy count).
    fn line(&self, x: f64, ys: &[f64]) -> Result<(Vec<PointValues>, usize, u64), StabilityError> {
        let params: Vec<Params> = ys
            .iter()
            .map(|&y| self.params_at(x, y))
            .collect::<Result<_, _>>()?;
        let systems: Vec<Homogeneous> = match &self.fixed {
            Some(_) => Vec::new(),
            None => params
                .iter()
                .map(|p| self.system(p))
                .collect::<Result<_, _>>()?,
        };
        let sys_at = |j: usize| self.fixed.as_ref().unwrap_or_else(|| &systems[j]);
        let exs: Vec<Excitation> = params.iter().map(Excitation::of).collect();
        // the point with the largest T |A| sets the cells of the line
        let cost = |j: usize| {
            let (lo, hi) = exs[j].kappa_bounds();
            exs[j].period() * sys_at(j).norm_bound(lo, hi)
        };
        let worst = (0..ys.len())
            .max_by(|&a, &b| cost(a).total_cmp(&cost(b)))
            .unwrap_or(0);
        let n = self.cells(sys_at(worst), &exs[worst], self.opts.tol, (x, ys[worst]))?;
        let mut count = 3;
        let mut out = Vec::with_capacity(ys.len());
        // one shared cell table: the 2 x 2 kernel runs LANES points at once
        let shared = exs
            .iter()
            .all(|e| e.omega == exs[0].omega && e.phases == exs[0].phases);
        if let (Some(Kernel::Pair(k)), true) = (self.fixed.as_ref().map(|h| &h.kernel), shared) {
            let table = NodeTable::new(exs[0].omega, n, &exs[0].phases);
            let undamped = k.traceless();
            for start in (0..ys.len()).step_by(LANES) {
                let idx: [usize; LANES] = std::array::from_fn(|l| (start + l).min(ys.len() - 1));
                let ms = k.monodromy_lanes(&table, idx.map(|j| exs[j].e.as_slice()));
                for (l, m) in ms.iter().enumerate().take(ys.len() - start) {
                    let m = DMatrix::from_fn(2, 2, |i, j| m[(i, j)]);
                    count += 1;
                    let v = point_values(&m, undamped)
                        .ok_or_else(|| self.non_finite(x, ys[start + l]))?;
                    out.push(v);
                }
            }
            return Ok((out, n, count));
        }
        let mut table: Option<NodeTable> = None;
        for (j, ex) in exs.iter().enumerate() {
            if !table
                .as_ref()
                .is_some_and(|t| t.matches(ex.omega, n, &ex.phases))
            {
                table = Some(NodeTable::new(ex.omega, n, &ex.phases));
            }
            let t = table.as_ref().expect("just set");
            let sys = sys_at(j);
            let m = sys.monodromy_with(t, &ex.e);
            count += 1;
            let v = point_values(&m, sys.undamped()).ok_or_else(|| self.non_finite(x, ys[j]))?;
            out.push(v);
        }
        Ok((out, n, count))
    }

    /// The test function along a segment, with cells fixed at the segment's midpoint.
    fn segment_fn(
        &self,
        p0: (f64, f64),
        p1: (f64, f64),
        test: BoundaryTest,
    ) -> Result<SegmentFn<'_>, StabilityError> {
        let mid = (0.5 * (p0.0 + p1.0), 0.5 * (p0.1 + p1.1));
        let pm = self.params_at(mid.0, mid.1)?;
        let sys = self.system(&pm)?;
        // cells for the worse end of the segment
        let ends = [self.params_at(p0.0, p0.1)?, self.params_at(p1.0, p1.1)?];
        let ex = ends
            .iter()
            .map(Excitation::of)
            .max_by(|a, b| {
                let ca = a.period() * sys.norm_bound(a.kappa_bounds().0, a.kappa_bounds().1);
                let cb = b.period() * sys.norm_bound(b.kappa_bounds().0, b.kappa_bounds().1);
                ca.total_cmp(&cb)
            })
            .expect("two ends");
        let n = self.cells(&sys, &ex, self.opts.boundary_tol, mid)?;
        Ok(SegmentFn {
            plane: self,
            p0,
            p1,
            test,
            n,
            sys: if self.fixed.is_some() {
                Some(sys)
            } else {
                None
            },
            evals: 3,
            table: None,
        })
    }
}

struct SegmentFn<'p> {
    plane: &'p Plane<'p>,
    p0: (f64, f64),
    p1: (f64, f64),
    test: BoundaryTest,
    n: usize,
    sys: Option<Homogeneous>,
    evals: u64,
    /// Node values of the last evaluation (reused while W and the phases stay).
    table: Option<NodeTable>,
}

impl SegmentFn<'_> {
    fn point(&self, s: f64) -> (f64, f64) {
        if s == 1.0 {
            return self.p1;
        }
        (
            self.p0.0 + s * (self.p1.0 - self.p0.0),
            self.p0.1 + s * (self.p1.1 - self.p0.1),
        )
    }

    fn monodromy(&mut self, s: f64) -> Result<DMatrix<f64>, StabilityError> {
        let (x, y) = self.point(s);
        let p = self.plane.params_at(x, y)?;
        let ex = Excitation::of(&p);
        let owned;
        let sys = match &self.sys {
            Some(s) => s,
            None => {
                owned = Homogeneous::new(&p, self.plane.opts.region)?;
                &owned
            }
        };
        self.evals += 1;
        if !self
            .table
            .as_ref()
            .is_some_and(|t| t.matches(ex.omega, self.n, &ex.phases))
        {
            self.table = Some(NodeTable::new(ex.omega, self.n, &ex.phases));
        }
        let m = sys.monodromy_with(self.table.as_ref().expect("just set"), &ex.e);
        if m.iter().any(|v| !v.is_finite()) {
            return Err(self.plane.non_finite(x, y));
        }
        Ok(m)
    }

    fn value(&mut self, s: f64) -> Result<f64, StabilityError> {
        let m = self.monodromy(s)?;
        Ok(test_value(&m, self.test))
    }
}

/// A zero of `f` on `[0, 1]` given a sign change of the (grid) end values:
/// [`root::find`] (Illinois, bisection when the step leaves the bracket) to
/// `|b - a| <= 1e-14`, then the end of smaller `|f|`. If the refined end values do not
/// bracket (a grid value within the tolerance of zero), that is the end taken.
fn illinois(f: &mut impl FnMut(f64) -> Result<f64, StabilityError>) -> Result<f64, StabilityError> {
    let (fa, fb) = (f(0.0)?, f(1.0)?);
    let settings = Settings {
        method: Method::Illinois,
        max_iter: 200,
    };
    let br = root::find(f, (0.0, fa), (1.0, fb), &settings, |b| b.width() <= 1e-14)?;
    Ok(br.best())
}

/// A grid edge: horizontal `(i, j)-(i+1, j)` or vertical `(i, j)-(i, j+1)`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
enum Edge {
    H(usize, usize),
    V(usize, usize),
}

/// The Floquet stability map of `params` over the plane `x` × `y` (default use: `omega`
/// × `eps`), with the tongue boundaries traced as polylines.
///
/// # Errors
/// Bad axes ([`StabilityError::Axis`], [`StabilityError::SameParameter`]), unknown parameter names or invalid parameter
/// values ([`StabilityError::Model`], [`StabilityError::BadValue`]), invalid options, a
/// tolerance no allowed cell count reaches, overflow.
pub fn floquet_map(
    params: &Params,
    x: &Axis,
    y: &Axis,
    opts: &MapOptions,
) -> Result<FloquetMap, StabilityError> {
    let all: Vec<usize> = (0..x.n).collect();
    let lines = floquet_map_lines(params, x, y, opts, &all)?;
    floquet_map_from_lines(params, x, y, opts, lines)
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

/// The validated plane of a map, and the system at the base parameters.
fn plane_of<'a>(
    params: &'a Params,
    x: &'a Axis,
    y: &'a Axis,
    opts: &'a MapOptions,
) -> Result<(Plane<'a>, Homogeneous), StabilityError> {
    x.validate("x axis", MAX_AXIS_POINTS)?;
    y.validate("y axis", MAX_AXIS_POINTS)?;
    opts.validate()?;
    if x.name == y.name {
        return Err(StabilityError::SameParameter {
            name: x.name.clone(),
        });
    }
    params.get(&x.name)?;
    params.get(&y.name)?;
    let base_sys = Homogeneous::new(params, opts.region)?;
    let fixed = (keeps_matrices(&x.name) && keeps_matrices(&y.name)).then(|| base_sys.clone());
    let plane = Plane {
        base: params,
        names: [&x.name, &y.name],
        opts,
        fixed,
    };
    Ok((plane, base_sys))
}

/// The grid lines `lines` (indices of x values) of the map [`floquet_map`] computes, in
/// parallel (rayon), in the order given.
///
/// # Errors
/// As [`floquet_map`]; an index beyond the x axis is [`StabilityError::InvalidOption`].
pub fn floquet_map_lines(
    params: &Params,
    x: &Axis,
    y: &Axis,
    opts: &MapOptions,
    lines: &[usize],
) -> Result<Vec<MapLine>, StabilityError> {
    let (plane, _) = plane_of(params, x, y, opts)?;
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
    params: &Params,
    x: &Axis,
    y: &Axis,
    opts: &MapOptions,
    mut lines: Vec<MapLine>,
) -> Result<FloquetMap, StabilityError> {
    let (plane, base_sys) = plane_of(params, x, y, opts)?;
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
    let undamped = base_sys.undamped();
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
                if let Some(b) = label(&plane, &base_sys, test, points)? {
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

/// Zeros of one test function on the grid edges, linked into polylines.
fn trace(
    plane: &Plane<'_>,
    xs: &[f64],
    ys: &[f64],
    test: BoundaryTest,
    g: &dyn Fn(usize, usize) -> f64,
    stats: &mut MapStats,
) -> Result<Vec<Vec<[f64; 2]>>, StabilityError> {
    let (nx, ny) = (xs.len(), ys.len());
    let pos = |i: usize, j: usize| g(i, j) >= 0.0;
    let valid = |i: usize, j: usize| !g(i, j).is_nan();
    let changes = |a: (usize, usize), b: (usize, usize)| {
        valid(a.0, a.1) && valid(b.0, b.1) && pos(a.0, a.1) != pos(b.0, b.1)
    };
    let mut edges = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            if i + 1 < nx && changes((i, j), (i + 1, j)) {
                edges.push(Edge::H(i, j));
            }
            if j + 1 < ny && changes((i, j), (i, j + 1)) {
                edges.push(Edge::V(i, j));
            }
        }
    }
    let refine = |e: &Edge| -> Result<(Option<[f64; 2]>, u64), StabilityError> {
        let (p0, p1) = match *e {
            Edge::H(i, j) => ((xs[i], ys[j]), (xs[i + 1], ys[j])),
            Edge::V(i, j) => ((xs[i], ys[j]), (xs[i], ys[j + 1])),
        };
        let mut f = plane.segment_fn(p0, p1, test)?;
        let s = illinois(&mut |s| f.value(s))?;
        let point = f.point(s);
        let keep = match test {
            BoundaryTest::ComplexPair => complex_on_circle(&f.monodromy(s)?, 1e-6),
            _ => true,
        };
        Ok((keep.then_some([point.0, point.1]), f.evals))
    };
    let refined: Vec<Result<_, _>> = edges.par_iter().map(refine).collect();
    let mut zero: BTreeMap<Edge, usize> = BTreeMap::new();
    let mut points = Vec::new();
    for (e, r) in edges.iter().zip(refined) {
        let (p, evals) = r?;
        stats.monodromies += evals;
        stats.edge_zeros += 1;
        match p {
            Some(p) => {
                zero.insert(*e, points.len());
                points.push(p);
            }
            None => stats.dropped_zeros += 1,
        }
    }
    // marching squares: link the zeros of each cell
    let mut adj: Vec<Vec<usize>> = vec![Vec::new(); points.len()];
    for j in 0..ny.saturating_sub(1) {
        for i in 0..nx.saturating_sub(1) {
            let sides = [
                Edge::H(i, j),
                Edge::V(i + 1, j),
                Edge::H(i, j + 1),
                Edge::V(i, j),
            ];
            let crossing: Vec<Edge> = sides
                .iter()
                .copied()
                .filter(|e| {
                    let (a, b) = match *e {
                        Edge::H(i, j) => ((i, j), (i + 1, j)),
                        Edge::V(i, j) => ((i, j), (i, j + 1)),
                    };
                    changes(a, b)
                })
                .collect();
            let pairs: Vec<(Edge, Edge)> = match crossing.len() {
                2 => vec![(crossing[0], crossing[1])],
                4 => {
                    // saddle: the sign at the centre decides which corners connect
                    let centre = (0.5 * (xs[i] + xs[i + 1]), 0.5 * (ys[j] + ys[j + 1]));
                    let mut f = plane.segment_fn(centre, centre, test)?;
                    let gc = f.value(0.0)?;
                    stats.monodromies += f.evals;
                    let [bottom, right, top, left] = sides;
                    if (gc >= 0.0) == pos(i, j) {
                        // bottom-left and top-right connected: cut around the others
                        vec![(bottom, right), (top, left)]
                    } else {
                        vec![(left, bottom), (right, top)]
                    }
                }
                _ => Vec::new(),
            };
            for (e1, e2) in pairs {
                if let (Some(&a), Some(&b)) = (zero.get(&e1), zero.get(&e2)) {
                    adj[a].push(b);
                    adj[b].push(a);
                }
            }
        }
    }
    // walk: open chains from their ends first, then closed loops
    let mut used = vec![false; points.len()];
    let mut lines = Vec::new();
    let starts: Vec<usize> = (0..points.len())
        .filter(|&k| adj[k].len() < 2)
        .chain(0..points.len())
        .collect();
    for s in starts {
        if used[s] {
            continue;
        }
        let mut chain = vec![s];
        used[s] = true;
        let mut cur = s;
        let closed;
        loop {
            let next = adj[cur].iter().copied().find(|&k| !used[k]);
            match next {
                Some(k) => {
                    used[k] = true;
                    chain.push(k);
                    cur = k;
                }
                None => {
                    closed = chain.len() > 2 && adj[cur].contains(&s);
                    break;
                }
            }
        }
        if closed {
            chain.push(s);
        }
        lines.push(chain.iter().map(|&k| points[k]).collect());
    }
    Ok(lines)
}

/// Name a polyline by the resonance it approaches most closely.
fn label(
    plane: &Plane<'_>,
    base: &Homogeneous,
    test: BoundaryTest,
    points: Vec<[f64; 2]>,
) -> Result<Option<Boundary>, StabilityError> {
    if points.is_empty() {
        return Ok(None);
    }
    // (omega, natural frequencies) at each vertex
    let mut at = Vec::with_capacity(points.len());
    for p in &points {
        let params = plane.params_at(p[0], p[1])?;
        let w = match &plane.fixed {
            Some(h) => h.natural_frequencies.clone(),
            None => Homogeneous::new(&params, plane.opts.region)?.natural_frequencies,
        };
        at.push((params.mesh.omega, w));
    }
    let n = base.natural_frequencies.len();
    let mut candidates: Vec<(Vec<usize>, usize)> = Vec::new();
    for k in 1..=plane.opts.max_order {
        match test {
            BoundaryTest::PlusOne | BoundaryTest::MinusOne => {
                if (k % 2 == 0) == (test == BoundaryTest::PlusOne) {
                    candidates.extend((0..n).map(|i| (vec![i], k)));
                }
            }
            _ => {
                for i in 0..n {
                    candidates.extend((i + 1..n).map(|j| (vec![i, j], k)));
                }
            }
        }
    }
    let resonance = |modes: &[usize], k: usize, w: &[f64]| -> f64 {
        let s: f64 = if modes.len() == 1 {
            2.0 * w[modes[0]]
        } else {
            modes.iter().map(|&m| w[m]).sum()
        };
        s / k as f64
    };
    let mut best: Option<(f64, usize)> = None;
    for (c, (modes, k)) in candidates.iter().enumerate() {
        let score = at
            .iter()
            .map(|(om, w)| (om / resonance(modes, *k, w)).ln().abs())
            .fold(f64::INFINITY, f64::min);
        if score.is_finite() && best.is_none_or(|(b, _)| score < b) {
            best = Some((score, c));
        }
    }
    let Some((mismatch, c)) = best else {
        return Ok(None);
    };
    let (modes, k) = &candidates[c];
    let names: Vec<String> = modes.iter().map(|m| format!("w{}", m + 1)).collect();
    let tongue = if modes.len() == 1 {
        format!("2{}/{}", names[0], k)
    } else {
        format!("({})/{}", names.join("+"), k)
    };
    let closed = points.len() > 2 && points.first() == points.last();
    Ok(Some(Boundary {
        tongue,
        kind: if modes.len() == 1 {
            "principal"
        } else {
            "combination"
        }
        .into(),
        modes: modes.iter().map(|m| m + 1).collect(),
        order: *k,
        center: resonance(modes, *k, &base.natural_frequencies),
        test,
        label_mismatch: mismatch,
        closed,
        points,
    }))
}

/// The physical monodromy of the homogeneous system at `params`, with its cell count
/// chosen to `tol` as on the map grid.
#[derive(Debug, Clone, PartialEq)]
pub struct Monodromy {
    /// `M`, `2 n x 2 n`.
    pub matrix: DMatrix<f64>,
    /// Cells per period.
    pub cells: usize,
    /// Spectral radius.
    pub spectral_radius: f64,
}

/// The monodromy over one mesh period of the homogeneous LTV system of `region` (default
/// all contacts closed) at `params`.
///
/// # Errors
/// Invalid parameters, region, tolerance not reached, non-finite result.
pub fn monodromy(
    params: &Params,
    region: Option<Region>,
    tol: f64,
) -> Result<Monodromy, StabilityError> {
    let opts = MapOptions {
        region,
        tol,
        ..MapOptions::default()
    };
    opts.validate()?;
    let sys = Homogeneous::new(params, region)?;
    let plane = Plane {
        base: params,
        names: ["omega", "eps"],
        opts: &opts,
        fixed: None,
    };
    let (x, y) = (params.mesh.omega, params.mesh.eps);
    let p = plane.params_at(x, y)?;
    let ex = Excitation::of(&p);
    let n = plane.cells(&sys, &ex, tol, (x, y))?;
    let matrix = sys.monodromy_with(&NodeTable::new(ex.omega, n, &ex.phases), &ex.e);
    let l = Multipliers::from_monodromy(&matrix).map_err(|_| plane.non_finite(x, y))?;
    Ok(Monodromy {
        spectral_radius: l.spectral_radius(),
        matrix,
        cells: n,
    })
}
