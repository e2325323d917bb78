//! The heat map of a [`FloquetMap`]: `log10` of the spectral radius (white where the
//! system is stable, radius <= 1) with a colour bar of its scale, the traced tongue
//! boundaries drawn on top and labelled beside their lowest point (labels that would
//! overlap another are moved or left out).

use super::labels::Placer;
use super::{draw_err, Drawing};
use crate::error::CliResult;
use geardyn_stability::{BoundaryTest, FloquetMap, StabilityError};
use plotters::coord::Shift;
use plotters::prelude::*;

/// Most cells drawn per axis (the grid is subsampled beyond, to keep the file small).
const MAX_CELLS: usize = 200;

fn colour(log_r: f64, top: f64) -> RGBColor {
    if log_r.is_nan() || log_r <= 1e-9 {
        return RGBColor(255, 255, 255);
    }
    // light yellow -> orange -> dark red with log10(radius)
    let s = (log_r / top).clamp(0.0, 1.0);
    let lerp = |a: f64, b: f64, t: f64| (a + (b - a) * t).round() as u8;
    if s < 0.5 {
        let t = s / 0.5;
        RGBColor(
            lerp(255.0, 253.0, t),
            lerp(245.0, 141.0, t),
            lerp(200.0, 60.0, t),
        )
    } else {
        let t = (s - 0.5) / 0.5;
        RGBColor(
            lerp(253.0, 128.0, t),
            lerp(141.0, 0.0, t),
            lerp(60.0, 38.0, t),
        )
    }
}

fn line_colour(test: BoundaryTest) -> RGBColor {
    match test {
        BoundaryTest::PlusOne => RGBColor(31, 119, 180),
        BoundaryTest::MinusOne => RGBColor(0, 0, 0),
        BoundaryTest::ComplexPair | BoundaryTest::KreinCollision => RGBColor(44, 160, 44),
    }
}

/// A Floquet map as a picture: the heat map, its boundaries and labels, and the colour
/// bar of `log10 max |mu|`.
pub(crate) struct HeatMap<'a> {
    map: &'a FloquetMap,
    xs: &'a [f64],
    ys: &'a [f64],
    size: (u32, u32),
    /// The top of the colour scale: the largest finite `log10` radius (at least 1e-6).
    top: f64,
}

/// Width of the colour bar's panel.
const BAR_W: u32 = 120;

impl<'a> HeatMap<'a> {
    /// The picture of `map` (`width` x `height` pixels), its layout checked.
    ///
    /// # Errors
    /// [`StabilityError::InvalidOption`] if the map has no axes of its named parameters
    /// or `spectral_radius` is not one row per y value of one value per x value.
    pub(crate) fn new(
        map: &'a FloquetMap,
        width: u32,
        height: u32,
    ) -> Result<Self, StabilityError> {
        let err = |why: String| StabilityError::InvalidOption { name: "svg", why };
        let (Some(xs), Some(ys)) = (map.axes.get(&map.x_param), map.axes.get(&map.y_param)) else {
            return Err(err("the map lacks its axis values".into()));
        };
        if xs.len() < 2 || ys.len() < 2 {
            return Err(err("the map needs at least 2 x 2 points".into()));
        }
        if map.spectral_radius.len() != ys.len()
            || map.spectral_radius.iter().any(|row| row.len() != xs.len())
        {
            return Err(err(format!(
                "spectral_radius must be {} rows of {} values",
                ys.len(),
                xs.len()
            )));
        }
        let top = map
            .spectral_radius
            .iter()
            .flatten()
            .map(|r| r.log10())
            .filter(|v| v.is_finite())
            .fold(0.0, f64::max)
            .max(1e-6);
        Ok(Self {
            map,
            xs,
            ys,
            size: (width, height),
            top,
        })
    }
}

impl Drawing for HeatMap<'_> {
    fn size(&self) -> (u32, u32) {
        self.size
    }

    fn draw<DB: DrawingBackend>(&self, root: &DrawingArea<DB, Shift>) -> CliResult<()> {
        let draw = |e: &dyn std::fmt::Display| draw_err(e);
        let (map, xs, ys, top) = (self.map, self.xs, self.ys, self.top);
        let (x0, x1) = (xs[0], xs[xs.len() - 1]);
        let (y0, y1) = (ys[0], ys[ys.len() - 1]);
        let (plot, bar) = root.split_horizontally(self.size.0.saturating_sub(BAR_W));
        let mut chart = ChartBuilder::on(&plot)
            .caption(
                format!(
                    "Floquet map: largest multiplier |mu| of the monodromy ({} x {})",
                    map.x_param, map.y_param
                ),
                ("sans-serif", 16),
            )
            .margin(10)
            .x_label_area_size(40)
            .y_label_area_size(50)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(|e| draw(&e))?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(axis_name(&map.x_param))
            .y_desc(axis_name(&map.y_param))
            .draw()
            .map_err(|e| draw(&e))?;
        let step_x = xs.len().div_ceil(MAX_CELLS);
        let step_y = ys.len().div_ceil(MAX_CELLS);
        let mut cells = Vec::new();
        for j in (0..ys.len()).step_by(step_y) {
            let ya = if j == 0 {
                y0
            } else {
                0.5 * (ys[j - 1] + ys[j])
            };
            let jb = (j + step_y).min(ys.len() - 1);
            let yb = if j + step_y >= ys.len() {
                y1
            } else {
                0.5 * (ys[jb - 1] + ys[jb])
            };
            for i in (0..xs.len()).step_by(step_x) {
                let xa = if i == 0 {
                    x0
                } else {
                    0.5 * (xs[i - 1] + xs[i])
                };
                let ib = (i + step_x).min(xs.len() - 1);
                let xb = if i + step_x >= xs.len() {
                    x1
                } else {
                    0.5 * (xs[ib - 1] + xs[ib])
                };
                let c = colour(map.spectral_radius[j][i].log10(), top);
                cells.push(Rectangle::new([(xa, ya), (xb, yb)], c.filled()));
            }
        }
        chart.draw_series(cells).map_err(|e| draw(&e))?;
        for b in &map.boundaries {
            let style = line_colour(b.test).stroke_width(2);
            chart
                .draw_series(std::iter::once(PathElement::new(
                    b.points.iter().map(|p| (p[0], p[1])).collect::<Vec<_>>(),
                    style,
                )))
                .map_err(|e| draw(&e))?;
        }
        // one label per tongue, beside its lowest traced point, clear of the others
        let (xr, yr) = chart.plotting_area().get_pixel_range();
        let mut placer = Placer::new((xr.start, yr.start, xr.end, yr.end));
        let font: TextStyle = ("sans-serif", 12).into_font().into();
        let mut labelled: Vec<&str> = Vec::new();
        for b in &map.boundaries {
            if labelled.contains(&b.tongue.as_str()) || b.points.len() < 4 {
                continue;
            }
            labelled.push(&b.tongue);
            let low = map
                .boundaries
                .iter()
                .filter(|o| o.tongue == b.tongue)
                .flat_map(|o| o.points.iter())
                .min_by(|p, q| p[1].total_cmp(&q[1]))
                .copied()
                .unwrap_or(b.points[0]);
            let at = chart.backend_coord(&(low[0], low[1]));
            let size = root
                .estimate_text_size(&b.tongue, &font)
                .map_err(|e| draw(&e))?;
            if let Some(pos) = placer.place(at, size) {
                root.draw(&Text::new(
                    b.tongue.clone(),
                    pos,
                    font.clone().color(&line_colour(b.test)),
                ))
                .map_err(|e| draw(&e))?;
            }
        }
        colour_bar(&bar, top)
    }
}

/// Axis label of a map parameter.
fn axis_name(name: &str) -> String {
    match name {
        "omega" => "W (dimensionless mesh frequency)".into(),
        "eps" => "eps (mesh stiffness variation)".into(),
        "zeta" => "zeta (mesh damping ratio)".into(),
        other => other.into(),
    }
}

/// The colour bar: the scale of `log10 max |mu|` from 0 (white: stable) to `top`, with
/// its ticks and label.
fn colour_bar<DB: DrawingBackend>(area: &DrawingArea<DB, Shift>, top: f64) -> CliResult<()> {
    let draw = |e: &dyn std::fmt::Display| draw_err(e);
    let mut bar = ChartBuilder::on(area)
        .margin_top(40)
        .margin_bottom(50)
        .margin_right(10)
        .y_label_area_size(55)
        .build_cartesian_2d(0.0..1.0, 0.0..top)
        .map_err(|e| draw(&e))?;
    bar.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .y_labels(6)
        .y_desc("log10 max |mu|")
        .label_style(("sans-serif", 12))
        .axis_desc_style(("sans-serif", 13))
        .draw()
        .map_err(|e| draw(&e))?;
    const STEPS: usize = 100;
    bar.draw_series((0..STEPS).map(|k| {
        let (a, b) = (
            top * k as f64 / STEPS as f64,
            top * (k + 1) as f64 / STEPS as f64,
        );
        // the bottom step is the stable colour (white), as in the map
        let c = if k == 0 {
            colour(0.0, top)
        } else {
            colour(0.5 * (a + b), top)
        };
        Rectangle::new([(0.0, a), (1.0, b)], c.filled())
    }))
    .map_err(|e| draw(&e))?;
    bar.draw_series(std::iter::once(Rectangle::new(
        [(0.0, 0.0), (1.0, top)],
        BLACK.stroke_width(1),
    )))
    .map_err(|e| draw(&e))?;
    area.draw(&Text::new(
        "white: |mu| <= 1",
        (8, 12),
        ("sans-serif", 12).into_font(),
    ))
    .map_err(|e| draw(&e))?;
    Ok(())
}

/// Render `map` as an SVG document (`width` x `height` pixels).
///
/// # Errors
/// As [`HeatMap::new`], and a drawing failure.
#[cfg(test)]
pub(crate) fn heat_map_svg(map: &FloquetMap, width: u32, height: u32) -> CliResult<String> {
    super::svg(&HeatMap::new(map, width, height)?)
}

/// Write the picture of `map` to `path` (PNG for `.png`, else SVG, and with `png` a PNG
/// beside it).
///
/// # Errors
/// As [`HeatMap::new`], and drawing or write failures.
pub(crate) fn write_heat_map(map: &FloquetMap, path: &std::path::Path, png: bool) -> CliResult<()> {
    super::write(&HeatMap::new(map, 1020, 600)?, path, png)
}

/// A document with one path per boundary and one label per tongue.
#[cfg(test)]
mod tests {
    use super::heat_map_svg;
    use geardyn_analysis::floquet_map::floquet_map;
    use geardyn_model::Case;
    use geardyn_stability::{Axis, MapOptions};

    #[test]
    fn svg_draws_every_boundary() {
        let case = Case::load(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/data/paper/fig03.json"
        ))
        .unwrap();
        let map = floquet_map(
            &case.params,
            &Axis::new("omega", 0.3, 2.6, 80),
            &Axis::new("eps", 0.0, 0.8, 40),
            &MapOptions::default(),
        )
        .unwrap();
        let svg = heat_map_svg(&map, 600, 400).unwrap();
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
        // boundaries are the 2-px polylines (axes and ticks are 1 px)
        let paths = svg
            .split("<polyline")
            .skip(1)
            .filter(|p| {
                p.split('>')
                    .next()
                    .is_some_and(|attrs| attrs.contains("stroke-width=\"2\""))
            })
            .count();
        assert_eq!(paths, map.boundaries.len());
        // 80 x 40 cells, each one rect, plus the background
        assert!(svg.matches("<rect").count() >= 80 * 40);
        for label in ["2w1/1", "2w1/2"] {
            assert!(
                svg.contains(&format!(">\n{label}\n<")) || svg.contains(label),
                "{label} missing"
            );
        }
        // an inconsistent document is an error, not a panic
        let mut bad = map.clone();
        bad.spectral_radius.pop();
        assert!(heat_map_svg(&bad, 600, 400)
            .unwrap_err()
            .to_string()
            .contains("rows"));
    }
}
