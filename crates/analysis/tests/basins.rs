//! Basins of attraction against independent facts: at a multi-valued W of Fig. 4 the
//! attractors are the two stable period-1 orbits that continuation finds (a march and a
//! continuation are two methods), their fractions converge as the grid is refined, and
//! the linear time-invariant gear pair has one attractor, its closed-form orbit.

mod common;

use geardyn_analysis::basins::{basin_rows, group, orbit_distance, BasinOptions, Basins};
use geardyn_analysis::regime::GridAxis;
use geardyn_analysis::{BranchOptions, GearProblem};
use geardyn_cont::floquet::multipliers;
use geardyn_cont::palc::solve_at;
use geardyn_flow::{FlowOptions, Periodicity, SteadyOptions};
use geardyn_model::Params;

/// Eps = 0.2 of Fig. 4 at W = 0.7: inside the hysteresis range of `jumps`
/// (0.6054594069 .. 0.7561953713).
const W: f64 = 0.7;

fn opts() -> BasinOptions {
    BasinOptions::new(FlowOptions::default(), SteadyOptions::default())
}

fn map(params: &Params, x: &GridAxis, y: &GridAxis) -> Basins {
    let rows: Vec<usize> = (0..y.n).collect();
    let rows: Vec<_> = basin_rows(&params.clone().into(), x, y, &rows, &opts(), &|| {})
        .into_iter()
        .map(|r| r.unwrap_or_else(|f| panic!("{f}")))
        .collect();
    group(&params.clone().into(), &rows, &opts()).expect("grouping")
}

/// The period-1 orbits at W on the continuation branch over W 0.2 .. 2, each corrected
/// by Newton at W from the interpolation of the two branch points around it, with
/// their stability.
fn branch_orbits(params: &Params) -> Vec<(Vec<f64>, bool)> {
    let br = common::w_branch(params, 0.2, 2.0);
    let mut prob =
        GearProblem::new(&params.clone().into(), "omega", FlowOptions::default()).expect("problem");
    let mut out: Vec<(Vec<f64>, bool)> = Vec::new();
    for w in br.points.windows(2) {
        let (a, b) = (&w[0], &w[1]);
        if (a.param - W) * (b.param - W) > 0.0 {
            continue;
        }
        let t = (W - a.param) / (b.param - a.param);
        let x = &a.x + (&b.x - &a.x) * t;
        let sol =
            solve_at(&mut prob, &x, 1, &BranchOptions::default().cont.newton).expect("Newton at W");
        let stable = multipliers(&sol.monodromy, W).expect("mu").is_stable();
        out.push((sol.x.as_slice().to_vec(), stable));
    }
    out
}

#[test]
fn fig04_basins_are_the_two_stable_orbits_of_the_branch_and_converge() {
    let params = common::fig04(0.2).with("omega", W).expect("W");
    let orbits = branch_orbits(&params);
    let stable: Vec<&Vec<f64>> = orbits.iter().filter(|o| o.1).map(|o| &o.0).collect();
    assert_eq!(
        orbits.len(),
        3,
        "S-curve: two stable orbits and a saddle at W: {orbits:?}"
    );
    assert_eq!(stable.len(), 2, "{orbits:?}");
    // a window holding both stable orbits and the saddle between them
    let span = |c: usize| {
        let v: Vec<f64> = orbits.iter().map(|o| o.0[c]).collect();
        let (a, b) = (
            v.iter().copied().fold(f64::INFINITY, f64::min),
            v.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        );
        (a - 0.5 * (b - a), b + 0.5 * (b - a))
    };
    let ((p0, p1), (v0, v1)) = (span(0), span(1));
    let mut fractions = Vec::new();
    for n in [21, 41, 81] {
        let x = GridAxis::new("p", p0, p1, n);
        let y = GridAxis::new("dp", v0, v1, n);
        let b = map(&params, &x, &y);
        assert_eq!(b.attractors.len(), 2, "n = {n}: {:?}", b.attractors);
        let mut f = [0.0; 2];
        for a in &b.attractors {
            assert_eq!(a.periodicity, Periodicity::Periodic { period: 1 });
            assert!(a.confirmed, "{a:?}");
            // the marched orbit and the confirmed one against continuation's, to 1e-6
            let which = stable
                .iter()
                .position(|s| {
                    orbit_distance(std::slice::from_ref(&a.state), std::slice::from_ref(*s)) < 1e-8
                })
                .unwrap_or_else(|| {
                    panic!(
                        "n = {n}: {:?} is no stable orbit of the branch {stable:?}",
                        a.state
                    )
                });
            let marched = &a.orbit[0];
            for (m, s) in marched.iter().zip(stable[which]) {
                assert!(
                    (m - s).abs() < 1e-6,
                    "marched {marched:?} vs {:?}",
                    stable[which]
                );
            }
            f[which] = a.fraction;
            // the grid point the attractor was first met at is in its own basin
            assert_eq!(
                b.grid[a.first[1]][a.first[0]],
                b.attractors.iter().position(|o| o == a).unwrap()
            );
        }
        assert!((f[0] + f[1] - 1.0).abs() < 1e-12);
        assert!(f[0] > 0.05 && f[1] > 0.05, "both basins are seen: {f:?}");
        let counted: usize = b.grid.iter().flatten().filter(|&&k| k == 0).count();
        assert_eq!(counted, b.attractors[0].count);
        fractions.push(f[0]);
    }
    let (d1, d2) = (
        (fractions[1] - fractions[0]).abs(),
        (fractions[2] - fractions[1]).abs(),
    );
    assert!(
        d2 < d1,
        "fractions {fractions:?}: differences {d1}, {d2} do not shrink"
    );
}

/// b = 0, eps = 0: `p'' + 2 zeta p' + p = F_m + F_ah W^2 cos W t`, every initial state
/// reaches `p = F_m + Re(A e^{i W t})`, `A = F_ah W^2 / (1 - W^2 + 2 i zeta W)`.
#[test]
fn linear_gear_pair_has_one_attractor_the_closed_form_orbit() {
    let mut params = common::fig04(0.0).with("omega", W).expect("W");
    params.set("b", 0.0).expect("b");
    let (fm, fah, zeta) = (params.mesh.fm, params.mesh.fah[0], params.mesh.zeta);
    let (re, im) = (1.0 - W * W, 2.0 * zeta * W);
    let d = re * re + im * im;
    let (ar, ai) = (fah * W * W * re / d, -fah * W * W * im / d);
    let exact = [fm + ar, -W * ai];
    let x = GridAxis::new("p", fm - 1.0, fm + 1.0, 7);
    let y = GridAxis::new("dp", -1.0, 1.0, 5);
    let b = map(&params, &x, &y);
    assert_eq!(b.attractors.len(), 1, "{:?}", b.attractors);
    let a = &b.attractors[0];
    assert_eq!(a.fraction, 1.0);
    assert_eq!(a.count, 35);
    assert!(a.confirmed);
    assert_eq!(a.periodicity, Periodicity::Periodic { period: 1 });
    for (s, e) in a.state.iter().zip(exact) {
        assert!((s - e).abs() < 1e-10, "{:?} vs {exact:?}", a.state);
    }
    for (s, e) in a.orbit[0].iter().zip(exact) {
        assert!(
            (s - e).abs() < 1e-8,
            "marched {:?} vs {exact:?}",
            a.orbit[0]
        );
    }
    let amp = fah * W * W / d.sqrt();
    assert!((a.p_a - amp).abs() < 1e-8 * amp, "p_a {} vs {amp}", a.p_a);
    // multipliers exp(lambda T), lambda = -zeta +- i sqrt(1 - zeta^2)
    let t = 2.0 * std::f64::consts::PI / W;
    let modulus = (-zeta * t).exp();
    for mu in a.multipliers.as_ref().expect("confirmed") {
        assert!((mu[0].hypot(mu[1]) - modulus).abs() < 1e-10, "{mu:?}");
    }
    assert!(b.grid.iter().flatten().all(|&k| k == 0));
}

/// The rows of a grid computed in any split give the same points as the whole run.
#[test]
fn rows_do_not_depend_on_the_split() {
    let params = common::fig04(0.2).with("omega", W).expect("W");
    let x = GridAxis::new("p", 0.0, 1.9, 5);
    let y = GridAxis::new("dp", -0.2, 0.3, 4);
    let all = basin_rows(
        &params.clone().into(),
        &x,
        &y,
        &[0, 1, 2, 3],
        &opts(),
        &|| {},
    );
    let odd = basin_rows(&params.clone().into(), &x, &y, &[3, 1], &opts(), &|| {});
    let (all, odd): (Vec<_>, Vec<_>) = (
        all.into_iter().map(|r| r.expect("row")).collect(),
        odd.into_iter().map(|r| r.expect("row")).collect(),
    );
    assert_eq!(all[3], odd[0]);
    assert_eq!(all[1], odd[1]);
}
