//! `geardyn paper 4` end to end on a coarse grid: exit 0, the JSON has the figure's
//! curves (sweeps up and down, the branch and its jumps for every eps), the SVG exists.

use serde_json::Value;
use std::path::Path;
use std::process::Command;

#[test]
fn paper_fig04_writes_json_and_svg() {
    let dir = std::env::temp_dir().join(format!("geardyn-paper-{}", std::process::id()));
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/paper");
    let out = Command::new(env!("CARGO_BIN_EXE_geardyn"))
        .args(["paper", "4", "--step", "0.05", "--out"])
        .arg(&dir)
        .arg("--data")
        .arg(&data)
        .output()
        .expect("the geardyn binary runs");
    assert!(
        out.status.success(),
        "exit {:?}: {}",
        out.status.code(),
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(dir.join("fig04.json")).expect("fig04.json written");
    let doc: Value = serde_json::from_str(&text).expect("fig04.json parses");
    assert_eq!(doc["schema"]["name"], "geardyn.paper");
    assert_eq!(doc["figure"], 4);
    for key in ["params", "solver", "status", "omega_range", "step", "plots"] {
        assert!(doc.get(key).is_some(), "missing key {key}");
    }
    let curves = doc["curves"].as_array().expect("curves");
    assert_eq!(curves.len(), 4, "one curve family per eps of Fig. 4");
    for c in curves {
        let n = |k: &str| c[k].as_array().map_or(0, Vec::len);
        assert_eq!(n("up"), 37, "{}: up sweep 0.2..2.0 step 0.05", c["label"]);
        assert_eq!(n("down"), 37, "{}: down sweep", c["label"]);
        assert!(c["up"][0]["p_a"].is_number());
        let branch = &c["branch"];
        assert!(
            branch["points"].as_array().is_some_and(|p| p.len() > 10),
            "{}: branch points",
            c["label"]
        );
        assert!(branch["points"][0]["stable"].is_boolean());
        assert!(n("jumps") >= 2, "{}: jump up and jump down", c["label"]);
    }
    let svg = std::fs::read_to_string(dir.join("fig04.svg")).expect("fig04.svg written");
    assert!(svg.contains("<svg"));
    let _ = std::fs::remove_dir_all(&dir);
}

/// Run `geardyn paper FIG` into a fresh folder; the parsed JSON.
fn paper_json(fig: u32, step: &str) -> Value {
    let dir = std::env::temp_dir().join(format!("geardyn-paper{fig}-{}", std::process::id()));
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let out = Command::new(env!("CARGO_BIN_EXE_geardyn"))
        .args(["paper", &fig.to_string(), "--step", step, "--out"])
        .arg(&dir)
        .arg("--data")
        .arg(root.join("data/paper"))
        .arg("--experiments")
        .arg(root.join("data/experiments"))
        .output()
        .expect("the geardyn binary runs");
    assert!(
        out.status.success(),
        "exit {:?}: {}",
        out.status.code(),
        String::from_utf8_lossy(&out.stderr)
    );
    let stem = format!("fig{fig:02}");
    let text = std::fs::read_to_string(dir.join(format!("{stem}.json"))).expect("JSON written");
    let svg = std::fs::read_to_string(dir.join(format!("{stem}.svg"))).expect("SVG written");
    assert!(svg.contains("<svg"));
    let _ = std::fs::remove_dir_all(&dir);
    serde_json::from_str(&text).expect("the JSON parses")
}

fn num(v: &Value, key: &str) -> f64 {
    v[key]
        .as_f64()
        .unwrap_or_else(|| panic!("{key} is not a number in {v}"))
}

/// `|a + i b|` of a complex division `(x + i y) / (u + i v)`.
fn cdiv_abs(x: f64, y: f64, u: f64, v: f64) -> f64 {
    (x.hypot(y)) / u.hypot(v)
}

/// Fig. 15 (Kubo, Table 2): the speed axis, the dynamic factor and the DTE against
/// hand-computed values from eq. (2c), (3b-3f) and the closed-form LTI response.
#[test]
fn paper_fig15_kubo_back_conversion() {
    let doc = paper_json(15, "0.1");
    assert_eq!(doc["figure"], 15);
    assert_eq!(doc["x_axis"], "speed_rpm");
    assert_eq!(doc["y_axis"], "dynamic_factor");
    for key in [
        "conversion",
        "comparison",
        "assumptions",
        "params",
        "solver",
        "status",
    ] {
        assert!(doc.get(key).is_some(), "missing key {key}");
    }
    // eq. (2c): m_c1 = 1 / (2 d^2 / 4 I), d = 0.094 m, I = 0.00115 kg m^2
    let m_c1 = 1.0 / (2.0 * 0.094f64.powi(2) / (4.0 * 0.00115));
    let omega_n = (3.8e8 / m_c1).sqrt();
    let (fm, fah, zeta) = (2295.0 / (3.8e8 * 1e-4), 1.9e-6 / 1e-4, 0.1);
    assert!((num(&doc["conversion"], "omega_n") - omega_n).abs() < 1e-9 * omega_n);
    let curves = doc["curves"].as_array().expect("curves");
    assert_eq!(curves.len(), 3, "k_h constant, sinusoidal, periodic");
    assert_eq!(num(&curves[0], "eps"), 0.0);
    assert_eq!(num(&curves[1], "eps"), 0.2);
    assert_eq!(curves[2]["eps_ratios"].as_array().map(Vec::len), Some(3));
    let mut checked = 0;
    for c in curves {
        for dir in ["up", "down"] {
            let pts = c[dir].as_array().expect("sweep");
            assert_eq!(pts.len(), 18, "W 0.3..2.0 step 0.1");
            for pt in pts {
                let w = num(pt, "omega");
                // pinion speed: mesh frequency W omega_n / 2 pi = 25 rpm / 60
                let rpm = w * omega_n / (2.0 * std::f64::consts::PI) * 60.0 / 25.0;
                assert!((num(pt, "speed_rpm") - rpm).abs() < 1e-9 * rpm);
                // b_c = 0.1 mm: p = 1 is 100 um
                assert!((num(pt, "p_a_um") - 100.0 * num(pt, "p_a")).abs() < 1e-9);
                let df = num(pt, "dynamic_factor");
                let dte = num(pt, "dte_a_um");
                assert!(df.is_finite() && df >= 1.0 && dte.is_finite() && dte > 0.0);
                if num(c, "eps") == 0.0 && pt["contact"] == "no_impact" {
                    // LTI, no separation: p = F_m + b + Re(X e^{iWt}),
                    // X = F_ah W^2 / (1 - W^2 + 2 i zeta W); force kappa f_h(p) = p - b
                    let x = cdiv_abs(fah * w * w, 0.0, 1.0 - w * w, 2.0 * zeta * w);
                    assert!((df - (1.0 + x / fm)).abs() < 1e-8, "W {w}: DF {df}");
                    // DTE = p + e: alternating amplitude |X + F_ah| (sampled extremes)
                    let (re, im) = (1.0 - w * w, 2.0 * zeta * w);
                    let den = re * re + im * im;
                    let (xr, xi) = (fah * w * w * re / den, -fah * w * w * im / den);
                    let want = 100.0 * (xr + fah).hypot(xi);
                    assert!(
                        (dte - want).abs() < 1e-4 * want,
                        "W {w}: DTE {dte} vs {want}"
                    );
                    checked += 1;
                }
            }
        }
    }
    assert!(checked >= 10, "only {checked} no-impact LTI points checked");
}

/// Fig. 16 (Munro, Table 3, design load): the Hz axis, micrometres, and the DTE of the
/// time-invariant 3-DOF model against the complex-amplitude solution of eq. (3a).
#[test]
fn paper_fig16_munro_back_conversion() {
    let doc = paper_json(16, "0.1");
    assert_eq!(doc["x_axis"], "mesh_frequency_hz");
    assert_eq!(doc["y_axis"], "dte_a_um");
    // eq. (2c): m_c1 = 1 / (2 * 0.2^2 / (4 * 0.136)) = 6.8 kg
    let m_c1 = 6.8;
    let omega_n = (3.44e8f64 / m_c1).sqrt();
    let b_c_um = 60.0; // half of the listed 0.12 mm
    let fah = 3.5e-7 / 6e-5;
    let (k11, k13) = (0.95, m_c1 / 31.1);
    let (z11, z13, z33) = (0.01, 0.015 * m_c1 / 31.1, 0.015);
    let curves = doc["curves"].as_array().expect("curves");
    assert_eq!(curves.len(), 2, "time-varying and time-invariant");
    let lti = curves
        .iter()
        .find(|c| num(c, "eps") == 0.0)
        .expect("a time-invariant curve");
    let mut checked = 0;
    for c in curves {
        for pt in c["up"].as_array().expect("up sweep") {
            let w = num(pt, "omega");
            let hz = w * omega_n / (2.0 * std::f64::consts::PI);
            assert!((num(pt, "mesh_frequency_hz") - hz).abs() < 1e-9 * hz);
            assert!((num(pt, "p_a_um") - b_c_um * num(pt, "p_a")).abs() < 1e-9);
            assert!(num(pt, "dte_a_um").is_finite());
        }
    }
    for pt in lti["up"].as_array().expect("up sweep") {
        if pt["contact"] != "no_impact" {
            continue;
        }
        let w = num(pt, "omega");
        // (K - W^2 M + i W C) X = (0, 0, F_ah W^2), eq. (3a) with M = [1 0 0; 0 1 0;
        // -1 1 1], C = 2 [z11 0 z13; 0 z11 -z13; 0 0 z33], K = [k11 0 k13; 0 k11 -k13;
        // 0 0 1]; by symmetry X_y2 = -X_y1 =: -Y, leaving two complex equations:
        // (k11 - W^2 + 2 i W z11) Y + (k13 + 2 i W z13) X_p = 0
        // (2 W^2) Y + (1 - W^2 + 2 i W z33) X_p = F_ah W^2
        use nalgebra::Complex;
        let i = Complex::new(0.0, 1.0);
        let a11 = Complex::new(k11 - w * w, 0.0) + i * 2.0 * w * z11;
        let a12 = Complex::new(k13, 0.0) + i * 2.0 * w * z13;
        let a21 = Complex::new(2.0 * w * w, 0.0);
        let a22 = Complex::new(1.0 - w * w, 0.0) + i * 2.0 * w * z33;
        let f = Complex::new(fah * w * w, 0.0);
        let xp = a11 * f / (a11 * a22 - a12 * a21);
        let want = b_c_um * (xp + fah).norm();
        let got = num(pt, "dte_a_um");
        assert!(
            (got - want).abs() < 1e-4 * want,
            "W {w}: DTE {got} vs {want}"
        );
        checked += 1;
    }
    assert!(checked >= 10, "only {checked} no-impact points checked");
}

/// Fig. 3 (LTV gear pair, b = 0): the eps = 0.4 curve has no bounded response inside
/// the principal instability tongue near W = 2; each such W lies inside the undamped
/// tongue from Hill's determinant (damping only narrows it), the tongue's centre is
/// among them, and every measured point is finite.
#[test]
fn paper_fig03_unbounded_inside_the_tongue() {
    use geardyn_stability::hill::gear_pair_tongue;
    let doc = paper_json(3, "0.05");
    assert_eq!(doc["status"], "ok");
    for c in doc["curves"].as_array().expect("curves") {
        let eps = num(c, "eps");
        let unb = c["unbounded"].as_array().cloned().unwrap_or_default();
        for pt in c["up"]
            .as_array()
            .expect("up")
            .iter()
            .chain(c["down"].as_array().expect("down"))
        {
            assert!(num(pt, "p_a").is_finite() && num(pt, "p_a") < 10.0);
        }
        if eps <= 0.2 {
            // 4 zeta = 0.2: the damped principal tongue closes for eps <= 0.2
            assert!(unb.is_empty(), "eps {eps}: {unb:?}");
            continue;
        }
        let (lo, hi) = gear_pair_tongue(1, eps);
        assert!(!unb.is_empty(), "eps {eps}: no unbounded point");
        for u in &unb {
            let w = num(u, "omega");
            assert!(
                w > lo && w < hi,
                "W {w} outside the undamped tongue ({lo}, {hi})"
            );
            assert!(num(u, "spectral_radius") > 1.0);
        }
        assert!(unb.iter().any(|u| (num(u, "omega") - 2.0).abs() < 1e-9));
        let up = c["up"].as_array().expect("up").len();
        assert_eq!(up + unb.len(), 37, "every W is measured or unbounded");
    }
}

/// `paper 11 --bifurcation`: at W = 1.5, eps = 0.4 the kicked start lands on the chaotic
/// attractor (positive exponent, no repeating section samples) while the static start
/// stays on the period-1 orbit (one repeated sample); a bad range is an input error.
/// The chaos label's independent source: chaos_ref::fig11_chaos_label_against_brute_force.
#[test]
fn paper_fig11_bifurcation_diagram() {
    let dir = std::env::temp_dir().join(format!("geardyn-bif-{}", std::process::id()));
    let data = Path::new(env!("CARGO_MANIFEST_DIR")).join("data/paper");
    let run = |spec: &str| {
        Command::new(env!("CARGO_BIN_EXE_geardyn"))
            .args(["paper", "11", "--bifurcation", spec, "--out"])
            .arg(&dir)
            .arg("--data")
            .arg(&data)
            .output()
            .expect("the geardyn binary runs")
    };
    let bad = run("1.5:1.4:0.1");
    assert_eq!(
        bad.status.code(),
        Some(2),
        "reversed range is an input error"
    );
    assert!(String::from_utf8_lossy(&bad.stderr).contains("--bifurcation"));
    let out = run("1.48:1.52:0.02");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = std::fs::read_to_string(dir.join("fig11-bifurcation.json")).expect("JSON");
    assert!(dir.join("fig11-bifurcation.svg").exists());
    let _ = std::fs::remove_dir_all(&dir);
    let doc: Value = serde_json::from_str(&text).expect("parses");
    assert_eq!(doc["schema"]["name"], "geardyn.bifurcation");
    let diagrams = doc["diagrams"].as_array().expect("diagrams");
    assert_eq!(diagrams.len(), 6, "eps 0.1, 0.2, 0.4 times two starts");
    let at = |eps: f64, kick: bool| {
        let d = diagrams
            .iter()
            .find(|d| {
                num(d, "eps") == eps && d["start"].as_str().unwrap().starts_with("kick") == kick
            })
            .expect("diagram");
        assert_eq!(d["points"].as_array().map(Vec::len), Some(3));
        d["points"]
            .as_array()
            .unwrap()
            .iter()
            .find(|p| (num(p, "parameter") - 1.5).abs() < 1e-9)
            .cloned()
            .expect("W = 1.5")
    };
    let samples = |p: &Value| -> Vec<f64> {
        p["samples"]
            .as_array()
            .unwrap()
            .iter()
            .map(|v| v.as_f64().unwrap())
            .collect()
    };
    let chaos = at(0.4, true);
    assert_eq!(chaos["classification"]["kind"], "chaotic");
    let e = chaos["exponent"].as_array().expect("exponent");
    assert!(e[0].as_f64().unwrap() > 0.01, "{e:?}");
    let s = samples(&chaos);
    assert_eq!(s.len(), 100);
    let mut sorted = s.clone();
    sorted.sort_by(f64::total_cmp);
    sorted.dedup_by(|a, b| (*a - *b).abs() < 1e-6);
    assert!(sorted.len() > 90, "{} distinct samples", sorted.len());
    let p1 = at(0.4, false);
    assert_eq!(p1["classification"]["kind"], "periodic");
    assert_eq!(p1["classification"]["period"], 1);
    let s = samples(&p1);
    assert!(s.iter().all(|v| (v - s[0]).abs() < 1e-8));
}
