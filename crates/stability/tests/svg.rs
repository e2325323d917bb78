//! The SVG heat map: a document with one path per boundary and one label per tongue.

use geardyn_model::Case;
use geardyn_stability::{floquet_map, heat_map_svg, Axis, MapOptions};

#[test]
fn svg_draws_every_boundary() {
    let case = Case::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../data/paper/fig03.json"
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
