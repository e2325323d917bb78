//! The map's contract: grid validation, JSON shape, thread-count independence.

use geardyn_analysis::floquet_map::floquet_map;
use geardyn_analysis::AnalysisError;
use geardyn_model::{Case, Params};
use geardyn_stability::{Axis, FloquetMap, MapOptions};

fn pair() -> Params {
    Case::load(concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../data/paper/fig03.json"
    ))
    .unwrap()
    .params
    .into_paper()
    .unwrap()
}

fn small(p: &Params) -> Result<FloquetMap, AnalysisError> {
    floquet_map(
        &p.clone().into(),
        &Axis::new("omega", 0.3, 2.6, 60),
        &Axis::new("eps", 0.0, 0.8, 30),
        &MapOptions::default(),
    )
}

#[test]
fn bad_grids_are_errors_not_panics() {
    let p = pair();
    let o = MapOptions::default();
    let e = Axis::new("eps", 0.0, 0.5, 10);
    let cases = [
        (Axis::new("omega", 0.1, 3.0, 1), "at least 2"),
        (Axis::new("omega", 0.1, 3.0, 0), "at least 2"),
        (Axis::new("omega", 0.1, 3.0, 4001), "at most 4000"),
        (Axis::new("omega", 3.0, 0.1, 10), "must increase"),
        (Axis::new("omega", 1.0, 1.0, 10), "must increase"),
        (Axis::new("omega", 0.1, f64::NAN, 10), "finite"),
        (
            Axis::new("kappa11", 0.1, 1.0, 10),
            "unknown parameter `kappa11`",
        ),
        (Axis::new("omega", -1.0, 1.0, 10), "`omega`"),
    ];
    for (x, want) in cases {
        let msg = floquet_map(&p.clone().into(), &x, &e, &o)
            .unwrap_err()
            .to_string();
        assert!(msg.contains(want), "{x:?}: {msg}");
    }
    let msg = floquet_map(&p.clone().into(), &e, &e, &o)
        .unwrap_err()
        .to_string();
    assert!(msg.contains("both axes"), "{msg}");
    let msg = floquet_map(
        &p.clone().into(),
        &Axis::new("omega", 0.5, 1.0, 4),
        &Axis::new("zeta", -0.2, 0.1, 4),
        &o,
    )
    .unwrap_err()
    .to_string();
    assert!(msg.contains("`zeta`"), "{msg}");
    let msg = floquet_map(
        &p.clone().into(),
        &Axis::new("omega", 0.5, 1.0, 4),
        &e,
        &MapOptions {
            tol: 0.0,
            ..o.clone()
        },
    )
    .unwrap_err()
    .to_string();
    assert!(msg.contains("`tol`"), "{msg}");
    let msg = floquet_map(
        &p.clone().into(),
        &Axis::new("omega", 0.5, 1.0, 4),
        &e,
        &MapOptions {
            region: Some(5),
            ..o.clone()
        },
    )
    .unwrap_err()
    .to_string();
    assert!(msg.contains("region 5"), "{msg}");
    assert!(Axis::parse_range("--omega", "omega", "0.1:3:400", 4000).is_ok());
    for bad in ["0.1:3", "a:3:4", "0.1:3:-4", "0.1:3:1", "3:0.1:40"] {
        let e = Axis::parse_range("--omega", "omega", bad, 4000).unwrap_err();
        assert!(e.to_string().starts_with("--omega: "), "{bad}: {e}");
    }
}

#[test]
fn json_has_the_axes_under_their_names_and_round_trips() {
    let m = small(&pair()).unwrap();
    let v: serde_json::Value = serde_json::to_value(&m).unwrap();
    assert_eq!(v["schema"], "geardyn.floquet_map/1");
    assert_eq!(v["omega"].as_array().unwrap().len(), 60);
    assert_eq!(v["eps"].as_array().unwrap().len(), 30);
    let r = v["spectral_radius"].as_array().unwrap();
    assert_eq!(r.len(), 30);
    assert_eq!(r[0].as_array().unwrap().len(), 60);
    let b = &v["boundaries"].as_array().unwrap()[0];
    assert!(b["tongue"].is_string() && b["points"][0].as_array().unwrap().len() == 2);
    let back: FloquetMap = serde_json::from_value(v).unwrap();
    assert_eq!(back, m);
    // the labels of a damped gear pair on this window
    let labels: Vec<&str> = m.boundaries.iter().map(|b| b.tongue.as_str()).collect();
    assert!(
        labels.contains(&"2w1/1") && labels.contains(&"2w1/2"),
        "{labels:?}"
    );
}

#[test]
fn output_does_not_depend_on_the_thread_count() {
    let p = pair();
    let run = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| small(&p).unwrap())
    };
    let (a, b) = (run(1), run(3));
    // bitwise: compare the serialized documents
    assert_eq!(
        serde_json::to_string(&a).unwrap(),
        serde_json::to_string(&b).unwrap()
    );
}

#[test]
fn any_two_named_parameters() {
    // zeta x eps at W = 2: the principal tongue's onset rises with zeta
    let mut p = pair();
    p.mesh.omega = 2.0;
    let m = floquet_map(
        &p.clone().into(),
        &Axis::new("zeta", 0.0, 0.1, 11),
        &Axis::new("eps", 0.0, 0.6, 61),
        &MapOptions::default(),
    )
    .unwrap();
    assert_eq!(m.x_param, "zeta");
    let eps = &m.axes["eps"];
    let onset: Vec<f64> = (0..11)
        .map(|i| eps[(0..61).find(|&j| m.spectral_radius[j][i] > 1.0).unwrap()])
        .collect();
    assert!(onset.windows(2).all(|w| w[1] >= w[0]), "{onset:?}");
    assert!(onset[0] <= eps[1] && onset[10] > 0.3, "{onset:?}");
    assert!(m.boundaries.iter().any(|b| b.tongue == "2w1/1"));
}
