//! What the two grid pictures share (the regime chart and the basin map): the plot of
//! a grid over two [`GridAxis`] with its caption and axis titles, the cell of a grid
//! point, the names of the contact patterns, and the legend drawn by hand in the side
//! panel.

use super::draw_err;
use crate::error::CliResult;
use geardyn_analysis::regime::GridAxis;
use geardyn_model::Contact;
use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;

/// A plot in the data coordinates of a grid.
pub(crate) type GridPlot<'a, DB> =
    ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>;

/// The plot over `x` and `y` on `area`: the caption, the axes titled `x_desc` and
/// `y_desc`, no mesh lines.
///
/// # Errors
/// A drawing failure of the backend.
pub(crate) fn grid_plot<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    caption: String,
    (x, y): (&GridAxis, &GridAxis),
    (x_desc, y_desc): (String, String),
) -> CliResult<GridPlot<'a, DB>> {
    let mut chart = ChartBuilder::on(area)
        .caption(caption, ("sans-serif", 18))
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(64)
        .build_cartesian_2d(x.from..x.to, y.from..y.to)
        .map_err(|e| draw_err(&e))?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc(x_desc)
        .y_desc(y_desc)
        .label_style(("sans-serif", 14))
        .axis_desc_style(("sans-serif", 16))
        .draw()
        .map_err(|e| draw_err(&e))?;
    Ok(chart)
}

/// The cell of the grid point `(cx, cy)`: centred on it, one grid step wide and high,
/// cut at the edges of the grid's rectangle.
pub(crate) fn cell(
    (x, y): (&GridAxis, &GridAxis),
    (cx, cy): (f64, f64),
    colour: RGBColor,
) -> Rectangle<(f64, f64)> {
    let (dx, dy) = (
        (x.to - x.from) / (x.n - 1) as f64,
        (y.to - y.from) / (y.n - 1) as f64,
    );
    Rectangle::new(
        [
            ((cx - 0.5 * dx).max(x.from), (cy - 0.5 * dy).max(y.from)),
            ((cx + 0.5 * dx).min(x.to), (cy + 0.5 * dy).min(y.to)),
        ],
        colour.filled(),
    )
}

/// A contact pattern in words.
pub(crate) fn contact_name(c: Contact) -> &'static str {
    match c {
        Contact::NoImpact => "no impact",
        Contact::SingleSided => "single-sided impact",
        Contact::NoContact => "no contact",
        Contact::DoubleSided => "double-sided impact",
    }
}

/// Draws a legend symbol on the side panel, centred on the line's height (given).
pub(crate) type Symbol<'s, DB> = &'s dyn Fn(&DrawingArea<DB, Shift>, i32) -> CliResult<()>;

/// The legend of a side panel: one entry a line, its symbol at x 10..32 and its text
/// from x 40.
pub(crate) struct Legend<'a, DB: DrawingBackend> {
    side: &'a DrawingArea<DB, Shift>,
    y: i32,
}

impl<'a, DB: DrawingBackend> Legend<'a, DB> {
    /// A legend whose first line is at y = 60 of `side`.
    pub(crate) fn new(side: &'a DrawingArea<DB, Shift>) -> Self {
        Self { side, y: 60 }
    }

    /// One line: `symbol` draws its symbol centred on the line's height (given), then
    /// `text`.
    ///
    /// # Errors
    /// A drawing failure of the backend.
    pub(crate) fn entry(&mut self, symbol: Symbol<'_, DB>, text: String) -> CliResult<()> {
        symbol(self.side, self.y)?;
        self.side
            .draw(&Text::new(
                text,
                (40, self.y - 6),
                ("sans-serif", 13).into_font(),
            ))
            .map_err(|e| draw_err(&e))?;
        self.y += 24;
        Ok(())
    }

    /// A line with a filled swatch of `colour`.
    ///
    /// # Errors
    /// A drawing failure of the backend.
    pub(crate) fn swatch(&mut self, colour: RGBColor, text: String) -> CliResult<()> {
        self.entry(
            &|side, yy| {
                side.draw(&Rectangle::new(
                    [(10, yy - 8), (30, yy + 6)],
                    colour.filled(),
                ))
                .map_err(|e| draw_err(&e))
            },
            text,
        )
    }
}
