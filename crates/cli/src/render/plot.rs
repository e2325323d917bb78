//! Line charts of the paper's figures (plotters): stacked panels sharing a horizontal
//! axis, one colour per curve family (eps value), with a legend, and named points
//! (special points of a branch) labelled without overlap.

use super::labels::Placer;
use super::{draw_err, Drawing, PALETTE};
use crate::error::CliResult;
use plotters::coord::Shift;
use plotters::prelude::*;

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum Style {
    /// A solid line (a stable branch, or a sweep drawn as a line).
    Solid,
    /// A dashed line (an unstable branch).
    Dashed,
    /// Small filled dots (an up sweep).
    Dots,
    /// Small hollow circles (a down sweep).
    Circles,
    /// A jump: a thin dashed segment with a cross at each end.
    Jump,
    /// Crosses (special points).
    Crosses,
}

/// One drawn series.
#[derive(Debug, Clone)]
pub(crate) struct Series {
    /// The points (non-finite ones are skipped).
    pub points: Vec<(f64, f64)>,
    /// Index into the palette.
    pub colour: usize,
    /// How it is drawn.
    pub style: Style,
    /// Legend entry (only the first series of a colour needs one).
    pub label: Option<String>,
    /// A label per point drawn beside it (special points: `fold`, `PD`, `NS`,
    /// `grazing`), or empty for none.
    pub names: Vec<String>,
}

/// One panel: a quantity against the common horizontal axis.
#[derive(Debug, Clone)]
pub(crate) struct Panel {
    /// Horizontal axis label.
    pub x_label: String,
    /// Vertical axis label.
    pub y_label: String,
    /// The series.
    pub series: Vec<Series>,
    /// Horizontal range to show (default: that of the points), so that stacked panels
    /// with sparse data share the axis.
    pub x_range: Option<(f64, f64)>,
}

fn colour(i: usize) -> RGBColor {
    // the first six colours of the palette
    PALETTE[i % 6]
}

/// Bounds of the finite points of a panel, padded. The vertical axis starts at 0 when
/// the values are non-negative and reach down to within half their span of 0 (an
/// amplitude); otherwise it spans the values (a mean such as `p_m`, far from 0).
fn bounds(panel: &Panel) -> ((f64, f64), (f64, f64)) {
    let pts = || {
        panel
            .series
            .iter()
            .flat_map(|s| s.points.iter())
            .filter(|(x, y)| x.is_finite() && y.is_finite())
    };
    let (mut x0, mut x1, mut y0, mut y1) = (f64::INFINITY, f64::NEG_INFINITY, 0.0, 0.0);
    let mut any = false;
    for &(x, y) in pts() {
        if !any {
            (y0, y1) = (y, y);
            any = true;
        }
        x0 = f64::min(x0, x);
        x1 = f64::max(x1, x);
        y0 = f64::min(y0, y);
        y1 = f64::max(y1, y);
    }
    if !any {
        return ((0.0, 1.0), (0.0, 1.0));
    }
    if let Some((a, b)) = panel.x_range {
        (x0, x1) = (a, b);
    }
    if x1 <= x0 {
        x1 = x0 + 1.0;
    }
    let from_zero = y0 >= 0.0 && y0 <= 0.5 * (y1 - y0);
    let span = if from_zero { y1 } else { y1 - y0 };
    // a flat series gets a band of 5 % of its value (or 1e-3) around it
    let pad = if span > 0.0 {
        0.05 * span
    } else {
        0.05 * y1.abs().max(0.02)
    };
    let y0 = if from_zero { 0.0 } else { y0 - pad };
    ((x0, x1), (y0, y1 + pad))
}

/// Stacked panels under a title and a key: a [`Drawing`].
#[derive(Debug, Clone)]
pub(crate) struct Figure {
    /// The title line.
    pub title: String,
    /// The key line under it.
    pub key: String,
    /// The panels, top to bottom.
    pub panels: Vec<Panel>,
    /// Width in pixels.
    pub width: u32,
    /// Height of each panel in pixels.
    pub panel_height: u32,
}

/// Height of the title and the key's first line above the panels.
const HEAD: u32 = 56;
/// Height of each further line of the key.
const KEY_LINE: i32 = 17;

impl Figure {
    /// Height of the title and key.
    fn head(&self) -> u32 {
        HEAD + KEY_LINE as u32 * self.key.lines().count().saturating_sub(1) as u32
    }
}

impl Drawing for Figure {
    fn size(&self) -> (u32, u32) {
        (
            self.width,
            self.head() + self.panel_height * self.panels.len().max(1) as u32,
        )
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> CliResult<()> {
        let draw = |e: &dyn std::fmt::Display| draw_err(e);
        let (top, body) = root.split_vertically(self.head());
        top.draw(&Text::new(
            self.title.clone(),
            (12, 8),
            ("sans-serif", 18).into_font(),
        ))
        .map_err(|e| draw(&e))?;
        for (k, line) in self.key.lines().enumerate() {
            top.draw(&Text::new(
                line.to_string(),
                (12, 32 + KEY_LINE * k as i32),
                ("sans-serif", 13).into_font().color(&RGBColor(80, 80, 80)),
            ))
            .map_err(|e| draw(&e))?;
        }
        let areas = body.split_evenly((self.panels.len().max(1), 1));
        for (panel, area) in self.panels.iter().zip(areas.iter()) {
            draw_panel(root, panel, area)?;
        }
        Ok(())
    }
}

/// One panel on `area` (of `root`, where its point labels go).
fn draw_panel<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    panel: &Panel,
    area: &DrawingArea<DB, Shift>,
) -> CliResult<()> {
    let draw = |e: &dyn std::fmt::Display| draw_err(e);
    let ((x0, x1), (y0, y1)) = bounds(panel);
    let mut chart = ChartBuilder::on(area)
        .margin(12)
        .x_label_area_size(42)
        .y_label_area_size(60)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(|e| draw(&e))?;
    chart
        .configure_mesh()
        .light_line_style(RGBColor(235, 235, 235))
        .x_desc(panel.x_label.as_str())
        .y_desc(panel.y_label.as_str())
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 16))
        .draw()
        .map_err(|e| draw(&e))?;
    let mut labelled = false;
    for s in &panel.series {
        let c = colour(s.colour);
        let pts: Vec<(f64, f64)> = s
            .points
            .iter()
            .copied()
            .filter(|(x, y)| x.is_finite() && y.is_finite())
            .collect();
        if pts.is_empty() {
            continue;
        }
        let anno = match s.style {
            Style::Solid => chart
                .draw_series(LineSeries::new(pts, c.stroke_width(2)))
                .map_err(|e| draw(&e))?,
            Style::Dashed => chart
                .draw_series(DashedLineSeries::new(pts, 6, 4, c.stroke_width(1)))
                .map_err(|e| draw(&e))?,
            Style::Dots => chart
                .draw_series(pts.into_iter().map(|p| Circle::new(p, 2, c.filled())))
                .map_err(|e| draw(&e))?,
            Style::Circles => chart
                .draw_series(
                    pts.into_iter()
                        .map(|p| Circle::new(p, 3, c.stroke_width(1))),
                )
                .map_err(|e| draw(&e))?,
            Style::Crosses => chart
                .draw_series(
                    pts.into_iter()
                        .map(|p| Cross::new(p, 5, BLACK.stroke_width(2))),
                )
                .map_err(|e| draw(&e))?,
            Style::Jump => {
                chart
                    .draw_series(DashedLineSeries::new(
                        pts.clone(),
                        3,
                        3,
                        BLACK.stroke_width(1),
                    ))
                    .map_err(|e| draw(&e))?;
                chart
                    .draw_series(pts.into_iter().map(|p| Cross::new(p, 4, c.stroke_width(2))))
                    .map_err(|e| draw(&e))?
            }
        };
        if let Some(l) = &s.label {
            labelled = true;
            anno.label(l.as_str()).legend(move |(x, y)| {
                PathElement::new(vec![(x, y), (x + 18, y)], c.stroke_width(2))
            });
        }
    }
    if labelled {
        // the legend goes in the emptier corner of the right half
        let right: Vec<f64> = panel
            .series
            .iter()
            .flat_map(|s| s.points.iter())
            .filter(|(x, y)| *x > 0.5 * (x0 + x1) && y.is_finite())
            .map(|&(_, y)| y)
            .collect();
        let mid = 0.5 * (y0 + y1);
        let high = right.iter().filter(|&&y| y > mid).count();
        let position = if 2 * high > right.len() {
            SeriesLabelPosition::LowerRight
        } else {
            SeriesLabelPosition::UpperRight
        };
        chart
            .configure_series_labels()
            .position(position)
            .background_style(WHITE.mix(0.85))
            .border_style(RGBColor(180, 180, 180))
            .label_font(("sans-serif", 14))
            .draw()
            .map_err(|e| draw(&e))?;
    }
    label_points(root, &chart, panel)
}

/// The names of named points beside them, without overlap, inside the plotting area.
fn label_points<DB: DrawingBackend>(
    root: &DrawingArea<DB, Shift>,
    chart: &ChartContext<
        '_,
        DB,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    panel: &Panel,
) -> CliResult<()> {
    let (xr, yr) = chart.plotting_area().get_pixel_range();
    let mut placer = Placer::new((xr.start, yr.start, xr.end, yr.end));
    let named: Vec<((i32, i32), &str)> = panel
        .series
        .iter()
        .flat_map(|s| s.points.iter().zip(&s.names))
        .filter(|((x, y), _)| x.is_finite() && y.is_finite())
        .map(|(&p, n)| (chart.backend_coord(&p), n.as_str()))
        .collect();
    // the markers themselves stay visible
    for &((px, py), _) in &named {
        placer.block((px - 5, py - 5, px + 5, py + 5));
    }
    let font: TextStyle = ("sans-serif", 12).into_font().into();
    for ((px, py), name) in named {
        let size = root
            .estimate_text_size(name, &font)
            .map_err(|e| draw_err(&e))?;
        if let Some(pos) = placer.place((px, py), size) {
            root.draw(&Text::new(name.to_string(), pos, font.clone()))
                .map_err(|e| draw_err(&e))?;
        }
    }
    Ok(())
}
