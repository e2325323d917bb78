//! Floquet maps of gear cases: one region of a [`GearSystem`] as a
//! [`geardyn_stability::LtvFamily`] in two named parameters of [`Model::set`].
//!
//! The affine parts `A0`, `A1` are the physical block of the system's own split
//! ([`PwlSystem::affine_parts`]); the excitation is the mesh frequency and the stiffness
//! harmonics. The matrices are built at a probe excitation (`eps = 0.5`, one harmonic)
//! since they do not depend on it, so a map may reach `sum |eps_r| = 1`, the edge of the
//! Ince–Strutt chart the default axis ends at. Every grid value goes through
//! [`Model::with`] first ([`check_axes`]).

use crate::{AnalysisError, AxisValueError};
use geardyn_flow::{
    uniform_region, Engine, FlowError, FlowOptions, Frozen, PwlSystem, Record, Region, DRIVE,
};
use geardyn_model::{GearSystem, Model, ModelError, Params};
use geardyn_stability::{
    Axis, Excitation, FloquetMap, LtvFamily, LtvMatrices, MapLine, MapOptions, Monodromy,
    StabilityError,
};
use nalgebra::DMatrix;
use std::sync::Arc;

/// The parameters that only change the period or `kappa(t)` (or the forcing): `A0`, `A1`
/// do not depend on them.
fn keeps_matrices(name: &str) -> bool {
    let base = name.trim_end_matches(|c: char| c.is_ascii_digit());
    matches!(
        base,
        "omega" | "w" | "eps" | "fm" | "fah" | "fat" | "omega_t"
    )
}

fn system_error(e: ModelError) -> StabilityError {
    StabilityError::System(Arc::new(e))
}

/// The homogeneous system of `region` (default: every clearance in drive contact, the
/// linear time-varying system of the paper's b = 0 cases) at `params`.
///
/// # Errors
/// Invalid parameters (other than the stiffness harmonics), a region out of range.
pub fn ltv_parts(params: &Model, region: Option<Region>) -> Result<LtvMatrices, StabilityError> {
    let mut probe = paper_of(params).map_err(system_error)?.clone();
    probe.mesh.omega = 1.0;
    probe.mesh.eps = 0.5;
    probe.mesh.eps_ratios = vec![1.0];
    probe.mesh.eps_phases = vec![0.0];
    let sys = GearSystem::paper(&probe).map_err(system_error)?;
    let region = match region {
        Some(r) if r >= sys.n_regions() => {
            return Err(StabilityError::InvalidRegion {
                region: r,
                n_regions: sys.n_regions(),
            })
        }
        Some(r) => r,
        None => uniform_region(sys.clearances().len(), DRIVE),
    };
    let (m, n) = (sys.dim(), sys.n_phys());
    let (mut a0, mut a1) = (DMatrix::zeros(m, m), DMatrix::zeros(m, m));
    if !sys.affine_parts(region, &mut a0, &mut a1) {
        return Err(StabilityError::UnsupportedDimension { dof: sys.dof() });
    }
    Ok(LtvMatrices {
        a0: a0.view((0, 0), (n, n)).into_owned(),
        a1: a1.view((0, 0), (n, n)).into_owned(),
        natural_frequencies: sys.natural_frequencies(),
    })
}

/// The mesh frequency and stiffness harmonics of `params`.
///
/// # Errors
/// A case that is not one of the paper's models.
pub fn excitation(params: &Model) -> Result<Excitation, ModelError> {
    let (e, phases) = paper_of(params)?.stiffness_harmonics().unzip();
    Ok(Excitation {
        omega: params.omega(),
        e,
        phases,
    })
}

/// The paper's parameters of a map's case.
fn paper_of(params: &Model) -> Result<&Params, ModelError> {
    params.require_paper(
        "a Floquet map",
        "its kernels take the paper's 1-DOF and 3-DOF models with Fourier stiffness",
    )
}

/// The region of a gearbox case at `params` as the stability crate sees a family that
/// integrates itself: `A0` the LTI state matrix at mean stiffness (its trace says whether
/// the system is undamped), `A1 = 0`, the natural frequencies.
fn gearbox_parts(params: &Model, region: Option<Region>) -> Result<LtvMatrices, StabilityError> {
    let sys = GearSystem::new(params).map_err(system_error)?;
    region_of(&sys, region)?;
    let (m_inv, k, c) = sys.lti_matrices();
    let n = sys.dof();
    let mut a0 = DMatrix::zeros(2 * n, 2 * n);
    a0.view_mut((0, n), (n, n)).fill_with_identity();
    a0.view_mut((n, 0), (n, n)).copy_from(&(-&m_inv * &k));
    a0.view_mut((n, n), (n, n)).copy_from(&(-&m_inv * &c));
    Ok(LtvMatrices {
        a1: DMatrix::zeros(2 * n, 2 * n),
        a0,
        natural_frequencies: sys.natural_frequencies(),
    })
}

/// `region`, checked, or every clearance in drive contact.
fn region_of(sys: &GearSystem, region: Option<Region>) -> Result<Region, StabilityError> {
    match region {
        Some(r) if r >= sys.n_regions() => Err(StabilityError::InvalidRegion {
            region: r,
            n_regions: sys.n_regions(),
        }),
        Some(r) => Ok(r),
        None => Ok(uniform_region(sys.clearances().len(), DRIVE)),
    }
}

/// The homogeneous monodromy over one period of `region` of a gearbox case at
/// `params`, by the engine on the frozen region (no crossings), cells chosen to `tol`.
fn gearbox_monodromy(
    params: &Model,
    region: Option<Region>,
    tol: f64,
) -> Result<(DMatrix<f64>, usize), StabilityError> {
    let sys = GearSystem::new(params).map_err(system_error)?;
    let frozen = Frozen {
        sys: &sys,
        region: region_of(&sys, region)?,
    };
    let opts = FlowOptions {
        tol,
        ..FlowOptions::default()
    };
    let flow = |e: FlowError| {
        system_error(ModelError::Flow {
            omega: params.omega(),
            source: e,
        })
    };
    let mut engine = Engine::new(&frozen, opts).map_err(flow)?;
    let mut st = engine.state(&vec![0.0; sys.n_phys()], 0).map_err(flow)?;
    let rec = Record {
        segments: false,
        monodromy: true,
    };
    let adv = engine.advance(&mut st, 1, rec).map_err(flow)?;
    let mono = adv.monodromy.expect("asked for");
    Ok((engine.physical_block(&mono), engine.grid_cells()))
}

/// A gear case's region over the plane of two named parameters.
#[derive(Debug, Clone)]
pub struct GearFamily<'a> {
    base: &'a Model,
    names: [String; 2],
    region: Option<Region>,
    base_parts: LtvMatrices,
    /// A gearbox case: the family integrates itself (the engine on the frozen region).
    own: bool,
}

impl<'a> GearFamily<'a> {
    /// The family of `region` of `params` over `x_name` × `y_name`.
    ///
    /// # Errors
    /// Unknown parameter names, invalid parameters, a region out of range.
    pub fn new(
        params: &'a Model,
        x_name: &str,
        y_name: &str,
        region: Option<Region>,
    ) -> Result<Self, AnalysisError> {
        params.get(x_name)?;
        params.get(y_name)?;
        let own = params.gearbox().is_some();
        Ok(Self {
            base: params,
            names: [x_name.to_string(), y_name.to_string()],
            region,
            base_parts: if own {
                gearbox_parts(params, region)?
            } else {
                ltv_parts(params, region)?
            },
            own,
        })
    }

    fn params_at(&self, x: f64, y: f64) -> Result<Model, StabilityError> {
        // grid values are checked by `check_axes`; boundary refinement evaluates between
        // them, where the same rules hold
        let mut p = self.base.clone();
        p.set(&self.names[0], x).map_err(system_error)?;
        p.set(&self.names[1], y).map_err(system_error)?;
        Ok(p)
    }
}

impl LtvFamily for GearFamily<'_> {
    fn matrices(&self, x: f64, y: f64) -> Result<LtvMatrices, StabilityError> {
        let p = self.params_at(x, y)?;
        if self.own {
            return gearbox_parts(&p, self.region);
        }
        ltv_parts(&p, self.region)
    }
    fn excitation(&self, x: f64, y: f64) -> Result<Excitation, StabilityError> {
        let p = self.params_at(x, y)?;
        if self.own {
            let sys = GearSystem::new(&p).map_err(system_error)?;
            return Ok(Excitation {
                omega: 2.0 * std::f64::consts::PI / sys.period(),
                e: Vec::new(),
                phases: Vec::new(),
            });
        }
        excitation(&p).map_err(system_error)
    }
    fn integrates_itself(&self) -> bool {
        self.own
    }
    fn own_monodromy(
        &self,
        x: f64,
        y: f64,
        tol: f64,
    ) -> Result<(DMatrix<f64>, usize), StabilityError> {
        gearbox_monodromy(&self.params_at(x, y)?, self.region, tol)
    }
    fn base(&self) -> Result<LtvMatrices, StabilityError> {
        Ok(self.base_parts.clone())
    }
    fn fixed_matrices(&self) -> bool {
        keeps_matrices(&self.names[0]) && keeps_matrices(&self.names[1])
    }
}

/// `params` with `name = value` by [`Model::with`], except that the stiffness may reach
/// zero (`sum |eps_r| = 1`, the Ince–Strutt chart's edge) when every other rule holds.
fn map_point(params: &Model, name: &str, value: f64) -> Result<Model, ModelError> {
    let e = match params.with(name, value) {
        Ok(p) => return Ok(p),
        Err(e) => e,
    };
    let mut p = params.clone();
    p.set(name, value)?;
    let Some(paper) = p.paper() else {
        return Err(e);
    };
    let swing: f64 = paper.stiffness_harmonics().map(|(e, _)| e.abs()).sum();
    if swing == 1.0 && p.with("eps", 0.0).is_ok() {
        return Ok(p);
    }
    Err(e)
}

/// Every value of both axes through [`Model::with`], with the other axis at each of its
/// end points: an [`AxisValueError`] naming the flag of the first bad one.
///
/// # Errors
/// As said.
pub fn check_axes(params: &Model, axes: [(&str, &Axis); 2]) -> Result<(), AnalysisError> {
    for k in 0..2 {
        let ((flag, ax), (other_flag, other)) = (axes[k], axes[1 - k]);
        for end in [other.from, other.to] {
            let q = map_point(params, &other.name, end).map_err(AxisValueError::at(
                other_flag,
                &other.name,
                end,
            ))?;
            for v in ax.values() {
                map_point(&q, &ax.name, v).map_err(AxisValueError::at(flag, &ax.name, v))?;
            }
        }
    }
    Ok(())
}

/// The Floquet map of a gear case ([`geardyn_stability::floquet_map`] on its
/// [`GearFamily`] of `opts.region`).
///
/// # Errors
/// As [`GearFamily::new`] and [`geardyn_stability::floquet_map`].
pub fn floquet_map(
    params: &Model,
    x: &Axis,
    y: &Axis,
    opts: &MapOptions,
) -> Result<FloquetMap, AnalysisError> {
    let family = GearFamily::new(params, &x.name, &y.name, opts.region)?;
    centers_in_w(params, geardyn_stability::floquet_map(&family, x, y, opts)?)
}

/// A gearbox's tongues are labelled in its system frequency `2 pi / T = W / q` (`q` the
/// common denominator of the mesh ratios: every mesh and load runs at a multiple of
/// it); their `center` is given in `W`, the map's own frequency.
fn centers_in_w(params: &Model, mut map: FloquetMap) -> Result<FloquetMap, AnalysisError> {
    if params.gearbox().is_some() {
        let sys = GearSystem::new(params)?;
        let q = params.omega() * sys.period() / (2.0 * std::f64::consts::PI);
        for b in &mut map.boundaries {
            b.center *= q;
        }
    }
    Ok(map)
}

/// The grid lines `lines` of [`floquet_map`] ([`geardyn_stability::floquet_map_lines`]).
///
/// # Errors
/// As [`floquet_map`].
pub fn floquet_map_lines(
    params: &Model,
    x: &Axis,
    y: &Axis,
    opts: &MapOptions,
    lines: &[usize],
) -> Result<Vec<MapLine>, AnalysisError> {
    let family = GearFamily::new(params, &x.name, &y.name, opts.region)?;
    Ok(geardyn_stability::floquet_map_lines(
        &family, x, y, opts, lines,
    )?)
}

/// The map from its lines ([`geardyn_stability::floquet_map_from_lines`]).
///
/// # Errors
/// As [`floquet_map`].
pub fn floquet_map_from_lines(
    params: &Model,
    x: &Axis,
    y: &Axis,
    opts: &MapOptions,
    lines: Vec<MapLine>,
) -> Result<FloquetMap, AnalysisError> {
    let family = GearFamily::new(params, &x.name, &y.name, opts.region)?;
    let map = geardyn_stability::floquet_map_from_lines(&family, x, y, opts, lines)?;
    centers_in_w(params, map)
}

/// The monodromy over one mesh period of the homogeneous system of `region` at `params`,
/// cells chosen to `tol` ([`geardyn_stability::monodromy`]).
///
/// # Errors
/// Invalid parameters or region, tolerance not reached, non-finite result.
pub fn monodromy(
    params: &Model,
    region: Option<Region>,
    tol: f64,
) -> Result<Monodromy, StabilityError> {
    geardyn_stability::monodromy(
        &ltv_parts(params, region)?,
        &excitation(params).map_err(system_error)?,
        tol,
    )
}
