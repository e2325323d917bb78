use geardyn_model::Case;
use geardyn_stability::*;
use std::time::Instant;

#[test]
fn explore() {
    let c10 = Case::load("../../data/paper/fig10.json").unwrap();
    for undamped in [false, true] {
        let mut p = c10.params.clone();
        if undamped {
            p.mesh.zeta = 0.0;
            let b = p.bearings.as_mut().unwrap();
            b.zeta11 = 0.0;
            b.zeta22 = 0.0;
            b.zeta13 = 0.0;
            b.zeta23 = 0.0;
        }
        let t = Instant::now();
        let m = floquet_map(
            &p,
            &Axis::new("omega", 0.3, 3.0, 136),
            &Axis::new("eps", 0.0, 0.9, 91),
            &MapOptions::default(),
        )
        .unwrap();
        println!(
            "undamped {undamped} {:?} {:?} {:?}",
            t.elapsed(),
            m.stats,
            m.tests
        );
        for b in &m.boundaries {
            let lo = b.points.iter().map(|p| p[1]).fold(f64::INFINITY, f64::min);
            println!(
                "{} {:?} n={} center {:.4} min eps {lo:.3} first {:?} last {:?}",
                b.tongue,
                b.test,
                b.points.len(),
                b.center,
                b.points.first(),
                b.points.last()
            );
        }
    }
}
