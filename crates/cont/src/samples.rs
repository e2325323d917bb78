//! Reference problems with closed forms, for tests and examples.

use crate::problem::{OrbitInfo, PeriodicProblem, Propagation};
use crate::{ContError, PlaneProblem};
use nalgebra::{DMatrix, DVector};

/// The logistic map `x -> r x (1 - x)` seen as a period map (parameter `r`).
///
/// Closed forms (May, Nature 261, 1976): the fixed point `x* = 1 - 1/r` has multiplier
/// `2 - r`, so it period-doubles at `r = 3`; the period-2 orbit is
/// `x = ((r + 1) +- sqrt((r + 1)(r - 3))) / (2 r)`.
#[derive(Debug, Clone)]
pub struct LogisticMap {
    /// The parameter `r`.
    pub r: f64,
}

impl LogisticMap {
    /// The period-2 orbit `(x_lo, x_hi)` for `r > 3`.
    pub fn period_two(r: f64) -> (f64, f64) {
        let d = ((r + 1.0) * (r - 3.0)).sqrt();
        ((r + 1.0 - d) / (2.0 * r), (r + 1.0 + d) / (2.0 * r))
    }
}

impl PeriodicProblem for LogisticMap {
    type Summary = ();
    fn dim(&self) -> usize {
        1
    }
    fn param(&self) -> f64 {
        self.r
    }
    fn set_param(&mut self, value: f64) -> Result<(), ContError> {
        self.r = value;
        Ok(())
    }
    fn period(&self) -> f64 {
        1.0
    }
    fn propagate(
        &mut self,
        x: &DVector<f64>,
        periods: usize,
        monodromy: bool,
    ) -> Result<Propagation, ContError> {
        let (mut y, mut d) = (x[0], 1.0);
        for _ in 0..periods {
            d *= self.r * (1.0 - 2.0 * y);
            y = self.r * y * (1.0 - y);
        }
        Ok(Propagation {
            x: DVector::from_element(1, y),
            monodromy: monodromy.then(|| DMatrix::from_element(1, 1, d)),
            crossings: 0,
        })
    }
    fn orbit_info(
        &mut self,
        _x: &DVector<f64>,
        _periods: usize,
    ) -> Result<OrbitInfo<()>, ContError> {
        Ok(OrbitInfo {
            margins: Vec::new(),
            summary: (),
        })
    }
}

/// An affine 3-D map `x -> A(r) x + c` whose multipliers are `r e^{+-i theta}` and `1/2`:
/// the fixed point `(I - A)^{-1} c` has a Neimark–Sacker point at `r = 1` exactly.
#[derive(Debug, Clone)]
pub struct RotationMap {
    /// The modulus `r` of the complex pair (the parameter).
    pub r: f64,
    /// The rotation angle `theta`.
    pub theta: f64,
}

impl RotationMap {
    /// `A(r)`.
    pub fn matrix(&self) -> DMatrix<f64> {
        let (c, s) = (self.theta.cos(), self.theta.sin());
        DMatrix::from_row_slice(
            3,
            3,
            &[
                self.r * c,
                -self.r * s,
                0.1,
                self.r * s,
                self.r * c,
                0.0,
                0.0,
                0.0,
                0.5,
            ],
        )
    }
}

impl PeriodicProblem for RotationMap {
    type Summary = ();
    fn dim(&self) -> usize {
        3
    }
    fn param(&self) -> f64 {
        self.r
    }
    fn set_param(&mut self, value: f64) -> Result<(), ContError> {
        self.r = value;
        Ok(())
    }
    fn period(&self) -> f64 {
        1.0
    }
    fn propagate(
        &mut self,
        x: &DVector<f64>,
        periods: usize,
        monodromy: bool,
    ) -> Result<Propagation, ContError> {
        let a = self.matrix();
        let c = DVector::from_column_slice(&[1.0, 0.5, 0.25]);
        let mut y = x.clone();
        let mut m = DMatrix::identity(3, 3);
        for _ in 0..periods {
            y = &a * y + &c;
            m = &a * m;
        }
        Ok(Propagation {
            x: y,
            monodromy: monodromy.then_some(m),
            crossings: 0,
        })
    }
    fn orbit_info(
        &mut self,
        _x: &DVector<f64>,
        _periods: usize,
    ) -> Result<OrbitInfo<()>, ContError> {
        Ok(OrbitInfo {
            margins: Vec::new(),
            summary: (),
        })
    }
}

/// The affine 1-D map `x -> mu(r) x + 1` with the multiplier
/// `mu(r) = -1 + (r - r0)^2 - delta`: the fixed point `x* = 1 / (1 - mu)` has two period
/// doublings `2 sqrt(delta)` apart, at `r = r0 -+ sqrt(delta)` exactly (the multiplier
/// dips below -1 between them by `delta`).
#[derive(Debug, Clone)]
pub struct DoublingPair {
    /// The parameter `r`.
    pub r: f64,
    /// Centre of the pair.
    pub r0: f64,
    /// Depth of the dip of the multiplier below -1.
    pub delta: f64,
}

impl DoublingPair {
    /// The multiplier at `r`.
    pub fn multiplier(&self, r: f64) -> f64 {
        -1.0 + (r - self.r0).powi(2) - self.delta
    }

    /// The two period doublings.
    pub fn doublings(&self) -> [f64; 2] {
        let w = self.delta.sqrt();
        [self.r0 - w, self.r0 + w]
    }
}

impl PeriodicProblem for DoublingPair {
    type Summary = ();
    fn dim(&self) -> usize {
        1
    }
    fn param(&self) -> f64 {
        self.r
    }
    fn set_param(&mut self, value: f64) -> Result<(), ContError> {
        self.r = value;
        Ok(())
    }
    fn period(&self) -> f64 {
        1.0
    }
    fn propagate(
        &mut self,
        x: &DVector<f64>,
        periods: usize,
        monodromy: bool,
    ) -> Result<Propagation, ContError> {
        let mu = self.multiplier(self.r);
        let (mut y, mut d) = (x[0], 1.0);
        for _ in 0..periods {
            y = mu * y + 1.0;
            d *= mu;
        }
        Ok(Propagation {
            x: DVector::from_element(1, y),
            monodromy: monodromy.then(|| DMatrix::from_element(1, 1, d)),
            crossings: 0,
        })
    }
    fn orbit_info(
        &mut self,
        _x: &DVector<f64>,
        _periods: usize,
    ) -> Result<OrbitInfo<()>, ContError> {
        Ok(OrbitInfo {
            margins: Vec::new(),
            summary: (),
        })
    }
}

/// A map of one state and two parameters, `x -> phi(x; a, b)`, as a [`PlaneProblem`]:
/// `map(x, [a, b])` gives `phi` and `phi_x`; `margin(u)` of the curve vector
/// `u = [x, a, b]`, if any, is its one grazing margin (a closed-form curve for each kind).
pub struct ScalarPlane {
    /// `(phi, phi_x)` at `(x, [a, b])`.
    pub map: fn(f64, [f64; 2]) -> (f64, f64),
    /// The grazing margin of `u = [x, a, b]`.
    pub margin: Option<fn(&DVector<f64>) -> f64>,
}

impl PlaneProblem for ScalarPlane {
    fn dim(&self) -> usize {
        1
    }
    fn adapt(&mut self, _: [f64; 2]) -> Result<(), ContError> {
        Ok(())
    }
    fn propagate_states(
        &self,
        ab: [f64; 2],
        xs: &[DVector<f64>],
        monodromy: bool,
    ) -> Result<Vec<(DVector<f64>, Option<DMatrix<f64>>)>, ContError> {
        Ok(xs
            .iter()
            .map(|x| {
                let (phi, phi_x) = (self.map)(x[0], ab);
                let m = monodromy.then(|| DMatrix::from_element(1, 1, phi_x));
                (DVector::from_element(1, phi), m)
            })
            .collect())
    }
    fn margins(&self, u: &DVector<f64>) -> Result<Vec<f64>, ContError> {
        Ok(self.margin.map(|m| m(u)).into_iter().collect())
    }
}

/// A scalar function of the parameter (`c` and the margin of [`ScalarAffine`]).
pub type ScalarFn = Box<dyn Fn(f64) -> f64 + Send + Sync>;

/// `x -> mu x + c(r)`: one state, the multiplier `mu` at every `r`, the fixed point
/// `x* = c(r) / (1 - mu)`; with a margin `m(r)`, the orbit crosses a boundary twice per
/// period where `m < 0` (a grazing wherever `m` changes sign).
pub struct ScalarAffine {
    /// The parameter `r`.
    pub r: f64,
    /// The multiplier.
    pub mu: f64,
    /// The constant term `c(r)`.
    pub c: ScalarFn,
    /// The grazing margin `m(r)`, if any.
    pub margin: Option<ScalarFn>,
}

impl PeriodicProblem for ScalarAffine {
    type Summary = ();
    fn dim(&self) -> usize {
        1
    }
    fn param(&self) -> f64 {
        self.r
    }
    fn set_param(&mut self, value: f64) -> Result<(), ContError> {
        self.r = value;
        Ok(())
    }
    fn period(&self) -> f64 {
        1.0
    }
    fn propagate(
        &mut self,
        x: &DVector<f64>,
        periods: usize,
        monodromy: bool,
    ) -> Result<Propagation, ContError> {
        let (c, mut y, mut d) = ((self.c)(self.r), x[0], 1.0);
        for _ in 0..periods {
            y = self.mu * y + c;
            d *= self.mu;
        }
        let dips = self.margin.as_ref().is_some_and(|m| m(self.r) < 0.0);
        Ok(Propagation {
            x: DVector::from_element(1, y),
            monodromy: monodromy.then(|| DMatrix::from_element(1, 1, d)),
            crossings: if dips { 2 * periods } else { 0 },
        })
    }
    fn orbit_info(
        &mut self,
        _x: &DVector<f64>,
        _periods: usize,
    ) -> Result<OrbitInfo<()>, ContError> {
        Ok(OrbitInfo {
            margins: self.margin.iter().map(|m| m(self.r)).collect(),
            summary: (),
        })
    }
}
