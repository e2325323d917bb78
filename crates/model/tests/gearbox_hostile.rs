//! Hostile gearbox input: thousands of mutated case files (numbers replaced by extreme
//! values, keys removed, lists cut) never panic; each is refused with an error that is
//! bad input, or builds a system whose matrices are finite.

use geardyn_flow::PwlSystem;
use geardyn_model::{Gearbox, GearboxSystem};
use nalgebra::DMatrix;
use serde_json::{json, Value};

fn base(units: bool) -> Value {
    let mut v = json!({
        "omega": 1.0,
        "dofs": ["th_p", "th_i", "th_g", "y_p"],
        "mass": [[1.0, 0.0, 0.0, 0.1], [0.0, 1.5, 0.0, 0.0], [0.0, 0.0, 2.0, 0.0], [0.1, 0.0, 0.0, 3.0]],
        "damping": [[0.01, 0.0, 0.0, 0.0], [0.0, 0.01, 0.0, 0.0], [0.0, 0.0, 0.01, 0.0], [0.0, 0.0, 0.0, 0.01]],
        "modal_damping": [0.01, 0.01, 0.02, 0.02],
        "springs": [{"coordinate": {"th_g": 1.0}, "stiffness": 4.0, "damping": 0.1}],
        "meshes": [
            {"coordinate": {"th_p": 1.0, "th_i": -1.0, "y_p": 1.0}, "stiffness": 1.0,
             "variation": {"fourier": {"eps": 0.1, "ratios": [1, 0.3], "phases": [3, 2]}},
             "damping": {"zeta": 0.05, "law": "proportional"}, "te": [{"amplitude": 0.01}], "backlash": 1.0},
            {"coordinate": {"th_i": 1.0, "th_g": -1.0}, "stiffness": 1.0, "ratio": 0.625,
             "variation": {"table": {"position": [0, 0.3, 0.6], "value": [1, 1.2, 0.9], "phase": 0.1}},
             "damping": {"constant": 0.02}, "backlash": {"drive": 0.5, "coast": 0.3}}
        ],
        "clearances": [{"coordinate": {"y_p": 1.0}, "stiffness": 2.0, "gap": {"upper": 0.2, "lower": 0.1}}],
        "loads": {"th_p": {"constant": 0.1, "harmonics": [{"amplitude": 0.01, "phase": 1}]}}
    });
    if units {
        v["units"] = json!({"system": "si", "length": 0.5});
    }
    v
}

/// A small deterministic generator (xorshift).
struct Rng(u64);
impl Rng {
    fn next(&mut self) -> u64 {
        self.0 ^= self.0 << 13;
        self.0 ^= self.0 >> 7;
        self.0 ^= self.0 << 17;
        self.0
    }
    fn pick(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

/// Every path to a leaf or container of `v`.
fn spots(v: &Value, at: Vec<Value>, out: &mut Vec<Vec<Value>>) {
    out.push(at.clone());
    match v {
        Value::Object(m) => {
            for (k, x) in m {
                let mut p = at.clone();
                p.push(json!(k));
                spots(x, p, out);
            }
        }
        Value::Array(a) => {
            for (i, x) in a.iter().enumerate() {
                let mut p = at.clone();
                p.push(json!(i));
                spots(x, p, out);
            }
        }
        _ => {}
    }
}

#[test]
fn mutated_cases_never_panic() {
    let values = [
        json!(-1.0),
        json!(0.0),
        json!(1e-300),
        json!(1e300),
        json!(0.5),
        json!(3.0),
        json!(1e7),
        json!(-0.0),
        json!(2.0),
        json!([]),
        json!({}),
        json!("x"),
        json!(null),
        json!([1.0]),
        json!(1),
    ];
    let mut rng = Rng(0x9e37_79b9_7f4a_7c15);
    let (mut refused, mut built) = (0, 0);
    for round in 0..3000 {
        let mut v = base(round % 3 == 0);
        let mut all = Vec::new();
        spots(&v.clone(), Vec::new(), &mut all);
        for _ in 0..1 + rng.pick(3) {
            let path = all[1 + rng.pick(all.len() - 1)].clone();
            let (last, head) = path.split_last().unwrap();
            match rng.pick(4) {
                0 => {
                    // remove the key or cut the list there
                    match (v.pointer_mut(&pointer(head)), last) {
                        (Some(Value::Object(m)), Value::String(k)) => {
                            m.remove(k.as_str());
                        }
                        (Some(Value::Array(a)), Value::Number(i)) => {
                            a.truncate(i.as_u64().unwrap() as usize)
                        }
                        _ => {}
                    }
                }
                _ => {
                    if let Some(x) = v.pointer_mut(&pointer(&path)) {
                        *x = values[rng.pick(values.len())].clone();
                    }
                }
            }
        }
        let text = v.to_string();
        let result = std::panic::catch_unwind(|| match Gearbox::from_value(&v) {
            Err(e) => {
                assert!(e.is_bad_input(), "{e}");
                false
            }
            Ok(g) => {
                let sys = GearboxSystem::new(&g).expect("a valid gearbox builds");
                let m = sys.dim();
                let mut a = DMatrix::zeros(m, m);
                for region in [0, sys.n_regions() / 2, sys.n_regions() - 1] {
                    for t in [0.0, 0.37 * sys.period()] {
                        sys.matrix(region, t, &mut a);
                        assert!(a.iter().all(|x| x.is_finite()), "non-finite matrix");
                    }
                }
                let _ = (
                    sys.static_state(),
                    sys.natural_frequencies(),
                    sys.breakpoints(),
                );
                true
            }
        });
        match result {
            Ok(true) => built += 1,
            Ok(false) => refused += 1,
            Err(_) => panic!("round {round} panicked on {text}"),
        }
    }
    assert!(
        refused > 500 && built > 100,
        "refused {refused}, built {built}"
    );
}

fn pointer(path: &[Value]) -> String {
    path.iter()
        .map(|k| match k {
            Value::String(s) => format!("/{}", s.replace('~', "~0").replace('/', "~1")),
            other => format!("/{other}"),
        })
        .collect()
}
