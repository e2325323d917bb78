//! The picture of `geardyn branch --cascade`: p_a of every branch against the
//! parameter, stable solid and unstable dashed, one colour per period, special points
//! marked.

use super::paper::{short_name, stability_runs};
use super::plot::{Figure, Panel, Series, Style};
use geardyn_analysis::Cascade;
use geardyn_cont::SpecialKind;

/// The figure of a cascade.
pub(crate) fn figure(c: &Cascade, case: &str) -> Figure {
    let mut series = Vec::new();
    let mut periods: Vec<usize> = c.branches.iter().map(|b| b.branch.period).collect();
    periods.sort_unstable();
    periods.dedup();
    for b in &c.branches {
        let colour = periods
            .iter()
            .position(|p| *p == b.branch.period)
            .unwrap_or(0);
        // one legend entry per period
        let mut label = (!c.branches[..b.index]
            .iter()
            .any(|o| o.branch.period == b.branch.period))
        .then(|| format!("period {}", b.branch.period));
        for (stable, run) in stability_runs(&b.branch, "p_a") {
            series.push(Series {
                points: run,
                colour,
                style: if stable { Style::Solid } else { Style::Dashed },
                label: label.take(),
                names: Vec::new(),
            });
        }
        let (points, names) = b
            .branch
            .special_points
            .iter()
            .map(|sp| {
                let name = match sp.kind {
                    SpecialKind::Grazing => "g",
                    k => short_name(k),
                };
                ((sp.data.value, sp.data.p_a), name.to_string())
            })
            .unzip();
        series.push(Series {
            points,
            colour,
            style: Style::Crosses,
            label: None,
            names,
        });
    }
    let x = if c.param == "omega" {
        "W (mesh frequency / natural frequency)".to_string()
    } else {
        c.param.clone()
    };
    Figure {
        title: format!("{case}: period-doubling cascade (depth {})", c.depth),
        key: format!(
            "{} branches: p_a of the orbits, stable solid, unstable dashed; fold, PD, NS, \
             g (grazing) marked",
            c.branches.len()
        ),
        panels: vec![Panel {
            x_label: x,
            y_label: "p_a (alternating mesh displacement)".into(),
            series,
            x_range: Some((c.from.min(c.to), c.from.max(c.to))),
        }],
        width: 900,
        panel_height: 480,
    }
}
