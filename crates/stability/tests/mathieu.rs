//! The generic map on the damped Mathieu equation p'' + 2 zeta p' + (1 - eps cos W t) p = 0
//! given directly by its affine parts: Hill's method against the traced boundaries,
//! Liouville's formula for the monodromy, and the errors of bad grids and systems.

use geardyn_stability::hill::{gear_pair_tongue, mathieu_a, mathieu_b};
use geardyn_stability::{
    floquet_map, monodromy, Axis, BoundaryTest, Excitation, LtvFamily, LtvMatrices, MapOptions,
    Mathieu, StabilityError,
};
use nalgebra::DMatrix;

/// Agreement required by the issue.
const AGREE: f64 = 1e-9;

#[test]
fn first_three_tongues_agree_with_hill_to_1e_9() {
    // rows at eps = 0.25, 0.35, 0.45; 4000 columns resolve tongue 3 (width ~8e-4 at 0.25)
    let x = Axis::new("omega", 0.6, 2.4, 4000);
    let y = Axis::new("eps", 0.25, 0.45, 3);
    let map = floquet_map(&Mathieu { zeta: 0.0 }, &x, &y, &MapOptions::default()).unwrap();
    assert!(map.undamped);
    let mut worst: f64 = 0.0;
    for &eps in &map.axes["eps"] {
        // vertices on this row: their eps is exactly the row value
        let on_row: Vec<(f64, &str, BoundaryTest)> = map
            .boundaries
            .iter()
            .flat_map(|b| b.points.iter().map(move |p| (p, b)))
            .filter(|(p, _)| p[1] == eps)
            .map(|(p, b)| (p[0], b.tongue.as_str(), b.test))
            .collect();
        for r in 1..=3usize {
            let label = format!("2w1/{r}");
            let test = if r % 2 == 0 {
                BoundaryTest::PlusOne
            } else {
                BoundaryTest::MinusOne
            };
            let (left, right) = gear_pair_tongue(r, eps);
            // the Hill values are on the Mathieu curves
            let (qa, qb) = (2.0 * eps / (left * left), 2.0 * eps / (right * right));
            assert!((4.0 / (left * left) - mathieu_a(r, qa)).abs() < 1e-12);
            assert!((4.0 / (right * right) - mathieu_b(r, qb)).abs() < 1e-12);
            assert!(left < right, "tongue {r}: {left} {right}");
            for w in [left, right] {
                let near = on_row
                    .iter()
                    .filter(|(_, l, t)| *l == label && *t == test)
                    .map(|(x, _, _)| (x - w).abs())
                    .fold(f64::INFINITY, f64::min);
                println!("eps {eps} tongue {r}: Hill W = {w:.15}, |monodromy - Hill| = {near:e}");
                assert!(
                    near < AGREE,
                    "eps {eps} tongue {r} boundary {w}: closest traced {near:e}"
                );
                worst = worst.max(near);
            }
            // and every traced vertex of the tongue on this row is one of the two
            for (xv, _, _) in on_row.iter().filter(|(_, l, _)| *l == label) {
                let d = (xv - left).abs().min((xv - right).abs());
                assert!(
                    d < AGREE,
                    "eps {eps} tongue {r}: extra vertex at {xv} ({d:e})"
                );
            }
        }
    }
    println!("worst disagreement {worst:e}");
}

/// det M = exp(integral of tr A) = exp(-2 zeta T), at any eps.
#[test]
fn monodromy_obeys_liouville() {
    for (zeta, w, eps) in [(0.0, 1.3, 0.2), (0.05, 0.4, 0.6), (0.1, 2.0, 0.3)] {
        let m = monodromy(
            &Mathieu { zeta }.parts(),
            &Mathieu::excitation(w, eps),
            1e-13,
        )
        .unwrap();
        let want = (-2.0 * zeta * std::f64::consts::TAU / w).exp();
        let det = m.matrix.determinant();
        assert!(
            (det - want).abs() < 1e-11 * want,
            "{zeta} {w} {eps}: {det} vs {want}"
        );
    }
}

/// A family with a bad excitation or size.
struct Bad {
    omega: f64,
    size: usize,
}

impl LtvFamily for Bad {
    fn matrices(&self, _: f64, _: f64) -> Result<LtvMatrices, StabilityError> {
        self.base()
    }
    fn excitation(&self, _: f64, _: f64) -> Result<Excitation, StabilityError> {
        Ok(Excitation {
            omega: self.omega,
            e: vec![0.1],
            phases: vec![0.0],
        })
    }
    fn base(&self) -> Result<LtvMatrices, StabilityError> {
        Ok(LtvMatrices {
            a0: DMatrix::identity(self.size, self.size),
            a1: DMatrix::zeros(self.size, self.size),
            natural_frequencies: vec![1.0],
        })
    }
    fn fixed_matrices(&self) -> bool {
        true
    }
}

#[test]
fn bad_grids_and_systems_are_errors_naming_the_input() {
    let o = MapOptions::default();
    let (x, e) = (
        Axis::new("omega", 0.5, 1.0, 4),
        Axis::new("eps", 0.0, 0.5, 4),
    );
    let pair = Mathieu { zeta: 0.01 };
    for (bad, want) in [
        (Axis::new("omega", 0.1, 3.0, 1), "at least 2"),
        (Axis::new("omega", 0.1, 3.0, 4001), "at most 4000"),
        (Axis::new("omega", 3.0, 0.1, 10), "must increase"),
        (Axis::new("omega", 0.1, f64::NAN, 10), "finite"),
    ] {
        let msg = floquet_map(&pair, &bad, &e, &o).unwrap_err().to_string();
        assert!(msg.contains(want), "{bad:?}: {msg}");
    }
    let msg = floquet_map(&pair, &e, &e, &o).unwrap_err().to_string();
    assert!(msg.contains("both axes"), "{msg}");
    let tol = MapOptions {
        tol: 0.0,
        ..o.clone()
    };
    let msg = floquet_map(&pair, &x, &e, &tol).unwrap_err().to_string();
    assert!(msg.contains("`tol`"), "{msg}");
    let msg = floquet_map(
        &Bad {
            omega: -1.0,
            size: 2,
        },
        &x,
        &e,
        &o,
    )
    .unwrap_err()
    .to_string();
    assert!(msg.contains("`omega` = -1"), "{msg}");
    // W = 0 has no period
    let msg = floquet_map(
        &Bad {
            omega: 0.0,
            size: 2,
        },
        &x,
        &e,
        &o,
    )
    .unwrap_err()
    .to_string();
    assert!(msg.contains("`omega` = 0"), "{msg}");
    let msg = floquet_map(
        &Bad {
            omega: 1.0,
            size: 3,
        },
        &x,
        &e,
        &o,
    )
    .unwrap_err()
    .to_string();
    assert!(msg.contains("only 2 x 2"), "{msg}");
}

/// The Mathieu family with its axes swapped: `(x, y) = (eps, W)`.
struct Swapped(Mathieu);

impl LtvFamily for Swapped {
    fn matrices(&self, x: f64, y: f64) -> Result<LtvMatrices, StabilityError> {
        self.0.matrices(y, x)
    }
    fn excitation(&self, x: f64, y: f64) -> Result<Excitation, StabilityError> {
        self.0.excitation(y, x)
    }
    fn base(&self) -> Result<LtvMatrices, StabilityError> {
        self.0.base()
    }
    fn fixed_matrices(&self) -> bool {
        self.0.fixed_matrices()
    }
}

#[test]
fn a_map_with_omega_on_the_vertical_axis_is_the_transposed_map() {
    // on a line of the swapped map the points differ in W (no shared cell table) but
    // not in their phases; the pair has one DOF, so only det(M -+ I) are traced
    let (w, e) = (
        Axis::new("omega", 0.8, 2.2, 15),
        Axis::new("eps", 0.0, 0.6, 7),
    );
    let o = MapOptions::default();
    let a = floquet_map(&Mathieu { zeta: 0.02 }, &w, &e, &o).unwrap();
    let b = floquet_map(&Swapped(Mathieu { zeta: 0.02 }), &e, &w, &o).unwrap();
    assert_eq!(a.tests, [BoundaryTest::PlusOne, BoundaryTest::MinusOne]);
    assert_eq!(b.tests, a.tests);
    for (j, row) in a.spectral_radius.iter().enumerate() {
        for (i, r) in row.iter().enumerate() {
            let t = b.spectral_radius[i][j];
            assert!((r - t).abs() <= 1e-9 * r.max(1.0), "({i}, {j}): {r} vs {t}");
        }
    }
}

#[test]
fn a_cell_limit_of_twice_the_least_count_is_enough() {
    // 64 cells resolve the pair at W near 2 far below tol; the doubling check at 128 is
    // within the limit, so the map is computed at 64 cells; the row eps = 0 is the
    // closed form exp(-zeta T)
    let o = MapOptions {
        min_cells: 64,
        max_cells: 128,
        boundaries: false,
        ..MapOptions::default()
    };
    let (w, e) = (
        Axis::new("omega", 1.8, 2.2, 3),
        Axis::new("eps", 0.0, 0.2, 2),
    );
    let map = floquet_map(&Mathieu { zeta: 0.02 }, &w, &e, &o).unwrap();
    assert_eq!((map.stats.cells_min, map.stats.cells_max), (64, 64));
    for (r, w) in map.spectral_radius[0].iter().zip(&map.axes["omega"]) {
        let want = (-0.02 * 2.0 * std::f64::consts::PI / w).exp();
        assert!((r - want).abs() < 1e-10, "W = {w}: {r} vs {want}");
    }
}

/// The undamped pair with natural frequency `w0 = 2`: `p'' + w0^2 (1 - eps cos W t) p =
/// 0`, which is the Mathieu pair (`w0 = 1`) at `W / w0` in the time `w0 t`.
struct Stiff;

impl LtvFamily for Stiff {
    fn matrices(&self, _: f64, _: f64) -> Result<LtvMatrices, StabilityError> {
        self.base()
    }
    fn excitation(&self, x: f64, y: f64) -> Result<Excitation, StabilityError> {
        Ok(Mathieu::excitation(x, y))
    }
    fn base(&self) -> Result<LtvMatrices, StabilityError> {
        Ok(LtvMatrices {
            a0: DMatrix::from_row_slice(2, 2, &[0.0, 1.0, 0.0, 0.0]),
            a1: DMatrix::from_row_slice(2, 2, &[0.0, 0.0, -4.0, 0.0]),
            natural_frequencies: vec![2.0],
        })
    }
    fn fixed_matrices(&self) -> bool {
        true
    }
}

/// The principal tongue of a mode `w1 = 2` is centred at the resonance `2 w1 / 1 = 4`
/// (not at 2 / w1): its boundaries are labelled `2w1/1`, order 1, centre 4, and lie at
/// `w0` times Hill's boundaries of the `w0 = 1` pair.
#[test]
fn a_principal_tongue_is_labelled_at_twice_the_natural_frequency() {
    let x = Axis::new("omega", 3.0, 5.0, 101);
    let y = Axis::new("eps", 0.2, 0.4, 3);
    let map = floquet_map(&Stiff, &x, &y, &MapOptions::default()).unwrap();
    let tongue: Vec<_> = map
        .boundaries
        .iter()
        .filter(|b| b.test == BoundaryTest::MinusOne)
        .collect();
    assert!(!tongue.is_empty());
    for b in &tongue {
        assert_eq!(b.tongue, "2w1/1");
        assert_eq!((b.order, b.modes.as_slice()), (1, &[1][..]));
        assert!((b.center - 4.0).abs() < 1e-15, "centre {}", b.center);
        assert!(b.label_mismatch < 0.2, "{}", b.label_mismatch);
    }
    for &eps in &map.axes["eps"] {
        let (left, right) = gear_pair_tongue(1, eps);
        for w in [2.0 * left, 2.0 * right] {
            let near = tongue
                .iter()
                .flat_map(|b| b.points.iter())
                .filter(|p| p[1] == eps)
                .map(|p| (p[0] - w).abs())
                .fold(f64::INFINITY, f64::min);
            assert!(
                near < 1e-8,
                "eps {eps}: boundary {w}, closest traced {near:e}"
            );
        }
    }
}
