//! The pictures of the paper's figures: panels of sweeps, branches and jumps, of time
//! histories, of the physical figures and of the bifurcation diagrams, as
//! [`Figure`]s (SVG or PNG).

use super::plot::{Figure, Panel, Series, Style};
use crate::error::CliResult;
use geardyn_analysis::paper::bifurcation::{Bifurcation, BIF_STARTS};
use geardyn_analysis::paper::physical::{PhysPoint, PhysicalFigure};
use geardyn_analysis::paper::{Curve, FigureData, HistoryCurve};
use geardyn_analysis::Response;
use geardyn_analysis::{Branch, BranchPoint};
use geardyn_cont::SpecialKind;

/// The value of a plotted quantity in a sweep point.
fn of_response(r: &Response, q: &str) -> Option<f64> {
    match q {
        "p_a" => Some(r.p_a),
        "p_m" => Some(r.p_m),
        "p_max" => Some(r.p_max),
        "p_min" => Some(r.p_min),
        "p_rms" => Some(r.p_rms),
        "y1_a" => r.y1.map(|m| m.a),
        "y1_m" => r.y1.map(|m| m.m),
        "y2_a" => r.y2.map(|m| m.a),
        "y2_m" => r.y2.map(|m| m.m),
        "dynamic_factor" => r.dynamic_factor,
        _ => None,
    }
}

/// The value of a plotted quantity on a branch point (p only).
fn of_branch(p: &BranchPoint, q: &str) -> Option<f64> {
    match q {
        "p_a" => Some(p.p_a),
        "p_m" => Some(p.p_m),
        "p_max" => Some(p.p_max),
        "p_min" => Some(p.p_min),
        _ => None,
    }
}

/// Axis label of a quantity, in the paper's notation.
fn axis_label(q: &str) -> String {
    match q {
        "p_a" => "p_a (alternating mesh displacement)".into(),
        "p_m" => "p_m (mean mesh displacement)".into(),
        "y1_a" => "y_g1a (alternating transverse displacement)".into(),
        "y2_a" => "y_g2a".into(),
        "dynamic_factor" => "dynamic factor".into(),
        other => other.into(),
    }
}

/// The label of a special point in a picture.
pub(crate) fn short_name(kind: SpecialKind) -> &'static str {
    match kind {
        SpecialKind::Fold => "fold",
        SpecialKind::PeriodDoubling => "PD",
        SpecialKind::NeimarkSacker => "NS",
        SpecialKind::Grazing => "grazing",
    }
}

/// Split a branch into runs of equal stability, each run sharing its end point with the
/// next so the drawn curve is continuous.
pub(crate) fn stability_runs(b: &Branch, q: &str) -> Vec<(bool, Vec<(f64, f64)>)> {
    let mut runs: Vec<(bool, Vec<(f64, f64)>)> = Vec::new();
    for pt in &b.points {
        let Some(v) = of_branch(pt, q) else { continue };
        let xy = (pt.value, v);
        match runs.last_mut() {
            Some((st, pts)) if *st == pt.stable => pts.push(xy),
            Some((_, pts)) => {
                let last = pts.last().copied();
                let mut fresh = Vec::new();
                fresh.extend(last);
                fresh.push(xy);
                runs.push((pt.stable, fresh));
            }
            None => runs.push((pt.stable, vec![xy])),
        }
    }
    runs
}

/// The series of one curve family in the panel of quantity `q`.
fn curve_series(c: &Curve, i: usize, q: &str, series: &mut Vec<Series>) {
    let pts = |rs: &[Response]| -> Vec<(f64, f64)> {
        rs.iter()
            .filter_map(|r| of_response(r, q).map(|v| (r.omega, v)))
            .collect()
    };
    let mut label = Some(c.label.clone());
    if let Some(b) = &c.branch {
        for (stable, run) in stability_runs(b, q) {
            series.push(Series {
                points: run,
                colour: i,
                style: if stable { Style::Solid } else { Style::Dashed },
                label: label.take(),
                names: Vec::new(),
            });
        }
        let (points, names) = b
            .special_points
            .iter()
            .filter_map(|sp| {
                of_branch(&sp.data, q)
                    .map(|v| ((sp.data.value, v), short_name(sp.kind).to_string()))
            })
            .unzip();
        series.push(Series {
            points,
            colour: i,
            style: Style::Crosses,
            label: None,
            names,
        });
        if q == "p_a" {
            for j in &c.jumps {
                series.push(Series {
                    points: vec![(j.omega, j.p_a_before), (j.omega, j.p_a_after)],
                    colour: i,
                    style: Style::Jump,
                    label: None,
                    names: Vec::new(),
                });
            }
        }
        series.push(Series {
            points: pts(&c.up),
            colour: i,
            style: Style::Dots,
            label: label.take(),
            names: Vec::new(),
        });
    } else {
        series.push(Series {
            points: pts(&c.up),
            colour: i,
            style: Style::Solid,
            label: label.take(),
            names: Vec::new(),
        });
    }
    series.push(Series {
        points: pts(&c.down),
        colour: i,
        style: Style::Circles,
        label: label.take(),
        names: Vec::new(),
    });
}

fn sweep_panels(curves: &[Curve], plots: &[String]) -> Vec<Panel> {
    plots
        .iter()
        .map(|q| {
            let mut series = Vec::new();
            for (i, c) in curves.iter().enumerate() {
                curve_series(c, i, q, &mut series);
            }
            Panel {
                x_label: "Omega_h (dimensionless mesh frequency)".into(),
                y_label: axis_label(q),
                series,
                x_range: None,
            }
        })
        .collect()
}

fn history_panel(histories: &[HistoryCurve]) -> Panel {
    Panel {
        x_label: "t / T_h (mesh periods)".into(),
        y_label: "p(t)".into(),
        series: histories
            .iter()
            .enumerate()
            .map(|(i, h)| Series {
                points: h
                    .t_over_period
                    .iter()
                    .copied()
                    .zip(h.p.iter().copied())
                    .collect(),
                colour: i,
                style: Style::Solid,
                label: Some(h.label.clone()),
                names: Vec::new(),
            })
            .collect(),
        x_range: None,
    }
}

/// The picture of a figure of Figs 3–14: one panel per plotted quantity (or the time
/// histories at `omega`), keyed for branches when `with_branch`.
///
/// # Errors
/// Drawing failures.
pub(crate) fn figure(
    title: &str,
    data: &FigureData,
    plots: &[String],
    with_branch: bool,
    omega: f64,
) -> CliResult<Figure> {
    let (key, panels) = if data.curves.is_empty() {
        (
            format!("steady p(t) over one response period at Omega_h = {omega}"),
            vec![history_panel(&data.histories)],
        )
    } else {
        let key = if with_branch {
            "branch: solid stable, dashed unstable; crosses: special points (fold, PD period doubling, \
             NS Neimark-Sacker, grazing)\nblack dashed verticals: jumps; dots: up sweep, circles: down sweep"
        } else {
            "line: up sweep; circles: down sweep"
        };
        (key.to_string(), sweep_panels(&data.curves, plots))
    };
    Ok(Figure {
        title: title.into(),
        key,
        panels,
        width: 900,
        panel_height: 380,
    })
}

/// The picture of a physical figure (Figs 15–19).
///
/// # Errors
/// Drawing failures.
pub(crate) fn physical(fig: &PhysicalFigure) -> CliResult<Figure> {
    let rpm = fig.rpm;
    let mut series = Vec::new();
    for (i, c) in fig.curves.iter().enumerate() {
        let pts = |v: &[PhysPoint]| -> Vec<(f64, f64)> {
            v.iter()
                .filter_map(|pt| pt.y(rpm).map(|y| (pt.x(rpm), y)))
                .collect()
        };
        series.push(Series {
            points: pts(&c.up),
            colour: i,
            style: Style::Solid,
            label: Some(c.label.clone()),
            names: Vec::new(),
        });
        series.push(Series {
            points: pts(&c.down),
            colour: i,
            style: Style::Circles,
            label: None,
            names: Vec::new(),
        });
    }
    let panel = Panel {
        x_label: if rpm {
            "pinion speed (rpm)".into()
        } else {
            "mesh frequency (Hz)".into()
        },
        y_label: if rpm {
            "dynamic factor".into()
        } else {
            "dynamic transmission error (µm)".into()
        },
        series,
        x_range: None,
    };
    let key = "line: up sweep; circles: down sweep; the experiment is not drawn (not in the paper's text)";
    Ok(Figure {
        title: fig.title.clone(),
        key: key.into(),
        panels: vec![panel],
        width: 900,
        panel_height: 480,
    })
}

/// The picture of the bifurcation diagrams over W in `(from, to)`: one panel of section
/// samples per eps, one of the exponents.
///
/// # Errors
/// Drawing failures.
pub(crate) fn bifurcation(
    title: &str,
    b: &Bifurcation,
    (from, to): (f64, f64),
) -> CliResult<Figure> {
    let axis = "Omega_h (dimensionless mesh frequency)";
    let mut panels = Vec::new();
    let mut exponents = Vec::new();
    for &eps in &b.eps_values {
        let mut series = Vec::new();
        for (i, d) in b.diagrams.iter().enumerate() {
            if d.eps != eps {
                continue;
            }
            let colour = i % BIF_STARTS.len();
            series.push(Series {
                points: d
                    .points
                    .iter()
                    .flat_map(|pt| pt.samples.iter().map(move |v| (pt.parameter, *v)))
                    .collect(),
                colour,
                style: Style::Dots,
                label: Some(format!("from the {}", d.start)),
                names: Vec::new(),
            });
            exponents.push(Series {
                points: d
                    .points
                    .iter()
                    .filter_map(|pt| pt.exponent.map(|e| (pt.parameter, e[0])))
                    .collect(),
                colour: i,
                style: Style::Circles,
                label: Some(format!("eps = {eps}, from the {}", d.start)),
                names: Vec::new(),
            });
        }
        panels.push(Panel {
            x_label: axis.into(),
            y_label: format!("p(kT), eps = {eps}"),
            series,
            x_range: Some((from, to)),
        });
    }
    panels.push(Panel {
        x_label: axis.into(),
        y_label: "largest Lyapunov exponent".into(),
        series: exponents,
        x_range: Some((from, to)),
    });
    let key = "dots: 100 section samples per W after the steady state; circles: exponent of the non-periodic points";
    Ok(Figure {
        title: title.into(),
        key: key.into(),
        panels,
        width: 900,
        panel_height: 300,
    })
}
