//! The picture of a basin map, drawn from its JSON document (so `geardyn merge --svg`
//! draws the same picture from shards), as SVG or PNG like every [`Drawing`]: one colour per attractor, the attractors'
//! section points marked, a legend with period, contact, `p_a` and basin fraction.

use super::grid::{cell, contact_name, grid_plot, Legend};
use super::{draw_err, Drawing, PALETTE};
use crate::commands::basins::BasinsDoc;
use crate::error::{CliError, CliResult};
use geardyn_analysis::basins::{coordinate_index, BasinAttractor};
use geardyn_flow::Periodicity;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// Write the picture of a (grouped) basins document: PNG when `path` ends in `.png`,
/// else SVG (and with `png` a PNG beside it).
///
/// # Errors
/// A shard (no attractors to draw), or a drawing or write failure.
pub(crate) fn write_svg(doc: &BasinsDoc, path: &Path, png: bool) -> CliResult<()> {
    super::write(&BasinsPicture::of(doc)?, path, png)
}

/// A grouped basins document as a picture.
pub(crate) struct BasinsPicture<'a> {
    doc: &'a BasinsDoc,
    attractors: &'a [BasinAttractor],
    grid: &'a [Vec<usize>],
}

impl<'a> BasinsPicture<'a> {
    /// The picture of `doc`.
    ///
    /// # Errors
    /// A document without attractors (a shard).
    pub(crate) fn of(doc: &'a BasinsDoc) -> CliResult<Self> {
        match (&doc.attractors, &doc.grid) {
            (Some(attractors), Some(grid)) => Ok(Self {
                doc,
                attractors,
                grid,
            }),
            _ => Err(CliError::BadInput(
                "basins: a shard has no attractors to draw; draw with `geardyn merge --svg`".into(),
            )),
        }
    }
}

fn colour(a: &BasinAttractor, index: usize) -> RGBColor {
    match a.periodicity {
        Periodicity::NotPeriodic => RGBColor(150, 150, 150),
        Periodicity::Periodic { .. } => PALETTE[index % PALETTE.len()],
    }
}

/// A lighter shade for the basin (the section points are drawn in the full colour).
fn light(c: RGBColor) -> RGBColor {
    let l = |v: u8| (f64::from(v) + 0.45 * (255.0 - f64::from(v))) as u8;
    RGBColor(l(c.0), l(c.1), l(c.2))
}

fn axis_label(name: &str) -> String {
    match name.strip_prefix('d') {
        Some(base) => format!("{base}' (initial velocity)"),
        None => format!("{name} (initial displacement)"),
    }
}

fn legend_text(a: &BasinAttractor, i: usize) -> String {
    let fraction = 100.0 * a.fraction;
    match a.periodicity {
        Periodicity::NotPeriodic => format!("{}: not periodic, {fraction:.1}%", i + 1),
        Periodicity::Periodic { period } => format!(
            "{}: period {period}, {}, p_a = {:.4}, {fraction:.1}%{}",
            i + 1,
            contact_name(a.contact),
            a.p_a,
            if a.confirmed { "" } else { " (unconfirmed)" }
        ),
    }
}

impl Drawing for BasinsPicture<'_> {
    fn size(&self) -> (u32, u32) {
        (1060, 640)
    }

    /// The basins shaded, the attractors' section points marked, the legend on the
    /// right.
    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> CliResult<()> {
        let (doc, attractors) = (self.doc, self.attractors);
        let legend_w = 360u32;
        let (x, y) = (&doc.x, &doc.y);
        let dof = attractors.first().map_or(1, |a| a.state.len() / 2);
        let (ix, iy) = (
            coordinate_index(dof, &x.name).unwrap_or(0),
            coordinate_index(dof, &y.name).unwrap_or(1),
        );
        let (plot, side) = root.split_horizontally(self.size().0 - legend_w);
        let mut chart = grid_plot(
            &plot,
            format!(
                "{}: basins at W = {} ({} x {} initial states)",
                doc.case,
                geardyn_model::show(doc.omega),
                x.n,
                y.n
            ),
            (x, y),
            (axis_label(&x.name), axis_label(&y.name)),
        )?;
        let (xs, ys) = (x.values(), y.values());
        let cells = self.grid.iter().enumerate().flat_map(|(j, line)| {
            let (xs, ys) = (&xs, &ys);
            line.iter()
                .enumerate()
                .map(move |(i, &k)| cell((x, y), (xs[i], ys[j]), light(colour(&attractors[k], k))))
        });
        chart.draw_series(cells).map_err(|e| draw_err(&e))?;
        let inside =
            |p: &[f64]| (x.from..=x.to).contains(&p[ix]) && (y.from..=y.to).contains(&p[iy]);
        for (k, a) in attractors.iter().enumerate() {
            if a.periodicity == Periodicity::NotPeriodic {
                continue;
            }
            let c = colour(a, k);
            let pts: Vec<(f64, f64)> = a
                .orbit
                .iter()
                .filter(|p| inside(p))
                .map(|p| (p[ix], p[iy]))
                .collect();
            chart
                .draw_series(pts.iter().map(|&p| Circle::new(p, 6, c.filled())))
                .map_err(|e| draw_err(&e))?;
            chart
                .draw_series(
                    pts.iter()
                        .map(|&p| Circle::new(p, 6, BLACK.stroke_width(2))),
                )
                .map_err(|e| draw_err(&e))?;
        }
        let mut legend = Legend::new(&side);
        for (k, a) in attractors.iter().enumerate() {
            legend.swatch(light(colour(a, k)), legend_text(a, k))?;
        }
        legend.entry(
            &|side, yy| {
                side.draw(&Circle::new((20, yy), 6, BLACK.stroke_width(2)))
                    .map_err(|e| draw_err(&e))
            },
            "section points of the orbit".into(),
        )
    }
}
