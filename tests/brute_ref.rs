//! A brute-force reference for eq. (3a) (the 3-DOF geared rotor-bearing system with
//! backlash and bearing clearances) and for the 1-DOF gear pair of eq. (4), (5) and (12),
//! written from the paper's equations and sharing nothing with the engine or the model's
//! matrices: fixed classical RK4 steps, every clearance crossing located by bisection on
//! the step length and the step restarted there in the new region, the monodromy by
//! central differences of the period map, the fixed point by Newton on that map.
//!
//! Eq. (3a), `q = (y1, y2, p)`, `kap(t) = 1 - eps cos W t` (phase pi), `F_ah = f W^2 cos W t`:
//!
//! ```text
//!  y1''               + 2 z11 y1' + 2 z13 c p' + k11 f1(y1) + k13 kap fh(p) = -Fb1
//!  y2''               + 2 z22 y2' - 2 z23 c p' + k22 f2(y2) - k23 kap fh(p) =  Fb2
//! -y1'' + y2'' + p''              + 2 zeta c p'             +     kap fh(p) =  Fm + F_ah
//! ```
//!
//! with `c = 1` (constant mesh damping) or `c = kap [|p| > b]` (eq. 12b, c: no mesh
//! damping while the teeth are separated). The 1-DOF pair is the last row with `y = 0`.

use geardyn_model::{MeshDamping, Params};
use nalgebra::{Complex, DMatrix};

/// One clearance: coordinate and half gap.
#[derive(Debug, Clone, Copy)]
struct Gap {
    coord: usize,
    b: f64,
}

/// The model, read from a case's parameters (single harmonic, the paper's phases).
#[derive(Debug, Clone)]
pub struct Model {
    /// Degrees of freedom (1 or 3); the mesh coordinate is the last.
    pub n: usize,
    w: f64,
    eps: f64,
    fm: f64,
    force: f64,
    zeta: f64,
    tv: bool,
    /// `[z11, z22, z13, z23, k11, k22, k13, k23, fb1, fb2]`.
    br: [f64; 10],
    gaps: Vec<Gap>,
}

/// Side of a clearance: +1 drive (`q > b`), 0 separated, -1 back (`q < -b`).
type Side = i8;

/// What one run records.
#[derive(Debug, Clone)]
pub struct Run {
    /// The physical state `[q; q']` at the end.
    pub end: Vec<f64>,
    /// Per coordinate: largest and smallest value (extrema located by bisection on
    /// `q' = 0`), and time average.
    pub max: Vec<f64>,
    pub min: Vec<f64>,
    pub mean: Vec<f64>,
    /// Crossings of each clearance (in the order bearing 1, bearing 2, mesh; only those
    /// present).
    pub crossings: Vec<usize>,
    /// Per clearance: whether the sides (back, free, drive) were visited.
    pub visited: Vec<[bool; 3]>,
}

impl Run {
    /// `(max - min) / 2` of coordinate `i`.
    pub fn amp(&self, i: usize) -> f64 {
        0.5 * (self.max[i] - self.min[i])
    }
}

impl Model {
    /// From the parameters; panics on anything the reference does not cover.
    pub fn of(p: &Params) -> Self {
        let m = &p.mesh;
        assert_eq!(m.fah.len(), 1, "one transmission-error harmonic");
        assert!(m.fah_phases.iter().all(|&x| x == 0.0));
        assert!(m.eps_ratios == [1.0] && m.eps_phases == [std::f64::consts::PI]);
        let (n, br, mut gaps) = match &p.bearings {
            None => (1, [0.0; 10], vec![]),
            Some(b) => {
                assert!(b.fat.iter().all(|&a| a == 0.0), "no input torque forcing");
                let mut gaps = vec![];
                for (coord, g) in [(0, b.bb1), (1, b.bb2)] {
                    if g > 0.0 {
                        gaps.push(Gap { coord, b: g });
                    }
                }
                let br = [
                    b.zeta11, b.zeta22, b.zeta13, b.zeta23, b.kappa11, b.kappa22, b.kappa13,
                    b.kappa23, b.fb1, b.fb2,
                ];
                (3, br, gaps)
            }
        };
        if m.b > 0.0 {
            gaps.push(Gap {
                coord: n - 1,
                b: m.b,
            });
        }
        Self {
            n,
            w: m.omega,
            eps: m.eps,
            fm: m.fm,
            force: m.fah[0] * m.omega * m.omega,
            zeta: m.zeta,
            tv: m.mesh_damping == MeshDamping::TimeVarying,
            br,
            gaps,
        }
    }

    /// The forcing period.
    pub fn period(&self) -> f64 {
        2.0 * std::f64::consts::PI / self.w
    }

    fn side_of(&self, g: Gap, q: f64, v: f64) -> Side {
        if q > g.b || (q == g.b && v > 0.0) {
            1
        } else if q < -g.b || (q == -g.b && v < 0.0) {
            -1
        } else {
            0
        }
    }

    /// `y' = (q', q'', q)` of `y = (q, q', integral q)` with the sides held fixed (each
    /// region's field extended smoothly beyond its boundaries).
    fn deriv(&self, sides: &[Side], t: f64, y: &[f64], dy: &mut [f64]) {
        let n = self.n;
        let mut f = [0.0; 3];
        f[..n].copy_from_slice(&y[..n]);
        let mut mesh_contact = true;
        for (g, &s) in self.gaps.iter().zip(sides) {
            f[g.coord] = match s {
                1 => y[g.coord] - g.b,
                -1 => y[g.coord] + g.b,
                _ => 0.0,
            };
            if g.coord == n - 1 {
                mesh_contact = s != 0;
            }
        }
        let kap = 1.0 - self.eps * (self.w * t).cos();
        let c = if self.tv {
            kap * if mesh_contact { 1.0 } else { 0.0 }
        } else {
            1.0
        };
        let (p, vp) = (f[n - 1], y[2 * n - 1]);
        let r3 = self.fm + self.force * (self.w * t).cos() - 2.0 * self.zeta * c * vp - kap * p;
        dy[..n].copy_from_slice(&y[n..2 * n]);
        dy[2 * n..3 * n].copy_from_slice(&y[..n]);
        if n == 1 {
            dy[1] = r3;
            return;
        }
        let [z11, z22, z13, z23, k11, k22, k13, k23, fb1, fb2] = self.br;
        let r1 = -fb1 - 2.0 * z11 * y[3] - 2.0 * z13 * c * vp - k11 * f[0] - k13 * kap * p;
        let r2 = fb2 - 2.0 * z22 * y[4] + 2.0 * z23 * c * vp - k22 * f[1] + k23 * kap * p;
        // mass row 3 is (-1, 1, 1): p'' = r3 + y1'' - y2''
        dy[3] = r1;
        dy[4] = r2;
        dy[5] = r3 + r1 - r2;
    }

    fn rk4(&self, sides: &[Side], t: f64, y: &[f64], h: f64) -> Vec<f64> {
        let m = y.len();
        let (mut k1, mut k2, mut k3, mut k4) =
            (vec![0.0; m], vec![0.0; m], vec![0.0; m], vec![0.0; m]);
        let mut tmp = vec![0.0; m];
        self.deriv(sides, t, y, &mut k1);
        for i in 0..m {
            tmp[i] = y[i] + 0.5 * h * k1[i];
        }
        self.deriv(sides, t + 0.5 * h, &tmp, &mut k2);
        for i in 0..m {
            tmp[i] = y[i] + 0.5 * h * k2[i];
        }
        self.deriv(sides, t + 0.5 * h, &tmp, &mut k3);
        for i in 0..m {
            tmp[i] = y[i] + h * k3[i];
        }
        self.deriv(sides, t + h, &tmp, &mut k4);
        (0..m)
            .map(|i| y[i] + h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]))
            .collect()
    }

    /// The first clearance whose region `sides[j]` the state `y` has left, with its new side.
    fn left(&self, sides: &[Side], y: &[f64]) -> Option<(usize, Side)> {
        for (j, (g, &s)) in self.gaps.iter().zip(sides).enumerate() {
            let q = y[g.coord];
            let to = match s {
                1 if q < g.b => 0,
                -1 if q > -g.b => 0,
                0 if q > g.b => 1,
                0 if q < -g.b => -1,
                _ => continue,
            };
            return Some((j, to));
        }
        None
    }

    /// Integrate `periods` periods from `x0 = [q; q']` at `t = 0` with `steps` RK4 steps
    /// per period, restarting at every crossing.
    pub fn run(&self, x0: &[f64], periods: usize, steps: usize) -> Run {
        let n = self.n;
        let t_end = periods as f64 * self.period();
        let total = periods * steps;
        let h = t_end / total as f64;
        let mut y: Vec<f64> = x0
            .iter()
            .copied()
            .chain(std::iter::repeat_n(0.0, n))
            .collect();
        let mut sides: Vec<Side> = self
            .gaps
            .iter()
            .map(|&g| self.side_of(g, y[g.coord], y[n + g.coord]))
            .collect();
        let mut run = Run {
            end: vec![],
            max: y[..n].to_vec(),
            min: y[..n].to_vec(),
            mean: vec![],
            crossings: vec![0; self.gaps.len()],
            visited: vec![[false; 3]; self.gaps.len()],
        };
        let mut t = 0.0;
        for k in 0..total {
            let target = if k + 1 == total {
                t_end
            } else {
                (k + 1) as f64 * h
            };
            while t < target {
                for (j, &s) in sides.iter().enumerate() {
                    run.visited[j][(s + 1) as usize] = true;
                }
                let dt = target - t;
                let full = self.rk4(&sides, t, &y, dt);
                let (dt, next, switch) = if self.left(&sides, &full).is_some() {
                    // bisection on the step length for the first exit
                    let (mut lo, mut hi) = (0.0, dt);
                    for _ in 0..200 {
                        let mid = 0.5 * (lo + hi);
                        if mid <= lo || mid >= hi {
                            break;
                        }
                        if self.left(&sides, &self.rk4(&sides, t, &y, mid)).is_some() {
                            hi = mid;
                        } else {
                            lo = mid;
                        }
                    }
                    let z = self.rk4(&sides, t, &y, hi);
                    let sw = self.left(&sides, &z);
                    (hi, z, sw)
                } else {
                    (dt, full, None)
                };
                self.extrema(&sides, t, &y, dt, &next, &mut run);
                y = next;
                t = if switch.is_some() { t + dt } else { target };
                if let Some((j, to)) = switch {
                    sides[j] = to;
                    run.crossings[j] += 1;
                }
            }
        }
        run.end = y[..2 * n].to_vec();
        run.mean = y[2 * n..].iter().map(|s| s / t_end).collect();
        run
    }

    /// Update the extrema with the step `y -> next` of length `dt` (crossing-free): the
    /// end point, and where some `q_i'` changes sign the point of `q_i' = 0` by bisection.
    fn extrema(&self, sides: &[Side], t: f64, y: &[f64], dt: f64, next: &[f64], run: &mut Run) {
        let n = self.n;
        for i in 0..n {
            let mut put = |q: f64| {
                run.max[i] = run.max[i].max(q);
                run.min[i] = run.min[i].min(q);
            };
            put(next[i]);
            let (v0, v1) = (y[n + i], next[n + i]);
            if v0 * v1 < 0.0 {
                let (mut lo, mut hi) = (0.0, dt);
                for _ in 0..60 {
                    let mid = 0.5 * (lo + hi);
                    let z = self.rk4(sides, t, y, mid);
                    if z[n + i] * v0 > 0.0 {
                        lo = mid;
                    } else {
                        hi = mid;
                    }
                }
                put(self.rk4(sides, t, y, 0.5 * (lo + hi))[i]);
            }
        }
    }

    /// The map `x(0) -> x(m T)`.
    pub fn map(&self, x0: &[f64], m: usize, steps: usize) -> Vec<f64> {
        self.run(x0, m, steps).end
    }

    /// The monodromy of the `m`-period map at `x0` by central differences,
    /// `dx = 1e-6 max(1, |x_j|)`.
    pub fn monodromy(&self, x0: &[f64], m: usize, steps: usize) -> DMatrix<f64> {
        let per = m;
        let m = x0.len();
        let mut j = DMatrix::zeros(m, m);
        for c in 0..m {
            let dx = 1e-6 * x0[c].abs().max(1.0);
            let (mut xp, mut xm) = (x0.to_vec(), x0.to_vec());
            xp[c] += dx;
            xm[c] -= dx;
            let (fp, fm) = (self.map(&xp, per, steps), self.map(&xm, per, steps));
            for r in 0..m {
                j[(r, c)] = (fp[r] - fm[r]) / (2.0 * dx);
            }
        }
        j
    }

    /// The reference's own fixed point of the `per`-period map by Newton from `guess`,
    /// with its finite-difference monodromy there. Panics unless the
    /// residual falls to `1e-13 (1 + |x|)`.
    pub fn fixed_point(&self, guess: &[f64], per: usize, steps: usize) -> (Vec<f64>, DMatrix<f64>) {
        let m = guess.len();
        let mut x = guess.to_vec();
        // Newton steps until the residual is at rounding level (at least one step, so
        // a guess from the engine is moved to the reference's own fixed point)
        let mut res = vec![];
        for it in 0..12 {
            let r: Vec<f64> = self
                .map(&x, per, steps)
                .iter()
                .zip(&x)
                .map(|(a, b)| a - b)
                .collect();
            let size = 1.0 + x.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            res.push(r.iter().fold(0.0f64, |a, v| a.max(v.abs())) / size);
            let j = self.monodromy(&x, per, steps);
            if it > 0 && res[it] <= 1e-13 {
                return (x, j);
            }
            let dx = (j - DMatrix::identity(m, m))
                .lu()
                .solve(&nalgebra::DVector::from_vec(r))
                .expect("I - Phi regular");
            for i in 0..m {
                x[i] -= dx[i];
            }
        }
        panic!("reference Newton did not converge from {guess:?}: residuals {res:?}");
    }
}

/// Eigenvalues of a real square matrix.
pub fn eigenvalues(a: &DMatrix<f64>) -> Vec<Complex<f64>> {
    let mut e: Vec<Complex<f64>> = a.complex_eigenvalues().iter().copied().collect();
    e.sort_by(|x, y| y.norm().total_cmp(&x.norm()));
    e
}
