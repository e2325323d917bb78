//! The picture of a regime chart, drawn from its JSON document (so `geardyn merge --svg`
//! draws the same picture from shards).

use super::grid::{cell, contact_name, grid_plot, Legend};
use super::labels::Placer;
use super::{draw_err, Drawing};
use crate::commands::chart::ChartDoc;
use crate::error::CliResult;
use geardyn_analysis::regime::CellPeriodicity;
use geardyn_model::Contact;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// Write the picture of a chart document: PNG when `path` ends in `.png`, else SVG (and
/// with `png` a PNG beside it).
pub(crate) fn write_svg(doc: &ChartDoc, path: &Path, png: bool) -> CliResult<()> {
    super::write(&ChartPicture(doc), path, png)
}

/// A chart document as a picture.
struct ChartPicture<'a>(&'a ChartDoc);

/// Axis label of a parameter name.
fn label(name: &str) -> String {
    match name {
        "omega" | "w" => "Omega_h (dimensionless mesh frequency)".into(),
        "eps" => "eps_1 (mesh stiffness variation)".into(),
        "fm" => "F_m (mean load)".into(),
        "fah" => "F_ah1 (alternating load)".into(),
        "zeta" => "zeta (mesh damping ratio)".into(),
        "b" => "b (half backlash)".into(),
        other => other.to_string(),
    }
}

/// Fill colour of a cell: by contact, darker where multi-valued.
fn fill(contact: Contact, multi: bool) -> RGBColor {
    let base = match contact {
        Contact::NoImpact => RGBColor(198, 219, 239),
        Contact::SingleSided => RGBColor(253, 208, 162),
        Contact::NoContact => RGBColor(218, 218, 235),
        Contact::DoubleSided => RGBColor(252, 146, 114),
    };
    if multi {
        let d = |c: u8| (f64::from(c) * 0.62) as u8;
        RGBColor(d(base.0), d(base.1), d(base.2))
    } else {
        base
    }
}

/// Legend order of the contact patterns.
fn rank(c: Contact) -> u8 {
    match c {
        Contact::NoImpact => 0,
        Contact::SingleSided => 1,
        Contact::NoContact => 2,
        Contact::DoubleSided => 3,
    }
}

/// The curves of the document: ((kind, period), polyline) and (kind, x, y) of the
/// codim-2 points.
type Polylines = Vec<((String, u64), Vec<(f64, f64)>)>;
type Marks = Vec<(String, f64, f64)>;

fn curves_of(doc: &ChartDoc) -> (Polylines, Marks) {
    let Some(c) = &doc.curves else {
        return (Vec::new(), Vec::new());
    };
    let s = |v: &serde_json::Value| v.as_str().unwrap_or("?").to_string();
    let lines = c["curves"]
        .as_array()
        .map(|cs| {
            cs.iter()
                .map(|cv| {
                    let pts = cv["points"]
                        .as_array()
                        .map(|ps| {
                            ps.iter()
                                .filter_map(|p| Some((p[0].as_f64()?, p[1].as_f64()?)))
                                .collect()
                        })
                        .unwrap_or_default();
                    ((s(&cv["kind"]), cv["period"].as_u64().unwrap_or(1)), pts)
                })
                .collect()
        })
        .unwrap_or_default();
    let marks = c["codim2"]
        .as_array()
        .map(|ps| {
            ps.iter()
                .filter_map(|p| Some((s(&p["kind"]), p["x"].as_f64()?, p["y"].as_f64()?)))
                .collect()
        })
        .unwrap_or_default();
    (lines, marks)
}

fn curve_colour(kind: &str) -> (RGBColor, bool) {
    match kind {
        "fold" => (RGBColor(0, 0, 0), false),
        "period_doubling" => (RGBColor(31, 119, 180), false),
        "neimark_sacker" => (RGBColor(44, 160, 44), false),
        "grazing" => (RGBColor(148, 103, 189), true),
        _ => (RGBColor(120, 120, 120), true),
    }
}

impl Drawing for ChartPicture<'_> {
    fn size(&self) -> (u32, u32) {
        (1000, 640)
    }

    /// Shaded cells, curves, codimension-two points (labelled without overlap), a legend
    /// on the right.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> CliResult<()> {
        draw_chart(self.0, root)
    }
}

fn draw_chart<DB: DrawingBackend>(doc: &ChartDoc, root: &DrawingArea<DB, Shift>) -> CliResult<()> {
    let draw = |e: &dyn std::fmt::Display| draw_err(e);
    let (width, legend_w) = (1000u32, 250u32);
    let (x, y) = (&doc.x, &doc.y);
    let (dx, dy) = (
        (x.to - x.from) / (x.n - 1) as f64,
        (y.to - y.from) / (y.n - 1) as f64,
    );
    let (lines, marks) = curves_of(doc);
    {
        let (plot, side) = root.split_horizontally(width - legend_w);
        let mut chart = grid_plot(
            &plot,
            format!("{}: regime chart ({} x {} grid)", doc.case, x.n, y.n),
            (x, y),
            (label(&x.name), label(&y.name)),
        )?;
        let roomy = x.n <= 60 && y.n <= 40;
        let mut classes: Vec<(Contact, bool)> = Vec::new();
        let (mut period_k, mut chaotic) = (false, false);
        for row in &doc.rows {
            for c in &row.cells {
                let multi = c.multi_valued == Some(true);
                if !classes.contains(&(c.contact, multi)) {
                    classes.push((c.contact, multi));
                }
                let rect = cell((x, y), (c.x, row.y), fill(c.contact, multi));
                chart.draw_series([rect]).map_err(|e| draw(&e))?;
                match c.periodicity {
                    // the period as a number where a cell has room for it, else a ring
                    CellPeriodicity::PeriodK { k } if roomy => {
                        period_k = true;
                        chart
                            .draw_series([Text::new(
                                k.to_string(),
                                (c.x - 0.2 * dx, row.y + 0.3 * dy),
                                ("sans-serif", 11).into_font(),
                            )])
                            .map_err(|e| draw(&e))?;
                    }
                    CellPeriodicity::PeriodK { .. } => {
                        period_k = true;
                        chart
                            .draw_series([Circle::new((c.x, row.y), 2, BLACK.stroke_width(1))])
                            .map_err(|e| draw(&e))?;
                    }
                    CellPeriodicity::NotPeriodic => {
                        chaotic = true;
                        chart
                            .draw_series([Circle::new((c.x, row.y), 2, BLACK.filled())])
                            .map_err(|e| draw(&e))?;
                    }
                    CellPeriodicity::Period1Stable => {}
                }
            }
        }
        let mut kinds: Vec<(String, u64)> = Vec::new();
        for (key, pts) in &lines {
            let (kind, period) = (&key.0, key.1);
            let (c, dashed) = curve_colour(kind);
            if !kinds.contains(key) {
                kinds.push(key.clone());
            }
            let pts: Vec<(f64, f64)> = pts
                .iter()
                .copied()
                .filter(|(a, b)| a.is_finite() && b.is_finite())
                .collect();
            // curves of period-k orbits: thin, in short dashes
            if period > 1 {
                chart
                    .draw_series(DashedLineSeries::new(pts, 3, 3, c.stroke_width(1)))
                    .map_err(|e| draw(&e))?;
            } else if dashed {
                chart
                    .draw_series(DashedLineSeries::new(pts, 6, 4, c.stroke_width(2)))
                    .map_err(|e| draw(&e))?;
            } else {
                chart
                    .draw_series(LineSeries::new(pts, c.stroke_width(2)))
                    .map_err(|e| draw(&e))?;
            }
        }
        let red = RGBColor(200, 0, 0);
        let (xr, yr) = chart.plotting_area().get_pixel_range();
        let mut placer = Placer::new((xr.start, yr.start, xr.end, yr.end));
        let at: Vec<(i32, i32)> = marks
            .iter()
            .map(|(_, mx, my)| chart.backend_coord(&(*mx, *my)))
            .collect();
        for &(px, py) in &at {
            placer.block((px - 6, py - 6, px + 6, py + 6));
        }
        let mark_font = ("sans-serif", 12).into_font().color(&red);
        for ((kind, mx, my), &p) in marks.iter().zip(&at) {
            chart
                .draw_series([Cross::new((*mx, *my), 6, red.stroke_width(2))])
                .map_err(|e| draw(&e))?;
            let size = root
                .estimate_text_size(kind, &mark_font)
                .map_err(|e| draw(&e))?;
            if let Some(pos) = placer.place(p, size) {
                root.draw(&Text::new(kind.clone(), pos, mark_font.clone()))
                    .map_err(|e| draw(&e))?;
            }
        }
        // the legend, drawn by hand in the side panel
        let font = ("sans-serif", 13).into_font();
        let mut legend = Legend::new(&side);
        classes.sort_by_key(|&(c, m)| (rank(c), m));
        for &(c, m) in &classes {
            let text = format!(
                "{}{}",
                contact_name(c),
                if m { ", multi-valued" } else { "" }
            );
            legend.swatch(fill(c, m), text)?;
        }
        if period_k && roomy {
            legend.entry(
                &|side, yy| {
                    side.draw(&Text::new("k", (16, yy - 7), font.clone()))
                        .map_err(|e| draw(&e))
                },
                "period k (k > 1)".into(),
            )?;
        } else if period_k {
            legend.entry(
                &|side, yy| {
                    side.draw(&Circle::new((20, yy), 3, BLACK.stroke_width(1)))
                        .map_err(|e| draw(&e))
                },
                "period k > 1".into(),
            )?;
        }
        if chaotic {
            legend.entry(
                &|side, yy| {
                    side.draw(&Circle::new((20, yy), 3, BLACK.filled()))
                        .map_err(|e| draw(&e))
                },
                "not periodic".into(),
            )?;
        }
        kinds.sort_by_key(|(_, period)| *period);
        for (kind, period) in &kinds {
            let (c, _) = curve_colour(kind);
            let width = if *period > 1 { 1 } else { 2 };
            let name = kind.replace('_', " ");
            legend.entry(
                &|side, yy| {
                    side.draw(&PathElement::new(
                        vec![(8, yy), (32, yy)],
                        c.stroke_width(width),
                    ))
                    .map_err(|e| draw(&e))
                },
                if *period > 1 {
                    format!("{name} curve, period {period}")
                } else {
                    format!("{name} curve")
                },
            )?;
        }
        if !marks.is_empty() {
            legend.entry(
                &|side, yy| {
                    side.draw(&Cross::new((20, yy), 6, red.stroke_width(2)))
                        .map_err(|e| draw(&e))
                },
                "codimension-two point".into(),
            )?;
        }
    }
    Ok(())
}
