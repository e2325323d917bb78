//! A brute-force reference for gearbox cases, written from the case format alone (it
//! shares no code with `geardyn_model::gearbox` beyond the parsed structs): fixed RK4
//! steps on `M q'' = F(t, q, q')` in the user's own coordinates `q`, the dead zone of
//! every mesh and clearance evaluated directly (frozen per step to the branch of the
//! step's start), region changes located by bisection on the step length, and steps cut
//! at every jump or kink of a rectangular or tabulated mesh stiffness.

#![allow(dead_code)]

use geardyn_model::gearbox::{DampingLaw, Gearbox, Mass, Variation};
use nalgebra::{DMatrix, DVector};
use std::f64::consts::PI;

/// One dead-zone element: its coordinate over the DOFs, the dead zone `[lo, hi]`.
#[derive(Debug, Clone)]
struct Zone {
    lo: f64,
    hi: f64,
}

/// The reference system.
pub struct Reference {
    pub g: Gearbox,
    n: usize,
    m_inv: DMatrix<f64>,
    ks: DMatrix<f64>,
    cs: DMatrix<f64>,
    f0: DVector<f64>,
    /// mesh: coefficient vector, stiffness, dashpot at mean, mean kappa, zone
    mesh_c: Vec<DVector<f64>>,
    mesh_damp: Vec<f64>,
    mesh_kbar: Vec<f64>,
    mesh_zone: Vec<Option<Zone>>,
    clr_c: Vec<DVector<f64>>,
    clr_zone: Vec<Zone>,
}

/// Contact state of each dead zone: -1 back, 0 free, 1 drive.
pub type State = Vec<i8>;

fn vec_of(g: &Gearbox, c: &std::collections::BTreeMap<String, f64>) -> DVector<f64> {
    DVector::from_iterator(
        g.dofs.len(),
        g.dofs.iter().map(|d| c.get(d).copied().unwrap_or(0.0)),
    )
}

/// `kappa` of a mesh at mesh angle `theta`, from the format's definitions.
pub fn kappa_of(v: Option<&Variation>, theta: f64) -> f64 {
    match v {
        None => 1.0,
        Some(Variation::Fourier(f)) => {
            let mut k = 1.0;
            for (i, r) in f.ratios.iter().enumerate() {
                let ph = f.phases.get(i).copied().unwrap_or(PI);
                k += f.eps * r * ((i + 1) as f64 * theta + ph).cos();
            }
            k
        }
        Some(Variation::ContactRatio(c)) => {
            let s = ((theta + c.phase) / (2.0 * PI)).rem_euclid(1.0);
            if s < c.ratio - c.ratio.floor() {
                c.high
            } else {
                c.low
            }
        }
        Some(Variation::Table(t)) => {
            let s = ((theta + t.phase) / (2.0 * PI)).rem_euclid(1.0);
            let n = t.position.len();
            let mut i = 0;
            while i + 1 < n && t.position[i + 1] <= s {
                i += 1;
            }
            let (s1, v1) = if i + 1 < n {
                (t.position[i + 1], t.value[i + 1])
            } else {
                (1.0, t.value[0])
            };
            t.value[i] + (v1 - t.value[i]) * (s - t.position[i]) / (s1 - t.position[i])
        }
    }
}

/// The mean of `kappa` over a cycle, from the format's definitions: 1 for Fourier, the
/// time-weighted levels of the rectangular waveform, the trapezoid sum of a table.
fn mean_kappa(v: Option<&Variation>) -> f64 {
    match v {
        None | Some(Variation::Fourier(_)) => 1.0,
        Some(Variation::ContactRatio(c)) => {
            let d = c.ratio - c.ratio.floor();
            c.high * d + c.low * (1.0 - d)
        }
        Some(Variation::Table(t)) => {
            let n = t.position.len();
            (0..n)
                .map(|i| {
                    let (s1, v1) = if i + 1 < n {
                        (t.position[i + 1], t.value[i + 1])
                    } else {
                        (1.0, t.value[0])
                    };
                    0.5 * (t.value[i] + v1) * (s1 - t.position[i])
                })
                .sum()
        }
    }
}

impl Reference {
    pub fn new(g: &Gearbox) -> Self {
        let n = g.dofs.len();
        let m = match &g.mass {
            Mass::Diagonal(d) => DMatrix::from_diagonal(&DVector::from_column_slice(d)),
            Mass::Full(r) => DMatrix::from_fn(n, n, |i, j| r[i][j]),
        };
        let m_inv = m.try_inverse().unwrap();
        let mut ks = DMatrix::zeros(n, n);
        let mut cs = DMatrix::zeros(n, n);
        for s in &g.springs {
            let v = vec_of(g, &s.coordinate);
            ks += &v * v.transpose() * s.stiffness;
            cs += &v * v.transpose() * s.damping;
        }
        if let Some(c) = &g.damping {
            cs += DMatrix::from_fn(n, n, |i, j| c[i][j]);
        }
        assert!(
            g.modal_damping.is_none(),
            "the reference has no modal damping"
        );
        let mut f0 = DVector::zeros(n);
        for (d, l) in &g.loads {
            let i = g.dofs.iter().position(|x| x == d).unwrap();
            f0[i] += l.constant;
        }
        let (mut mesh_c, mut mesh_damp, mut mesh_kbar, mut mesh_zone) =
            (vec![], vec![], vec![], vec![]);
        for mesh in &g.meshes {
            let c = vec_of(g, &mesh.coordinate);
            let kbar = mean_kappa(mesh.variation.as_ref());
            let me = mesh
                .damping
                .reference_mass
                .unwrap_or(1.0 / (c.transpose() * &m_inv * &c)[(0, 0)]);
            let damp = match (mesh.damping.zeta, mesh.damping.constant) {
                (Some(z), _) => 2.0 * z * (mesh.stiffness * kbar * me).sqrt(),
                (None, Some(c)) => c,
                _ => 0.0,
            };
            let b = mesh.backlash;
            mesh_zone.push((b.drive + b.coast > 0.0).then_some(Zone {
                lo: -b.coast,
                hi: b.drive,
            }));
            mesh_c.push(c);
            mesh_damp.push(damp);
            mesh_kbar.push(kbar);
        }
        let (mut clr_c, mut clr_zone) = (vec![], vec![]);
        for c in &g.clearances {
            clr_c.push(vec_of(g, &c.coordinate));
            clr_zone.push(Zone {
                lo: -c.gap.lower,
                hi: c.gap.upper,
            });
            cs += &clr_c[clr_c.len() - 1] * clr_c[clr_c.len() - 1].transpose() * c.damping;
        }
        Self {
            g: g.clone(),
            n,
            m_inv,
            ks,
            cs,
            f0,
            mesh_c,
            mesh_damp,
            mesh_kbar,
            mesh_zone,
            clr_c,
            clr_zone,
        }
    }

    fn theta(&self, k: usize, t: f64) -> f64 {
        self.g.meshes[k].ratio * self.g.omega * t
    }

    /// The transmission error of mesh `k` and its rate.
    pub fn te(&self, k: usize, t: f64) -> (f64, f64) {
        let mesh = &self.g.meshes[k];
        let f = mesh.ratio * self.g.omega;
        let (mut e, mut de) = (0.0, 0.0);
        for (i, h) in mesh.te.iter().enumerate() {
            let r = (i + 1) as f64;
            e += h.amplitude * (r * f * t + h.phase).cos();
            de -= h.amplitude * r * f * (r * f * t + h.phase).sin();
        }
        (e, de)
    }

    /// The values of every dead-zone coordinate (meshes with backlash, then clearance
    /// elements with a gap).
    fn zone_values(&self, t: f64, q: &DVector<f64>) -> Vec<(f64, Zone)> {
        let mut out = Vec::new();
        for (k, z) in self.mesh_zone.iter().enumerate() {
            if let Some(z) = z {
                out.push((self.mesh_c[k].dot(q) - self.te(k, t).0, z.clone()));
            }
        }
        for (j, z) in self.clr_zone.iter().enumerate() {
            if z.hi - z.lo > 0.0 {
                out.push((self.clr_c[j].dot(q), z.clone()));
            }
        }
        out
    }

    /// The contact state of every dead zone at `(t, q)`.
    pub fn state_at(&self, t: f64, q: &DVector<f64>) -> State {
        self.zone_values(t, q)
            .into_iter()
            .map(|(p, z)| {
                if p > z.hi {
                    1
                } else if p < z.lo {
                    -1
                } else {
                    0
                }
            })
            .collect()
    }

    /// `f(p)` on the branch `s` of a dead zone.
    fn branch(p: f64, z: Option<&Zone>, s: Option<i8>) -> f64 {
        match (z, s) {
            (None, _) | (_, None) => p,
            (Some(z), Some(s)) => match s {
                1 => p - z.hi,
                -1 => p - z.lo,
                _ => 0.0,
            },
        }
    }

    /// `(q', q'')` on the branch `st`; a stepped or tabulated stiffness is read inside the
    /// step `window` (the step ends lie on its jumps, where the level is ambiguous).
    fn rhs(
        &self,
        t: f64,
        window: (f64, f64),
        q: &DVector<f64>,
        v: &DVector<f64>,
        st: &State,
    ) -> (DVector<f64>, DVector<f64>) {
        let g = &self.g;
        let mut f = &self.f0 - &self.ks * q - &self.cs * v;
        for (d, l) in &g.loads {
            let i = g.dofs.iter().position(|x| x == d).unwrap();
            for (r, h) in l.harmonics.iter().enumerate() {
                f[i] += h.amplitude * ((r + 1) as f64 * g.omega * t + h.phase).cos();
            }
        }
        let mut zi = 0;
        for (k, mesh) in g.meshes.iter().enumerate() {
            let (e, de) = self.te(k, t);
            let p = self.mesh_c[k].dot(q) - e;
            let dp = self.mesh_c[k].dot(v) - de;
            let s = self.mesh_zone[k].as_ref().map(|_| {
                zi += 1;
                st[zi - 1]
            });
            let tk = match mesh.variation {
                Some(Variation::ContactRatio(_) | Variation::Table(_)) => {
                    let d = 1e-9 * (window.1 - window.0);
                    t.clamp(window.0 + d, window.1 - d)
                }
                _ => t,
            };
            let kap = kappa_of(mesh.variation.as_ref(), self.theta(k, tk));
            let contact = s.is_none_or(|s| s != 0);
            let damp = match mesh.damping.law {
                DampingLaw::Constant => self.mesh_damp[k],
                DampingLaw::Proportional => {
                    if contact {
                        self.mesh_damp[k] * kap / self.mesh_kbar[k]
                    } else {
                        0.0
                    }
                }
            };
            let force =
                mesh.stiffness * kap * Self::branch(p, self.mesh_zone[k].as_ref(), s) + damp * dp;
            f -= &self.mesh_c[k] * force;
        }
        for (j, c) in g.clearances.iter().enumerate() {
            let z = &self.clr_zone[j];
            let y = self.clr_c[j].dot(q);
            let fy = if z.hi - z.lo > 0.0 {
                zi += 1;
                Self::branch(y, Some(z), Some(st[zi - 1]))
            } else {
                y
            };
            f -= &self.clr_c[j] * (c.stiffness * fy);
        }
        (v.clone(), &self.m_inv * f)
    }

    fn rk4(
        &self,
        t: f64,
        h: f64,
        q: &DVector<f64>,
        v: &DVector<f64>,
        st: &State,
    ) -> (DVector<f64>, DVector<f64>) {
        let w = (t, t + h);
        let (k1q, k1v) = self.rhs(t, w, q, v, st);
        let (q2, v2) = (q + &k1q * (h / 2.0), v + &k1v * (h / 2.0));
        let (k2q, k2v) = self.rhs(t + h / 2.0, w, &q2, &v2, st);
        let (q3, v3) = (q + &k2q * (h / 2.0), v + &k2v * (h / 2.0));
        let (k3q, k3v) = self.rhs(t + h / 2.0, w, &q3, &v3, st);
        let (q4, v4) = (q + &k3q * h, v + &k3v * h);
        let (k4q, k4v) = self.rhs(t + h, w, &q4, &v4, st);
        (
            q + (k1q + k2q * 2.0 + k3q * 2.0 + k4q) * (h / 6.0),
            v + (k1v + k2v * 2.0 + k3v * 2.0 + k4v) * (h / 6.0),
        )
    }

    /// The first time after `t` where a mesh stiffness jumps or kinks.
    fn next_kink(&self, t: f64) -> f64 {
        let mut best = f64::INFINITY;
        for (k, mesh) in self.g.meshes.iter().enumerate() {
            let (nodes, phase): (Vec<f64>, f64) = match &mesh.variation {
                Some(Variation::ContactRatio(c)) => (vec![0.0, c.ratio - c.ratio.floor()], c.phase),
                Some(Variation::Table(tb)) => (tb.position.clone(), tb.phase),
                _ => continue,
            };
            let f = mesh.ratio * self.g.omega;
            let _ = k;
            for s in nodes {
                let mut m = ((f * t + phase) / (2.0 * PI) - s).floor();
                loop {
                    let tn = (2.0 * PI * (m + s) - phase) / f;
                    if tn > t * (1.0 + 1e-14) + 1e-14 {
                        best = best.min(tn);
                        break;
                    }
                    m += 1.0;
                }
            }
        }
        best
    }

    /// Integrate from `(t0, q, v)` to `t1` with steps of at most `h`. Returns the end
    /// state and the number of region changes.
    pub fn run(
        &self,
        t0: f64,
        t1: f64,
        h: f64,
        q: &DVector<f64>,
        v: &DVector<f64>,
    ) -> (DVector<f64>, DVector<f64>, usize) {
        let (mut t, mut q, mut v) = (t0, q.clone(), v.clone());
        let mut st = self.state_at(t, &q);
        let mut changes = 0;
        while t < t1 {
            let dt = h.min(t1 - t).min(self.next_kink(t) - t);
            let (q1, v1) = self.rk4(t, dt, &q, &v, &st);
            let st1 = self.state_at(t + dt, &q1);
            if st1 == st {
                (q, v) = (q1, v1);
                t += dt;
                continue;
            }
            // the first region change inside the step, by bisection on its length
            let (mut lo, mut hi) = (0.0, dt);
            for _ in 0..80 {
                let mid = 0.5 * (lo + hi);
                let (qm, _) = self.rk4(t, mid, &q, &v, &st);
                if self.state_at(t + mid, &qm) == st {
                    lo = mid;
                } else {
                    hi = mid;
                }
            }
            let (qh, vh) = self.rk4(t, hi, &q, &v, &st);
            let new = self.state_at(t + hi, &qh);
            changes += new.iter().zip(&st).filter(|(a, b)| a != b).count();
            (q, v, st) = (qh, vh, new);
            t += hi;
        }
        (q, v, changes)
    }

    /// `T` of the engine coordinates from their names (a DOF keeps its unit row, a mesh
    /// or clearance element's name gives its coordinate's row).
    pub fn transform(&self, names: &[String]) -> DMatrix<f64> {
        let g = &self.g;
        let n = self.n;
        let mut t = DMatrix::identity(n, n);
        for (i, name) in names.iter().enumerate() {
            if g.dofs[i] == *name {
                continue;
            }
            let row = (0..g.meshes.len())
                .find(|&k| g.mesh_name(k) == *name)
                .map(|k| self.mesh_c[k].clone())
                .or_else(|| {
                    (0..g.clearances.len())
                        .find(|&j| g.clearance_name(j) == *name)
                        .map(|j| self.clr_c[j].clone())
                })
                .expect("an engine coordinate is a DOF, a mesh or a clearance");
            t.set_row(i, &row.transpose());
        }
        t
    }

    /// The engine state `(y, y')` of `(q, q')` at `t`: `y = T q - E(t)`.
    pub fn to_engine(
        &self,
        t_mat: &DMatrix<f64>,
        names: &[String],
        t: f64,
        q: &DVector<f64>,
        v: &DVector<f64>,
    ) -> Vec<f64> {
        let mut y = t_mat * q;
        let mut dy = t_mat * v;
        for (k, _) in self.g.meshes.iter().enumerate() {
            let i = names
                .iter()
                .position(|n| *n == self.g.mesh_name(k))
                .unwrap();
            let (e, de) = self.te(k, t);
            y[i] -= e;
            dy[i] -= de;
        }
        y.iter().chain(dy.iter()).copied().collect()
    }
}
