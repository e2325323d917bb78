//! The SVG of a basin map, drawn from its JSON document (so `geardyn merge --svg`
//! draws the same picture from shards): one colour per attractor, the attractors'
//! section points marked, a legend with period, contact, `p_a` and basin fraction.

use crate::commands::basins::BasinsDoc;
use crate::error::{CliError, CliResult};
use geardyn_analysis::basins::{coordinate_index, BasinAttractor};
use geardyn_flow::Periodicity;
use geardyn_model::Contact;
use plotters::prelude::*;
use std::path::Path;

/// Write the SVG of a (grouped) basins document.
pub(crate) fn write_svg(doc: &BasinsDoc, path: &Path) -> CliResult<()> {
    crate::output::write_picture(path, &basins_svg(doc)?)
}

/// Colours of the attractors in the order of the list (the not-periodic class grey).
const PALETTE: [RGBColor; 10] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(188, 189, 34),
    RGBColor(23, 190, 207),
    RGBColor(255, 187, 120),
];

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

fn contact_name(c: Contact) -> &'static str {
    match c {
        Contact::NoImpact => "no impact",
        Contact::SingleSided => "single-sided impact",
        Contact::NoContact => "no contact",
        Contact::DoubleSided => "double-sided impact",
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

/// Render the basin map.
///
/// # Errors
/// A document without attractors (a shard), or a drawing failure of the backend.
pub(crate) fn basins_svg(doc: &BasinsDoc) -> CliResult<String> {
    super::fonts()?;
    let draw = |e: &dyn std::fmt::Display| CliError::Draw(e.to_string());
    let (Some(attractors), Some(grid)) = (&doc.attractors, &doc.grid) else {
        return Err(CliError::BadInput(
            "basins: a shard has no attractors to draw; draw with `geardyn merge --svg`".into(),
        ));
    };
    let (width, height, legend_w) = (1060u32, 640u32, 360u32);
    let (x, y) = (&doc.x, &doc.y);
    let (dx, dy) = (
        (x.to - x.from) / (x.n - 1) as f64,
        (y.to - y.from) / (y.n - 1) as f64,
    );
    let dof = attractors.first().map_or(1, |a| a.state.len() / 2);
    let (ix, iy) = (
        coordinate_index(dof, &x.name).unwrap_or(0),
        coordinate_index(dof, &y.name).unwrap_or(1),
    );
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| draw(&e))?;
        let (plot, side) = root.split_horizontally(width - legend_w);
        let mut chart = ChartBuilder::on(&plot)
            .caption(
                format!(
                    "{}: basins at W = {} ({} x {} initial states)",
                    doc.case,
                    geardyn_model::show(doc.omega),
                    x.n,
                    y.n
                ),
                ("sans-serif", 18),
            )
            .margin(12)
            .x_label_area_size(44)
            .y_label_area_size(64)
            .build_cartesian_2d(x.from..x.to, y.from..y.to)
            .map_err(|e| draw(&e))?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_desc(axis_label(&x.name))
            .y_desc(axis_label(&y.name))
            .label_style(("sans-serif", 14))
            .axis_desc_style(("sans-serif", 16))
            .draw()
            .map_err(|e| draw(&e))?;
        let (xs, ys) = (x.values(), y.values());
        let cells = grid.iter().enumerate().flat_map(|(j, line)| {
            let (xs, ys) = (&xs, &ys);
            line.iter().enumerate().map(move |(i, &k)| {
                let (cx, cy) = (xs[i], ys[j]);
                Rectangle::new(
                    [
                        ((cx - 0.5 * dx).max(x.from), (cy - 0.5 * dy).max(y.from)),
                        ((cx + 0.5 * dx).min(x.to), (cy + 0.5 * dy).min(y.to)),
                    ],
                    light(colour(&attractors[k], k)).filled(),
                )
            })
        });
        chart.draw_series(cells).map_err(|e| draw(&e))?;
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
                .map_err(|e| draw(&e))?;
            chart
                .draw_series(
                    pts.iter()
                        .map(|&p| Circle::new(p, 6, BLACK.stroke_width(2))),
                )
                .map_err(|e| draw(&e))?;
        }
        // the legend, drawn by hand in the side panel
        let font = ("sans-serif", 13).into_font();
        let mut yy = 60i32;
        for (k, a) in attractors.iter().enumerate() {
            side.draw(&Rectangle::new(
                [(10, yy - 8), (30, yy + 6)],
                light(colour(a, k)).filled(),
            ))
            .map_err(|e| draw(&e))?;
            side.draw(&Text::new(legend_text(a, k), (40, yy - 6), font.clone()))
                .map_err(|e| draw(&e))?;
            yy += 24;
        }
        side.draw(&Circle::new((20, yy), 6, BLACK.stroke_width(2)))
            .map_err(|e| draw(&e))?;
        side.draw(&Text::new(
            "section points of the orbit",
            (40, yy - 6),
            font.clone(),
        ))
        .map_err(|e| draw(&e))?;
        root.present().map_err(|e| draw(&e))?;
    }
    Ok(out)
}
