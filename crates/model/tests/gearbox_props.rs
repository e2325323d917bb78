//! Invariants of gearbox systems: two uncoupled pairs in one file move as each pair
//! alone; Liouville's formula for the monodromy; the rectangular contact-ratio waveform
//! as the limit of its Fourier series; statics and frequencies against closed forms.

use geardyn_flow::{state_of, Engine, FlowOptions, PwlSystem, Record};
use geardyn_model::gearbox::{Fourier, Variation};
use geardyn_model::{Gearbox, GearboxSystem};
use nalgebra::{DMatrix, DVector};
use std::f64::consts::PI;
use std::path::PathBuf;

fn gearbox(name: &str) -> Gearbox {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../data/systems")
        .join(name);
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(path).unwrap()).unwrap();
    Gearbox::from_value(&v["params"]).unwrap()
}

fn parse(json: &str) -> Gearbox {
    Gearbox::from_value(&serde_json::from_str(json).unwrap()).unwrap()
}

/// Advance `periods` system periods from `x`: the end state and the crossings.
fn run(sys: &GearboxSystem, x: &[f64], periods: usize) -> (Vec<f64>, Vec<geardyn_flow::Crossing>) {
    let mut eng = Engine::new(sys, FlowOptions::default()).unwrap();
    let mut st = eng.state(x, 0).unwrap();
    let adv = eng.advance(&mut st, periods, Record::default()).unwrap();
    (st.z.as_slice()[..sys.n_phys()].to_vec(), adv.crossings)
}

const PAIR_A: &str = r#"{"coordinate": {"p": 1}, "stiffness": 1, "variation": {"fourier": {"eps": 0.2}},
    "damping": {"zeta": 0.05}, "te": [{"amplitude": 0.05}], "backlash": 1}"#;
const PAIR_B: &str = r#"{"coordinate": {"r": 1}, "stiffness": 1.3, "ratio": 0.5,
    "variation": {"contact_ratio": {"ratio": 1.45, "low": 0.8, "high": 1.3, "phase": 0.7}},
    "damping": {"zeta": 0.04, "law": "proportional"}, "te": [{"amplitude": 0.03, "phase": 0.2}],
    "backlash": {"drive": 0.8, "coast": 0.5}}"#;

#[test]
fn two_uncoupled_pairs_move_as_each_pair_alone() {
    let both = parse(&format!(
        r#"{{"omega": 0.9, "dofs": ["p", "r"], "mass": [1, 0.7], "meshes": [{PAIR_A}, {PAIR_B}],
            "loads": {{"p": {{"constant": 0.1}}, "r": {{"constant": 0.2, "harmonics": [{{"amplitude": 0.02}}]}}}}}}"#
    ));
    let a = parse(&format!(
        r#"{{"omega": 0.9, "dofs": ["p"], "mass": [1], "meshes": [{PAIR_A}], "loads": {{"p": {{"constant": 0.1}}}}}}"#
    ));
    let b = parse(&format!(
        r#"{{"omega": 0.9, "dofs": ["r"], "mass": [0.7], "meshes": [{PAIR_B}],
            "loads": {{"r": {{"constant": 0.2, "harmonics": [{{"amplitude": 0.02}}]}}}}}}"#
    ));
    let (sb, sa, sbb) = (
        GearboxSystem::new(&both).unwrap(),
        GearboxSystem::new(&a).unwrap(),
        GearboxSystem::new(&b).unwrap(),
    );
    // mesh B runs at W / 2 with a waveform of its own: the period is two base periods,
    // A's is one, and both kappa vary (the general, non-affine matrices)
    assert!((sb.period() - 2.0 * sa.period()).abs() < 1e-14);
    assert!((sb.period() - sbb.period()).abs() < 1e-14);
    let mut x = vec![0.0; 4];
    // kicked: both pairs separate and hit back
    let (xa, xb) = ([1.6, -0.4], [0.2, -1.5]);
    x[0] = xa[0];
    x[1] = xb[0];
    x[2] = xa[1];
    x[3] = xb[1];
    for periods in [1, 3] {
        let (z, cross) = run(&sb, &x, periods);
        let (za, ca) = run(&sa, &xa, 2 * periods);
        let (zb, cb) = run(&sbb, &xb, periods);
        assert!(!ca.is_empty() && !cb.is_empty());
        assert_eq!(cross.len(), ca.len() + cb.len(), "crossings");
        for (got, want) in [(z[0], za[0]), (z[2], za[1]), (z[1], zb[0]), (z[3], zb[1])] {
            assert!(
                (got - want).abs() <= 1e-12 * (1.0 + want.abs()),
                "{periods} periods: {got} vs {want}"
            );
        }
    }
}

/// `-tr(M^-1 C(t))` of a two-stage train with eq. (12) damping on both meshes, from the
/// case's fields: what the trace of the engine's matrix must be in each region.
fn damping_trace(g: &Gearbox, t: f64, contact: &[bool]) -> f64 {
    let m = [1.0, 2.0, 0.8, 3.0];
    // springs: shaft (0.5, -1) c = 0.02, output (0.5) c = 0.05
    let mut tr = -(0.02 * (0.25 / m[1] + 1.0 / m[2]) + 0.05 * 0.25 / m[3]);
    for (k, mesh) in g.meshes.iter().enumerate() {
        let (i, j) = (2 * k, 2 * k + 1);
        let inv = 1.0 / m[i] + 1.0 / m[j]; // c^T M^-1 c for c = e_i - e_j
        let zeta = mesh.damping.zeta.unwrap();
        let c0 = 2.0 * zeta * (mesh.stiffness / inv).sqrt();
        let Some(Variation::Fourier(f)) = &mesh.variation else {
            panic!()
        };
        let kappa = 1.0 - f.eps * (mesh.ratio * g.omega * t).cos();
        if contact[k] {
            tr -= c0 * kappa * inv;
        }
    }
    tr
}

#[test]
fn liouville_det_of_the_monodromy_is_the_integrated_trace() {
    let mut g = gearbox("two-stage.json");
    for m in &mut g.meshes {
        m.damping.law = geardyn_model::gearbox::DampingLaw::Proportional;
    }
    let g = g
        .with("omega", 1.1)
        .unwrap()
        .with("mesh1.eps", 0.3)
        .unwrap();
    let sys = GearboxSystem::new(&g).unwrap();
    let n = sys.n_phys();
    let mut eng = Engine::new(&sys, FlowOptions::default()).unwrap();
    let mut x = sys.static_state();
    x[sys.mesh_coord(0)] -= 1.5;
    x[n / 2 + sys.mesh_coord(1)] += 1.0;
    let mut st = eng.state(&x, 0).unwrap();
    let adv = eng
        .advance(
            &mut st,
            1,
            Record {
                segments: true,
                monodromy: true,
            },
        )
        .unwrap();
    assert!(
        adv.crossings.len() >= 4,
        "{} crossings",
        adv.crossings.len()
    );
    let mono = eng.physical_block(adv.monodromy.as_ref().unwrap());
    let det = mono.clone().lu().determinant();
    // the trace along the orbit: Gauss-Legendre (5 points) on pieces of at most 0.05
    let (gx, gw) = (
        [
            0.0,
            -0.538_469_310_105_683_1,
            0.538_469_310_105_683_1,
            -0.906_179_845_938_664,
            0.906_179_845_938_664,
        ],
        [
            0.568_888_888_888_888_9,
            0.478_628_670_499_366_5,
            0.478_628_670_499_366_5,
            0.236_926_885_056_189_1,
            0.236_926_885_056_189_1,
        ],
    );
    let mut integral = 0.0;
    let mut a = DMatrix::zeros(sys.dim(), sys.dim());
    for seg in &adv.segments {
        let contact: Vec<bool> = (0..2)
            .map(|k| state_of(seg.region, sys.mesh_clearance(k).unwrap()) != 0)
            .collect();
        let pieces = (seg.tau / 0.05).ceil().max(1.0) as usize;
        let h = seg.tau / pieces as f64;
        for p in 0..pieces {
            let mid = seg.t0 + (p as f64 + 0.5) * h;
            for (xg, wg) in gx.iter().zip(&gw) {
                let t = mid + 0.5 * h * xg;
                let tr = damping_trace(&g, t, &contact);
                sys.matrix(seg.region, t, &mut a);
                assert!((a.trace() - tr).abs() <= 1e-13, "trace at t = {t}");
                integral += 0.5 * h * wg * tr;
            }
        }
    }
    let span: f64 = adv.segments.iter().map(|s| s.tau).sum();
    assert!(
        (span - sys.period()).abs() <= 1e-9,
        "segments cover the period: {span}"
    );
    assert!(det > 0.0);
    let e = (det.ln() - integral).abs();
    assert!(
        e <= 1e-9,
        "ln det = {} vs integral {integral}: {e:e}",
        det.ln()
    );
}

/// The Fourier series of the contact-ratio case's waveform, truncated at `n` harmonics,
/// in the format's terms (kappa = 1 + eps sum ratios_r cos(r theta + phi_r), mean 1).
fn fourier_of_rectangle(low: f64, high: f64, d: f64, n: usize) -> Fourier {
    let mean = high * d + low * (1.0 - d);
    assert!((mean - 1.0).abs() < 1e-15);
    let mut amp = Vec::new();
    let mut phases = Vec::new();
    for r in 1..=n {
        let rf = r as f64;
        // high on [0, d) of the cycle: a_r cos + b_r sin
        let a = (high - low) * (2.0 * PI * rf * d).sin() / (PI * rf);
        let b = (high - low) * (1.0 - (2.0 * PI * rf * d).cos()) / (PI * rf);
        amp.push(a.hypot(b));
        phases.push(-b.atan2(a));
    }
    Fourier {
        eps: amp[0],
        ratios: amp.iter().map(|x| x / amp[0]).collect(),
        phases,
    }
}

/// The end states' distance after three periods between the rectangular waveform and
/// its Fourier series truncated at each `n`.
fn fourier_errors(g: &Gearbox, x0: &[f64], ns: &[usize]) -> Vec<f64> {
    let Some(Variation::ContactRatio(c)) = g.meshes[0].variation.clone() else {
        panic!()
    };
    let rect = GearboxSystem::new(g).unwrap();
    let (want, _) = run(&rect, x0, 3);
    let mut errs = Vec::new();
    for &n in ns {
        let mut gf = g.clone();
        gf.meshes[0].variation = Some(Variation::Fourier(fourier_of_rectangle(
            c.low,
            c.high,
            c.ratio - 1.0,
            n,
        )));
        let sys = GearboxSystem::new(&gf).unwrap();
        // the series itself converges to the waveform away from the jumps
        for s in [0.1, 0.3, 0.75, 0.9] {
            let t = 2.0 * PI * s / g.omega;
            let e = (sys.kappa(0, t) - rect.kappa(0, t)).abs();
            assert!(n < 32 || e < 0.02, "kappa at s = {s}: {e}");
        }
        let (got, _) = run(&sys, x0, 3);
        errs.push(
            got.iter()
                .zip(&want)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max),
        );
    }
    errs
}

#[test]
fn the_rectangular_waveform_is_the_limit_of_its_fourier_series() {
    // linear (no backlash): the error falls with every doubling of the harmonics
    let g = gearbox("contact-ratio.json")
        .with("omega", 0.8)
        .unwrap()
        .with("b", 0.0)
        .unwrap();
    let errs = fourier_errors(&g, &[0.1, 0.3], &[2, 4, 8, 16, 32]);
    for w in errs.windows(2) {
        assert!(
            w[1] < w[0],
            "the error must fall as harmonics are added: {errs:?}"
        );
    }
    assert!(errs[4] < errs[0] / 8.0, "{errs:?}");
    // with impacts on the transient: the crossing times move with the series too, so
    // the error is not monotone in every doubling, but falls by each factor 4
    let g = gearbox("contact-ratio.json").with("omega", 0.8).unwrap();
    let errs = fourier_errors(&g, &[1.1, 1.8], &[2, 8, 32]);
    assert!(
        errs[1] < errs[0] / 2.0 && errs[2] < errs[1] / 2.0,
        "{errs:?}"
    );
}

#[test]
fn statics_and_frequencies_of_the_two_stage_train() {
    let g = gearbox("two-stage.json");
    let sys = GearboxSystem::new(&g).unwrap();
    assert_eq!(sys.coordinate_names(), ["x1", "stage1", "x3", "stage2"]);
    assert_eq!(sys.n_meshes(), 2);
    // the input force 0.1 through stage 1; torque 0.1 r2 through the shaft to stage 2
    assert!((sys.mean_mesh_force(0) - 0.1).abs() < 1e-14);
    assert!((sys.mean_mesh_force(1) - 0.2).abs() < 1e-14);
    let x = sys.static_state();
    assert!((x[sys.mesh_coord(0)] - (1.0 + 0.1)).abs() < 1e-14);
    assert!((x[sys.mesh_coord(1)] - (1.0 + 0.2 / 1.5)).abs() < 1e-14);
    // at rest in the static state nothing moves: the engine's acceleration is zero
    let mut z = DVector::zeros(sys.dim());
    z.rows_mut(0, x.len()).copy_from_slice(&x);
    sys.set_aux(0.0, &mut z);
    let mut a = DMatrix::zeros(sys.dim(), sys.dim());
    let region = sys.region_of(&x);
    // at mean stiffness (kappa = 1 where cos(theta) = 0) and without the TE forcing
    let t = 0.5 * PI; // mesh 1 at pi/2; mesh 2 at pi/4: not mean, so use the split
    sys.matrix(region, t, &mut a);
    let mut g0 = g.clone();
    for m in &mut g0.meshes {
        m.variation = None;
        m.te.clear();
    }
    let s0 = GearboxSystem::new(&g0).unwrap();
    let mut a0 = DMatrix::zeros(s0.dim(), s0.dim());
    s0.matrix(region, t, &mut a0);
    let mut z0 = DVector::zeros(s0.dim());
    z0.rows_mut(0, x.len()).copy_from_slice(&x);
    s0.set_aux(0.0, &mut z0);
    let acc = &a0 * &z0;
    assert!(acc.amax() < 1e-14, "{acc}");
    // the frequencies are those of M^-1 K in the DOFs, written out here
    let m = DMatrix::from_diagonal(&DVector::from_column_slice(&[1.0, 2.0, 0.8, 3.0]));
    let mut k = DMatrix::<f64>::zeros(4, 4);
    for (c, s) in [
        ([1.0, -1.0, 0.0, 0.0], 1.0),
        ([0.0, 0.0, 1.0, -1.0], 1.5),
        ([0.0, 0.5, -1.0, 0.0], 2.0),
        ([0.0, 0.0, 0.0, 0.5], 5.0),
    ] {
        let v = DVector::from_column_slice(&c);
        k += &v * v.transpose() * s;
    }
    let mut w: Vec<f64> = (m.try_inverse().unwrap() * k)
        .complex_eigenvalues()
        .iter()
        .map(|l| f64::sqrt(l.re))
        .collect();
    w.sort_by(f64::total_cmp);
    for (a, b) in sys.natural_frequencies().iter().zip(&w) {
        assert!((a - b).abs() < 1e-12 * b, "{a} vs {b}");
    }
    // the period: stage 2 at W / 2, so 2 base periods
    assert!((sys.period() - 4.0 * PI).abs() < 1e-13);
    assert!(
        !sys.affine_parts(0, &mut a.clone(), &mut a.clone()),
        "two varying meshes"
    );
}

#[test]
fn breakpoints_are_the_jumps_of_the_waveform() {
    let g = gearbox("contact-ratio.json").with("omega", 2.0).unwrap();
    let sys = GearboxSystem::new(&g).unwrap();
    let bp = sys.breakpoints();
    // a pair enters at theta = 0 and leaves at theta = 2 pi 0.6
    let t = 2.0 * PI / 2.0;
    assert_eq!(bp.len(), 2);
    assert!(
        bp[0].abs() < 1e-15 && (bp[1] - 0.6 * t).abs() < 1e-14,
        "{bp:?}"
    );
    let mut g2 = g.clone();
    g2.set("mesh1.ratio", 1.5).unwrap();
    let sys = GearboxSystem::new(&g2).unwrap();
    // ratio 3/2: two base periods hold three mesh cycles, six jumps
    assert_eq!(sys.breakpoints().len(), 6);
    for w in sys.breakpoints().windows(2) {
        assert!(w[1] > w[0]);
    }
    assert!(sys
        .breakpoints()
        .iter()
        .all(|t| *t >= 0.0 && *t < sys.period()));
    // kappa is the level of the zone just inside each piece
    for (i, t) in sys.breakpoints().iter().enumerate() {
        let inside = sys.kappa(0, t + 1e-9);
        assert_eq!(inside, if i % 2 == 0 { 1.2 } else { 0.7 }, "piece {i}");
    }
}

#[test]
fn modal_damping_gives_each_mode_its_ratio() {
    let mut g = gearbox("two-stage.json");
    for s in &mut g.springs {
        s.damping = 0.0;
    }
    for m in &mut g.meshes {
        m.damping = Default::default();
    }
    let zetas = [0.01, 0.02, 0.05, 0.1];
    g.modal_damping = Some(zetas.to_vec());
    let sys = GearboxSystem::new(&g).unwrap();
    let w = sys.natural_frequencies();
    let (m_inv, k, c) = sys.lti_matrices();
    let n = sys.dof();
    let mut a = DMatrix::zeros(2 * n, 2 * n);
    a.view_mut((0, n), (n, n)).fill_with_identity();
    a.view_mut((n, 0), (n, n)).copy_from(&(-(&m_inv * &k)));
    a.view_mut((n, n), (n, n)).copy_from(&(-(&m_inv * &c)));
    let mut lam: Vec<_> = a
        .complex_eigenvalues()
        .iter()
        .copied()
        .filter(|l| l.im > 0.0)
        .collect();
    lam.sort_by(|x, y| x.norm().total_cmp(&y.norm()));
    assert_eq!(lam.len(), n);
    for i in 0..n {
        // lambda = -zeta w +- i w sqrt(1 - zeta^2)
        assert!(
            (lam[i].norm() - w[i]).abs() < 1e-12 * w[i],
            "{i}: {} vs {}",
            lam[i].norm(),
            w[i]
        );
        assert!(
            (-lam[i].re / w[i] - zetas[i]).abs() < 1e-12,
            "mode {i}: {}",
            -lam[i].re / w[i]
        );
    }
}

/// The dead zone of an asymmetric backlash (drive 0.8, coast 0.5), written out: `f(p) =
/// p - 0.8` above the drive side, `p + 0.5` below the coast side, 0 between; the mesh
/// force is `k kappa(t) f(p)`.
#[test]
fn the_mesh_deflection_is_the_dead_zone_of_drive_and_coast() {
    let g = parse(&format!(
        r#"{{"omega": 0.9, "dofs": ["r"], "mass": [0.7], "meshes": [{PAIR_B}],
            "loads": {{"r": {{"constant": 0.2}}}}}}"#
    ));
    let sys = GearboxSystem::new(&g).unwrap();
    for (p, want) in [
        (1.3, 0.5),
        (0.8 + 2.0, 2.0),
        (0.81, 0.01),
        (0.8, 0.0),
        (0.3, 0.0),
        (0.0, 0.0),
        (-0.5, 0.0),
        (-0.9, -0.4),
        (-3.5, -3.0),
    ] {
        let got = sys.mesh_deflection(0, p);
        assert!((got - want).abs() < 1e-15, "f({p}) = {got}, want {want}");
        let t = 0.4;
        let q = [p];
        let f = sys.mesh_force(0, t, &q);
        let k = 1.3 * sys.kappa(0, t);
        assert!((f - k * want).abs() < 1e-15, "force at p = {p}: {f}");
    }
}

/// The state is `[y; y'; 1; cos f_1 t, sin f_1 t, ...]` with one oscillator per
/// distinct forcing frequency. A mesh at `W / 2` has its TE harmonic 2 at `W` (the key
/// 2/2, to be reduced to 1/1), a load harmonic 4 is at `4 W`, a load harmonic 1 at `W`:
/// TE 2 and load 4 are two oscillators (W and 4W), TE 2 and load 1 share one.
#[test]
fn forcing_oscillators_are_one_per_distinct_frequency() {
    let w = 0.9;
    let mesh = r#"{"coordinate": {"r": 1}, "stiffness": 1.3, "ratio": 0.5,
        "damping": {"zeta": 0.04}, "te": [{"amplitude": 0}, {"amplitude": 0.03}],
        "backlash": 0.5}"#;
    let system = |harmonics: &str| {
        GearboxSystem::new(&parse(&format!(
            r#"{{"omega": {w}, "dofs": ["r"], "mass": [0.7], "meshes": [{mesh}],
                "loads": {{"r": {{"constant": 0.2, "harmonics": {harmonics}}}}}}}"#
        )))
        .unwrap()
    };
    // (load harmonics, the distinct forcing frequencies over W)
    for (harmonics, freqs) in [
        (
            r#"[{"amplitude": 0}, {"amplitude": 0}, {"amplitude": 0}, {"amplitude": 0.02}]"#,
            vec![1.0, 4.0],
        ),
        (r#"[{"amplitude": 0.02}]"#, vec![1.0]),
    ] {
        let sys = system(harmonics);
        assert_eq!(sys.dim(), 2 + 1 + 2 * freqs.len(), "{harmonics}");
        let t = 0.37;
        let mut z = DVector::zeros(sys.dim());
        sys.set_aux(t, &mut z);
        assert_eq!(z[2], 1.0);
        let mut got: Vec<f64> = (0..freqs.len())
            .map(|o| f64::atan2(z[4 + 2 * o], z[3 + 2 * o]) / (w * t))
            .collect();
        got.sort_by(f64::total_cmp);
        for (g, f) in got.iter().zip(&freqs) {
            assert!((g - f).abs() < 1e-12, "{harmonics}: {got:?} vs {freqs:?}");
        }
    }
}
