//! Hill's method (Mathieu characteristic values) against the traced monodromy boundaries
//! of the undamped gear pair p'' + (1 - eps cos W t) p = 0, first three tongues.

use geardyn_analysis::floquet_map::floquet_map;
use geardyn_model::Case;
use geardyn_stability::hill::{gear_pair_tongue, mathieu_a, mathieu_b};
use geardyn_stability::{Axis, BoundaryTest, MapOptions};

/// Agreement required by the issue.
const AGREE: f64 = 1e-9;

#[test]
fn first_three_tongues_agree_with_hill_to_1e_9() {
    let mut case = Case::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../data/paper/fig03.json"
    ))
    .unwrap();
    case.params.mesh.zeta = 0.0;
    // rows at eps = 0.25, 0.35, 0.45; 4000 columns resolve tongue 3 (width ~8e-4 at 0.25)
    let x = Axis::new("omega", 0.6, 2.4, 4000);
    let y = Axis::new("eps", 0.25, 0.45, 3);
    let map = floquet_map(&case.params, &x, &y, &MapOptions::default()).unwrap();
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
