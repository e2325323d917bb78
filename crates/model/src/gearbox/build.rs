//! Assembly of a [`Gearbox`] into the matrices of the engine coordinates `y = T q`.
//!
//! `T` is the identity with one row per mesh or clearance coordinate replacing the row
//! of a DOF in it. Mesh `k`'s coordinate is `p_k = c_k^T q - e_k(t)` (measured from the
//! transmission error), so `y = T q - E(t)` and `q = S (y + E)`, `S = T^-1`. With
//! `P = T M^-1`:
//!
//! ```text
//! y'' = P [F0 + F_load(t) - K S (y + E) - C S (y' + E')
//!          - sum_k c_k (k_k kappa_k D_k (y_k - d_k) + c_k(t) y_k')
//!          - sum_j g_j k_j D_j (y_j - d_j)] - E''
//! ```
//!
//! (`D` the contact indicator, `d` the side's boundary): the transmission error enters
//! as exact harmonic forcing `-E'' - P K S E - P C S E'`.

use super::wave::{lcm, rational, Wave};
use super::{Coordinate, DampingLaw, Gearbox, Mass};
use crate::error::show;
use crate::ModelError;
use geardyn_flow::Clearance;
use nalgebra::{DMatrix, DVector};

/// One mesh, assembled.
#[derive(Debug, Clone)]
pub(crate) struct MeshPart {
    /// Engine coordinate index of the mesh coordinate.
    pub idx: usize,
    /// Its coefficients over the DOFs.
    pub c: DVector<f64>,
    /// `P c`: the acceleration of the engine coordinates per unit mesh force.
    pub pc: DVector<f64>,
    /// Stiffness scale.
    pub k: f64,
    pub wave: Wave,
    /// Mesh angular frequency `ratio W`.
    pub freq: f64,
    /// Mean of `kappa`.
    pub kbar: f64,
    /// The dashpot at mean stiffness.
    pub damp: f64,
    pub proportional: bool,
    /// Index in the engine clearances.
    pub clearance: Option<usize>,
}

/// One clearance element with a gap, assembled.
#[derive(Debug, Clone)]
pub(crate) struct ClearPart {
    pub idx: usize,
    /// Its coefficients over the DOFs.
    pub g: DVector<f64>,
    /// `P g`.
    pub pg: DVector<f64>,
    pub k: f64,
}

/// A forcing oscillator: frequency, and the accelerations multiplying `cos f t`, `sin f t`.
#[derive(Debug, Clone)]
pub(crate) struct Osc {
    pub freq: f64,
    pub cos: DVector<f64>,
    pub sin: DVector<f64>,
}

/// The assembled system.
#[derive(Debug, Clone)]
pub(crate) struct Built {
    pub n: usize,
    pub names: Vec<String>,
    pub m: DMatrix<f64>,
    /// `T M^-1`.
    pub p: DMatrix<f64>,
    /// `-P K S` (springs, zero-gap clearances).
    pub a_k: DMatrix<f64>,
    /// `-P C S` (damping matrix, modal damping, dashpots).
    pub a_c: DMatrix<f64>,
    /// The DOF-space stiffness of springs and zero-gap clearances.
    pub ks: DMatrix<f64>,
    /// The DOF-space damping.
    pub cs: DMatrix<f64>,
    pub s: DMatrix<f64>,
    /// Constant loads over the DOFs.
    pub f0: DVector<f64>,
    pub meshes: Vec<MeshPart>,
    pub clear: Vec<ClearPart>,
    pub clearances: Vec<Clearance>,
    pub osc: Vec<Osc>,
    /// The period in base periods `2 pi / W`.
    pub periods: u64,
}

pub(crate) fn bad(
    field: impl Into<String>,
    value: impl Into<String>,
    rule: impl Into<String>,
) -> ModelError {
    ModelError::InvalidField {
        field: field.into(),
        value: value.into(),
        rule: rule.into(),
    }
}

pub(crate) fn coord_vec(g: &Gearbox, c: &Coordinate) -> DVector<f64> {
    let mut v = DVector::zeros(g.dofs.len());
    for (name, a) in c {
        if let Some(i) = g.dofs.iter().position(|d| d == name) {
            v[i] += a;
        }
    }
    v
}

/// The mass matrix (fields already checked).
pub(crate) fn mass_matrix(g: &Gearbox) -> DMatrix<f64> {
    let n = g.dofs.len();
    match &g.mass {
        Mass::Diagonal(d) => DMatrix::from_diagonal(&DVector::from_column_slice(d)),
        Mass::Full(rows) => DMatrix::from_fn(n, n, |i, j| rows[i][j]),
    }
}

/// Assemble a gearbox whose fields passed `validate::fields`.
pub(crate) fn build(g: &Gearbox) -> Result<Built, ModelError> {
    let n = g.dofs.len();
    let m = mass_matrix(g);
    let chol = m.clone().cholesky().ok_or_else(|| {
        bad(
            "params.mass",
            "not positive definite",
            "the mass matrix must be symmetric and positive definite",
        )
    })?;
    let m_inv = chol.inverse();
    // the engine coordinates: one row of T per mesh, then per clearance with a gap
    let mut constraints: Vec<(String, DVector<f64>, String)> = Vec::new();
    for (k, mesh) in g.meshes.iter().enumerate() {
        constraints.push((
            format!("params.meshes[{k}].coordinate"),
            coord_vec(g, &mesh.coordinate),
            g.mesh_name(k),
        ));
    }
    let gapped: Vec<usize> = (0..g.clearances.len())
        .filter(|&j| g.clearances[j].gap.upper + g.clearances[j].gap.lower > 0.0)
        .collect();
    for &j in &gapped {
        constraints.push((
            format!("params.clearances[{j}].coordinate"),
            coord_vec(g, &g.clearances[j].coordinate),
            g.clearance_name(j),
        ));
    }
    let mut t = DMatrix::<f64>::identity(n, n);
    let mut owner: Vec<Option<usize>> = vec![None; n];
    let mut names = g.dofs.clone();
    let mut rows = Vec::with_capacity(constraints.len());
    for (ci, (field, c, name)) in constraints.iter().enumerate() {
        // c = sum_i a_i (row i of T): T^T a = c
        let a = t.transpose().lu().solve(c).ok_or_else(|| {
            bad(
                field.clone(),
                "singular",
                "the coordinate transform is singular",
            )
        })?;
        let scale = a.amax().max(c.amax());
        let tol = 1e-9 * scale;
        let Some(j) = (0..n)
            .rev()
            .find(|&j| owner[j].is_none() && a[j].abs() > tol)
        else {
            let other = (0..n)
                .filter_map(|j| owner[j].filter(|_| a[j].abs() > tol))
                .next()
                .map(|o| constraints[o].0.clone())
                .unwrap_or_default();
            return Err(bad(
                field.clone(),
                name.clone(),
                format!(
                    "is linearly dependent on {other} (and the coordinates before it): every mesh and clearance coordinate must be independent of the others"
                ),
            ));
        };
        owner[j] = Some(ci);
        t.set_row(j, &c.transpose());
        names[j] = name.clone();
        rows.push(j);
    }
    let s = t.clone().try_inverse().ok_or_else(|| {
        bad(
            "params.meshes",
            "singular",
            "the mesh and clearance coordinates are dependent",
        )
    })?;
    let p = &t * &m_inv;

    // springs, dashpots, zero-gap clearances
    let mut ks = DMatrix::zeros(n, n);
    let mut cs = DMatrix::zeros(n, n);
    for sp in &g.springs {
        let v = coord_vec(g, &sp.coordinate);
        ks += &v * v.transpose() * sp.stiffness;
        cs += &v * v.transpose() * sp.damping;
    }
    for (j, cl) in g.clearances.iter().enumerate() {
        let v = coord_vec(g, &cl.coordinate);
        cs += &v * v.transpose() * cl.damping;
        if !gapped.contains(&j) {
            ks += &v * v.transpose() * cl.stiffness;
        }
    }
    if let Some(c) = &g.damping {
        cs += DMatrix::from_fn(n, n, |i, j| c[i][j]);
    }

    let mut meshes = Vec::with_capacity(g.meshes.len());
    let mut clearances = Vec::new();
    let mut clear = Vec::new();
    // engine clearances: the clearance elements first, then the backlashes (the paper's
    // order: bearings, then mesh)
    for (ord, &j) in gapped.iter().enumerate() {
        let cl = &g.clearances[j];
        let idx = rows[g.meshes.len() + ord];
        let gv = coord_vec(g, &cl.coordinate);
        clearances.push(Clearance {
            coord: idx,
            half_gap: 0.5 * (cl.gap.upper + cl.gap.lower),
            center: 0.5 * (cl.gap.upper - cl.gap.lower),
        });
        clear.push(ClearPart {
            idx,
            pg: &p * &gv,
            g: gv,
            k: cl.stiffness,
        });
    }
    let mut periods = 1u64;
    for (k, mesh) in g.meshes.iter().enumerate() {
        let c = constraints[k].1.clone();
        let idx = rows[k];
        let (num, den) = rational(mesh.ratio).ok_or_else(|| {
            bad(
                format!("params.meshes[{k}].ratio"),
                show(mesh.ratio),
                "must be a ratio of small integers p/q (q <= 1000, to 1e-9), so that the system is periodic",
            )
        })?;
        periods = lcm(periods, den);
        if periods > super::wave::MAX_DENOMINATOR {
            return Err(bad(
                format!("params.meshes[{k}].ratio"),
                show(mesh.ratio),
                format!("the common period of the meshes would be {periods} base periods 2 pi / W (at most 1000)"),
            ));
        }
        let wave = Wave::of(mesh.variation.as_ref());
        let kbar = wave.mean();
        let reference = mesh
            .damping
            .reference_mass
            .unwrap_or_else(|| 1.0 / (c.transpose() * &m_inv * &c)[(0, 0)]);
        let damp = match (mesh.damping.zeta, mesh.damping.constant) {
            (Some(z), _) => 2.0 * z * (mesh.stiffness * kbar * reference).sqrt(),
            (None, Some(c)) => c,
            (None, None) => 0.0,
        };
        let clearance = (mesh.backlash.drive + mesh.backlash.coast > 0.0).then(|| {
            clearances.push(Clearance {
                coord: idx,
                half_gap: 0.5 * (mesh.backlash.drive + mesh.backlash.coast),
                center: 0.5 * (mesh.backlash.drive - mesh.backlash.coast),
            });
            clearances.len() - 1
        });
        meshes.push(MeshPart {
            idx,
            pc: &p * &c,
            c,
            k: mesh.stiffness,
            wave,
            freq: (num as f64 / den as f64) * g.omega,
            kbar,
            damp,
            proportional: mesh.damping.law == DampingLaw::Proportional,
            clearance,
        });
    }

    // the stiffness at mean kappa, every clearance closed: no rigid-body mode
    let mut kq = ks.clone();
    for mp in &meshes {
        kq += &mp.c * mp.c.transpose() * (mp.k * mp.kbar);
    }
    for &j in &gapped {
        let v = coord_vec(g, &g.clearances[j].coordinate);
        kq += &v * v.transpose() * g.clearances[j].stiffness;
    }
    let l_inv = chol.l().try_inverse().ok_or_else(|| {
        bad(
            "params.mass",
            "singular",
            "the mass matrix must be invertible",
        )
    })?;
    let sym = &l_inv * &kq * l_inv.transpose();
    let sym = (&sym + sym.transpose()) * 0.5;
    let eig = sym.clone().symmetric_eigen();
    let lmax = eig.eigenvalues.amax();
    let (imin, lmin) = eig
        .eigenvalues
        .iter()
        .copied()
        .enumerate()
        .min_by(|a, b| a.1.total_cmp(&b.1))
        .unwrap_or((0, 0.0));
    if lmin <= 1e-10 * lmax {
        let shape = l_inv.transpose() * eig.eigenvectors.column(imin);
        let big = shape.amax();
        let moving: Vec<&str> = (0..n)
            .filter(|&i| shape[i].abs() > 1e-6 * big)
            .map(|i| g.dofs[i].as_str())
            .collect();
        return Err(bad(
            "params",
            format!("a rigid-body mode in {}", moving.join(", ")),
            "the stiffness at mean mesh stiffness with every clearance closed is singular, so periodic orbits are not isolated: ground the shafts (a spring to ground) or write relative coordinates",
        ));
    }
    if let Some(ratios) = &g.modal_damping {
        // C = M Phi diag(2 zeta_i w_i) Phi^T M with Phi = L^-T V (M-orthonormal modes)
        let mut order: Vec<usize> = (0..n).collect();
        order.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
        let phi = l_inv.transpose() * &eig.eigenvectors;
        for (mode, &i) in order.iter().enumerate() {
            let w = eig.eigenvalues[i].max(0.0).sqrt();
            let v = &m * phi.column(i);
            cs += &v * v.transpose() * (2.0 * ratios[mode] * w);
        }
    }

    let mut f0 = DVector::zeros(n);
    for (name, load) in &g.loads {
        if let Some(i) = g.dofs.iter().position(|d| d == name) {
            f0[i] += load.constant;
        }
    }
    let a_k = -(&p * &ks * &s);
    let a_c = -(&p * &cs * &s);

    // forcing oscillators keyed by their frequency over W as a reduced fraction
    let mut keys: Vec<(u64, u64)> = Vec::new();
    let mut osc: Vec<Osc> = Vec::new();
    let mut slot = |key: (u64, u64), freq: f64, osc: &mut Vec<Osc>| {
        let g = super::wave::gcd(key.0, key.1);
        let key = (key.0 / g, key.1 / g);
        match keys.iter().position(|k| *k == key) {
            Some(i) => i,
            None => {
                keys.push(key);
                osc.push(Osc {
                    freq,
                    cos: DVector::zeros(n),
                    sin: DVector::zeros(n),
                });
                osc.len() - 1
            }
        }
    };
    for (k, mesh) in g.meshes.iter().enumerate() {
        let (num, den) = rational(mesh.ratio).unwrap_or((1, 1));
        let mp = &meshes[k];
        for (r, h) in mesh.te.iter().enumerate() {
            if h.amplitude == 0.0 {
                continue;
            }
            let r1 = (r + 1) as u64;
            let f = (r + 1) as f64 * mp.freq;
            let o = slot((r1 * num, den), f, &mut osc);
            let (a, ph) = (h.amplitude, h.phase);
            // E = a cos(f t + ph) e_idx: cos part a cos ph, sin part -a sin ph;
            // E' cos part -a f sin ph, sin part -a f cos ph
            let parts = [
                (a * ph.cos(), -a * f * ph.sin()),
                (-a * ph.sin(), -a * f * ph.cos()),
            ];
            for (side, (e, de)) in parts.into_iter().enumerate() {
                let col = if side == 0 {
                    &mut osc[o].cos
                } else {
                    &mut osc[o].sin
                };
                col[mp.idx] += f * f * e;
                *col += a_k.column(mp.idx) * e + a_c.column(mp.idx) * de;
            }
        }
    }
    for (name, load) in &g.loads {
        let Some(i) = g.dofs.iter().position(|d| d == name) else {
            continue;
        };
        for (r, h) in load.harmonics.iter().enumerate() {
            if h.amplitude == 0.0 {
                continue;
            }
            let o = slot(((r + 1) as u64, 1), (r + 1) as f64 * g.omega, &mut osc);
            osc[o].cos += p.column(i) * (h.amplitude * h.phase.cos());
            osc[o].sin -= p.column(i) * (h.amplitude * h.phase.sin());
        }
    }
    osc.retain(|o| o.cos.iter().chain(o.sin.iter()).any(|v| *v != 0.0));
    Ok(Built {
        n,
        names,
        m,
        p,
        a_k,
        a_c,
        ks,
        cs,
        s,
        f0,
        meshes,
        clear,
        clearances,
        osc,
        periods,
    })
}
