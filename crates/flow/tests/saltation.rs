//! The saltation matrix where the vector field jumps: a dead-zone oscillator whose
//! dashpot acts only in contact, `x'' + 2 zeta_c s(x) x' + g(x) = force`. Its monodromy
//! against central differences of the engine's own period map (which carry no
//! saltation term), and its determinant against Liouville's formula with the
//! saltations' determinants (1 here: the clearance coordinate's velocity is continuous):
//! `det M = exp(-2 zeta_c * time in contact)`.

mod common;

use common::linear::Linear;
use geardyn_flow::{Clearance, Engine, FlowOptions, Record, FREE};
use nalgebra::{DMatrix, Matrix2};
use std::f64::consts::PI;

const ZETA_C: f64 = 0.1;

/// State `[x, v, 1]`, half gap 1.
fn contact_dashpot(force: f64) -> Linear {
    Linear {
        n_phys: 2,
        forcing: None,
        period: 2.0 * PI,
        clearances: vec![Clearance::symmetric(0, 1.0)],
        max_frequency: 1.0,
        time_invariant: true,
        rows: Box::new(move |s, _, a| {
            a[(0, 1)] = 1.0;
            a[(1, 2)] = force;
            if s != FREE {
                a[(1, 0)] = -1.0;
                a[(1, 1)] = -2.0 * ZETA_C;
                a[(1, 2)] += f64::from(s);
            }
        }),
    }
}

/// The state after one period from `x0`, the monodromy's physical block and the
/// crossings.
fn period_map(
    engine: &mut Engine<'_, Linear>,
    x0: [f64; 2],
) -> ([f64; 2], DMatrix<f64>, Vec<geardyn_flow::Crossing>) {
    let rec = Record {
        segments: false,
        monodromy: true,
    };
    let mut st = engine.state(&x0, 0).unwrap();
    let adv = engine.advance(&mut st, 1, rec).unwrap();
    let m = adv.monodromy.unwrap().view((0, 0), (2, 2)).into_owned();
    ([st.z[0], st.z[1]], m, adv.crossings)
}

/// The monodromy of the period map at `x0` by central differences (step 1e-6).
fn central_differences(engine: &mut Engine<'_, Linear>, x0: [f64; 2]) -> DMatrix<f64> {
    let h = 1e-6;
    let mut fd = DMatrix::zeros(2, 2);
    for j in 0..2 {
        let (mut up, mut down) = (x0, x0);
        up[j] += h;
        down[j] -= h;
        let (up, down) = (period_map(engine, up).0, period_map(engine, down).0);
        for i in 0..2 {
            fd[(i, j)] = (up[i] - down[i]) / (2.0 * h);
        }
    }
    fd
}

#[test]
fn a_jumping_vector_field_gets_the_saltation_the_period_map_has() {
    // without a force the contact lasts pi / wd whatever the entry velocity and the two
    // saltations cancel; the preload (force 0.3) makes the contact time depend on the
    // state, so the saltations matter
    for force in [0.0, 0.3] {
        let sys = contact_dashpot(force);
        let mut engine = Engine::new(&sys, FlowOptions::default()).unwrap();
        let x0 = [0.0, 0.5];
        let (_, m, c) = period_map(&mut engine, x0);
        if force == 0.0 {
            // free flight to x = 1 (t = 2), a damped half oscillation, release
            let wd = (1.0 - 0.01f64).sqrt();
            assert_eq!(c.len(), 2, "{c:?}");
            assert!((c[0].t - 2.0).abs() < 1e-12, "{c:?}");
            assert!((c[1].t - (2.0 + PI / wd)).abs() < 1e-11, "{c:?}");
        }
        assert!(c.len() >= 2, "{c:?}");
        // the regions' pieces in time order: (contact?, duration)
        let mut pieces = Vec::new();
        let (mut t, mut inside) = (0.0, false);
        for x in &c {
            pieces.push((inside, x.t - t));
            (t, inside) = (x.t, x.to != FREE);
        }
        pieces.push((inside, 2.0 * PI - t));
        // Liouville: only the contact phase contracts volume (the saltations have
        // determinant 1: the clearance coordinate's velocity is continuous)
        let contact: f64 = pieces.iter().filter(|p| p.0).map(|p| p.1).sum();
        let det = (-2.0 * ZETA_C * contact).exp();
        assert!(
            (m.determinant() - det).abs() < 1e-12,
            "{} vs {det}",
            m.determinant()
        );
        // central differences of the period map
        let fd = central_differences(&mut engine, x0);
        let err = (&m - &fd).amax();
        assert!(
            err < 1e-7,
            "force {force}: monodromy {m} vs finite differences {fd}: {err:e}"
        );
        // the product of the pieces' exponentials alone (no saltation)
        let free = Matrix2::new(0.0, 1.0, 0.0, 0.0);
        let inner = Matrix2::new(0.0, 1.0, -1.0, -2.0 * ZETA_C);
        let bare = pieces
            .iter()
            .fold(Matrix2::identity(), |acc, &(inside, tau)| {
                (if inside { inner } else { free } * tau).exp() * acc
            });
        let bare_err = (bare - Matrix2::from_iterator(fd.iter().copied())).amax();
        if force == 0.0 {
            assert!(bare_err < 1e-7, "the saltations cancel: {bare_err:e}");
        } else {
            assert!(bare_err > 1e-2, "the saltations matter: {bare_err:e}");
        }
    }
}

#[test]
fn a_jump_that_varies_in_time_is_taken_at_the_crossing_time() {
    // the contact dashpot 2 zeta_c (1 + 0.8 cos t) x': the jump of the field at a
    // crossing, and so the saltation, depends on when it happens; the monodromy against
    // central differences of the period map, and det M against Liouville's formula
    // (exp of minus the dashpot's integral over the contact time, saltations det 1)
    let sys = Linear {
        n_phys: 2,
        forcing: None,
        period: 2.0 * PI,
        clearances: vec![Clearance::symmetric(0, 1.0)],
        max_frequency: 1.0,
        time_invariant: false,
        rows: Box::new(|s, t, a| {
            a[(0, 1)] = 1.0;
            a[(1, 2)] = 0.3;
            if s != FREE {
                a[(1, 0)] = -1.0;
                a[(1, 1)] = -2.0 * ZETA_C * (1.0 + 0.8 * t.cos());
                a[(1, 2)] += f64::from(s);
            }
        }),
    };
    let mut engine = Engine::new(&sys, FlowOptions::default()).unwrap();
    let x0 = [0.0, 0.5];
    let (_, m, c) = period_map(&mut engine, x0);
    assert!(c.len() >= 2, "{c:?}");
    let (mut t, mut inside, mut damping) = (0.0, false, 0.0);
    for x in c
        .iter()
        .map(|x| (x.t, x.to != FREE))
        .chain([(2.0 * PI, false)])
    {
        if inside {
            // the integral of 2 zeta_c (1 + 0.8 cos t) from t to x.t
            damping += 2.0 * ZETA_C * (x.0 - t + 0.8 * (x.0.sin() - t.sin()));
        }
        (t, inside) = x;
    }
    let det = (-damping).exp();
    assert!(
        (m.determinant() - det).abs() < 1e-11,
        "{} vs {det}",
        m.determinant()
    );
    let fd = central_differences(&mut engine, x0);
    let err = (&m - &fd).amax();
    assert!(
        err < 1e-7,
        "monodromy {m} vs finite differences {fd}: {err:e}"
    );
}
