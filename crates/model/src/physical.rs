//! Cases written in physical units, converted to the dimensionless model by eq. (2c–e),
//! (3b–3o), with a side-by-side comparison against the dimensionless values a source
//! table lists, and back-conversion of results (speed, mesh frequency, dynamic
//! transmission error, mesh force).
//!
//! ```text
//! m_c1 = 1 / (d_g1^2 / 4 I_g1 + d_g2^2 / 4 I_g2)          (2c)
//! omega_n = sqrt(k_hm / m_c1),   t = omega_n t_bar,   W = Omega_h / omega_n
//! F_m = F_m_bar / (m_c1 b_c omega_n^2) = F_m_bar / (k_hm b_c)   (3f)
//! F_ahr = e_r / b_c                                        (3c)
//! eps_r = k_har / k_hm                                     (3m)
//! b = b_h / b_c  (b_h the half backlash),  b_bi / b_c      (3n, o)
//! kappa_ii = k_bi m_c1 / (m_gi k_hm),  kappa_i3 = m_c1 / m_gi       (3k, l)
//! zeta_i3 = c_h / (2 m_gi omega_n) = zeta_33 m_c1 / m_gi            (3i, j)
//! F_bi = F_bi_bar / (m_gi b_c omega_n^2)                             (3g)
//! ```
//!
//! # Printed precision
//!
//! A source table prints each number to a few significant digits. A [`Printed`] value
//! keeps the text it was printed as (`"1.9E-6"`: two digits, so the true value lies in
//! `[1.85, 1.95] 10^-6`). The comparison ([`PhysicalCase::compare`]) reports, for each
//! listed dimensionless value,
//!
//! * the value computed from the nominal inputs and its relative difference,
//! * the range the computed value can take when every printed input moves within half a
//!   unit of its last printed digit (each quantity is monotone in each input, so the
//!   range is spanned by the corners of the input box),
//! * [`Agreement::Agrees`] when the computed value rounds to the listed one (within half
//!   a unit of the listed value's last digit), [`Agreement::WithinInputRounding`] when it
//!   does not but the listed value lies inside that range, [`Agreement::Mismatch`]
//!   otherwise. Everything but `Agrees` is flagged.
//!
//! Kubo's `e = 1.9E-6 m` with `b_c = 0.1 mm` gives `F_ah = 0.0190`; the table lists
//! `0.0192`. The input carries two significant digits, so the converter can honestly
//! reproduce `F_ah` to two digits only (`0.019`): `0.0192` is inside the range
//! `[0.0185, 0.0195]` that the printed `e` allows (the table was evidently computed from
//! an unprinted `e ~ 1.92E-6`), and the comparison says `within_input_rounding`.
//!
//! The characteristic length `b_c` is a choice of scale, not a measurement: give it as a
//! JSON number (exact). It defaults to the half backlash.

use crate::case::{Case, ModelKind, CASE_SCHEMA};
use crate::params::{Bearings, Mesh, MeshDamping, Params};
use crate::ModelError;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::f64::consts::PI;
use std::fmt;
use std::path::Path;

/// Schema name of physical case files.
pub const PHYSICAL_SCHEMA: &str = "geardyn.physical/1";

/// The most printed inputs whose rounding is propagated (2^N corners are evaluated).
const MAX_ROUNDED_INPUTS: usize = 20;

/// A number as a source printed it: the value, and (when written as a JSON string) the
/// printed text, from which the significant digits and the rounding half-unit follow.
/// A JSON number is taken as exact.
#[derive(Debug, Clone, PartialEq)]
pub struct Printed {
    /// The value.
    pub value: f64,
    /// The printed text, when known (`"1.9E-6"`).
    pub text: Option<String>,
    /// Half a unit of the last printed digit (0 for an exact value).
    pub half_unit: f64,
    /// Significant digits printed (None for an exact value).
    pub digits: Option<u32>,
}

impl Printed {
    /// An exact value.
    pub fn exact(value: f64) -> Self {
        Self {
            value,
            text: None,
            half_unit: 0.0,
            digits: None,
        }
    }

    /// Parse a printed decimal such as `"0.00115"`, `"3.8E8"`, `"0.1E-3"`, `"2295"`.
    ///
    /// Significant digits are counted from the first non-zero digit of the mantissa; the
    /// trailing zeros of an integer mantissa (`"2000"`) count as significant.
    ///
    /// # Errors
    /// A message when the text is not a decimal number.
    pub fn parse(text: &str) -> Result<Self, String> {
        let t = text.trim();
        let value: f64 = t
            .parse()
            .map_err(|_| format!("`{text}` is not a decimal number"))?;
        if !value.is_finite() {
            return Err(format!("`{text}` is not finite"));
        }
        let body = t.trim_start_matches(['+', '-']);
        let (mantissa, exp) = match body.find(['e', 'E']) {
            Some(i) => (
                &body[..i],
                body[i + 1..]
                    .parse::<i32>()
                    .map_err(|_| format!("`{text}`: bad exponent"))?,
            ),
            None => (body, 0),
        };
        if mantissa.is_empty() || !mantissa.chars().all(|c| c.is_ascii_digit() || c == '.') {
            return Err(format!("`{text}` is not a plain decimal number"));
        }
        let decimals = mantissa.find('.').map_or(0, |i| mantissa.len() - i - 1) as i32;
        let all: String = mantissa.chars().filter(|c| c.is_ascii_digit()).collect();
        let significant = all.trim_start_matches('0');
        let digits = significant.len().max(1) as u32;
        let half_unit = 0.5 * 10f64.powi(exp - decimals);
        Ok(Self {
            value,
            text: Some(t.to_string()),
            half_unit,
            digits: Some(digits),
        })
    }

    /// `[value - half_unit, value + half_unit]`.
    pub fn range(&self) -> [f64; 2] {
        [self.value - self.half_unit, self.value + self.half_unit]
    }
}

impl Serialize for Printed {
    fn serialize<S: serde::Serializer>(&self, s: S) -> Result<S::Ok, S::Error> {
        match &self.text {
            Some(t) => s.serialize_str(t),
            None => s.serialize_f64(self.value),
        }
    }
}

impl<'de> Deserialize<'de> for Printed {
    fn deserialize<D: serde::Deserializer<'de>>(d: D) -> Result<Self, D::Error> {
        #[derive(Deserialize)]
        #[serde(untagged)]
        enum Raw {
            Number(f64),
            Text(String),
        }
        match Raw::deserialize(d)? {
            Raw::Number(v) => Ok(Printed::exact(v)),
            Raw::Text(t) => Printed::parse(&t).map_err(serde::de::Error::custom),
        }
    }
}

/// What a listed backlash number means.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum BacklashConvention {
    /// The number is the half backlash `b_h` of eq. (2h) (dead zone `[-b_h, b_h]`).
    Half,
    /// The number is the total backlash `2 b_h`.
    Total,
}

/// Gear backlash as listed, with its convention.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Backlash {
    /// The listed backlash (m).
    pub value: Printed,
    /// Whether `value` is the half or the total backlash.
    pub convention: BacklashConvention,
}

/// Bearings and gear masses of the 3-DOF model, in physical units.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PhysicalBearings {
    /// Gear masses m_g1, m_g2 (kg).
    pub m_g1: Printed,
    /// See `m_g1`.
    pub m_g2: Printed,
    /// Bearing stiffnesses k_b1, k_b2 (N/m); give these or `kappa11`/`kappa22`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub k_b1: Option<Printed>,
    /// See `k_b1`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub k_b2: Option<Printed>,
    /// Dimensionless bearing stiffness, when the source lists no physical value
    /// (passed through unchanged).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kappa11: Option<Printed>,
    /// See `kappa11`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub kappa22: Option<Printed>,
    /// Bearing damping ratios zeta_11 = c_b1 / (2 m_g1 omega_n), zeta_22.
    pub zeta11: Printed,
    /// See `zeta11`.
    pub zeta22: Printed,
    /// Bearing half clearances b_b1, b_b2 (m, default 0: linear bearings).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub b_b1: Option<Printed>,
    /// See `b_b1`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub b_b2: Option<Printed>,
    /// Radial preloads F_b1, F_b2 (N, default 0).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub f_b1: Option<Printed>,
    /// See `f_b1`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub f_b2: Option<Printed>,
}

/// A case in physical units (SI).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PhysicalCase {
    /// `geardyn.physical/1`.
    #[serde(default)]
    pub schema: Option<String>,
    /// Short name, e.g. `kubo`.
    pub name: String,
    /// One line on what the case is.
    #[serde(default)]
    pub title: String,
    /// Where the numbers come from.
    #[serde(default)]
    pub source: String,
    /// Numbers of teeth of gear 1 (pinion) and gear 2.
    pub teeth: [u32; 2],
    /// Polar inertias I_g1, I_g2 (kg m^2).
    pub i_g1: Printed,
    /// See `i_g1`.
    pub i_g2: Printed,
    /// Base circle diameters d_g1, d_g2 (m).
    pub d_g1: Printed,
    /// See `d_g1`.
    pub d_g2: Printed,
    /// Mean mesh stiffness k_hm (N/m).
    pub k_hm: Printed,
    /// Mesh stiffness harmonics k_har, r = 1, 2, ... (N/m; default none: eps = 0).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub k_ha: Vec<Printed>,
    /// Stiffness phases phi_hr (default pi each, the paper's out-of-phase convention).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub k_phases: Vec<f64>,
    /// Mean mesh force F_m (N).
    pub f_m: Printed,
    /// Static transmission-error harmonics e_r (m).
    pub e: Vec<Printed>,
    /// Transmission-error phases phi_er (default 0 each).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub e_phases: Vec<f64>,
    /// Gear backlash with its convention.
    pub b_h: Backlash,
    /// Characteristic length b_c (m; default: the half backlash).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub b_c: Option<Printed>,
    /// Mesh damping ratio zeta_33 = c_h / (2 m_c1 omega_n).
    pub zeta33: Printed,
    /// Gear masses and bearings: present for the 3-DOF rotor-bearing model.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub bearings: Option<PhysicalBearings>,
    /// Dimensionless (and derived) values the source lists, by the names of
    /// [`Conversion::quantities`], for comparison.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub listed: BTreeMap<String, Printed>,
    /// Free text.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub notes: Option<String>,
}

/// One derived quantity.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Quantity {
    /// Name (`fm`, `fah1`, `kappa13`, `m_c1`, ...).
    pub name: String,
    /// Value from the nominal inputs.
    pub value: f64,
    /// Smallest and largest value over the rounding box of the printed inputs.
    pub range: [f64; 2],
}

/// The result of converting a physical case.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Conversion {
    /// Case name.
    pub name: String,
    /// Equivalent gear-pair mass m_c1 (kg), eq. (2c).
    pub m_c1: f64,
    /// omega_n = sqrt(k_hm / m_c1) (rad/s).
    pub omega_n: f64,
    /// Characteristic length b_c (m).
    pub b_c: f64,
    /// Half backlash (m).
    pub half_backlash: f64,
    /// Mean mesh stiffness k_hm (N/m).
    pub k_hm: f64,
    /// Mean mesh force (N).
    pub f_m: f64,
    /// Teeth of gear 1 and gear 2.
    pub teeth: [u32; 2],
    /// Every derived quantity, in a fixed order.
    pub quantities: Vec<Quantity>,
}

/// How a computed value compares with a listed one.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Agreement {
    /// The computed value rounds to the listed value at the listed precision.
    Agrees,
    /// It does not, but the listed value lies in the range the printed inputs allow.
    WithinInputRounding,
    /// The listed value is outside that range.
    Mismatch,
}

/// One row of the comparison.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ComparisonRow {
    /// Quantity name.
    pub name: String,
    /// Computed from the nominal inputs.
    pub computed: f64,
    /// Range allowed by the printed inputs.
    pub range: [f64; 2],
    /// Listed value.
    pub listed: Printed,
    /// `(computed - listed) / listed`.
    pub rel_diff: f64,
    /// Agreement class.
    pub agreement: Agreement,
}

impl ComparisonRow {
    /// Anything but [`Agreement::Agrees`].
    pub fn flagged(&self) -> bool {
        self.agreement != Agreement::Agrees
    }
}

/// Computed beside listed values.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Comparison {
    /// Case name.
    pub name: String,
    /// One row per listed value.
    pub rows: Vec<ComparisonRow>,
}

impl Comparison {
    /// The row of a quantity.
    pub fn row(&self, name: &str) -> Option<&ComparisonRow> {
        self.rows.iter().find(|r| r.name == name)
    }
}

impl fmt::Display for Comparison {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        writeln!(f, "{}: computed vs listed", self.name)?;
        writeln!(
            f,
            "{:<10} {:>12} {:>26} {:>10} {:>9}  status",
            "quantity", "computed", "input-rounding range", "listed", "rel diff"
        )?;
        for r in &self.rows {
            let listed = r
                .listed
                .text
                .clone()
                .unwrap_or_else(|| r.listed.value.to_string());
            let status = match r.agreement {
                Agreement::Agrees => "agrees",
                Agreement::WithinInputRounding => "FLAG within input rounding",
                Agreement::Mismatch => "FLAG MISMATCH",
            };
            writeln!(
                f,
                "{:<10} {:>12.5} [{:>11.5}, {:>11.5}] {:>10} {:>+8.2}%  {}",
                r.name,
                r.computed,
                r.range[0],
                r.range[1],
                listed,
                100.0 * r.rel_diff,
                status
            )?;
        }
        Ok(())
    }
}

/// Every printed input as a plain number, in one fixed traversal order.
struct Numbers {
    i1: f64,
    i2: f64,
    d1: f64,
    d2: f64,
    k_hm: f64,
    k_ha: Vec<f64>,
    f_m: f64,
    e: Vec<f64>,
    backlash: f64,
    b_c: Option<f64>,
    zeta33: f64,
    bearings: Option<BearingNumbers>,
}

struct BearingNumbers {
    m1: f64,
    m2: f64,
    k_b: [Option<f64>; 2],
    kappa: [Option<f64>; 2],
    zeta: [f64; 2],
    b_b: [f64; 2],
    f_b: [f64; 2],
}

fn invalid(field: &str, value: impl fmt::Display, rule: &str) -> ModelError {
    ModelError::InvalidField {
        field: field.to_string(),
        value: value.to_string(),
        rule: rule.to_string(),
    }
}

impl PhysicalCase {
    /// Read, parse and validate a physical case file.
    ///
    /// # Errors
    /// [`ModelError::Io`], [`ModelError::Parse`], [`ModelError::InvalidField`].
    pub fn load(path: impl AsRef<Path>) -> Result<Self, ModelError> {
        let (shown, text) = crate::case::read_text(path.as_ref())?;
        let case: PhysicalCase = serde_json::from_str(&text).map_err(|e| ModelError::Parse {
            path: shown,
            reason: e.to_string(),
        })?;
        case.validate()?;
        Ok(case)
    }

    /// Check the schema, signs, and the bearing stiffness choice.
    ///
    /// # Errors
    /// [`ModelError::InvalidField`] naming the field.
    pub fn validate(&self) -> Result<(), ModelError> {
        if let Some(s) = &self.schema {
            if s != PHYSICAL_SCHEMA {
                return Err(invalid("schema", s, &format!("must be {PHYSICAL_SCHEMA}")));
            }
        }
        let positive = |name: &str, p: &Printed| {
            if p.value > 0.0 && p.value.is_finite() {
                Ok(())
            } else {
                Err(invalid(name, p.value, "must be a finite number > 0"))
            }
        };
        positive("i_g1", &self.i_g1)?;
        positive("i_g2", &self.i_g2)?;
        positive("d_g1", &self.d_g1)?;
        positive("d_g2", &self.d_g2)?;
        positive("k_hm", &self.k_hm)?;
        if let Some(bc) = &self.b_c {
            positive("b_c", bc)?;
        }
        if self.b_c.is_none() && self.b_h.value.value <= 0.0 {
            return Err(invalid(
                "b_c",
                "none",
                "give b_c when there is no backlash (it defaults to the half backlash)",
            ));
        }
        if self.b_h.value.value < 0.0 {
            return Err(invalid("b_h.value", self.b_h.value.value, "must be >= 0"));
        }
        if self.e.is_empty() {
            return Err(invalid("e", "[]", "give at least e_1 (0 for none)"));
        }
        if self.teeth.contains(&0) {
            return Err(invalid("teeth", format!("{:?}", self.teeth), "must be > 0"));
        }
        if let Some(b) = &self.bearings {
            positive("bearings.m_g1", &b.m_g1)?;
            positive("bearings.m_g2", &b.m_g2)?;
            for (i, (k, kap)) in [(&b.k_b1, &b.kappa11), (&b.k_b2, &b.kappa22)]
                .into_iter()
                .enumerate()
            {
                if k.is_some() == kap.is_some() {
                    return Err(invalid(
                        &format!("bearings.k_b{}", i + 1),
                        if k.is_some() { "both" } else { "neither" },
                        &format!(
                            "give exactly one of k_b{} (N/m) and kappa{}{}",
                            i + 1,
                            i + 1,
                            i + 1
                        ),
                    ));
                }
            }
        }
        Ok(())
    }

    /// The model kind the case describes.
    pub fn model(&self) -> ModelKind {
        if self.bearings.is_some() {
            ModelKind::RotorBearing
        } else {
            ModelKind::GearPair
        }
    }

    /// Visit every printed input once, in a fixed order, mapping it to a number.
    fn numbers(&self, val: &mut dyn FnMut(&Printed) -> f64) -> Numbers {
        let opt = |p: &Option<Printed>, val: &mut dyn FnMut(&Printed) -> f64| p.as_ref().map(val);
        Numbers {
            i1: val(&self.i_g1),
            i2: val(&self.i_g2),
            d1: val(&self.d_g1),
            d2: val(&self.d_g2),
            k_hm: val(&self.k_hm),
            k_ha: self.k_ha.iter().map(&mut *val).collect(),
            f_m: val(&self.f_m),
            e: self.e.iter().map(&mut *val).collect(),
            backlash: val(&self.b_h.value),
            b_c: opt(&self.b_c, val),
            zeta33: val(&self.zeta33),
            bearings: self.bearings.as_ref().map(|b| BearingNumbers {
                m1: val(&b.m_g1),
                m2: val(&b.m_g2),
                k_b: [opt(&b.k_b1, val), opt(&b.k_b2, val)],
                kappa: [opt(&b.kappa11, val), opt(&b.kappa22, val)],
                zeta: [val(&b.zeta11), val(&b.zeta22)],
                b_b: [
                    opt(&b.b_b1, val).unwrap_or(0.0),
                    opt(&b.b_b2, val).unwrap_or(0.0),
                ],
                f_b: [
                    opt(&b.f_b1, val).unwrap_or(0.0),
                    opt(&b.f_b2, val).unwrap_or(0.0),
                ],
            }),
        }
    }

    fn half_backlash_of(&self, n: &Numbers) -> f64 {
        match self.b_h.convention {
            BacklashConvention::Half => n.backlash,
            BacklashConvention::Total => 0.5 * n.backlash,
        }
    }

    /// The derived quantities of one set of input numbers, in a fixed order.
    fn derive(&self, n: &Numbers) -> Vec<(String, f64)> {
        let mut q: Vec<(String, f64)> = Vec::new();
        let mut put = |name: &str, v: f64| q.push((name.to_string(), v));
        let m_c1 = 1.0 / (n.d1 * n.d1 / (4.0 * n.i1) + n.d2 * n.d2 / (4.0 * n.i2));
        let omega_n = (n.k_hm / m_c1).sqrt();
        let half = self.half_backlash_of(n);
        let b_c = n.b_c.unwrap_or(half);
        put("m_c1", m_c1);
        put("omega_n", omega_n);
        put("b_c", b_c);
        let fm = n.f_m / (m_c1 * b_c * omega_n * omega_n);
        put("fm", fm);
        for (r, e) in n.e.iter().enumerate() {
            put(&format!("fah{}", r + 1), e / b_c);
        }
        put("fah", n.e[0] / b_c);
        put("fm/fah", fm / (n.e[0] / b_c));
        for (r, k) in n.k_ha.iter().enumerate() {
            put(&format!("eps{}", r + 1), k / n.k_hm);
        }
        put("eps", n.k_ha.first().map_or(0.0, |k| k / n.k_hm));
        put("b", half / b_c);
        put("zeta33", n.zeta33);
        if let Some(br) = &n.bearings {
            let m = [br.m1, br.m2];
            for (i, &mi) in m.iter().enumerate() {
                let kappa_ii = match (br.k_b[i], br.kappa[i]) {
                    (Some(k), _) => k * m_c1 / (mi * n.k_hm),
                    (None, Some(kap)) => kap,
                    (None, None) => f64::NAN,
                };
                let s = i + 1;
                put(&format!("kappa{s}{s}"), kappa_ii);
                put(&format!("kappa{s}3"), m_c1 / mi);
                put(&format!("zeta{s}{s}"), br.zeta[i]);
                put(&format!("zeta{s}3"), n.zeta33 * m_c1 / mi);
                put(
                    &format!("fb{s}"),
                    br.f_b[i] / (mi * b_c * omega_n * omega_n),
                );
                put(&format!("bb{s}"), br.b_b[i] / b_c);
            }
        }
        q
    }

    /// Convert: nominal values, and the range of each over the rounding box of the
    /// printed inputs.
    ///
    /// # Errors
    /// [`ModelError::InvalidField`] from validation, or more than 20 printed inputs.
    pub fn convert(&self) -> Result<Conversion, ModelError> {
        self.validate()?;
        let nominal = self.numbers(&mut |p| p.value);
        let values = self.derive(&nominal);
        // the printed inputs with a rounding, in traversal order
        let mut rounded = Vec::new();
        self.numbers(&mut |p| {
            rounded.push(p.half_unit > 0.0);
            p.value
        });
        let n_rounded = rounded.iter().filter(|r| **r).count();
        if n_rounded > MAX_ROUNDED_INPUTS {
            return Err(invalid(
                "printed inputs",
                n_rounded,
                &format!("at most {MAX_ROUNDED_INPUTS} inputs may carry a printed precision"),
            ));
        }
        let mut lo: Vec<f64> = values.iter().map(|(_, v)| *v).collect();
        let mut hi = lo.clone();
        for mask in 0u64..(1u64 << n_rounded) {
            let mut j = 0;
            let corner = self.numbers(&mut |p| {
                if p.half_unit > 0.0 {
                    let up = mask >> j & 1 == 1;
                    j += 1;
                    if up {
                        p.value + p.half_unit
                    } else {
                        p.value - p.half_unit
                    }
                } else {
                    p.value
                }
            });
            for (k, (_, v)) in self.derive(&corner).iter().enumerate() {
                lo[k] = lo[k].min(*v);
                hi[k] = hi[k].max(*v);
            }
        }
        let quantities: Vec<Quantity> = values
            .iter()
            .enumerate()
            .map(|(k, (name, v))| Quantity {
                name: name.clone(),
                value: *v,
                range: [lo[k], hi[k]],
            })
            .collect();
        let get = |name: &str| {
            values
                .iter()
                .find(|(n, _)| n == name)
                .map(|(_, v)| *v)
                .expect("always derived")
        };
        Ok(Conversion {
            name: self.name.clone(),
            m_c1: get("m_c1"),
            omega_n: get("omega_n"),
            b_c: get("b_c"),
            half_backlash: self.half_backlash_of(&nominal),
            k_hm: nominal.k_hm,
            f_m: nominal.f_m,
            teeth: self.teeth,
            quantities,
        })
    }

    /// The computed values beside the listed ones.
    ///
    /// # Errors
    /// As [`PhysicalCase::convert`]; a listed name that is not a derived quantity.
    pub fn compare(&self) -> Result<Comparison, ModelError> {
        let conv = self.convert()?;
        let mut rows = Vec::new();
        for (name, listed) in &self.listed {
            let q = conv.quantity(name).ok_or_else(|| {
                invalid(
                    &format!("listed.{name}"),
                    listed.value,
                    &format!(
                        "not a derived quantity (known: {})",
                        conv.quantities
                            .iter()
                            .map(|q| q.name.as_str())
                            .collect::<Vec<_>>()
                            .join(", ")
                    ),
                )
            })?;
            // a relative guard of a few ulps against decimal-to-binary noise
            let guard = 1e-12 * listed.value.abs();
            let agreement = if (q.value - listed.value).abs() <= listed.half_unit + guard {
                Agreement::Agrees
            } else if listed.value >= q.range[0] - listed.half_unit - guard
                && listed.value <= q.range[1] + listed.half_unit + guard
            {
                Agreement::WithinInputRounding
            } else {
                Agreement::Mismatch
            };
            rows.push(ComparisonRow {
                name: name.clone(),
                computed: q.value,
                range: q.range,
                listed: listed.clone(),
                rel_diff: (q.value - listed.value) / listed.value,
                agreement,
            });
        }
        Ok(Comparison {
            name: self.name.clone(),
            rows,
        })
    }

    /// The dimensionless parameters at mesh frequency `w` (constant mesh damping).
    ///
    /// # Errors
    /// As [`PhysicalCase::convert`]; stiffness harmonics with `k_ha1 = 0` but a higher
    /// one non-zero (eps ratios undefined); the result's own validation.
    pub fn to_params(&self, w: f64) -> Result<Params, ModelError> {
        let conv = self.convert()?;
        let q = |name: &str| conv.value(name).expect("derived");
        let eps: Vec<f64> = (1..=self.k_ha.len())
            .map(|r| q(&format!("eps{r}")))
            .collect();
        let eps1 = eps.first().copied().unwrap_or(0.0);
        let eps_ratios = if eps.is_empty() {
            vec![1.0]
        } else if eps1 == 0.0 {
            if eps.iter().any(|e| *e != 0.0) {
                return Err(invalid(
                    "k_ha",
                    format!("{eps:?}"),
                    "k_ha1 must be non-zero when a higher stiffness harmonic is",
                ));
            }
            vec![1.0; eps.len()]
        } else {
            eps.iter().map(|e| e / eps1).collect()
        };
        let eps_phases = if self.k_phases.is_empty() {
            vec![PI; eps_ratios.len()]
        } else {
            self.k_phases.clone()
        };
        let mesh = Mesh {
            omega: w,
            eps: eps1,
            eps_ratios,
            eps_phases,
            fm: q("fm"),
            fah: (1..=self.e.len()).map(|r| q(&format!("fah{r}"))).collect(),
            fah_phases: self.e_phases.clone(),
            zeta: q("zeta33"),
            b: q("b"),
            mesh_damping: MeshDamping::Constant,
        };
        let bearings = self.bearings.as_ref().map(|_| Bearings {
            zeta11: q("zeta11"),
            zeta22: q("zeta22"),
            zeta13: q("zeta13"),
            zeta23: q("zeta23"),
            kappa11: q("kappa11"),
            kappa22: q("kappa22"),
            kappa13: q("kappa13"),
            kappa23: q("kappa23"),
            fb1: q("fb1"),
            fb2: q("fb2"),
            bb1: q("bb1"),
            bb2: q("bb2"),
            fat: Vec::new(),
            fat_phases: Vec::new(),
            omega_t: 0.0,
        });
        let params = Params { mesh, bearings };
        params.validate()?;
        Ok(params)
    }

    /// A dimensionless [`Case`] at mesh frequency `w`.
    ///
    /// # Errors
    /// As [`PhysicalCase::to_params`].
    pub fn to_case(&self, w: f64) -> Result<Case, ModelError> {
        let case = Case {
            schema: Some(CASE_SCHEMA.to_string()),
            name: self.name.clone(),
            title: self.title.clone(),
            model: self.model(),
            params: crate::Model::Paper(self.to_params(w)?),
            figure: None,
            omega_range: None,
            notes: Some(format!(
                "converted from physical units ({}) by eq. (2c-e), (3b-3o)",
                self.source
            )),
        };
        case.validate()?;
        Ok(case)
    }
}

impl Conversion {
    /// A derived quantity by name.
    pub fn quantity(&self, name: &str) -> Option<&Quantity> {
        self.quantities.iter().find(|q| q.name == name)
    }

    /// The nominal value of a derived quantity.
    pub fn value(&self, name: &str) -> Option<f64> {
        self.quantity(name).map(|q| q.value)
    }

    /// Mesh frequency in Hz at dimensionless W: `W omega_n / 2 pi`.
    pub fn mesh_frequency_hz(&self, w: f64) -> f64 {
        w * self.omega_n / (2.0 * PI)
    }

    /// Speed of gear 1 (pinion) in rpm at W: mesh frequency = teeth * rpm / 60.
    pub fn speed_rpm(&self, w: f64) -> f64 {
        60.0 * self.mesh_frequency_hz(w) / f64::from(self.teeth[0])
    }

    /// W at a pinion speed in rpm (inverse of [`Conversion::speed_rpm`]).
    pub fn omega_from_rpm(&self, rpm: f64) -> f64 {
        rpm * f64::from(self.teeth[0]) / 60.0 * 2.0 * PI / self.omega_n
    }

    /// W at a mesh frequency in Hz.
    pub fn omega_from_hz(&self, hz: f64) -> f64 {
        hz * 2.0 * PI / self.omega_n
    }

    /// A dimensionless displacement (p: dynamic minus static transmission error, or y)
    /// in micrometres: `p b_c 10^6`.
    pub fn micrometres(&self, p: f64) -> f64 {
        p * self.b_c * 1e6
    }

    /// A dimensionless mesh force in newtons: `F m_c1 b_c omega_n^2 = F k_hm b_c`.
    pub fn mesh_force_n(&self, f: f64) -> f64 {
        f * self.k_hm * self.b_c
    }

    /// The dynamic factor (max dynamic over static mesh force) of a largest
    /// dimensionless elastic mesh force `kappa f_h(p)` over the orbit. It is the same
    /// ratio in physical units, since both forces scale by `k_hm b_c`.
    pub fn dynamic_factor(&self, max_mesh_force: f64) -> f64 {
        self.mesh_force_n(max_mesh_force) / self.f_m
    }
}
