//! Physical-unit cases (Tables 2 and 3) converted by eq. (2c-e), (3b-3o), compared with
//! the listed dimensionless values at their printed precision.

use crate::common::data;
use geardyn_model::physical::{Agreement, BacklashConvention, PhysicalCase, Printed};
use geardyn_model::{GearSystem, ModelKind};

fn load(name: &str) -> PhysicalCase {
    PhysicalCase::load(data(&format!("experiments/{name}.json"))).expect("shipped case loads")
}

/// Round to `digits` significant digits.
fn round_sig(x: f64, digits: i32) -> f64 {
    let e = x.abs().log10().floor() as i32;
    let s = 10f64.powi(digits - 1 - e);
    (x * s).round() / s
}

#[test]
fn printed_precision_parsing() {
    let p = Printed::parse("1.9E-6").unwrap();
    assert_eq!(p.digits, Some(2));
    assert!((p.half_unit - 0.05e-6).abs() < 1e-20);
    let p = Printed::parse("0.1E-3").unwrap();
    assert_eq!(p.digits, Some(1));
    assert!((p.half_unit - 0.05e-3).abs() < 1e-18);
    let p = Printed::parse("0.00115").unwrap();
    assert_eq!(p.digits, Some(3));
    assert!((p.half_unit - 0.5e-5).abs() < 1e-18);
    let p = Printed::parse("2295").unwrap();
    assert_eq!((p.digits, p.half_unit), (Some(4), 0.5));
    let p = Printed::parse("0.950").unwrap();
    assert_eq!(p.digits, Some(3));
    assert!(Printed::parse("abc").is_err());
}

#[test]
fn kubo_table2() {
    let case = load("kubo");
    assert_eq!(case.model(), ModelKind::GearPair);
    let conv = case.convert().unwrap();
    let cmp = case.compare().unwrap();
    println!("{cmp}");
    // F_m = 2295 / (3.8e8 * 1e-4) = 0.060395: agrees with 0.06 at its printed precision
    let fm = cmp.row("fm").unwrap();
    assert!((fm.computed - 2295.0 / 3.8e4).abs() < 1e-15);
    assert_eq!(fm.agreement, Agreement::Agrees);
    // F_ah = 1.9e-6 / 1e-4 = 0.019; the table's 0.0192 has a third digit the printed
    // e (two digits) does not carry: equal to two significant digits, and inside the
    // range [0.0185, 0.0195] that the rounding of e allows
    let fah = cmp.row("fah").unwrap();
    assert!((fah.computed - 0.019).abs() < 1e-15);
    assert_eq!(round_sig(fah.computed, 2), round_sig(0.0192, 2));
    assert!((fah.range[0] - 0.0185).abs() < 1e-12 && (fah.range[1] - 0.0195).abs() < 1e-12);
    assert_eq!(fah.agreement, Agreement::WithinInputRounding);
    assert!(fah.flagged());
    // F_m / F_ah: 3.18 vs 3.12, also explained by the rounding of e
    let ratio = cmp.row("fm/fah").unwrap();
    assert_eq!(ratio.agreement, Agreement::WithinInputRounding);
    // m_c1 = 1 / (2 * 0.094^2 / (4 * 0.00115)) = 0.2603 kg: not the listed 0.23, and not
    // explained by the rounding of I and d ([0.2564, 0.2642])
    let mc = cmp.row("m_c1").unwrap();
    let expected = 1.0 / (2.0 * 0.094f64.powi(2) / (4.0 * 0.00115));
    assert!((mc.computed - expected).abs() < 1e-14);
    assert!((conv.m_c1 - expected).abs() < 1e-14);
    assert_eq!(mc.agreement, Agreement::Mismatch);
    assert!((mc.rel_diff - (expected - 0.23) / 0.23).abs() < 1e-14);
    assert!(mc.rel_diff > 0.13 && mc.rel_diff < 0.14);
    // the listed 0.23 is eq. (2c) with d = 0.1 m, the pitch diameter 0.094 / cos 20 deg
    assert!((1.0 / (2.0 * 0.1f64.powi(2) / (4.0 * 0.00115)) - 0.23).abs() < 1e-12);
    // the dimensionless model
    let params = case.to_params(1.0).unwrap();
    assert!(params.bearings.is_none());
    assert!((params.mesh.fm - 0.060394736842105).abs() < 1e-12);
    assert_eq!(params.mesh.fah, vec![0.019]);
    assert_eq!(params.mesh.b, 1.0);
    assert_eq!(params.mesh.zeta, 0.1);
    GearSystem::new(&params.clone().into()).unwrap();
    case.to_case(1.0).unwrap();
}

#[test]
fn munro_table3_design_load() {
    let case = load("munro-100");
    assert_eq!(case.model(), ModelKind::RotorBearing);
    assert_eq!(case.b_h.convention, BacklashConvention::Total);
    let cmp = case.compare().unwrap();
    println!("{cmp}");
    let fm = cmp.row("fm").unwrap();
    assert!((fm.computed - 3782.0 / (3.44e8 * 6e-5)).abs() < 1e-14);
    assert_eq!(fm.agreement, Agreement::Agrees);
    assert_eq!(round_sig(fm.computed, 3), 0.183);
    let fah = cmp.row("fah").unwrap();
    assert!((fah.computed - 3.5e-7 / 6e-5).abs() < 1e-15);
    assert_eq!(fah.agreement, Agreement::Agrees);
    assert_eq!(round_sig(fah.computed, 2), 0.0058);
    // kappa_13 = m_c1 / m_g1 = (2 I / d^2) / m_g = 6.8 / 31.1 = 0.2186, listed 0.242
    for name in ["kappa13", "kappa23"] {
        let k = cmp.row(name).unwrap();
        assert!((k.computed - 6.8 / 31.1).abs() < 1e-14, "{}", k.computed);
        assert!(k.flagged(), "{name} must be flagged");
        assert!((k.rel_diff - (6.8 / 31.1 - 0.242) / 0.242).abs() < 1e-14);
        assert!(k.rel_diff < -0.09);
        // only the one printed digit of d = 0.2 m can explain it
        assert_eq!(k.agreement, Agreement::WithinInputRounding);
    }
    // zeta_13 = zeta_33 m_c1 / m_g1 follows kappa_13
    let z = cmp.row("zeta13").unwrap();
    assert!((z.computed - 0.015 * 6.8 / 31.1).abs() < 1e-15);
    assert!(z.flagged());
    // the dimensionless 3-DOF model
    let params = case.to_params(1.0).unwrap();
    let br = params.bearings.as_ref().unwrap();
    assert_eq!(br.kappa11, 0.95);
    assert!((br.kappa13 - 6.8 / 31.1).abs() < 1e-14);
    assert!((params.mesh.b - 1.0).abs() < 1e-12);
    GearSystem::new(&params.clone().into()).unwrap();
}

#[test]
fn munro_half_backlash_reading_does_not_reproduce_fm() {
    // read as the half backlash, b_c = 0.12 mm halves F_m: the listed 0.183 is then off
    let mut case = load("munro-100");
    case.b_h.convention = BacklashConvention::Half;
    case.b_c = Some(Printed::exact(1.2e-4));
    let cmp = case.compare().unwrap();
    let fm = cmp.row("fm").unwrap();
    assert!((fm.computed - 0.0916).abs() < 1e-3);
    assert_eq!(fm.agreement, Agreement::Mismatch);
}

#[test]
fn munro_all_loads() {
    // F_m and F_ah at every load, with the agreement found (hand-checked: b_c = 0.06 mm)
    //   load  F_m computed (listed)   F_ah computed (listed)
    //   DL    0.18324 (0.183) agrees  0.005833 (0.0058) agrees
    //   3/4   0.14679 (0.146) MISMATCH +0.54%: no rounding of 2836 N, 3.22E8 N/m gives
    //         0.146 (truncation would; 1/2 DL's 0.10471 -> 0.105 is rounded, not truncated)
    //         0.017667 (0.0178) within the rounding of e = 1.06E-6
    //   1/2   0.10471 (0.105) agrees  0.029667 (0.0296) within the rounding of e = 1.78E-6
    //   1/4   0.05803 (0.058) agrees  0.039333 (0.0393) agrees
    use Agreement::{Agrees, Mismatch, WithinInputRounding as Rounding};
    let expected = [
        (100, Agrees, Agrees),
        (75, Mismatch, Rounding),
        (50, Agrees, Rounding),
        (25, Agrees, Agrees),
    ];
    let mut tables = Vec::new();
    for (load_pct, _, _) in expected {
        let case = load(&format!("munro-{load_pct}"));
        let cmp = case.compare().unwrap();
        println!("{cmp}");
        let (fm, fah) = (cmp.row("fm").unwrap(), cmp.row("fah").unwrap());
        let f = case.f_m.value / (case.k_hm.value * 6e-5);
        assert!((fm.computed - f).abs() < 1e-14);
        assert!((fah.computed - case.e[0].value / 6e-5).abs() < 1e-15);
        assert!(fm.rel_diff.abs() < 0.006 && fah.rel_diff.abs() < 0.008);
        tables.push((load_pct, fm.agreement, fah.agreement));
        for name in ["kappa11", "zeta11", "zeta33"] {
            assert_eq!(cmp.row(name).unwrap().agreement, Agrees);
        }
        assert!(cmp.row("kappa13").unwrap().flagged());
    }
    let got: Vec<_> = tables.iter().map(|t| (t.0, t.1, t.2)).collect();
    assert_eq!(got, expected.to_vec());
}

#[test]
fn back_conversion() {
    let case = load("kubo");
    let c = case.convert().unwrap();
    let omega_n = (3.8e8 / c.m_c1).sqrt();
    assert!((c.omega_n - omega_n).abs() < 1e-9);
    // W = 1: mesh frequency omega_n / 2 pi, pinion speed 60 f / 25
    let hz = c.mesh_frequency_hz(1.0);
    assert!((hz - omega_n / (2.0 * std::f64::consts::PI)).abs() < 1e-9);
    assert!((c.speed_rpm(1.0) - 60.0 * hz / 25.0).abs() < 1e-9);
    assert!((c.omega_from_rpm(c.speed_rpm(1.3)) - 1.3).abs() < 1e-14);
    assert!((c.omega_from_hz(c.mesh_frequency_hz(0.7)) - 0.7).abs() < 1e-14);
    // p = 1 is b_c = 100 um
    assert!((c.micrometres(1.0) - 100.0).abs() < 1e-12);
    // the static mesh force F_m is F_m_bar; the dynamic factor of kappa f_h = F_m is 1
    assert!((c.mesh_force_n(2295.0 / 3.8e4) - 2295.0).abs() < 1e-9);
    assert!((c.dynamic_factor(2.0 * 2295.0 / 3.8e4) - 2.0).abs() < 1e-12);
}
