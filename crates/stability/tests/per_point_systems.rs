//! A gap found by cargo-mutants (docs/testing.md): a map whose matrices may vary over
//! the plane (`Plane::line` without a fixed kernel, one system per point) against the
//! same map through the fixed 2 x 2 lane kernel, and its row `eps = 0` against the
//! closed form `exp(-zeta T)`. Which families may share one kernel, and which test
//! functions a map of several degrees of freedom traces.

use geardyn_stability::{
    floquet_map, Axis, BoundaryTest, Excitation, LtvFamily, LtvMatrices, MapOptions, Mathieu,
    StabilityError,
};
use nalgebra::DMatrix;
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

#[test]
fn the_mathieu_family_has_the_same_matrices_everywhere_and_says_so() {
    // only W and kappa vary over its plane: the map may build its kernel once
    let fam = Mathieu { zeta: 0.02 };
    let (a, b) = (
        fam.matrices(0.5, 0.1).unwrap(),
        fam.matrices(2.5, 0.7).unwrap(),
    );
    assert_eq!((a.a0, a.a1), (b.a0, b.a1));
    assert!(fam.fixed_matrices());
}

/// Three uncoupled oscillators `[q1, q2, q3, q1', q2', q3']` (frequencies 1, 1.6, 2.3,
/// each stiffness modulated by `kappa`), damped or not.
struct ThreeModes {
    zeta: f64,
}

impl LtvFamily for ThreeModes {
    fn matrices(&self, _: f64, _: f64) -> Result<LtvMatrices, StabilityError> {
        let w = [1.0, 1.6, 2.3];
        let mut a0 = DMatrix::zeros(6, 6);
        let mut a1 = DMatrix::zeros(6, 6);
        for i in 0..3 {
            a0[(i, 3 + i)] = 1.0;
            a0[(3 + i, 3 + i)] = -2.0 * self.zeta * w[i];
            a1[(3 + i, i)] = -w[i] * w[i];
        }
        Ok(LtvMatrices {
            a0,
            a1,
            natural_frequencies: w.to_vec(),
        })
    }
    fn excitation(&self, x: f64, y: f64) -> Result<Excitation, StabilityError> {
        LtvFamily::excitation(&Mathieu { zeta: 0.0 }, x, y)
    }
    fn base(&self) -> Result<LtvMatrices, StabilityError> {
        self.matrices(0.0, 0.0)
    }
    fn fixed_matrices(&self) -> bool {
        true
    }
}

#[test]
fn a_map_of_three_degrees_of_freedom_tests_for_complex_pairs_too() {
    // beside multipliers at +1 and -1, several DOF can leave the circle as a complex
    // pair (combination tongues): the bialternate test, or Krein's when undamped
    let x = Axis::new("omega", 1.5, 2.5, 2);
    let y = Axis::new("eps", 0.0, 0.1, 2);
    let opts = MapOptions {
        boundaries: false,
        ..MapOptions::default()
    };
    for (zeta, third) in [
        (0.01, BoundaryTest::ComplexPair),
        (0.0, BoundaryTest::KreinCollision),
    ] {
        let map = floquet_map(&ThreeModes { zeta }, &x, &y, &opts).unwrap();
        assert_eq!(
            map.tests,
            [BoundaryTest::PlusOne, BoundaryTest::MinusOne, third],
            "zeta {zeta}"
        );
    }
}
