//! The gear models in a plane of two named parameters, as the [`PlaneProblem`] whose
//! curves of special points `geardyn_cont::curves` traces.

use crate::problem::GearProblem;
use geardyn_cont::{ContError, PeriodicProblem, PlaneProblem};
use geardyn_flow::{Engine, FlowOptions, PwlSystem, Record};
use geardyn_model::{GearSystem, Model};
use nalgebra::{DMatrix, DVector};

fn flow_err(param: f64) -> impl Fn(geardyn_flow::FlowError) -> ContError {
    move |source| ContError::Flow { param, source }
}

/// The gear model in the plane of two named parameters `(a, b)` (`x` and `y` of a
/// chart), as a [`PlaneProblem`].
#[derive(Debug, Clone)]
pub struct Plane {
    base: Model,
    names: [String; 2],
    flow: FlowOptions,
    cells: Option<usize>,
    n: usize,
    period: usize,
}

impl Plane {
    /// The plane of the parameters `x` and `y` (names of [`Model::set`]) at `params`.
    ///
    /// # Errors
    /// [`ContError::Model`] for an unknown name or invalid parameters.
    pub fn new(params: &Model, x: &str, y: &str, flow: &FlowOptions) -> Result<Self, ContError> {
        let sys = GearSystem::new(params).map_err(|e| ContError::model(f64::NAN, e))?;
        for name in [x, y] {
            params
                .get(name)
                .map_err(|e| ContError::model(f64::NAN, e))?;
        }
        Ok(Self {
            base: params.clone(),
            names: [x.to_string(), y.to_string()],
            flow: flow.clone(),
            cells: None,
            n: sys.n_phys(),
            period: 1,
        })
    }

    /// The same plane seen through the `k`-period map: the curves of period-`k` orbits.
    pub fn with_period(&self, k: usize) -> Self {
        Self {
            period: k.max(1),
            ..self.clone()
        }
    }

    /// The dimension of the physical state.
    pub fn dim(&self) -> usize {
        self.n
    }

    /// The two parameter names.
    pub fn names(&self) -> &[String; 2] {
        &self.names
    }

    /// The parameters at `(a, b)`.
    ///
    /// # Errors
    /// [`ContError::Model`] for a value the model rejects.
    pub fn params_at(&self, a: f64, b: f64) -> Result<Model, ContError> {
        let mut p = self.base.clone();
        // `load_ratio` reads fah1: set it after the other parameter
        let order = if self.names[0] == "load_ratio" {
            [(1, b), (0, a)]
        } else {
            [(0, a), (1, b)]
        };
        for (i, v) in order {
            p.set(&self.names[i], v).map_err(|e| ContError::Model {
                param: v,
                source: format!("{} = {v}: {e}", self.names[i]).into(),
            })?;
        }
        Ok(p)
    }

    fn system(&self, a: f64, b: f64) -> Result<GearSystem, ContError> {
        GearSystem::new(&self.params_at(a, b)?).map_err(|e| ContError::Model {
            param: a,
            source: format!("{} = {a}, {} = {b}: {e}", self.names[0], self.names[1]).into(),
        })
    }

    fn flow_opts(&self) -> FlowOptions {
        let mut f = self.flow.clone();
        if f.cells.is_none() {
            f.cells = self.cells;
        }
        f
    }
}

impl PlaneProblem for Plane {
    fn dim(&self) -> usize {
        self.n
    }

    /// Choose the cell count at `(a, b)` and hold it.
    fn adapt(&mut self, [a, b]: [f64; 2]) -> Result<(), ContError> {
        if self.flow.cells.is_some() {
            return Ok(());
        }
        let sys = self.system(a, b)?;
        let e = Engine::new(&sys, self.flow.clone()).map_err(flow_err(a))?;
        self.cells = Some(e.n_cells());
        Ok(())
    }

    /// `phi_kT(x)` (k the plane's period) and (optionally) the monodromy of every state of `xs` at `(a, b)`,
    /// with one engine.
    fn propagate_states(
        &self,
        [a, b]: [f64; 2],
        xs: &[DVector<f64>],
        monodromy: bool,
    ) -> Result<Vec<(DVector<f64>, Option<DMatrix<f64>>)>, ContError> {
        let n = self.n;
        let sys = self.system(a, b)?;
        let mut engine = Engine::new(&sys, self.flow_opts()).map_err(flow_err(a))?;
        xs.iter()
            .map(|x| {
                let mut st = engine.state(x.as_slice(), 0).map_err(flow_err(a))?;
                let adv = engine
                    .advance(
                        &mut st,
                        self.period,
                        Record {
                            segments: false,
                            monodromy,
                        },
                    )
                    .map_err(flow_err(a))?;
                Ok((
                    st.z.rows(0, n).into_owned(),
                    adv.monodromy.map(|m| engine.physical_block(&m)),
                ))
            })
            .collect()
    }

    fn margins(&self, u: &DVector<f64>) -> Result<Vec<f64>, ContError> {
        let n = self.n;
        let p = self.params_at(u[n], u[n + 1])?;
        let mut prob = GearProblem::new(&p, &self.names[0], self.flow_opts())?;
        Ok(prob
            .orbit_info(&u.rows(0, n).into_owned(), self.period)?
            .margins)
    }

    fn period(&self) -> usize {
        self.period
    }
}
