//! User-defined geared systems: N degrees of freedom, any number of meshes (each with its
//! own stiffness waveform, frequency ratio, damping, transmission error and asymmetric
//! backlash), clearance elements, springs and loads. The case format is documented
//! field by field in `docs/systems.md`.
//!
//! The equations of motion in the user's coordinates `q` (the DOFs, in the order of
//! `dofs`):
//!
//! ```text
//! M q'' + C q' + K q + sum_k c_k F_k + sum_j g_j G_j = F(t)
//! F_k = k_k kappa_k(t) f_k(p_k) + c_k(t) p_k',   p_k = c_k^T q - e_k(t)      (meshes)
//! G_j = k_j f_j(g_j^T q) + c_j g_j^T q'                                       (clearances)
//! ```
//!
//! with `f` the dead zone of each element (boundaries `+drive`, `-coast`), `e_k` the
//! static transmission error (the mesh coordinate is measured from it, as in the paper)
//! and `K`, `C` the springs, the constant damping matrix and the modal damping.
//! [`GearboxSystem`] integrates them in engine coordinates `y = T q` where every mesh and
//! clearance coordinate is one position (see [`GearboxSystem::coordinate_names`]).

mod build;
mod names;
mod system;
mod units;
mod validate;
mod wave;

pub use names::GEARBOX_MESH_NAMES;

pub use system::GearboxSystem;
pub use units::{Scales, UnitSystem, Units};

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::f64::consts::PI;

/// A linear combination of DOFs: `{"th_p": 1.0, "th_g": -1.0}`.
pub type Coordinate = BTreeMap<String, f64>;

/// The `params` object of a case file whose `model` is `gearbox`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Gearbox {
    /// The base frequency W (dimensionless): mesh `k` runs at `ratio_k W`, load harmonic
    /// `r` at `r W`.
    pub omega: f64,
    /// The names of the degrees of freedom (rotations and translations), in order.
    pub dofs: Vec<String>,
    /// The mass matrix: one mass per DOF (diagonal) or a full symmetric matrix by rows.
    pub mass: Mass,
    /// A constant damping matrix (symmetric, by rows), added to every other damping.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damping: Option<Vec<Vec<f64>>>,
    /// Modal damping ratios, one per mode of the undamped system at mean stiffness with
    /// every clearance closed, modes in ascending frequency.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub modal_damping: Option<Vec<f64>>,
    /// Linear springs (and dashpots) on a coordinate: between two DOFs or to ground.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub springs: Vec<Spring>,
    /// The gear meshes (at least one; mesh 0 is the mesh the analyses report).
    pub meshes: Vec<GearMesh>,
    /// Dead-zone clearance elements (bearing radial clearances, stops).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub clearances: Vec<ClearanceElement>,
    /// External loads by DOF name: constant plus harmonics of W.
    #[serde(default, skip_serializing_if = "BTreeMap::is_empty")]
    pub loads: BTreeMap<String, Load>,
    /// Physical units of the numbers (default: dimensionless); see
    /// [`Gearbox::to_dimensionless`].
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub units: Option<Units>,
}

/// The mass matrix, diagonal or full.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(
    untagged,
    expecting = "a list of masses (diagonal) or a list of rows (a full symmetric matrix)"
)]
pub enum Mass {
    /// One mass per DOF.
    Diagonal(Vec<f64>),
    /// The full matrix by rows.
    Full(Vec<Vec<f64>>),
}

/// A linear spring with an optional parallel dashpot on a coordinate.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Spring {
    /// A name for messages (default `springN`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// The coordinate it stretches: `{"th_2": 1, "th_3": -1}`, or `{"th_4": 1}` to ground.
    pub coordinate: Coordinate,
    /// Its stiffness (>= 0).
    pub stiffness: f64,
    /// Its viscous damping (>= 0, default 0).
    #[serde(default)]
    pub damping: f64,
}

/// One gear mesh.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct GearMesh {
    /// A name for messages and engine coordinates (default `meshN`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// The mesh coordinate (along the line of action): `{"x_p": 1, "x_g": -1}`.
    pub coordinate: Coordinate,
    /// The stiffness scale `k`: the mesh stiffness is `k kappa(t)` (`k` is the mean for
    /// a Fourier waveform).
    pub stiffness: f64,
    /// The waveform `kappa(t)` (default: constant 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub variation: Option<Variation>,
    /// The mesh frequency over W (default 1): a ratio of small integers, e.g. 0.625 for
    /// a second stage 25/40.
    #[serde(default = "one", skip_serializing_if = "is_one")]
    pub ratio: f64,
    /// Mesh damping (default none).
    #[serde(default, skip_serializing_if = "MeshDamping::is_none")]
    pub damping: MeshDamping,
    /// Static transmission error `e(t) = sum_r a_r cos(r ratio W t + phi_r)`.
    #[serde(
        default,
        skip_serializing_if = "Vec::is_empty",
        deserialize_with = "te_list"
    )]
    pub te: Vec<Harmonic>,
    /// Backlash: a number `b` (symmetric, dead zone `[-b, b]`) or `{"drive", "coast"}`
    /// (dead zone `[-coast, drive]`); default 0 (no backlash).
    #[serde(default, skip_serializing_if = "Backlash::is_zero")]
    pub backlash: Backlash,
}

/// The TE harmonics; a table is refused with the reason (its second derivative, the
/// forcing, would be impulsive: not exact in this form).
fn te_list<'de, D: serde::Deserializer<'de>>(d: D) -> Result<Vec<Harmonic>, D::Error> {
    use serde::de::Error;
    let v = serde_json::Value::deserialize(d)?;
    if v.is_object() {
        return Err(D::Error::custom(
            "te is a list of harmonics [{\"amplitude\": a, \"phase\": phi}, ...]; a tabulated transmission error is not supported (its second derivative, which drives the mesh coordinate, is a train of impulses at the nodes): give its Fourier harmonics",
        ));
    }
    serde_json::from_value(v).map_err(D::Error::custom)
}

fn one() -> f64 {
    1.0
}
fn is_one(v: &f64) -> bool {
    *v == 1.0
}

/// The stiffness waveform `kappa(t)` of a mesh, a function of the mesh angle
/// `theta = ratio W t`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case", deny_unknown_fields)]
pub enum Variation {
    /// `kappa = 1 + eps sum_r ratios[r] cos(r theta + phases[r])` (the paper's eq. 3m).
    Fourier(Fourier),
    /// The rectangular waveform of a spur pair of contact ratio `1 < ratio < 3`.
    ContactRatio(ContactRatio),
    /// Samples over one mesh cycle, linear between them, periodic.
    Table(Table),
}

/// Fourier harmonics of the stiffness, as the paper's `eps`, `eps_ratios`, `eps_phases`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Fourier {
    /// The first harmonic eps_1.
    pub eps: f64,
    /// eps_r / eps_1, r = 1, 2, ... (default `[1]`).
    #[serde(default = "unit_list")]
    pub ratios: Vec<f64>,
    /// The phases phi_r in radians (default pi for each: the paper's `1 - eps cos`).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub phases: Vec<f64>,
}

fn unit_list() -> Vec<f64> {
    vec![1.0]
}

impl Fourier {
    /// The harmonics `(eps_r, phi_r)`, a missing phase being pi.
    pub fn harmonics(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        self.ratios
            .iter()
            .enumerate()
            .map(|(i, r)| (self.eps * r, self.phases.get(i).copied().unwrap_or(PI)))
    }
}

/// The rectangular stiffness of a spur pair: `ceil(ratio)` tooth pairs in contact for
/// the fraction `ratio - floor(ratio)` of each mesh cycle, `floor(ratio)` for the rest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactRatio {
    /// The contact ratio, `1 < ratio < 3`.
    pub ratio: f64,
    /// `kappa` while `floor(ratio)` pairs are in contact (> 0).
    pub low: f64,
    /// `kappa` while `ceil(ratio)` pairs are in contact (> 0).
    pub high: f64,
    /// The waveform's phase in radians of the mesh angle (default 0: a pair enters
    /// contact at `theta = 0`).
    #[serde(default)]
    pub phase: f64,
}

/// `kappa` sampled over one mesh cycle.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Table {
    /// Positions in the mesh cycle, fractions in `[0, 1]`: the first 0, strictly
    /// increasing; a last position 1 must repeat the first value.
    pub position: Vec<f64>,
    /// `kappa` at each position (> 0).
    pub value: Vec<f64>,
    /// The table's phase in radians of the mesh angle (default 0).
    #[serde(default)]
    pub phase: f64,
}

/// How the mesh damping depends on time.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum DampingLaw {
    /// A constant dashpot, acting also while the teeth are separated (eq. 4/5).
    #[default]
    Constant,
    /// Proportional to the stiffness, `c kappa(t) / mean(kappa)`, and none while the
    /// teeth are separated (eq. 12).
    Proportional,
}

/// Mesh damping: a ratio `zeta` (`c = 2 zeta sqrt(k_mean m_e)`) or a dashpot `constant`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MeshDamping {
    /// The damping ratio.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub zeta: Option<f64>,
    /// The dashpot coefficient `c` itself.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub constant: Option<f64>,
    /// Constant (default) or proportional to the stiffness (eq. 12).
    #[serde(default)]
    pub law: DampingLaw,
    /// The mass `m_e` of the ratio (default `1 / (c^T M^-1 c)`, the effective mass of the
    /// mesh coordinate).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reference_mass: Option<f64>,
}

impl MeshDamping {
    fn is_none(&self) -> bool {
        *self == MeshDamping::default()
    }
}

/// One harmonic `amplitude cos(r theta + phase)`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Harmonic {
    /// Its amplitude.
    pub amplitude: f64,
    /// Its phase in radians (default 0).
    #[serde(default)]
    pub phase: f64,
}

/// A backlash with separate drive-side and coast-side clearances: the dead zone is
/// `[-coast, drive]` of the mesh coordinate.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(from = "BacklashRepr")]
pub struct Backlash {
    /// Clearance on the drive side (>= 0).
    pub drive: f64,
    /// Clearance on the coast side (>= 0).
    pub coast: f64,
}

impl Backlash {
    fn is_zero(&self) -> bool {
        self.drive == 0.0 && self.coast == 0.0
    }
}

/// The gaps of a clearance element: the dead zone is `[-lower, upper]`.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(from = "GapRepr")]
pub struct Gap {
    /// Gap above (>= 0).
    pub upper: f64,
    /// Gap below (>= 0).
    pub lower: f64,
}

#[derive(Deserialize)]
#[serde(
    untagged,
    expecting = "a number b (the dead zone [-b, b]) or {\"drive\": b_d, \"coast\": b_c}"
)]
enum BacklashRepr {
    Half(f64),
    Sides(BacklashSides),
}

#[derive(Deserialize)]
#[serde(
    untagged,
    expecting = "a number b (the dead zone [-b, b]) or {\"upper\": b_u, \"lower\": b_l}"
)]
enum GapRepr {
    Half(f64),
    Sides(GapSides),
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct BacklashSides {
    drive: f64,
    coast: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct GapSides {
    upper: f64,
    lower: f64,
}

impl From<BacklashRepr> for Backlash {
    fn from(r: BacklashRepr) -> Self {
        match r {
            BacklashRepr::Half(b) => Backlash { drive: b, coast: b },
            BacklashRepr::Sides(s) => Backlash {
                drive: s.drive,
                coast: s.coast,
            },
        }
    }
}

impl From<GapRepr> for Gap {
    fn from(r: GapRepr) -> Self {
        match r {
            GapRepr::Half(b) => Gap { upper: b, lower: b },
            GapRepr::Sides(s) => Gap {
                upper: s.upper,
                lower: s.lower,
            },
        }
    }
}

/// A dead-zone clearance element (a bearing radial clearance, a stop).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ClearanceElement {
    /// A name for messages and engine coordinates (default `clearanceN`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// The coordinate of the clearance: `{"y_p": 1}`.
    pub coordinate: Coordinate,
    /// The contact stiffness (> 0).
    pub stiffness: f64,
    /// A viscous damping on the coordinate, acting also inside the gap (>= 0, default 0).
    #[serde(default)]
    pub damping: f64,
    /// The gaps: a number `b` for `[-b, b]` or `{"upper", "lower"}` (0 for a linear
    /// spring).
    pub gap: Gap,
}

/// An external load on one DOF: `constant + sum_r a_r cos(r W t + phi_r)`.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Load {
    /// The constant part (default 0; a bearing preload is one).
    #[serde(default)]
    pub constant: f64,
    /// Harmonics of the base frequency W, r = 1, 2, ... (default none).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub harmonics: Vec<Harmonic>,
}

impl Gearbox {
    /// The base frequency W.
    pub fn omega(&self) -> f64 {
        self.omega
    }

    /// The name of mesh `k` (its `name`, else `mesh{k+1}`).
    pub fn mesh_name(&self, k: usize) -> String {
        self.meshes[k]
            .name
            .clone()
            .unwrap_or_else(|| format!("mesh{}", k + 1))
    }

    /// The name of clearance element `j` (its `name`, else `clearance{j+1}`).
    pub fn clearance_name(&self, j: usize) -> String {
        self.clearances[j]
            .name
            .clone()
            .unwrap_or_else(|| format!("clearance{}", j + 1))
    }

    /// Parse the `params` object of a gearbox case, then validate it.
    ///
    /// # Errors
    /// [`crate::ModelError::Parse`] when the JSON does not match the format (the message
    /// names the field serde stopped at), [`crate::ModelError::InvalidField`] from
    /// [`Gearbox::validate`].
    pub fn from_value(v: &serde_json::Value) -> Result<Self, crate::ModelError> {
        let g: Gearbox =
            serde_json::from_value(v.clone()).map_err(|e| crate::ModelError::Parse {
                path: "params".into(),
                reason: locate(v).map_or_else(|| e.to_string(), |(at, why)| format!("{at}: {why}")),
            })?;
        g.validate()?;
        Ok(g)
    }
}

/// The element of `params` that does not parse, and why: serde's message names the
/// field but not where it is, so each list entry is parsed on its own.
fn locate(v: &serde_json::Value) -> Option<(String, String)> {
    fn first<T: serde::de::DeserializeOwned>(
        v: &serde_json::Value,
        key: &str,
    ) -> Option<(String, String)> {
        let list = v.get(key)?.as_array()?;
        list.iter().enumerate().find_map(|(i, x)| {
            serde_json::from_value::<T>(x.clone())
                .err()
                .map(|e| (format!("params.{key}[{i}]"), e.to_string()))
        })
    }
    first::<GearMesh>(v, "meshes")
        .or_else(|| first::<Spring>(v, "springs"))
        .or_else(|| first::<ClearanceElement>(v, "clearances"))
        .or_else(|| {
            v.get("loads")?.as_object()?.iter().find_map(|(k, x)| {
                serde_json::from_value::<Load>(x.clone())
                    .err()
                    .map(|e| (format!("params.loads.{k}"), e.to_string()))
            })
        })
}
