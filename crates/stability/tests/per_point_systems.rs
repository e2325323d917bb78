//! A gap found by cargo-mutants (docs/testing.md): a map whose matrices may vary over
//! the plane (`Plane::line` without a fixed kernel, one system per point) against the
//! same map through the fixed 2 x 2 lane kernel, and its row `eps = 0` against the
//! closed form `exp(-zeta T)`.

use geardyn_stability::{
    floquet_map, Axis, Excitation, LtvFamily, LtvMatrices, MapOptions, Mathieu, StabilityError,
};
use std::f64::consts::PI;

/// The Mathieu family with `fixed_matrices` false: the map builds the system at every
/// point and integrates the points one by one.
struct Unfixed(Mathieu);

impl LtvFamily for Unfixed {
    fn matrices(&self, x: f64, y: f64) -> Result<LtvMatrices, StabilityError> {
        self.0.matrices(x, y)
    }
    fn excitation(&self, x: f64, y: f64) -> Result<Excitation, StabilityError> {
        LtvFamily::excitation(&self.0, x, y)
    }
    fn base(&self) -> Result<LtvMatrices, StabilityError> {
        self.0.base()
    }
    fn fixed_matrices(&self) -> bool {
        false
    }
}

#[test]
fn per_point_systems_count_and_give_the_fixed_kernels_map() {
    let x = Axis::new("omega", 1.5, 2.5, 5);
    let y = Axis::new("eps", 0.0, 0.3, 4);
    let opts = MapOptions {
        boundaries: false,
        ..MapOptions::default()
    };
    let fam = Mathieu { zeta: 0.02 };
    let fixed = floquet_map(&fam, &x, &y, &opts).unwrap();
    let each = floquet_map(&Unfixed(fam), &x, &y, &opts).unwrap();
    // one monodromy per grid point at least, and the same work either way
    assert!(fixed.stats.monodromies >= 20, "{:?}", fixed.stats);
    assert_eq!(each.stats.monodromies, fixed.stats.monodromies);
    assert_eq!(each.stats.cells_max, fixed.stats.cells_max);
    // both to tol = 1e-10 (relative to max(|M|, 1)); radii here are below 1.5
    for (a, b) in each.spectral_radius.iter().zip(&fixed.spectral_radius) {
        for (u, v) in a.iter().zip(b) {
            assert!((u - v).abs() < 3e-10, "{u} vs {v}");
        }
    }
    // and the row eps = 0 is the closed form exp(-zeta T)
    for (r, w) in each.spectral_radius[0].iter().zip(&each.axes["omega"]) {
        let want = (-0.02 * 2.0 * PI / w).exp();
        assert!((r - want).abs() < 1e-10, "W = {w}: {r} vs {want}");
    }
}
