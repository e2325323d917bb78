//! The affine period map of the engine (`crates/flow/src/engine/period_map.rs`): a
//! crossing-free period marched by one mat-vec once proved crossing-free. Checked
//! against the brute-force integrator, against the same engine marching cell by cell
//! (a period that records segments never uses the map), and on states that do cross:
//! the map never steps over a crossing.

use crate::common::case_params;
use crate::reference::{brute_force, Eq5};
use geardyn_analysis::response::steady_response;
use geardyn_flow::{Engine, FlowOptions, Record, SteadyOptions};
use geardyn_model::{Contact, GearSystem, Params};

const CELL_BY_CELL: Record = Record {
    segments: true,
    monodromy: false,
};

fn fig04(w: f64) -> Params {
    case_params("paper/fig04.json", &[("eps", 0.2), ("omega", w)])
}

fn no_impact_steady(sys: &GearSystem) -> Vec<f64> {
    let r = steady_response(
        sys,
        &sys.static_state(),
        &FlowOptions::default(),
        &SteadyOptions::default(),
    )
    .unwrap();
    assert_eq!(r.contact, Contact::NoImpact);
    r.state
}

#[test]
fn mapped_periods_agree_with_brute_force_and_with_cells() {
    for w in [0.3, 0.4, 0.5] {
        let p = fig04(w);
        let sys = GearSystem::paper(&p).unwrap();
        // a transient in contact: from the steady state with a velocity kick that does
        // not separate the teeth
        let mut x0 = no_impact_steady(&sys);
        x0[1] += 0.02;
        let periods = 20;
        let (ends, want) = brute_force(&Eq5::of(&p), (x0[0], x0[1]), periods, 16384);
        assert!(want.is_empty(), "W {w}: the test needs a crossing-free run");
        let mut mapped = Engine::new(&sys, FlowOptions::default()).unwrap();
        let mut cells = Engine::new(&sys, FlowOptions::default()).unwrap();
        let (mut a, mut b) = (mapped.state(&x0, 0).unwrap(), cells.state(&x0, 0).unwrap());
        let (mut vs_brute, mut vs_cells) = (0.0f64, 0.0f64);
        for end in &ends {
            assert!(mapped
                .advance(&mut a, 1, Record::default())
                .unwrap()
                .crossings
                .is_empty());
            assert!(cells
                .advance(&mut b, 1, CELL_BY_CELL)
                .unwrap()
                .crossings
                .is_empty());
            vs_brute = vs_brute.max((a.z[0] - end.0).abs().max((a.z[1] - end.1).abs()));
            vs_cells = vs_cells.max((&a.z - &b.z).amax());
        }
        // then many more periods in one call
        mapped.advance(&mut a, 300, Record::default()).unwrap();
        for _ in 0..300 {
            cells.advance(&mut b, 1, CELL_BY_CELL).unwrap();
        }
        vs_cells = vs_cells.max((&a.z - &b.z).amax());
        assert_eq!(
            cells.mapped_periods(),
            0,
            "W {w}: segments are marched by cells"
        );
        assert!(
            mapped.mapped_periods() >= 300,
            "W {w}: only {} of 320 periods mapped",
            mapped.mapped_periods()
        );
        assert_eq!(mapped.stats().periods, cells.stats().periods);
        assert!(vs_brute < 1e-8, "W {w}: {vs_brute:e} from the brute force");
        assert!(
            vs_cells < 1e-12,
            "W {w}: {vs_cells:e} from the cell-by-cell march"
        );
    }
}

#[test]
fn mapped_monodromy_equals_the_cell_product() {
    let p = fig04(0.4);
    let sys = GearSystem::paper(&p).unwrap();
    let x0 = no_impact_steady(&sys);
    let mut eng = Engine::new(&sys, FlowOptions::default()).unwrap();
    let mut st = eng.state(&x0, 0).unwrap();
    eng.advance(&mut st, 5, Record::default()).unwrap();
    let before = eng.mapped_periods();
    let with_map = Record {
        segments: false,
        monodromy: true,
    };
    let mut st2 = st.clone();
    let m1 = eng
        .advance(&mut st, 3, with_map)
        .unwrap()
        .monodromy
        .unwrap();
    assert_eq!(eng.mapped_periods(), before + 3);
    let both = Record {
        segments: true,
        monodromy: true,
    };
    let m2 = eng.advance(&mut st2, 3, both).unwrap().monodromy.unwrap();
    let diff = (&m1 - &m2).amax();
    assert!(
        diff < 1e-12 * m2.amax().max(1.0),
        "monodromy differs by {diff:e}"
    );
    assert!((&st.z - &st2.z).amax() < 1e-12);
}

#[test]
fn the_map_never_steps_over_a_crossing() {
    // an engine primed on the no-impact orbit (its map and reference in place), then
    // restarted from kicked states: every period's crossings are those of a fresh
    // engine marching cell by cell, from kicks far too small to separate the teeth to
    // kicks that separate them barely (grazing) and fully
    for w in [0.3, 0.6] {
        let p = fig04(w);
        let sys = GearSystem::paper(&p).unwrap();
        let x_steady = no_impact_steady(&sys);
        let (mut crossing_kicks, mut mapped_kicks) = (0, 0);
        for i in 0..=60 {
            // denser near zero: the kicks the map may march
            let kick = 0.9 * (i as f64 / 60.0).powi(2);
            let mut primed = Engine::new(&sys, FlowOptions::default()).unwrap();
            let mut st = primed.state(&x_steady, 0).unwrap();
            primed.advance(&mut st, 4, Record::default()).unwrap();
            assert!(primed.mapped_periods() > 0, "W {w}: the map is not primed");
            let mut fresh = Engine::new(&sys, FlowOptions::default()).unwrap();
            let mut x = x_steady.clone();
            x[1] += kick;
            let mut a = primed.state(&x, 4).unwrap();
            let mut b = fresh.state(&x, 4).unwrap();
            let before = primed.mapped_periods();
            for period in 0..3 {
                let got = primed
                    .advance(&mut a, 1, Record::default())
                    .unwrap()
                    .crossings;
                let want = fresh.advance(&mut b, 1, CELL_BY_CELL).unwrap().crossings;
                assert_eq!(
                    got.len(),
                    want.len(),
                    "W {w}, kick {kick}, period {period}: {} crossings with the map, {} without",
                    got.len(),
                    want.len()
                );
                for (g, h) in got.iter().zip(&want) {
                    assert!((g.t - h.t).abs() < 1e-12, "W {w}, kick {kick}");
                }
                assert!((&a.z - &b.z).amax() < 1e-10, "W {w}, kick {kick}");
                crossing_kicks += usize::from(!want.is_empty() && period == 0);
            }
            mapped_kicks += usize::from(primed.mapped_periods() > before);
        }
        // both kinds were met: kicks that cross, and kicks the map marched
        assert!(crossing_kicks > 10, "W {w}: {crossing_kicks} kicks crossed");
        assert!(mapped_kicks > 5, "W {w}: {mapped_kicks} kicks were mapped");
    }
}
