//! Figs 15–19: the experimental validation, computed from the physical cases (Tables 2
//! and 3): the paper's predictions swept in W and converted to physical units, with the
//! dynamic transmission error (DTE) on the engine, the peaks and the dual-valued
//! intervals of each curve.

use super::sweeps::figure_sweep;
use super::{Failure, Variant};
use crate::response::{history, periods_of, Response};
use crate::sweep::grid;
use crate::{AnalysisError, Solver};
use geardyn_flow::Engine;
use geardyn_model::physical::{Comparison, Conversion, PhysicalCase};
use geardyn_model::{GearSystem, ModelError, Params};
use rayon::prelude::*;
use serde::Serialize;

/// Figures computed from a physical case, with the stem of its file (kubo.json,
/// munro-NN.json).
pub const PHYSICAL_FIGURES: [(u32, &str); 5] = [
    (15, "kubo"),
    (16, "munro-100"),
    (17, "munro-75"),
    (18, "munro-50"),
    (19, "munro-25"),
];

/// eps_1 of the time-varying predictions of Figs 15–19. The text does not give it (the
/// paper took k_h(t) from an elastic gear model, ref. 36); 0.2 is the middle of the range
/// its own parameter studies use (Figs 3–14: 0.1, 0.2, 0.4).
pub const PHYSICAL_EPS: f64 = 0.2;

/// `eps_r / eps_1` of the periodic mesh stiffness, as in the paper's periodic studies
/// (Figs 9 and 14: eps_1 / eps_2 = 2, eps_1 / eps_3 = 4).
const PERIODIC_EPS_RATIOS: [f64; 3] = [1.0, 0.5, 0.25];

/// `e_r / e_1` of Kubo's periodic transmission error, as in Fig. 9
/// (F_ah = 0.05, 0.02, 0.01).
const PERIODIC_E_RATIOS: [f64; 3] = [1.0, 0.4, 0.2];

/// W range of Figs 15–19 (the paper's axis ranges are not in the text): both LTI
/// coupled modes of Munro's rig (W = 0.70, 1.39) and Kubo's resonance (W = 1).
pub const PHYSICAL_RANGE: [f64; 2] = [0.3, 2.0];

/// Samples per response period for the DTE amplitude (the sampled extremes are within
/// about (pi / 720)^2 / 2 = 1e-5 of the exact ones, relative).
const DTE_SAMPLES: usize = 720;

/// One sweep point of a physical figure: the dimensionless response and its values in
/// physical units.
#[derive(Debug, Clone, Serialize)]
pub struct PhysPoint {
    /// The dimensionless steady response.
    #[serde(flatten)]
    pub response: Response,
    /// Pinion speed (rpm) at this W: mesh frequency = teeth_1 rpm / 60.
    pub speed_rpm: f64,
    /// Mesh frequency (Hz): W omega_n / 2 pi.
    pub mesh_frequency_hz: f64,
    /// `p_a b_c` in micrometres (p: dynamic minus static transmission error, eq. 2b).
    pub p_a_um: f64,
    /// Alternating amplitude (max - min) / 2 of the dynamic transmission error
    /// `p + e(t)` in micrometres (null when its evaluation failed).
    pub dte_a_um: Option<f64>,
}

impl PhysPoint {
    /// The horizontal value: pinion speed (`rpm`, Fig. 15) or mesh frequency.
    pub fn x(&self, rpm: bool) -> f64 {
        if rpm {
            self.speed_rpm
        } else {
            self.mesh_frequency_hz
        }
    }

    /// The plotted value: dynamic factor (`rpm`, Fig. 15) or DTE amplitude.
    pub fn y(&self, rpm: bool) -> Option<f64> {
        if rpm {
            self.response.dynamic_factor
        } else {
            self.dte_a_um
        }
    }
}

/// The largest value of a curve.
#[derive(Debug, Serialize, Clone, Copy)]
pub struct Peak {
    /// Its mesh frequency W.
    pub omega: f64,
    /// In the figure's horizontal unit (rpm or Hz).
    pub x: f64,
    /// The plotted value.
    pub value: f64,
}

/// Peaks and dual-valued intervals of a curve.
#[derive(Debug, Clone, Serialize)]
pub struct PhysSummary {
    /// Peak of the up sweep.
    pub peak_up: Option<Peak>,
    /// Peak of the down sweep.
    pub peak_down: Option<Peak>,
    /// Intervals `[x_from, x_to]` (figure units) where the up and down sweeps differ by
    /// more than 1% in the plotted quantity: the multi-valued regions bounded by the
    /// jumps (a non-periodic point can also differ).
    pub dual_valued: Vec<[f64; 2]>,
}

/// One predicted curve family of a physical figure.
#[derive(Debug, Clone, Serialize)]
pub struct PhysCurve {
    /// Legend text.
    pub label: String,
    /// eps_1.
    pub eps: f64,
    /// `eps_r / eps_1`.
    pub eps_ratios: Vec<f64>,
    /// Forcing harmonics.
    pub fah: Vec<f64>,
    /// The up sweep.
    pub up: Vec<PhysPoint>,
    /// The down sweep, in decreasing W.
    pub down: Vec<PhysPoint>,
    /// Peaks and dual-valued intervals.
    pub summary: PhysSummary,
    /// What failed.
    pub failures: Vec<Failure>,
}

/// The numbers of a physical figure.
#[derive(Debug, Clone)]
pub struct PhysicalFigure {
    /// The figure number.
    pub number: u32,
    /// Pinion speed in rpm and dynamic factor (Fig. 15), else mesh frequency in Hz and
    /// DTE amplitude.
    pub rpm: bool,
    /// The figure's title.
    pub title: String,
    /// The physical-to-dimensionless conversion (eq. 2c–e, 3b–3o).
    pub conversion: Conversion,
    /// Computed beside listed values (Tables 2, 3).
    pub comparison: Comparison,
    /// What the paper does not state and geardyn assumed.
    pub assumptions: Vec<String>,
    /// The converted parameters (eps = 0; each curve sets its harmonics).
    pub params: Params,
    /// The curve families.
    pub curves: Vec<PhysCurve>,
}

impl PhysicalFigure {
    /// Failed computations recorded.
    pub fn failures(&self) -> usize {
        self.curves.iter().map(|c| c.failures.len()).sum()
    }
}

/// The curve families of a physical figure: the paper's predictions.
fn physical_variants(number: u32, base: &Params) -> Result<Vec<Variant>, ModelError> {
    let with = |eps: f64, ratios: &[f64], e_ratios: &[f64]| -> Result<Params, ModelError> {
        let mut p = base.clone();
        p.mesh.eps = eps;
        p.mesh.eps_ratios = ratios.to_vec();
        p.mesh.eps_phases = vec![std::f64::consts::PI; ratios.len()];
        let e1 = base.mesh.fah[0];
        p.mesh.fah = e_ratios.iter().map(|r| r * e1).collect();
        p.mesh.fah_phases = vec![0.0; e_ratios.len()];
        p.validate()?;
        Ok(p)
    };
    let e = PHYSICAL_EPS;
    let out = if number == 15 {
        vec![
            Variant {
                label: "k_h constant, sinusoidal e(t)".into(),
                params: with(0.0, &[1.0], &[1.0])?,
            },
            Variant {
                label: format!("sinusoidal k_h(t) (eps = {e}) and e(t)"),
                params: with(e, &[1.0], &[1.0])?,
            },
            Variant {
                label: format!(
                    "periodic k_h(t) (eps_r = {e}, {}, {}) and e(t) (e_r / e_1 = 1, 0.4, 0.2)",
                    e / 2.0,
                    e / 4.0
                ),
                params: with(e, &PERIODIC_EPS_RATIOS, &PERIODIC_E_RATIOS)?,
            },
        ]
    } else {
        vec![
            Variant {
                label: format!(
                    "time-varying k_h(t) (eps_r = {e}, {}, {})",
                    e / 2.0,
                    e / 4.0
                ),
                params: with(e, &PERIODIC_EPS_RATIOS, &[1.0])?,
            },
            Variant {
                label: "time-invariant k_h".into(),
                params: with(0.0, &[1.0], &[1.0])?,
            },
        ]
    };
    Ok(out)
}

/// The alternating amplitude of the dynamic transmission error `p + e(t) / b_c`
/// (dimensionless) over the response period of `r`, sampled.
fn dte_amplitude(p: &Params, r: &Response, solver: &Solver) -> Result<f64, AnalysisError> {
    let mut p = p.clone();
    p.mesh.omega = r.omega;
    let sys = GearSystem::paper(&p)?;
    let wrap = AnalysisError::flow(r.omega);
    let mut engine = Engine::new(&sys, solver.flow.clone()).map_err(&wrap)?;
    let s = engine.state(&r.state, 0).map_err(&wrap)?;
    let k = periods_of(r.periodicity, &solver.steady);
    let h = history(&mut engine, &s, k, |_, period| {
        let t_end = k as f64 * period;
        let n = k * DTE_SAMPLES;
        (0..=n).map(|i| t_end * i as f64 / n as f64).collect()
    })
    .map_err(&wrap)?;
    let pc = sys.mesh_coord();
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for (t, z) in h.times.iter().zip(&h.states) {
        // e(t) / b_c = sum_r F_ahr cos(r W t + phi_er), eq. (3b, c)
        let e: f64 = p
            .forcing_harmonics()
            .enumerate()
            .map(|(i, (a, ph))| a * ((i + 1) as f64 * r.omega * t + ph).cos())
            .sum();
        let v = z[pc] + e;
        lo = lo.min(v);
        hi = hi.max(v);
    }
    Ok(0.5 * (hi - lo))
}

fn phys_point(
    p: &Params,
    r: Response,
    conv: &Conversion,
    solver: &Solver,
) -> (PhysPoint, Option<String>) {
    let (dte, fail) = match dte_amplitude(p, &r, solver) {
        Ok(a) => (Some(conv.micrometres(a)), None),
        Err(e) => (None, Some(format!("DTE at omega = {}: {e}", r.omega))),
    };
    let point = PhysPoint {
        speed_rpm: conv.speed_rpm(r.omega),
        mesh_frequency_hz: conv.mesh_frequency_hz(r.omega),
        p_a_um: conv.micrometres(r.p_a),
        dte_a_um: dte,
        response: r,
    };
    (point, fail)
}

fn peak(pts: &[PhysPoint], rpm: bool) -> Option<Peak> {
    pts.iter()
        .filter_map(|pt| {
            pt.y(rpm).filter(|v| v.is_finite()).map(|value| Peak {
                omega: pt.response.omega,
                x: pt.x(rpm),
                value,
            })
        })
        .max_by(|a, b| a.value.total_cmp(&b.value))
}

/// Where the up and down sweeps differ by more than 1 %, as intervals of x.
fn dual_valued(up: &[PhysPoint], down: &[PhysPoint], rpm: bool) -> Vec<[f64; 2]> {
    let mut out: Vec<[f64; 2]> = Vec::new();
    let mut open = false;
    for u in up {
        let d = down
            .iter()
            .find(|d| (d.response.omega - u.response.omega).abs() < 1e-9);
        let differ = match (u.y(rpm), d.and_then(|d| d.y(rpm))) {
            (Some(a), Some(b)) => (a - b).abs() > 0.01 * a.abs().max(b.abs()),
            _ => false,
        };
        let x = u.x(rpm);
        match (differ, open, out.last_mut()) {
            (true, true, Some(last)) => last[1] = x,
            (true, _, _) => out.push([x, x]),
            _ => {}
        }
        open = differ;
    }
    out
}

fn assumptions(rpm: bool) -> Vec<String> {
    let mut out = vec![
        format!(
            "eps_1 = {PHYSICAL_EPS} for the time-varying predictions (the text does not give k_h(t) of the rig)"
        ),
        "periodic k_h(t): eps_1 / eps_2 = 2, eps_1 / eps_3 = 4 (as in Figs 9 and 14), phases pi".into(),
        format!(
            "W from {} to {} (the paper's axis ranges are not in the text)",
            PHYSICAL_RANGE[0], PHYSICAL_RANGE[1]
        ),
    ];
    if rpm {
        out.push("periodic e(t): e_2 / e_1 = 0.4, e_3 / e_1 = 0.2 (as in Fig. 9), phases 0".into());
        out.push(
            "dynamic factor: max over the orbit of the elastic mesh force kappa(t) f_h(p) over F_m"
                .into(),
        );
    } else {
        out.push("e(t) sinusoidal (Table 3 lists one e)".into());
        out.push(
            "DTE: the dynamic transmission error p + e(t) (eq. 2b), alternating amplitude (max - min) / 2; p_a_um is p alone".into(),
        );
    }
    out
}

/// Compute physical figure `number` from `pc` with sweeps in W steps of `step`.
///
/// # Errors
/// The case does not convert, or a curve family or the W grid is invalid; solver
/// failures are recorded in the curves.
pub fn physical_figure(
    number: u32,
    pc: &PhysicalCase,
    solver: &Solver,
    step: f64,
) -> Result<PhysicalFigure, ModelError> {
    physical_figure_with(number, pc, solver, step, &|_, _| {})
}

/// [`physical_figure`], telling `progress(done, total)` after each sweep (up or down
/// of one curve; a progress bar; called from the worker threads).
///
/// # Errors
/// As [`physical_figure`].
pub fn physical_figure_with(
    number: u32,
    pc: &PhysicalCase,
    solver: &Solver,
    step: f64,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<PhysicalFigure, ModelError> {
    let conversion = pc.convert()?;
    let comparison = pc.compare()?;
    let base = pc.to_params(1.0)?;
    let variants = physical_variants(number, &base)?;
    let rpm = number == 15;
    let ws = grid(PHYSICAL_RANGE[0], PHYSICAL_RANGE[1], step)?;
    let jobs: Vec<(usize, bool)> = (0..variants.len())
        .flat_map(|i| [(i, true), (i, false)])
        .collect();
    let done = std::sync::atomic::AtomicUsize::new(0);
    let results: Vec<(Vec<PhysPoint>, Vec<String>)> = jobs
        .par_iter()
        .map(|&(i, up)| {
            let _tell = super::Tell(&done, jobs.len(), progress);
            let p = &variants[i].params;
            let out = figure_sweep(p, &ws, up, solver);
            let mut fail = out.failures;
            let mut pts = Vec::with_capacity(out.points.len());
            for r in out.points {
                let (pt, f) = phys_point(p, r, &conversion, solver);
                fail.extend(f);
                pts.push(pt);
            }
            (pts, fail)
        })
        .collect();
    let mut curves: Vec<PhysCurve> = variants
        .iter()
        .map(|v| PhysCurve {
            label: v.label.clone(),
            eps: v.params.mesh.eps,
            eps_ratios: v.params.mesh.eps_ratios.clone(),
            fah: v.params.mesh.fah.clone(),
            up: Vec::new(),
            down: Vec::new(),
            summary: PhysSummary {
                peak_up: None,
                peak_down: None,
                dual_valued: Vec::new(),
            },
            failures: Vec::new(),
        })
        .collect();
    for (&(i, up), (pts, fail)) in jobs.iter().zip(results) {
        let c = &mut curves[i];
        let what = if up { "up" } else { "down" };
        c.failures
            .extend(fail.into_iter().map(|reason| Failure { what, reason }));
        if up {
            c.up = pts;
        } else {
            c.down = pts;
        }
    }
    for c in &mut curves {
        c.summary = PhysSummary {
            peak_up: peak(&c.up, rpm),
            peak_down: peak(&c.down, rpm),
            dual_valued: dual_valued(&c.up, &c.down, rpm),
        };
    }
    let title = if rpm {
        format!("Fig. {number}: {} - predicted dynamic factor", pc.title)
    } else {
        format!(
            "Fig. {number}: {} - predicted dynamic transmission error",
            pc.title
        )
    };
    Ok(PhysicalFigure {
        number,
        rpm,
        title,
        conversion,
        comparison,
        assumptions: assumptions(rpm),
        params: base,
        curves,
    })
}
