//! The gear models as a [`PeriodicProblem`]: a [`GearSystem`] in any scalar parameter
//! (by name, through [`Model::set`]), with the cell count chosen at accepted points and
//! the cell propagators reused between the evaluations at one parameter value.

use crate::orbit::measure;
use geardyn_cont::{ContError, OrbitInfo, PeriodicProblem, Propagation};
use geardyn_flow::{Engine, FlowOptions, Propagators, PwlSystem, Record};
use geardyn_model::Contact;
use geardyn_model::{GearSystem, Model};
use nalgebra::DVector;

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
    params: Model,
    name: String,
    value: f64,
    sys: GearSystem,
    flow: FlowOptions,
    /// The cell count chosen by `adapt` and the parameter value it was chosen at.
    chosen: Option<(usize, f64)>,
    /// The cell propagators of the last engine at the parameter value they belong to:
    /// an orbit measured at the value of the last Newton iterate, or Newton at a fixed
    /// value, reuses them instead of computing every cell again.
    pub(crate) held: Option<(f64, Propagators)>,
}

impl GearProblem {
    /// The problem at `params`, continued in `name` (any name of [`Model::set`]).
    ///
    /// # Errors
    /// [`ContError::Model`] for an unknown name or invalid parameters.
    pub fn new(params: &Model, name: &str, flow: FlowOptions) -> Result<Self, ContError> {
        let value = params
            .get(name)
            .map_err(|e| ContError::model(f64::NAN, e))?;
        let sys = GearSystem::new(params).map_err(|e| ContError::model(value, e))?;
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
    pub fn params(&self) -> &Model {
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
            .map_err(|e| ContError::model(value, e))?;
        self.sys = GearSystem::new(&self.params).map_err(|e| ContError::model(value, e))?;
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
