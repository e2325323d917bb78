//! The general form `M q'' + C(t) q' + K(t) f(q) = F(t)` (eq. 3a) as a
//! [`PwlSystem`]: the 1-DOF gear pair (eq. 4–6, 12, 13) and the 3-DOF geared
//! rotor-bearing system.
//!
//! The stiffness is `K(t) = K0 + kappa(t) K1` (K1 holds the mesh column), the damping
//! `C_s(t) = C0 + c_s(t) C1` with `c_s = 1` for constant mesh damping and
//! `c_s = kappa(t) [mesh in contact]` for eq. (12). The augmented state is
//! `z = [q; q'; 1; cos W t, sin W t, cos 2Wt, ...; cos W_T t, sin W_T t, ...]`.

use crate::params::{MeshDamping, Params};
use crate::ModelError;
use geardyn_flow::{state_of, Clearance, PwlSystem, Region, FREE};
use nalgebra::{DMatrix, DVector};
use std::sync::OnceLock;

/// One of the paper's two models ready to integrate.
#[derive(Debug, Clone)]
pub struct PaperSystem {
    params: Params,
    n: usize,
    mesh: usize,
    m_inv: DMatrix<f64>,
    k0: DMatrix<f64>,
    k1: DMatrix<f64>,
    c0: DMatrix<f64>,
    c1: DMatrix<f64>,
    f0: DVector<f64>,
    /// (frequency, amplitude cos-part, sin-part) of each forcing oscillator on the mesh row
    osc: Vec<(f64, f64, f64)>,
    stiff: Vec<(f64, f64)>,
    clearances: Vec<Clearance>,
    mesh_clearance: Option<usize>,
    dim: usize,
    max_freq: f64,
    /// Each region's split `A_s(kappa) = A0 + kappa A1` (`matrix_at` at 0 and its slope),
    /// computed on first use: every matrix of the region is then one `axpy`.
    split: Vec<OnceLock<(DMatrix<f64>, DMatrix<f64>)>>,
}

impl PaperSystem {
    /// Build the system of validated parameters.
    ///
    /// # Errors
    /// [`ModelError::InvalidField`] from validation.
    pub fn new(params: &Params) -> Result<Self, ModelError> {
        params.validate()?;
        let m = &params.mesh;
        let w = m.omega;
        let (n, mesh) = if params.bearings.is_some() {
            (3, 2)
        } else {
            (1, 0)
        };
        let mut mass = DMatrix::identity(n, n);
        let mut k0 = DMatrix::zeros(n, n);
        let mut k1 = DMatrix::zeros(n, n);
        let mut c0 = DMatrix::zeros(n, n);
        let mut c1 = DMatrix::zeros(n, n);
        let mut f0 = DVector::zeros(n);
        let mut clearances = Vec::new();
        c1[(mesh, mesh)] = 2.0 * m.zeta;
        k1[(mesh, mesh)] = 1.0;
        f0[mesh] = m.fm;
        let mut osc = Vec::new();
        for (r, (a, ph)) in params.forcing_harmonics().enumerate() {
            let rw = (r + 1) as f64 * w;
            if a != 0.0 {
                osc.push((rw, a * rw * rw * ph.cos(), -a * rw * rw * ph.sin()));
            }
        }
        if let Some(br) = &params.bearings {
            // eq. (3a): mass row 3 is (-1, 1, 1)
            mass[(2, 0)] = -1.0;
            mass[(2, 1)] = 1.0;
            c0[(0, 0)] = 2.0 * br.zeta11;
            c0[(1, 1)] = 2.0 * br.zeta22;
            c1[(0, 2)] = 2.0 * br.zeta13;
            c1[(1, 2)] = -2.0 * br.zeta23;
            k0[(0, 0)] = br.kappa11;
            k0[(1, 1)] = br.kappa22;
            k1[(0, 2)] = br.kappa13;
            k1[(1, 2)] = -br.kappa23;
            f0[0] = -br.fb1;
            f0[1] = br.fb2;
            for (coord, b) in [(0, br.bb1), (1, br.bb2)] {
                if b > 0.0 {
                    clearances.push(Clearance::symmetric(coord, b));
                }
            }
            for (r, a) in br.fat.iter().enumerate() {
                let ph = br.fat_phases.get(r).copied().unwrap_or(0.0);
                if *a != 0.0 {
                    osc.push(((r + 1) as f64 * br.omega_t, a * ph.cos(), -a * ph.sin()));
                }
            }
        }
        let mesh_clearance = (m.b > 0.0).then(|| {
            clearances.push(Clearance::symmetric(mesh, m.b));
            clearances.len() - 1
        });
        let m_inv = mass
            .try_inverse()
            .expect("the mass matrix of eq. (3a) is invertible");
        let stiff: Vec<(f64, f64)> = params.stiffness_harmonics().collect();
        let swing: f64 = stiff.iter().map(|(e, _)| e.abs()).sum();
        let kmax = &m_inv * (&k0 + &k1 * (1.0 + swing));
        let natural = kmax
            .row_iter()
            .map(|r| r.iter().map(|x| x.abs()).sum::<f64>())
            .fold(0.0, f64::max)
            .sqrt();
        let forcing = osc.iter().map(|o| o.0).fold(0.0, f64::max);
        let harmonics = stiff
            .iter()
            .enumerate()
            .filter(|(_, (e, _))| *e != 0.0)
            .map(|(i, _)| (i + 1) as f64 * w);
        let max_freq = harmonics.fold(natural.max(forcing).max(w), f64::max);
        let dim = 2 * n + 1 + 2 * osc.len();
        let regions = 3usize.pow(clearances.len() as u32);
        Ok(Self {
            params: params.clone(),
            n,
            mesh,
            m_inv,
            k0,
            k1,
            c0,
            c1,
            f0,
            osc,
            stiff,
            clearances,
            mesh_clearance,
            dim,
            max_freq,
            split: (0..regions).map(|_| OnceLock::new()).collect(),
        })
    }

    /// The split `(A0, A1)` of `region` (see the field).
    fn split(&self, region: Region) -> &(DMatrix<f64>, DMatrix<f64>) {
        self.split[region].get_or_init(|| {
            let (mut a0, mut a1) = (
                DMatrix::zeros(self.dim, self.dim),
                DMatrix::zeros(self.dim, self.dim),
            );
            self.matrix_at(region, 0.0, &mut a0);
            self.matrix_at(region, 1.0, &mut a1);
            a1 -= &a0;
            (a0, a1)
        })
    }

    /// The parameters.
    pub fn params(&self) -> &Params {
        &self.params
    }

    /// Degrees of freedom (1 or 3).
    pub fn dof(&self) -> usize {
        self.n
    }

    /// Index of the mesh coordinate `p` in `q`.
    pub fn mesh_coord(&self) -> usize {
        self.mesh
    }

    /// Index of the backlash in [`PwlSystem::clearances`], if there is backlash.
    pub fn mesh_clearance(&self) -> Option<usize> {
        self.mesh_clearance
    }

    /// `kappa(t)`.
    pub fn kappa(&self, t: f64) -> f64 {
        let w = self.params.mesh.omega;
        1.0 + self
            .stiff
            .iter()
            .enumerate()
            .map(|(i, (e, ph))| e * ((i + 1) as f64 * w * t + ph).cos())
            .sum::<f64>()
    }

    /// The dead-zone function `f_h(p)` of the mesh.
    pub fn mesh_deflection(&self, p: f64) -> f64 {
        dead_zone(p, self.params.mesh.b)
    }

    /// Elastic mesh force `kappa(t) f_h(p)` (the dynamic factor is its maximum over F_m).
    pub fn mesh_force(&self, t: f64, q: &[f64]) -> f64 {
        self.kappa(t) * self.mesh_deflection(q[self.mesh])
    }

    /// Static equilibrium at mean stiffness, all clearances closed on the loaded side,
    /// at rest: a starting point for sweeps.
    pub fn static_state(&self) -> Vec<f64> {
        let k = &self.k0 + &self.k1;
        let y = k
            .lu()
            .solve(&self.f0)
            .unwrap_or_else(|| DVector::zeros(self.n));
        let mut x = vec![0.0; 2 * self.n];
        for i in 0..self.n {
            x[i] = y[i];
        }
        for c in &self.clearances {
            let v = y[c.coord];
            x[c.coord] = v + c.half_gap * v.signum() * (v != 0.0) as i32 as f64;
        }
        x
    }

    /// The undamped LTI natural frequencies at mean stiffness, all clearances closed:
    /// `sqrt` of the eigenvalues of `M^-1 (K0 + K1)`, ascending.
    pub fn natural_frequencies(&self) -> Vec<f64> {
        let a = &self.m_inv * (&self.k0 + &self.k1);
        let mut w: Vec<f64> = a
            .complex_eigenvalues()
            .iter()
            .map(|l| l.re.max(0.0).sqrt())
            .collect();
        w.sort_by(f64::total_cmp);
        w
    }

    /// The time-invariant matrices `(M^-1, K0 + K1, C0 + C1)` at mean stiffness.
    pub fn lti_matrices(&self) -> (DMatrix<f64>, DMatrix<f64>, DMatrix<f64>) {
        (self.m_inv.clone(), &self.k0 + &self.k1, &self.c0 + &self.c1)
    }

    /// `A_s` at the stiffness value `kap` (the matrix is affine in it).
    fn matrix_at(&self, region: Region, kap: f64, a: &mut DMatrix<f64>) {
        let n = self.n;
        a.fill(0.0);
        // D_s (contact indicator) and d_s (offset) per coordinate
        let mut contact = [1.0; 3];
        let mut offset = [0.0; 3];
        for (j, c) in self.clearances.iter().enumerate() {
            let s = state_of(region, j);
            contact[c.coord] = if s == FREE { 0.0 } else { 1.0 };
            offset[c.coord] = s as f64 * c.half_gap;
        }
        let mesh_damp = match self.params.mesh.mesh_damping {
            MeshDamping::Constant => 1.0,
            MeshDamping::TimeVarying => kap * contact[self.mesh],
        };
        for i in 0..n {
            a[(i, n + i)] = 1.0;
        }
        // q'' = M^-1 [F - C q' - K (D q - d)]
        for i in 0..n {
            let mut rhs_const = 0.0;
            for k in 0..n {
                let mi = self.m_inv[(i, k)];
                if mi == 0.0 {
                    continue;
                }
                rhs_const += mi * self.f0[k];
                for j in 0..n {
                    let kkj = self.k0[(k, j)] + kap * self.k1[(k, j)];
                    let ckj = self.c0[(k, j)] + mesh_damp * self.c1[(k, j)];
                    a[(n + i, j)] -= mi * kkj * contact[j];
                    a[(n + i, n + j)] -= mi * ckj;
                    rhs_const += mi * kkj * offset[j];
                }
            }
            a[(n + i, 2 * n)] = rhs_const;
            for (o, &(_, ac, as_)) in self.osc.iter().enumerate() {
                let mi = self.m_inv[(i, self.mesh)];
                a[(n + i, 2 * n + 1 + 2 * o)] = mi * ac;
                a[(n + i, 2 * n + 2 + 2 * o)] = mi * as_;
            }
        }
        for (o, &(f, _, _)) in self.osc.iter().enumerate() {
            let (c, s) = (2 * n + 1 + 2 * o, 2 * n + 2 + 2 * o);
            a[(c, s)] = -f;
            a[(s, c)] = f;
        }
    }
}

/// `f(q)` of eq. (2g, h) with half clearance `b` (the identity for `b = 0`).
pub fn dead_zone(q: f64, b: f64) -> f64 {
    if q > b {
        q - b
    } else if q < -b {
        q + b
    } else {
        0.0
    }
}

impl PwlSystem for PaperSystem {
    fn dim(&self) -> usize {
        self.dim
    }
    fn n_phys(&self) -> usize {
        2 * self.n
    }
    fn period(&self) -> f64 {
        2.0 * std::f64::consts::PI / self.params.mesh.omega
    }
    fn clearances(&self) -> &[Clearance] {
        &self.clearances
    }
    fn matrix(&self, region: Region, t: f64, a: &mut DMatrix<f64>) {
        let (a0, a1) = self.split(region);
        let k = self.kappa(t);
        a.zip_zip_apply(a0, a1, |x, x0, x1| *x = x0 + k * x1);
    }
    fn affine_parts(&self, region: Region, a0: &mut DMatrix<f64>, a1: &mut DMatrix<f64>) -> bool {
        // every kappa-dependent term (stiffness, eq. (12) damping, offsets) is linear in kappa
        let (s0, s1) = self.split(region);
        a0.copy_from(s0);
        a1.copy_from(s1);
        true
    }
    fn affine_coefficient(&self, t: f64) -> f64 {
        self.kappa(t)
    }
    fn affine_coefficient_taylor(&self, t: f64, h: f64, out: &mut [f64]) -> bool {
        // kappa = 1 + sum_r e_r cos(r W t + ph_r): the j-th derivative of a cosine is the
        // cosine advanced by j quarter turns
        let w = self.params.mesh.omega;
        out.fill(0.0);
        if let Some(o) = out.first_mut() {
            *o = 1.0;
        }
        for (i, (e, ph)) in self.stiff.iter().enumerate() {
            let f = (i + 1) as f64 * w;
            let (sn, cs) = (f * t + ph).sin_cos();
            let quarter = [cs, -sn, -cs, sn];
            let mut scale = *e;
            for (j, o) in out.iter_mut().enumerate() {
                *o += scale * quarter[j % 4];
                scale *= f * h / (j + 1) as f64;
            }
        }
        true
    }
    fn set_aux(&self, t: f64, z: &mut DVector<f64>) {
        let n = self.n;
        z[2 * n] = 1.0;
        for (o, &(f, _, _)) in self.osc.iter().enumerate() {
            z[2 * n + 1 + 2 * o] = (f * t).cos();
            z[2 * n + 2 + 2 * o] = (f * t).sin();
        }
    }
    fn max_frequency(&self) -> f64 {
        self.max_freq
    }
    fn is_time_invariant(&self) -> bool {
        self.stiff.iter().all(|(e, _)| *e == 0.0)
    }
}
