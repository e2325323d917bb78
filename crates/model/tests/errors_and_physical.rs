//! Two gaps found by cargo-mutants (docs/testing.md): `ModelError`'s equality, field by
//! field, and the stiffness-harmonic ratios of a physical case, against the definition
//! `eps_r = k_ha_r / k_hm` (Kahraman & Singh 1991, eq. 2).

use geardyn_flow::FlowError;
use geardyn_model::physical::{PhysicalCase, Printed};
use geardyn_model::ModelError;
use std::io::ErrorKind;
use std::sync::Arc;

fn s(x: &str) -> String {
    x.to_string()
}

/// `make(i)` builds a variant whose field `i` (of `fields`) differs from `make(fields)`'s;
/// every such error is unequal to the base and equal to a copy of itself.
fn differ_field_by_field(fields: usize, make: impl Fn(usize) -> ModelError) {
    let base = make(fields);
    assert_eq!(base, make(fields), "{base:?} equals its copy");
    for i in 0..fields {
        let other = make(i);
        assert_ne!(base, other, "field {i} differs: {other:?}");
        assert_ne!(other, base, "field {i} differs (reversed): {other:?}");
        assert_eq!(other, make(i), "{other:?} equals its copy");
    }
}

fn pick(i: usize, field: usize, same: &str) -> String {
    if i == field {
        format!("{same}-changed")
    } else {
        s(same)
    }
}

#[test]
fn model_errors_are_equal_exactly_when_every_field_is() {
    differ_field_by_field(3, |i| ModelError::InvalidField {
        field: pick(i, 0, "zeta"),
        value: pick(i, 1, "-1"),
        rule: pick(i, 2, "must be >= 0"),
    });
    differ_field_by_field(3, |i| ModelError::UnknownParameter {
        name: pick(i, 0, "kb9"),
        model: pick(i, 1, "rotor"),
        known: pick(i, 2, "kb1, kb2"),
    });
    differ_field_by_field(3, |i| ModelError::NotForModel {
        what: pick(i, 0, "paper 13"),
        model: pick(i, 1, "gearbox"),
        why: pick(i, 2, "the paper's figures are of the built-in models"),
    });
    differ_field_by_field(2, |i| ModelError::Parse {
        path: pick(i, 0, "case.json"),
        reason: pick(i, 1, "expected value at line 1 column 1"),
    });
    differ_field_by_field(2, |i| ModelError::InvalidName {
        name: pick(i, 0, "eps_phase40"),
        rule: pick(i, 1, "at most 32 harmonics"),
    });
    differ_field_by_field(2, |i| ModelError::Flow {
        omega: if i == 0 { 0.75 } else { 0.5 },
        source: FlowError::InvalidOption {
            name: "tol",
            why: pick(i, 1, "must be > 0"),
        },
    });
    // I/O errors: path, kind and text
    differ_field_by_field(3, |i| ModelError::Io {
        path: pick(i, 0, "missing.json"),
        source: Arc::new(std::io::Error::new(
            if i == 1 {
                ErrorKind::PermissionDenied
            } else {
                ErrorKind::NotFound
            },
            pick(i, 2, "no such file"),
        )),
    });
    // different variants with the same texts
    let a = ModelError::Parse {
        path: s("a"),
        reason: s("b"),
    };
    let b = ModelError::InvalidName {
        name: s("a"),
        rule: s("b"),
    };
    assert_ne!(a, b);
}

#[test]
fn physical_stiffness_harmonics_give_eps_and_its_ratios() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../data/experiments/kubo.json"
    );
    let mut case = PhysicalCase::load(path).expect("kubo case");
    // k_hm = 3.8e8 N/m in the case; eps_r = k_ha_r / k_hm
    let k_hm = case.k_hm.value;
    assert_eq!(k_hm, 3.8e8);
    let k_ha = [0.2 * k_hm, 0.05 * k_hm, 0.03 * k_hm];
    case.k_ha = k_ha.iter().map(|k| Printed::exact(*k)).collect();
    let p = case.to_params(1.1).expect("params");
    let m = &p.mesh;
    assert_eq!(m.omega, 1.1);
    assert!((m.eps - 0.2).abs() < 1e-15, "eps = {}", m.eps);
    let want = [1.0, 0.05 / 0.2, 0.03 / 0.2];
    assert_eq!(m.eps_ratios.len(), 3, "{:?}", m.eps_ratios);
    for (r, w) in m.eps_ratios.iter().zip(want) {
        assert!((r - w).abs() < 1e-15, "{:?} vs {want:?}", m.eps_ratios);
    }
    // the harmonic amplitudes the model sees, eps * ratio_r, are k_ha_r / k_hm
    for (r, k) in m.eps_ratios.iter().zip(k_ha) {
        assert!((m.eps * r - k / k_hm).abs() < 1e-15);
    }
    // a zero first harmonic under a non-zero second one is refused, naming k_ha
    case.k_ha = vec![Printed::exact(0.0), Printed::exact(0.05 * k_hm)];
    match case.to_params(1.1) {
        Err(ModelError::InvalidField { field, .. }) => assert_eq!(field, "k_ha"),
        other => panic!("expected an invalid k_ha, got {other:?}"),
    }
}

#[test]
fn physical_inertias_diameters_and_stiffness_must_be_finite_and_positive() {
    let path = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../../data/experiments/kubo.json"
    );
    let case = PhysicalCase::load(path).expect("kubo case");
    case.validate().expect("the shipped case is valid");
    type Field = fn(&mut PhysicalCase) -> &mut Printed;
    let fields: [(&str, Field); 5] = [
        ("i_g1", |c| &mut c.i_g1),
        ("i_g2", |c| &mut c.i_g2),
        ("d_g1", |c| &mut c.d_g1),
        ("d_g2", |c| &mut c.d_g2),
        ("k_hm", |c| &mut c.k_hm),
    ];
    for (name, field) in fields {
        for bad in [-1.0, 0.0, f64::INFINITY, f64::NAN] {
            let mut c = case.clone();
            *field(&mut c) = Printed::exact(bad);
            match c.validate() {
                Err(ModelError::InvalidField { field, .. }) => {
                    assert_eq!(field, name, "{name} = {bad}")
                }
                other => panic!("{name} = {bad}: {other:?}"),
            }
        }
    }
}

fn experiment(name: &str) -> PhysicalCase {
    let path = format!(
        "{}/../../data/experiments/{name}.json",
        env!("CARGO_MANIFEST_DIR")
    );
    PhysicalCase::load(path).expect("shipped case")
}

#[test]
fn the_conversion_is_eq_2_written_out() {
    // Munro at design load: bearings with a preload and a clearance added, so every
    // bearing quantity is exercised; eq. (2c) m_c1, omega_n = sqrt(k_hm / m_c1),
    // fm = F_m / (k_hm b_c), fah = e / b_c, fb_i = F_bi / (m_gi b_c omega_n^2),
    // bb_i = b_bi / b_c, kappa_i3 = m_c1 / m_gi, zeta_i3 = zeta33 m_c1 / m_gi
    let mut case = experiment("munro-100");
    let br = case.bearings.as_mut().expect("bearings");
    br.f_b1 = Some(Printed::exact(120.0));
    br.f_b2 = Some(Printed::exact(80.0));
    br.b_b1 = Some(Printed::exact(2e-5));
    br.b_b2 = Some(Printed::exact(3e-5));
    let c = case.convert().unwrap();
    let (i, d): (f64, f64) = (0.136, 0.2);
    let m_c1 = 1.0 / (2.0 * d * d / (4.0 * i));
    let k_hm = 3.44e8;
    let omega_n = (k_hm / m_c1).sqrt();
    let b_c = 0.00006;
    let m_g = 31.1;
    let want = [
        ("m_c1", m_c1),
        ("omega_n", omega_n),
        ("b_c", b_c),
        ("fm", 3782.0 / (k_hm * b_c)),
        ("fah", 3.5e-7 / b_c),
        ("fm/fah", (3782.0 / (k_hm * b_c)) / (3.5e-7 / b_c)),
        ("b", 0.06e-3 / b_c),
        ("kappa13", m_c1 / m_g),
        ("zeta13", 0.015 * m_c1 / m_g),
        ("fb1", 120.0 / (m_g * b_c * omega_n * omega_n)),
        ("fb2", 80.0 / (m_g * b_c * omega_n * omega_n)),
        ("bb1", 2e-5 / b_c),
        ("bb2", 3e-5 / b_c),
    ];
    for (name, v) in want {
        let got = c.value(name).unwrap_or_else(|| panic!("no {name}"));
        assert!((got - v).abs() <= 1e-13 * v.abs(), "{name}: {got} vs {v}");
    }
    // rpm and Hz: mesh frequency = teeth rpm / 60 = W omega_n / 2 pi
    for w in [0.3, 1.0, 1.7] {
        let hz = w * omega_n / (2.0 * std::f64::consts::PI);
        assert!((c.mesh_frequency_hz(w) - hz).abs() <= 1e-12 * hz);
        let rpm = 60.0 * hz / 32.0;
        assert!((c.speed_rpm(w) - rpm).abs() <= 1e-12 * rpm);
        assert!((c.omega_from_rpm(rpm) - w).abs() <= 1e-13, "{w}");
        assert!((c.omega_from_hz(hz) - w).abs() <= 1e-13, "{w}");
    }
}

/// Eq. (3f) backwards: a dimensionless force F is `F k_hm b_c` newtons, so Munro's
/// (k_hm = 3.44e8 N/m, b_c = 60 um) unit force is 20640 N, its static fm is the listed
/// F_m = 3782 N again, and the dynamic factor of a peak equal to fm is 1.
#[test]
fn a_dimensionless_mesh_force_is_f_k_hm_b_c_newtons() {
    let c = experiment("munro-100").convert().unwrap();
    let unit: f64 = 3.44e8 * 0.00006;
    assert!((unit - 20640.0).abs() < 1e-9);
    for f in [1.0, 0.25, -2.0] {
        let want = f * unit;
        let got = c.mesh_force_n(f);
        assert!(
            (got - want).abs() <= 1e-12 * want.abs(),
            "{f}: {got} vs {want}"
        );
    }
    let fm = c.value("fm").unwrap();
    assert!(
        (c.mesh_force_n(fm) - 3782.0).abs() <= 1e-9,
        "{}",
        c.mesh_force_n(fm)
    );
    assert!((c.dynamic_factor(fm) - 1.0).abs() <= 1e-12);
    assert!((c.dynamic_factor(2.0 * fm) - 2.0).abs() <= 1e-12);
}

#[test]
fn a_negative_backlash_is_refused_and_zero_is_allowed() {
    let mut case = experiment("kubo");
    case.b_h.value = Printed::exact(-1e-4);
    match case.validate() {
        Err(ModelError::InvalidField { field, .. }) => assert_eq!(field, "b_h.value"),
        other => panic!("{other:?}"),
    }
    // no backlash with an explicit b_c is a valid case (a gear pair always in mesh)
    case.b_h.value = Printed::exact(0.0);
    case.validate().expect("b_h = 0 with b_c given");
}

#[test]
fn a_listed_value_is_within_input_rounding_up_to_half_its_unit_outside_the_range() {
    // Kubo's fm: computed v over the range [lo, hi] its printed inputs allow; a listed
    // value with half unit u agrees within u of v, is within the inputs' rounding up to u
    // outside [lo, hi] on either side, and a mismatch beyond
    use geardyn_model::physical::Agreement;
    let case = experiment("kubo");
    let q = case.convert().unwrap().quantity("fm").unwrap().clone();
    let (lo, hi) = (q.range[0], q.range[1]);
    assert!(lo < q.value && q.value < hi, "{q:?}");
    let u = 0.05 * (hi - lo);
    let agreement = |listed: f64| {
        let mut c = case.clone();
        c.listed = [(
            "fm".to_string(),
            Printed {
                value: listed,
                text: None,
                half_unit: u,
                digits: Some(3),
            },
        )]
        .into_iter()
        .collect();
        c.compare().unwrap().rows[0].agreement
    };
    assert_eq!(agreement(q.value + 0.5 * u), Agreement::Agrees);
    for listed in [hi + 0.5 * u, lo - 0.5 * u, hi, lo] {
        assert_eq!(
            agreement(listed),
            Agreement::WithinInputRounding,
            "{listed} in [{lo}, {hi}]"
        );
    }
    for listed in [hi + 2.0 * u, lo - 2.0 * u] {
        assert_eq!(
            agreement(listed),
            Agreement::Mismatch,
            "{listed} in [{lo}, {hi}]"
        );
    }
}

#[test]
fn a_printed_value_ranges_over_half_its_last_unit() {
    let case = experiment("kubo");
    // "0.00115": half a unit of the fifth decimal
    let i = &case.i_g1;
    assert_eq!(i.value, 0.00115);
    assert!((i.half_unit - 0.000005).abs() < 1e-18, "{i:?}");
    let [lo, hi] = i.range();
    assert!(
        (lo - 0.001145).abs() < 1e-18 && (hi - 0.001155).abs() < 1e-18,
        "[{lo}, {hi}]"
    );
}

#[test]
fn a_quantity_ranges_over_every_corner_of_its_printed_inputs() {
    // Kubo's fm = F_m / (k_hm b_c) with F_m = "2295" (half unit 0.5), k_hm = "3.8E8"
    // (half unit 5e6) and b_c = 1e-4 exact: the range is
    // [(F - 0.5) / ((k + 5e6) b_c), (F + 0.5) / ((k - 5e6) b_c)], one input up and the
    // other down (the corners beside the other printed inputs, which fm does not use)
    let case = experiment("kubo");
    assert_eq!((case.f_m.value, case.f_m.half_unit), (2295.0, 0.5));
    assert_eq!(case.k_hm.value, 3.8e8);
    assert!((case.k_hm.half_unit - 5e6).abs() < 1e-6, "{:?}", case.k_hm);
    let q = case.convert().unwrap().quantity("fm").unwrap().clone();
    let lo = 2294.5 / ((3.8e8 + case.k_hm.half_unit) * 1e-4);
    let hi = 2295.5 / ((3.8e8 - case.k_hm.half_unit) * 1e-4);
    assert!(
        (q.range[0] - lo).abs() <= 1e-15 * lo,
        "{:?} vs [{lo}, {hi}]",
        q.range
    );
    assert!(
        (q.range[1] - hi).abs() <= 1e-15 * hi,
        "{:?} vs [{lo}, {hi}]",
        q.range
    );
}
