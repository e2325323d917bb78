//! The adapter between the gear models of `geardyn-model` and the model-free core: a
//! [`PeriodicProblem`] over [`GearSystem`] in any scalar parameter (by name, through
//! [`Params::set`]), and the public functions the CLI calls, [`branch`] and [`jumps`],
//! with their serde output.

use crate::floquet::{is_stable, multipliers};
use crate::palc::{
    continuation, solve_at, ContOptions, ContStats, CoreBranch, Point, SpecialKind, Stop,
};
use crate::problem::{OrbitInfo, PeriodicProblem, Propagation};
use crate::shooting::newton;
use crate::switching::switch_period_doubling;
use crate::ContError;
use geardyn_flow::measures::segment_root;
use geardyn_flow::{Engine, FlowOptions, Propagators, PwlSystem, Record, Segment, SteadyOptions};
use geardyn_model::{contact_of, Contact};
use geardyn_model::{GearSystem, Params};
use nalgebra::{DMatrix, DVector};
use serde::ser::SerializeMap;
use serde::{Deserialize, Serialize, Serializer};

/// Measures of a gear orbit.
#[derive(Debug, Clone, PartialEq)]
pub struct GearSummary {
    /// `(max p - min p) / 2`.
    pub p_a: f64,
    /// Time average of p.
    pub p_m: f64,
    /// Max of p.
    pub p_max: f64,
    /// Min of p.
    pub p_min: f64,
    /// Contact pattern of the mesh.
    pub contact: Contact,
    /// Backlash crossings per forcing period.
    pub crossings_per_period: f64,
}

/// A gear model as a [`PeriodicProblem`] in the parameter `name`.
#[derive(Debug, Clone)]
pub struct GearProblem {
    params: Params,
    name: String,
    value: f64,
    sys: GearSystem,
    flow: FlowOptions,
    /// The cell count chosen by `adapt` and the parameter value it was chosen at.
    chosen: Option<(usize, f64)>,
    /// The cell propagators of the last engine at the parameter value they belong to:
    /// an orbit measured at the value of the last Newton iterate, or Newton at a fixed
    /// value, reuses them instead of computing every cell again.
    held: Option<(f64, Propagators)>,
}

fn model_err(param: f64) -> impl Fn(geardyn_model::ModelError) -> ContError {
    move |e| ContError::Model {
        param,
        reason: e.to_string(),
    }
}

impl GearProblem {
    /// The problem at `params`, continued in `name` (any name of [`Params::set`]).
    ///
    /// # Errors
    /// [`ContError::Model`] for an unknown name or invalid parameters.
    pub fn new(params: &Params, name: &str, flow: FlowOptions) -> Result<Self, ContError> {
        let value = params.get(name).map_err(model_err(f64::NAN))?;
        let sys = GearSystem::new(params).map_err(model_err(value))?;
        flow.validate().map_err(|source| ContError::Flow {
            param: value,
            source,
        })?;
        Ok(Self {
            params: params.clone(),
            name: name.to_string(),
            value,
            sys,
            flow,
            chosen: None,
            held: None,
        })
    }

    /// The system at the current parameter.
    pub fn system(&self) -> &GearSystem {
        &self.sys
    }

    /// The parameters at the current value.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// The count `adapt` chose.
    fn cells(&self) -> Option<usize> {
        self.chosen.map(|(n, _)| n)
    }

    /// The cell count in use (`None` before the first [`PeriodicProblem::adapt`]).
    pub fn cell_count(&self) -> Option<usize> {
        self.flow.cells.or(self.cells())
    }
}

/// Parameter move (relative to `1 + |lambda|`) below which [`GearProblem::adapt`] keeps
/// the cell count chosen last.
pub const RECHOOSE: f64 = 0.01;

/// An engine for `sys` at parameter `value`, with the `held` propagators when they
/// belong to `value` (true in the second field).
fn engine_at<'a>(
    sys: &'a GearSystem,
    flow: &FlowOptions,
    cells: Option<usize>,
    value: f64,
    held: &mut Option<(f64, Propagators)>,
) -> Result<(Engine<'a, GearSystem>, bool), ContError> {
    let mut opts = flow.clone();
    if opts.cells.is_none() {
        opts.cells = cells;
    }
    let mut engine = Engine::new(sys, opts).map_err(|source| ContError::Flow {
        param: value,
        source,
    })?;
    let reused = match held.take() {
        Some((v, props)) if v == value => engine.reuse_propagators(props),
        other => {
            *held = other;
            false
        }
    };
    Ok((engine, reused))
}

impl PeriodicProblem for GearProblem {
    type Summary = GearSummary;

    fn dim(&self) -> usize {
        self.sys.n_phys()
    }
    fn param(&self) -> f64 {
        self.value
    }
    fn set_param(&mut self, value: f64) -> Result<(), ContError> {
        if value == self.value {
            return Ok(());
        }
        self.params
            .set(&self.name, value)
            .map_err(model_err(value))?;
        self.sys = GearSystem::new(&self.params).map_err(model_err(value))?;
        self.value = value;
        Ok(())
    }
    fn period(&self) -> f64 {
        self.sys.period()
    }
    /// The cell count for `flow.tol` at the current value: searched from the last count
    /// (with the held cells of this value, [`Engine::new_near`]) once there is one; the
    /// verified product's cells are held for the orbit at this value. Within
    /// [`RECHOOSE`]` (1 + |lambda|)` of where the count was last chosen it is kept: a
    /// continuation step (whose Newton iterates all use the count) moves further.
    fn adapt(&mut self) -> Result<(), ContError> {
        let opts = self.flow.clone();
        if opts.cells.is_some() {
            return Ok(());
        }
        let param = self.value;
        if let Some((_, at)) = self.chosen {
            if (param - at).abs() <= RECHOOSE * (1.0 + at.abs()) {
                return Ok(());
            }
        }
        let wrap = |source| ContError::Flow { param, source };
        let n = match self.cells() {
            Some(hint) => {
                let held = match self.held.take() {
                    Some((v, props)) if v == param => Some(props),
                    _ => None,
                };
                let mut e = Engine::new_near(&self.sys, opts, hint, held).map_err(wrap)?;
                self.held = Some((param, e.take_propagators()));
                e.n_cells()
            }
            None => Engine::new(&self.sys, opts).map_err(wrap)?.n_cells(),
        };
        self.chosen = Some((n, param));
        Ok(())
    }
    fn propagate(
        &mut self,
        x: &DVector<f64>,
        periods: usize,
        monodromy: bool,
    ) -> Result<Propagation, ContError> {
        let param = self.value;
        let wrap = |source| ContError::Flow { param, source };
        let n = self.sys.n_phys();
        let (mut engine, reused) =
            engine_at(&self.sys, &self.flow, self.cells(), param, &mut self.held)?;
        let mut st = engine.state(x.as_slice(), 0).map_err(wrap)?;
        let adv = engine
            .advance(
                &mut st,
                periods,
                Record {
                    segments: false,
                    monodromy,
                },
            )
            .map_err(wrap)?;
        let out = Propagation {
            x: st.z.rows(0, n).into_owned(),
            monodromy: adv.monodromy.map(|m| engine.physical_block(&m)),
            crossings: adv.crossings.len(),
        };
        // hold the propagators of Newton iterates (the orbit is measured there next),
        // not those of the side evaluations of G_lambda
        if monodromy || reused {
            let props = engine.take_propagators();
            self.held = Some((param, props));
        }
        Ok(out)
    }
    fn orbit_info(
        &mut self,
        x: &DVector<f64>,
        periods: usize,
    ) -> Result<OrbitInfo<GearSummary>, ContError> {
        let param = self.value;
        let wrap = |source| ContError::Flow { param, source };
        let (mut engine, _) =
            engine_at(&self.sys, &self.flow, self.cells(), param, &mut self.held)?;
        let st = engine.state(x.as_slice(), 0).map_err(wrap)?;
        let info = measure(&mut engine, st, periods);
        let props = engine.take_propagators();
        self.held = Some((param, props));
        info.map_err(wrap)
    }
}

/// The orbit from `st` over `periods` periods: its margins and [`GearSummary`].
fn measure(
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
        let b = c.half_gap;
        margins.extend([lo - b, hi - b, lo + b, hi + b]);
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

/// Section samples repeating to this (relative) tolerance identify the attractor and its
/// period for [`land`], which then shoots to the orbit instead of marching on.
const LAND_LOOSE: f64 = 1e-5;

/// The attractor reached by marching from `x0` (the engine's own choice of cells): its
/// section state, periodicity, and the [`GearSummary`] over its period (over
/// `max_subharmonic` periods when none was found). The march runs until the samples
/// repeat with some period `k` to [`LAND_LOOSE`]; [`newton`] on the `k`-period map
/// (exact monodromy, the march's cells) then converges to the orbit, kept when it is
/// stable (it is the attractor the march was settling on); otherwise the march goes on
/// to `steady.tol`.
fn land(
    sys: &GearSystem,
    x0: &[f64],
    opts: &BranchOptions,
) -> Result<(Vec<f64>, geardyn_flow::Periodicity, GearSummary), ContError> {
    use geardyn_flow::Periodicity;
    let omega = sys.params().mesh.omega;
    let wrap = |source| ContError::Flow {
        param: omega,
        source,
    };
    let n = sys.n_phys();
    let mut engine = Engine::new(sys, opts.flow.clone()).map_err(wrap)?;
    let st = engine.state(x0, 0).map_err(wrap)?;
    let loose = SteadyOptions {
        tol: opts.steady.tol.max(LAND_LOOSE),
        ..opts.steady.clone()
    };
    let first = geardyn_flow::march_to_steady(&mut engine, st, &loose).map_err(wrap)?;
    if let Periodicity::Periodic { period: k } = first.periodicity {
        // the shot at this W with the march's cell count and cells
        let flow = FlowOptions {
            cells: Some(engine.n_cells()),
            ..opts.flow.clone()
        };
        let mut prob = GearProblem::new(sys.params(), "omega", flow)?;
        let props = engine.take_propagators();
        prob.held = Some((omega, props.clone()));
        engine.reuse_propagators(props);
        let x = DVector::from_column_slice(&first.state.z.as_slice()[..n]);
        // a failed shot (diverged, singular) or an unstable orbit leaves the march to decide
        if let Ok(sol) = newton(&mut prob, &x, k, &opts.cont.newton) {
            if multipliers(&sol.monodromy, omega).is_ok_and(|mu| is_stable(&mu)) {
                let info = prob.orbit_info(&sol.x, k)?;
                return Ok((sol.x.as_slice().to_vec(), first.periodicity, info.summary));
            }
        }
    }
    let end =
        geardyn_flow::march_to_steady(&mut engine, first.state, &opts.steady).map_err(wrap)?;
    let k = match end.periodicity {
        Periodicity::Periodic { period } => period,
        Periodicity::NotPeriodic => opts.steady.max_subharmonic,
    };
    let x = end.state.z.as_slice()[..n].to_vec();
    let info = measure(&mut engine, end.state, k).map_err(wrap)?;
    Ok((x, end.periodicity, info.summary))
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

/// Options of [`branch`] and [`jumps`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct BranchOptions {
    /// Integrator options (the cell count is chosen from `flow.tol` at an accepted point
    /// once the parameter has moved more than [`RECHOOSE`]` (1 + |lambda|)` from where it
    /// was last chosen, and held fixed in between).
    pub flow: FlowOptions,
    /// Continuation options.
    pub cont: ContOptions,
    /// March to the starting orbit (at `from`, from the static state).
    pub steady: SteadyOptions,
    /// Period of the orbits in forcing periods (default 1).
    pub period: usize,
    /// How far past a fold the jump is simulated, in W (default 1e-4).
    pub jump_offset: f64,
    /// Initial offset along the critical eigenvector when switching at a period
    /// doubling (default 1e-2).
    pub switch_delta: f64,
}

impl Default for BranchOptions {
    fn default() -> Self {
        Self {
            flow: FlowOptions::default(),
            cont: ContOptions::default(),
            steady: SteadyOptions::default(),
            period: 1,
            jump_offset: 1e-4,
            switch_delta: 1e-2,
        }
    }
}

/// One point of a branch. Serialised with the parameter value under the parameter's
/// name (`omega`, `eps`, ...).
#[derive(Debug, Clone, PartialEq)]
pub struct BranchPoint {
    /// Name of the continued parameter.
    pub param: String,
    /// Its value.
    pub value: f64,
    /// Section state `[q; q']` at t = 0.
    pub state: Vec<f64>,
    /// Amplitude of p.
    pub p_a: f64,
    /// Mean of p.
    pub p_m: f64,
    /// Max of p.
    pub p_max: f64,
    /// Min of p.
    pub p_min: f64,
    /// Floquet multipliers `[re, im]`, largest modulus first.
    pub multipliers: Vec<[f64; 2]>,
    /// Every multiplier inside the unit circle.
    pub stable: bool,
    /// Contact pattern.
    pub contact: Contact,
    /// Backlash crossings per forcing period.
    pub crossings_per_period: f64,
    /// Shooting residual `|phi(x) - x|_inf`.
    pub residual: f64,
    /// The parameter component of the unit tangent.
    pub dparam_ds: f64,
    /// Arclength from the start.
    pub s: f64,
}

impl Serialize for BranchPoint {
    fn serialize<S: Serializer>(&self, ser: S) -> Result<S::Ok, S::Error> {
        let mut m = ser.serialize_map(Some(14))?;
        m.serialize_entry(&self.param, &self.value)?;
        m.serialize_entry("state", &self.state)?;
        m.serialize_entry("p_a", &self.p_a)?;
        m.serialize_entry("p_m", &self.p_m)?;
        m.serialize_entry("p_max", &self.p_max)?;
        m.serialize_entry("p_min", &self.p_min)?;
        m.serialize_entry("multipliers", &self.multipliers)?;
        m.serialize_entry("stable", &self.stable)?;
        m.serialize_entry("contact", &self.contact)?;
        m.serialize_entry("crossings_per_period", &self.crossings_per_period)?;
        m.serialize_entry("residual", &self.residual)?;
        m.serialize_entry("dparam_ds", &self.dparam_ds)?;
        m.serialize_entry("s", &self.s)?;
        m.end()
    }
}

/// A located special point: `kind`, the parameter value under the parameter's name,
/// and its `data`.
#[derive(Debug, Clone, PartialEq)]
pub struct SpecialPoint {
    /// `fold`, `period_doubling`, `neimark_sacker` or `grazing`.
    pub kind: SpecialKind,
    /// The orbit at the point (its `param`/`value` are the location).
    pub data: BranchPoint,
    /// Width of the final parameter bracket of the location.
    pub param_bracket: f64,
    /// Contact pattern at the branch points before and after it.
    pub contact_before: Contact,
    /// See `contact_before`.
    pub contact_after: Contact,
    /// Stability at the branch points before and after it.
    pub stable_before: bool,
    /// See `stable_before`.
    pub stable_after: bool,
    /// Index of the branch point before it in `points`.
    pub after_point: usize,
}

#[derive(Serialize)]
struct SpecialData<'a> {
    #[serde(flatten)]
    point: &'a BranchPoint,
    param_bracket: f64,
    contact_before: Contact,
    contact_after: Contact,
    stable_before: bool,
    stable_after: bool,
    after_point: usize,
}

impl Serialize for SpecialPoint {
    fn serialize<S: Serializer>(&self, ser: S) -> Result<S::Ok, S::Error> {
        let mut m = ser.serialize_map(Some(3))?;
        m.serialize_entry("kind", &self.kind)?;
        m.serialize_entry(&self.data.param, &self.data.value)?;
        m.serialize_entry(
            "data",
            &SpecialData {
                point: &self.data,
                param_bracket: self.param_bracket,
                contact_before: self.contact_before,
                contact_after: self.contact_after,
                stable_before: self.stable_before,
                stable_after: self.stable_after,
                after_point: self.after_point,
            },
        )?;
        m.end()
    }
}

/// A branch of periodic orbits.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Branch {
    /// The continued parameter.
    pub param: String,
    /// Period of the orbits in forcing periods.
    pub period: usize,
    /// The requested interval.
    pub from: f64,
    /// See `from`.
    pub to: f64,
    /// Accepted points in arclength order.
    pub points: Vec<BranchPoint>,
    /// Located special points in arclength order.
    pub special_points: Vec<SpecialPoint>,
    /// `completed`, `max_steps`, or `failed` with `reason` and `last_param`.
    #[serde(flatten)]
    pub status: Stop,
    /// Counters.
    pub stats: ContStats,
    /// Shooting residual tolerance used (`|G|_inf <= tol (1 + |x|_inf)`).
    pub residual_tol: f64,
}

fn canonical(name: &str) -> String {
    match name {
        "w" | "omega" => "omega".into(),
        other => other.to_string(),
    }
}

fn to_point(name: &str, pt: &Point<GearSummary>) -> BranchPoint {
    let s = &pt.info.summary;
    BranchPoint {
        param: name.to_string(),
        value: pt.param,
        state: pt.x.as_slice().to_vec(),
        p_a: s.p_a,
        p_m: s.p_m,
        p_max: s.p_max,
        p_min: s.p_min,
        multipliers: pt.multipliers.clone(),
        stable: pt.stable,
        contact: s.contact,
        crossings_per_period: s.crossings_per_period,
        residual: pt.residual,
        dparam_ds: pt.tangent[pt.x.len()],
        s: pt.s,
    }
}

/// The serialisable branch of a core branch.
pub fn to_branch(
    name: &str,
    from: f64,
    to: f64,
    core: &CoreBranch<GearSummary>,
    tol: f64,
) -> Branch {
    let name = canonical(name);
    let points: Vec<BranchPoint> = core.points.iter().map(|p| to_point(&name, p)).collect();
    let special_points = core
        .specials
        .iter()
        .map(|sp| {
            let (a, b) = (
                &core.points[sp.after],
                &core.points[(sp.after + 1).min(core.points.len() - 1)],
            );
            SpecialPoint {
                kind: sp.kind,
                data: to_point(&name, &sp.point),
                param_bracket: sp.param_bracket,
                contact_before: a.info.summary.contact,
                contact_after: b.info.summary.contact,
                stable_before: a.stable,
                stable_after: b.stable,
                after_point: sp.after,
            }
        })
        .collect();
    Branch {
        param: name,
        period: core.period,
        from,
        to,
        points,
        special_points,
        status: core.stop.clone(),
        stats: core.stats,
        residual_tol: tol,
    }
}

/// The periodic orbit at `params` (parameter `name` set to `value`), found by marching
/// from the static state and polishing by Newton (or, when that fails, by Newton from
/// the static state).
///
/// # Errors
/// [`ContError::NoStart`] when Newton does not converge from the marched state.
pub fn start_orbit(
    prob: &mut GearProblem,
    value: f64,
    opts: &BranchOptions,
) -> Result<crate::shooting::Solution, ContError> {
    prob.set_param(value)?;
    let sys = prob.system().clone();
    let (x0, _, _) = land(&sys, &sys.static_state(), opts)?;
    let x0 = DVector::from_vec(x0);
    // the marched attractor may have another period than the one asked for: then try
    // Newton from the static state too
    solve_at(prob, &x0, opts.period, &opts.cont.newton)
        .or_else(|first| {
            let xs = DVector::from_vec(sys.static_state());
            solve_at(prob, &xs, opts.period, &opts.cont.newton).map_err(|_| first)
        })
        .map_err(|e| ContError::NoStart {
            param: value,
            period: opts.period,
            why: e.to_string(),
        })
}

/// The core branch in `name` over `[from, to]` from the attractor at `from`.
///
/// # Errors
/// Bad parameters or options, no starting orbit.
pub fn core_branch(
    params: &Params,
    name: &str,
    from: f64,
    to: f64,
    opts: &BranchOptions,
) -> Result<CoreBranch<GearSummary>, ContError> {
    opts.cont.validate()?;
    if !(1..=64).contains(&opts.period) {
        return Err(ContError::InvalidOption {
            name: "period",
            why: "must be between 1 and 64".into(),
        });
    }
    if !(from.is_finite() && to.is_finite() && from != to) {
        return Err(ContError::InvalidOption {
            name: "from/to",
            why: format!("need finite from != to, got {from}, {to}"),
        });
    }
    let mut prob = GearProblem::new(params, name, opts.flow.clone())?;
    let start = start_orbit(&mut prob, from, opts)?;
    let n = start.x.len();
    let mut guide = DVector::zeros(n + 1);
    guide[n] = if to > from { 1.0 } else { -1.0 };
    Ok(continuation(
        &mut prob,
        start,
        &guide,
        (from.min(to), from.max(to)),
        opts.period,
        &opts.cont,
    ))
}

/// The branch of period-`opts.period` orbits in the parameter `name` (`omega`, `eps`,
/// `fm`, `zeta`, `fah`, ...) from the attractor at `from` to `to`, with multipliers,
/// stability, contact pattern, and every special point located. A branch that cannot
/// be continued to `to` comes back with `status: failed`, the reason and the points so far.
///
/// # Errors
/// Bad parameters or options, or no periodic orbit at `from`.
pub fn branch(
    params: &Params,
    name: &str,
    from: f64,
    to: f64,
    opts: &BranchOptions,
) -> Result<Branch, ContError> {
    let core = core_branch(params, name, from, to, opts)?;
    Ok(to_branch(name, from, to, &core, opts.cont.newton.tol))
}

/// Where a frequency sweep jumps.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum JumpKind {
    /// An increasing-W sweep jumps here.
    UpSweep,
    /// A decreasing-W sweep jumps here.
    DownSweep,
}

/// A jump: a fold that ends a stable branch.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Jump {
    /// `up_sweep` or `down_sweep`.
    pub kind: JumpKind,
    /// The fold frequency.
    pub omega: f64,
    /// `p_a` of the orbit at the fold.
    pub p_a_before: f64,
    /// `p_a` of the attractor the motion lands on.
    pub p_a_after: f64,
    /// The frequency the landing was simulated at (`omega` plus or minus `jump_offset`).
    pub omega_after: f64,
    /// Period of the attractor landed on (`None`: not periodic within the budget).
    pub period_after: Option<usize>,
    /// Contact pattern of the fold orbit.
    pub contact_before: Contact,
    /// Contact pattern of the attractor landed on.
    pub contact_after: Contact,
}

/// The jumps of a frequency range.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Jumps {
    /// The jumps in arclength order of the branch.
    pub jumps: Vec<Jump>,
    /// The range.
    pub from: f64,
    /// See `from`.
    pub to: f64,
    /// Status of the underlying branch.
    #[serde(flatten)]
    pub status: Stop,
}

/// The jumps of a computed W branch: every fold with a stable side, simulated from the
/// fold orbit at `jump_offset` past the fold.
///
/// # Errors
/// Model or engine failures of the landing simulation.
pub fn jumps_of(
    params: &Params,
    core: &CoreBranch<GearSummary>,
    opts: &BranchOptions,
) -> Result<Vec<Jump>, ContError> {
    let mut out = Vec::new();
    for sp in core.specials.iter().filter(|s| s.kind == SpecialKind::Fold) {
        let a = &core.points[sp.after];
        let Some(b) = core.points.get(sp.after + 1) else {
            continue;
        };
        if a.stable == b.stable {
            continue;
        }
        let n = a.x.len();
        let dir = a.tangent[n].signum();
        let omega = sp.point.param;
        let omega_after = omega + dir * opts.jump_offset;
        let mut p = params.clone();
        p.mesh.omega = omega_after;
        let sys = GearSystem::new(&p).map_err(model_err(omega_after))?;
        let (_, periodicity, after) = land(&sys, sp.point.x.as_slice(), opts)?;
        out.push(Jump {
            kind: if dir > 0.0 {
                JumpKind::UpSweep
            } else {
                JumpKind::DownSweep
            },
            omega,
            p_a_before: sp.point.info.summary.p_a,
            p_a_after: after.p_a,
            omega_after,
            period_after: match periodicity {
                geardyn_flow::Periodicity::Periodic { period } => Some(period),
                geardyn_flow::Periodicity::NotPeriodic => None,
            },
            contact_before: sp.point.info.summary.contact,
            contact_after: after.contact,
        });
    }
    Ok(out)
}

/// The jump-up and jump-down frequencies of W in `[from, to]`: the W branch from the
/// attractor at `from`, its folds that end a stable branch, and the attractor each jump
/// lands on.
///
/// # Errors
/// As [`branch`], and failures of the landing simulation.
pub fn jumps(
    params: &Params,
    from: f64,
    to: f64,
    opts: &BranchOptions,
) -> Result<Jumps, ContError> {
    let core = core_branch(params, "omega", from, to, opts)?;
    Ok(Jumps {
        jumps: jumps_of(params, &core, opts)?,
        from,
        to,
        status: core.stop,
    })
}

/// Switch at a period doubling of a computed branch onto the period-`2m` branch and
/// continue it within `[from, to]` of the parameter `name`.
///
/// # Errors
/// [`ContError::NoStart`] when the switch fails; bad parameters.
pub fn period_doubling_branch(
    params: &Params,
    name: &str,
    pd: &SpecialPoint,
    period: usize,
    from: f64,
    to: f64,
    opts: &BranchOptions,
) -> Result<Branch, ContError> {
    let mut prob = GearProblem::new(params, name, opts.flow.clone())?;
    let x = DVector::from_vec(pd.data.state.clone());
    let sw = switch_period_doubling(
        &mut prob,
        &x,
        pd.data.value,
        period,
        opts.switch_delta,
        &opts.cont.newton,
    )?;
    let core = continuation(
        &mut prob,
        sw.solution,
        &sw.guide,
        (from.min(to), from.max(to)),
        2 * period,
        &opts.cont,
    );
    Ok(to_branch(name, from, to, &core, opts.cont.newton.tol))
}

/// Multipliers of the orbit through `x` at the problem's parameter (for checks).
///
/// # Errors
/// Engine or eigenvalue failures.
pub fn multipliers_at(
    prob: &mut GearProblem,
    x: &DVector<f64>,
    periods: usize,
) -> Result<Vec<[f64; 2]>, ContError> {
    let pr = prob.propagate(x, periods, true)?;
    let mono = pr.monodromy.ok_or(ContError::Singular {
        param: prob.param(),
    })?;
    multipliers(&mono, prob.param())
}
