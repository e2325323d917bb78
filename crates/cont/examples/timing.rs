//! Cost of the elementary calls of the gear adapter (development aid).

use geardyn_cont::gear::{start_orbit, GearProblem};
use geardyn_cont::{BranchOptions, PeriodicProblem};
use geardyn_model::Case;
use std::time::Instant;

fn main() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../../data/paper/fig04.json");
    let case = Case::load(path).expect("case");
    let opts = BranchOptions::default();
    for w in [0.3, 0.7, 1.5] {
        let mut prob = GearProblem::new(&case.params, "omega", opts.flow.clone()).expect("p");
        let sol = start_orbit(&mut prob, w, &opts).expect("start");
        let time = |name: &str, f: &mut dyn FnMut()| {
            let t = Instant::now();
            for _ in 0..10 {
                f();
            }
            println!("W {w}: {name} {:.3} ms", t.elapsed().as_secs_f64() * 100.0);
        };
        time("adapt", &mut || prob.clone().adapt().expect("a"));
        let x = sol.x.clone();
        time("propagate+mono", &mut || {
            prob.clone().propagate(&x, 1, true).expect("p");
        });
        time("set_param+propagate", &mut || {
            let mut q = prob.clone();
            q.set_param(w + 1e-5).expect("s");
            q.propagate(&x, 1, false).expect("p");
        });
        time("orbit_info", &mut || {
            prob.clone().orbit_info(&x, 1).expect("o");
        });
        let e = geardyn_flow::Engine::new(prob.system(), opts.flow.clone()).expect("e");
        println!("cells {}", e.n_cells());
    }
}
