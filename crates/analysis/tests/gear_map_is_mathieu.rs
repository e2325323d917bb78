//! The undamped gear pair p'' + (1 - eps cos W t) p = 0 is the Mathieu equation: its map
//! through the gear adapter must equal the generic `Mathieu` family's map exactly
//! (same spectral radii, same traced boundaries). Hill's method checks the Mathieu map
//! itself (crates/stability/tests/mathieu.rs), so this ties the gear path to Hill too.

use geardyn_analysis::floquet_map::floquet_map;
use geardyn_model::Case;
use geardyn_stability::{Axis, MapOptions, Mathieu};

#[test]
fn undamped_gear_pair_map_is_the_mathieu_map() {
    let mut case = Case::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../data/paper/fig03.json"
    ))
    .unwrap();
    for zeta in [0.0, 0.05] {
        case.params.set("zeta", zeta).unwrap();
        let x = Axis::new("omega", 0.6, 2.4, 200);
        let y = Axis::new("eps", 0.0, 0.8, 40);
        let opts = MapOptions::default();
        let gear = floquet_map(&case.params, &x, &y, &opts).unwrap();
        let mathieu = geardyn_stability::floquet_map(&Mathieu { zeta }, &x, &y, &opts).unwrap();
        assert_eq!(gear.undamped, zeta == 0.0);
        assert!(!gear.boundaries.is_empty(), "zeta {zeta}: tongues traced");
        let json = |m| serde_json::to_value(m).unwrap();
        for key in ["spectral_radius", "boundaries", "tests"] {
            assert_eq!(
                json(&gear)[key],
                json(&mathieu)[key],
                "zeta {zeta}: {key} differs between the gear case and Mathieu"
            );
        }
    }
}
