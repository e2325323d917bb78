//! An SVG heat map of a [`FloquetMap`]: `log10` of the spectral radius (white where the
//! system is stable, radius <= 1) with the traced tongue boundaries drawn on top and
//! labelled at their lowest point.

use geardyn_stability::{BoundaryTest, FloquetMap, StabilityError};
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

/// Render `map` as an SVG document (`width` x `height` pixels).
///
/// # Errors
/// [`StabilityError::InvalidOption`] if the map has no axes of its named parameters or
/// the drawing backend fails.
pub(crate) fn heat_map_svg(
    map: &FloquetMap,
    width: u32,
    height: u32,
) -> Result<String, StabilityError> {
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
    let (x0, x1) = (xs[0], xs[xs.len() - 1]);
    let (y0, y1) = (ys[0], ys[ys.len() - 1]);
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, (width, height)).into_drawing_area();
        let draw = |e: &dyn std::fmt::Display| err(format!("drawing failed: {e}"));
        root.fill(&WHITE).map_err(|e| draw(&e))?;
        let mut chart = ChartBuilder::on(&root)
            .caption(
                format!(
                    "log10 spectral radius of the monodromy ({} x {})",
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
            .x_desc(map.x_param.as_str())
            .y_desc(map.y_param.as_str())
            .draw()
            .map_err(|e| draw(&e))?;
        let step_x = xs.len().div_ceil(MAX_CELLS);
        let step_y = ys.len().div_ceil(MAX_CELLS);
        let top = map
            .spectral_radius
            .iter()
            .flatten()
            .map(|r| r.log10())
            .filter(|v| v.is_finite())
            .fold(0.0, f64::max)
            .max(1e-6);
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
        // one label per tongue, at its lowest traced point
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
            chart
                .draw_series(std::iter::once(Text::new(
                    b.tongue.clone(),
                    (low[0], low[1]),
                    ("sans-serif", 12).into_font().color(&line_colour(b.test)),
                )))
                .map_err(|e| draw(&e))?;
        }
        root.present().map_err(|e| draw(&e))?;
    }
    Ok(out)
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
