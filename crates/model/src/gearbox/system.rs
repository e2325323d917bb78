//! [`GearboxSystem`]: a [`Gearbox`] as a [`PwlSystem`].

use super::build::{build, Built};
use super::{Gearbox, Scales};
use crate::ModelError;
use geardyn_flow::{state_of, Clearance, PwlSystem, Region, BACK, DRIVE, FREE};
use nalgebra::{DMatrix, DVector};
use std::f64::consts::PI;
use std::sync::OnceLock;

/// A user-defined geared system ready to integrate.
///
/// The engine state is `z = [y; y'; 1; cos f_1 t, sin f_1 t, ...]` with `y = T q` the
/// engine coordinates ([`GearboxSystem::coordinate_names`]): the DOFs, with the row of
/// one DOF per mesh (and per clearance element with a gap) replaced by that element's
/// coordinate. In a region `A_s(t) = A0_s + sum_k kappa_k(t) A_k,s` over the meshes
/// whose stiffness varies.
#[derive(Debug)]
pub struct GearboxSystem {
    gearbox: Gearbox,
    scales: Option<Scales>,
    b: Built,
    dim: usize,
    max_freq: f64,
    period: f64,
    /// Meshes whose `kappa` varies in time.
    varying: Vec<usize>,
    /// The meshes split out of `A0` (the varying ones, or mesh 0 when none varies).
    split_meshes: Vec<usize>,
    /// Per region: `A0`, then one slope per split mesh, computed on first use.
    split: Vec<OnceLock<Vec<DMatrix<f64>>>>,
}

impl Clone for GearboxSystem {
    fn clone(&self) -> Self {
        Self {
            gearbox: self.gearbox.clone(),
            scales: self.scales,
            b: self.b.clone(),
            dim: self.dim,
            max_freq: self.max_freq,
            period: self.period,
            varying: self.varying.clone(),
            split_meshes: self.split_meshes.clone(),
            split: self.split.clone(),
        }
    }
}

impl GearboxSystem {
    /// Build the system of a gearbox (validated first; one in physical units is
    /// converted to dimensionless first, see [`GearboxSystem::scales`]).
    ///
    /// # Errors
    /// [`ModelError::InvalidField`] from [`Gearbox::validate`].
    pub fn new(g: &Gearbox) -> Result<Self, ModelError> {
        let (g, scales) = g.to_dimensionless()?;
        let g = &g;
        super::validate::fields(g)?;
        let b = build(g)?;
        let n = b.n;
        let dim = 2 * n + 1 + 2 * b.osc.len();
        let varying: Vec<usize> = (0..b.meshes.len())
            .filter(|&k| b.meshes[k].wave.varies())
            .collect();
        let split_meshes = if varying.is_empty() {
            vec![0]
        } else {
            varying.clone()
        };
        // the fastest free oscillation is bounded by the row norm of M^-1 K at the
        // largest stiffness
        let mut kmax = -b.a_k.clone();
        for mp in &b.meshes {
            kmax += &mp.pc
                * DMatrix::from_fn(1, n, |_, j| {
                    if j == mp.idx {
                        mp.k * mp.wave.max()
                    } else {
                        0.0
                    }
                });
        }
        for cp in &b.clear {
            kmax += &cp.pg * DMatrix::from_fn(1, n, |_, j| if j == cp.idx { cp.k } else { 0.0 });
        }
        let natural = kmax
            .row_iter()
            .map(|r| r.iter().map(|x| x.abs()).sum::<f64>())
            .fold(0.0, f64::max)
            .sqrt();
        let forcing = b.osc.iter().map(|o| o.freq).fold(0.0, f64::max);
        let stiff = b
            .meshes
            .iter()
            .map(|m| m.freq * m.wave.top_harmonic() as f64)
            .fold(0.0, f64::max);
        let max_freq = natural.max(forcing).max(stiff).max(g.omega);
        let period = 2.0 * PI * b.periods as f64 / g.omega;
        let regions = 3usize.pow(b.clearances.len() as u32);
        Ok(Self {
            gearbox: g.clone(),
            scales,
            dim,
            max_freq,
            period,
            varying,
            split_meshes,
            split: (0..regions).map(|_| OnceLock::new()).collect(),
            b,
        })
    }

    /// The (dimensionless) gearbox it integrates.
    pub fn gearbox(&self) -> &Gearbox {
        &self.gearbox
    }

    /// The scales of the conversion when the gearbox was given in physical units.
    pub fn scales(&self) -> Option<Scales> {
        self.scales
    }

    /// Positions in the engine state.
    pub fn dof(&self) -> usize {
        self.b.n
    }

    /// The name of each engine position coordinate: a DOF, or the mesh or clearance
    /// element whose coordinate replaced it.
    pub fn coordinate_names(&self) -> Vec<String> {
        self.b.names.clone()
    }

    /// Number of meshes.
    pub fn n_meshes(&self) -> usize {
        self.b.meshes.len()
    }

    /// Engine position index of mesh `k`'s coordinate (mesh 0 is the one the analyses
    /// report).
    pub fn mesh_coord(&self, k: usize) -> usize {
        self.b.meshes[k].idx
    }

    /// Index in [`PwlSystem::clearances`] of mesh `k`'s backlash, if it has one.
    pub fn mesh_clearance(&self, k: usize) -> Option<usize> {
        self.b.meshes[k].clearance
    }

    /// The mesh angle `ratio_k W t` of mesh `k`.
    fn angle(&self, k: usize, t: f64) -> f64 {
        self.b.meshes[k].freq * t
    }

    /// `kappa_k(t)` of mesh `k` (its stiffness is `k_k kappa_k(t)`).
    pub fn kappa(&self, k: usize, t: f64) -> f64 {
        self.b.meshes[k].wave.at(self.angle(k, t))
    }

    /// The mesh's dead zone `f(p)` (boundaries `drive`, `-coast`).
    pub fn mesh_deflection(&self, k: usize, p: f64) -> f64 {
        match self.b.meshes[k].clearance {
            None => p,
            Some(j) => {
                let c = &self.b.clearances[j];
                if p > c.upper() {
                    p - c.upper()
                } else if p < c.lower() {
                    p - c.lower()
                } else {
                    0.0
                }
            }
        }
    }

    /// Elastic force `k_k kappa_k(t) f(p_k)` of mesh `k` (the dynamic factor numerator).
    pub fn mesh_force(&self, k: usize, t: f64, q: &[f64]) -> f64 {
        let mp = &self.b.meshes[k];
        mp.k * self.kappa(k, t) * self.mesh_deflection(k, q[mp.idx])
    }

    /// The static elastic deflections of every mesh and clearance coordinate (loaded
    /// sides closed, mean stiffness), and the engine positions.
    fn statics(&self) -> (DVector<f64>, Vec<f64>) {
        let b = &self.b;
        let n = b.n;
        // y solves (K S + sum elem e_idx^T) y = F0 + sum elem d with d the loaded side
        let mut offsets: Vec<f64> = b.clearances.iter().map(|c| c.center).collect();
        let mut y = DVector::zeros(n);
        for _ in 0..(2 * b.clearances.len() + 2) {
            let mut k = b.ks.clone() * &b.s;
            let mut rhs = b.f0.clone();
            for mp in &b.meshes {
                let kk = mp.k * mp.kbar;
                let d = mp.clearance.map_or(0.0, |j| offsets[j]);
                for i in 0..n {
                    k[(i, mp.idx)] += mp.c[i] * kk;
                    rhs[i] += mp.c[i] * kk * d;
                }
            }
            for (j, cp) in b.clear.iter().enumerate() {
                for i in 0..n {
                    k[(i, cp.idx)] += cp.g[i] * cp.k;
                    rhs[i] += cp.g[i] * cp.k * offsets[j];
                }
            }
            y = k.lu().solve(&rhs).unwrap_or_else(|| DVector::zeros(n));
            // the loaded side is the sign of the elastic deflection from the centre
            let mut changed = false;
            for (j, c) in b.clearances.iter().enumerate() {
                let delta = y[c.coord] - offsets[j];
                let side = if delta > 0.0 {
                    c.upper()
                } else if delta < 0.0 {
                    c.lower()
                } else {
                    offsets[j]
                };
                if side != offsets[j] {
                    offsets[j] = side;
                    changed = true;
                }
            }
            if !changed {
                break;
            }
        }
        let mut x = vec![0.0; 2 * n];
        x[..n].copy_from_slice(y.as_slice());
        let mut delta = y.clone();
        for (j, c) in b.clearances.iter().enumerate() {
            delta[c.coord] = y[c.coord] - offsets[j];
        }
        (delta, x)
    }

    /// Static equilibrium at mean stiffness with the loaded side of every clearance
    /// closed, at rest: the engine state `x` (positions, then zero velocities).
    pub fn static_state(&self) -> Vec<f64> {
        self.statics().1
    }

    /// The static (mean-load) elastic force of mesh `k`: `k_k mean(kappa_k)` times its
    /// static deflection (the dynamic factor denominator; `F_m` of the paper).
    pub fn mean_mesh_force(&self, k: usize) -> f64 {
        let mp = &self.b.meshes[k];
        mp.k * mp.kbar * self.statics().0[mp.idx]
    }

    /// `K` of the DOFs at mean stiffness with every clearance closed.
    fn stiffness_closed(&self) -> DMatrix<f64> {
        let b = &self.b;
        let mut kq = b.ks.clone();
        for mp in &b.meshes {
            kq += &mp.c * mp.c.transpose() * (mp.k * mp.kbar);
        }
        for cp in &b.clear {
            kq += &cp.g * cp.g.transpose() * cp.k;
        }
        kq
    }

    /// The undamped natural frequencies at mean stiffness, every clearance closed,
    /// ascending.
    pub fn natural_frequencies(&self) -> Vec<f64> {
        let Some(chol) = self.b.m.clone().cholesky() else {
            return Vec::new();
        };
        let Some(l_inv) = chol.l().try_inverse() else {
            return Vec::new();
        };
        let a = &l_inv * self.stiffness_closed() * l_inv.transpose();
        let a = (&a + a.transpose()) * 0.5;
        let mut w: Vec<f64> = a
            .symmetric_eigenvalues()
            .iter()
            .map(|l| l.max(0.0).sqrt())
            .collect();
        w.sort_by(f64::total_cmp);
        w
    }

    /// `(M_y^-1, K_y, C_y)` of the engine coordinates at mean stiffness, clearances
    /// closed: `y'' = M_y^-1 (F - K_y y - C_y y')` with `M_y^-1 = T M^-1`,
    /// `K_y = K S`, `C_y = C S` (DOF-space forces of the engine coordinates).
    pub fn lti_matrices(&self) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
        let b = &self.b;
        let k = self.stiffness_closed() * &b.s;
        let mut c = &b.cs * &b.s;
        for mp in &b.meshes {
            for i in 0..b.n {
                c[(i, mp.idx)] += mp.c[i] * mp.damp;
            }
        }
        (b.p.clone(), k, c)
    }

    /// `A_s` with the given `kappa` of every mesh.
    fn matrix_at(&self, region: Region, kappa: &[f64], a: &mut DMatrix<f64>) {
        let b = &self.b;
        let n = b.n;
        a.fill(0.0);
        for i in 0..n {
            a[(i, n + i)] = 1.0;
        }
        a.view_mut((n, 0), (n, n)).copy_from(&b.a_k);
        a.view_mut((n, n), (n, n)).copy_from(&b.a_c);
        for i in 0..n {
            a[(n + i, 2 * n)] = b.p.row(i).dot(&b.f0.transpose());
        }
        let side = |j: Option<usize>| -> (f64, f64) {
            match j {
                None => (1.0, 0.0),
                Some(j) => {
                    let c = &b.clearances[j];
                    match state_of(region, j) {
                        FREE => (0.0, 0.0),
                        DRIVE => (1.0, c.upper()),
                        BACK => (1.0, c.lower()),
                        _ => (1.0, 0.0),
                    }
                }
            }
        };
        for (k, mp) in b.meshes.iter().enumerate() {
            let (contact, d) = side(mp.clearance);
            let stiff = mp.k * kappa[k] * contact;
            let damp = if mp.proportional {
                mp.damp * kappa[k] / mp.kbar * contact
            } else {
                mp.damp
            };
            for i in 0..n {
                a[(n + i, mp.idx)] -= mp.pc[i] * stiff;
                a[(n + i, 2 * n)] += mp.pc[i] * stiff * d;
                a[(n + i, n + mp.idx)] -= mp.pc[i] * damp;
            }
        }
        for (j, cp) in b.clear.iter().enumerate() {
            let (contact, d) = side(Some(j));
            for i in 0..n {
                a[(n + i, cp.idx)] -= cp.pg[i] * cp.k * contact;
                a[(n + i, 2 * n)] += cp.pg[i] * cp.k * contact * d;
            }
        }
        for (o, osc) in b.osc.iter().enumerate() {
            let (c, s) = (2 * n + 1 + 2 * o, 2 * n + 2 + 2 * o);
            for i in 0..n {
                a[(n + i, c)] = osc.cos[i];
                a[(n + i, s)] = osc.sin[i];
            }
            a[(c, s)] = -osc.freq;
            a[(s, c)] = osc.freq;
        }
    }

    fn split(&self, region: Region) -> &[DMatrix<f64>] {
        self.split[region].get_or_init(|| {
            let mut kappa: Vec<f64> = self.b.meshes.iter().map(|m| m.wave.at(0.0)).collect();
            for &k in &self.split_meshes {
                kappa[k] = 0.0;
            }
            let mut a0 = DMatrix::zeros(self.dim, self.dim);
            self.matrix_at(region, &kappa, &mut a0);
            let mut out = vec![a0];
            for &k in &self.split_meshes {
                kappa[k] = 1.0;
                let mut a1 = DMatrix::zeros(self.dim, self.dim);
                self.matrix_at(region, &kappa, &mut a1);
                a1 -= &out[0];
                kappa[k] = 0.0;
                out.push(a1);
            }
            out
        })
    }
}

impl PwlSystem for GearboxSystem {
    fn dim(&self) -> usize {
        self.dim
    }
    fn n_phys(&self) -> usize {
        2 * self.b.n
    }
    fn period(&self) -> f64 {
        self.period
    }
    fn clearances(&self) -> &[Clearance] {
        &self.b.clearances
    }
    fn matrix(&self, region: Region, t: f64, a: &mut DMatrix<f64>) {
        let parts = self.split(region);
        a.copy_from(&parts[0]);
        for (i, &k) in self.split_meshes.iter().enumerate() {
            let kap = self.kappa(k, t);
            a.zip_apply(&parts[i + 1], |x, y| *x += kap * y);
        }
    }
    fn affine_parts(&self, region: Region, a0: &mut DMatrix<f64>, a1: &mut DMatrix<f64>) -> bool {
        if self.split_meshes.len() != 1 {
            return false;
        }
        let parts = self.split(region);
        a0.copy_from(&parts[0]);
        a1.copy_from(&parts[1]);
        true
    }
    fn affine_coefficient(&self, t: f64) -> f64 {
        match self.split_meshes.as_slice() {
            [k] => self.kappa(*k, t),
            _ => 0.0,
        }
    }
    fn set_aux(&self, t: f64, z: &mut DVector<f64>) {
        let n = self.b.n;
        z[2 * n] = 1.0;
        for (o, osc) in self.b.osc.iter().enumerate() {
            z[2 * n + 1 + 2 * o] = (osc.freq * t).cos();
            z[2 * n + 2 + 2 * o] = (osc.freq * t).sin();
        }
    }
    fn max_frequency(&self) -> f64 {
        self.max_freq
    }
    fn is_time_invariant(&self) -> bool {
        self.varying.is_empty()
    }
    fn breakpoints(&self) -> Vec<f64> {
        let mut out = Vec::new();
        for mp in &self.b.meshes {
            let kinks = mp.wave.kinks();
            if kinks.is_empty() {
                continue;
            }
            let cycles = (mp.freq * self.period / (2.0 * PI)).round() as u64;
            for c in 0..cycles {
                for th in &kinks {
                    let t = (th + 2.0 * PI * c as f64) / mp.freq;
                    if t >= 0.0 && t < self.period {
                        out.push(t);
                    }
                }
            }
        }
        out.sort_by(f64::total_cmp);
        let tol = 1e-12 * self.period;
        let mut uniq: Vec<f64> = Vec::with_capacity(out.len());
        for t in out {
            if uniq.last().is_none_or(|l| t - l > tol) {
                uniq.push(t);
            }
        }
        if let (Some(&first), Some(&last)) = (uniq.first(), uniq.last()) {
            // a kink just below the period is the one at 0
            if uniq.len() > 1 && self.period - last <= tol && first <= tol {
                uniq.pop();
            }
        }
        uniq
    }
}
