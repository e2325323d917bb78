//! The bracketing root finder's convergence: the Illinois method is superlinear (order
//! 1.442, Dowell & Jarratt 1971), so on smooth functions it needs a fraction of the
//! evaluations of bisection, which halves the bracket exactly once per evaluation.

use geardyn_flow::root::{find, Method, Settings, Status};
use std::convert::Infallible;

type F = fn(f64) -> f64;

/// Smooth functions with one simple root in the bracket, and the root in closed form.
fn cases() -> Vec<(&'static str, F, (f64, f64), f64)> {
    vec![
        ("x^3 - 2", |x| x * x * x - 2.0, (0.0, 2.0), 2f64.cbrt()),
        ("exp(x) - 3", |x| x.exp() - 3.0, (0.0, 2.0), 3f64.ln()),
        (
            "1 / (1 + x) - 0.2",
            |x| 1.0 / (1.0 + x) - 0.2,
            (0.0, 10.0),
            4.0,
        ),
        ("atan(x - 0.3)", |x| (x - 0.3).atan(), (-2.0, 1.0), 0.3),
    ]
}

fn solve(f: F, (a, b): (f64, f64), method: Method) -> (f64, usize, Status) {
    let settings = Settings {
        method,
        max_iter: 200,
    };
    let g = |x: f64| Ok::<_, Infallible>(f(x));
    let br = find(g, (a, f(a)), (b, f(b)), &settings, |br| br.width() <= 1e-12).unwrap();
    (br.best(), br.iterations, br.status)
}

#[test]
fn illinois_is_superlinear_and_bisection_halves() {
    for (name, f, bracket, root) in cases() {
        for ends in [bracket, (bracket.1, bracket.0)] {
            let (x, n_bis, status) = solve(f, ends, Method::Bisection);
            assert!(
                matches!(status, Status::Converged | Status::Exact),
                "{name}"
            );
            assert!(
                (x - root).abs() <= 1e-12 * (1.0 + root.abs()),
                "{name}: {x}"
            );
            let want = ((ends.1 - ends.0).abs() / 1e-12).log2().ceil() as usize;
            assert!(
                n_bis.abs_diff(want) <= 1,
                "{name}: {n_bis} bisections, {want} expected"
            );
            for method in [Method::Illinois, Method::IllinoisSymmetric] {
                let (x, n, status) = solve(f, ends, method);
                assert!(
                    matches!(status, Status::Converged | Status::Exact),
                    "{name}"
                );
                assert!(
                    (x - root).abs() <= 1e-12 * (1.0 + root.abs()),
                    "{name}: {x}"
                );
                assert!(
                    3 * n <= n_bis,
                    "{name} {method:?}: {n} evaluations, bisection {n_bis}"
                );
            }
        }
    }
}
