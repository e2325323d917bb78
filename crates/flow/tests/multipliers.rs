//! Multipliers of closed-form monodromies: a rotation (a complex pair on the unit
//! circle), the same pair scaled inside it, a real multiplier on the circle.

use geardyn_flow::floquet::Multipliers;
use nalgebra::DMatrix;

#[test]
fn a_unit_complex_pair_is_a_complex_pair_on_the_circle() {
    let rot = |r: f64, a: f64| {
        DMatrix::from_row_slice(2, 2, &[r * a.cos(), -r * a.sin(), r * a.sin(), r * a.cos()])
    };
    let on = Multipliers::from_monodromy(&rot(1.0, 0.7)).unwrap();
    assert!(on.has_unit_complex_pair(1e-9));
    assert!((on.spectral_radius() - 1.0).abs() < 1e-15);
    // inside the circle: complex but not on it
    let inside = Multipliers::from_monodromy(&rot(0.9, 0.7)).unwrap();
    assert!(!inside.has_unit_complex_pair(1e-9));
    assert!(inside.is_stable());
    // on the circle but real (-1 and 0.5)
    let real = Multipliers::from_monodromy(&DMatrix::from_row_slice(2, 2, &[-1.0, 0.0, 0.0, 0.5]))
        .unwrap();
    assert!(!real.has_unit_complex_pair(1e-9));
    assert!(!real.is_stable());
}
