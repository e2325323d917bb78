//! Breakpoints as cell boundaries, and off-centre clearances.
//!
//! A piecewise-constant stiffness `k(t) = k1` on `[0, a)`, `k2` on `[a, T)` makes the
//! one-period propagator of the linear oscillator exactly `exp(A2 (T - a)) exp(A1 a)`
//! (nalgebra's own exponential, not the engine's); an asymmetric dead zone
//! `[c - b, c + b]` is the symmetric one `[-b, b]` moved by `c`.

use geardyn_flow::{state_of, Clearance, Engine, FlowOptions, PwlSystem, Record, Region, FREE};
use nalgebra::{DMatrix, DVector};

/// `x'' + 2 zeta x' + k(t) g(x) = f`, state `[x, v, 1]`.
struct Stepped {
    k1: f64,
    k2: f64,
    /// Where the stiffness switches, as a fraction of the period.
    switch: f64,
    zeta: f64,
    f: f64,
    period: f64,
    clearances: Vec<Clearance>,
    /// Declare the switch as a breakpoint (the engine's contract).
    declare: bool,
    /// Declare the period's start too (it is one anyway: the breakpoints are cyclic).
    declare_start: bool,
    /// Offer the affine split (the fixed-size kernel) or not (the general Magnus path).
    affine: bool,
}

impl Stepped {
    fn stiffness(&self, t: f64) -> f64 {
        let phase = t.rem_euclid(self.period);
        if phase < self.switch * self.period {
            self.k1
        } else {
            self.k2
        }
    }

    /// `A` at stiffness `k`.
    fn matrix_at(&self, region: Region, k: f64, a: &mut DMatrix<f64>) {
        a.fill(0.0);
        a[(0, 1)] = 1.0;
        a[(1, 1)] = -2.0 * self.zeta;
        a[(1, 2)] = self.f;
        match self.clearances.first() {
            None => a[(1, 0)] = -k,
            Some(c) => match state_of(region, 0) {
                FREE => {}
                s => {
                    a[(1, 0)] = -k;
                    a[(1, 2)] += k * if s > 0 { c.upper() } else { c.lower() };
                }
            },
        }
    }
}

impl PwlSystem for Stepped {
    fn dim(&self) -> usize {
        3
    }
    fn n_phys(&self) -> usize {
        2
    }
    fn period(&self) -> f64 {
        self.period
    }
    fn clearances(&self) -> &[Clearance] {
        &self.clearances
    }
    fn matrix(&self, region: Region, t: f64, a: &mut DMatrix<f64>) {
        self.matrix_at(region, self.stiffness(t), a);
    }
    fn affine_parts(&self, region: Region, a0: &mut DMatrix<f64>, a1: &mut DMatrix<f64>) -> bool {
        if !self.affine {
            return false;
        }
        self.matrix_at(region, 0.0, a0);
        self.matrix_at(region, 1.0, a1);
        *a1 -= &*a0;
        true
    }
    fn affine_coefficient(&self, t: f64) -> f64 {
        self.stiffness(t)
    }
    fn set_aux(&self, _t: f64, z: &mut DVector<f64>) {
        z[2] = 1.0;
    }
    fn max_frequency(&self) -> f64 {
        self.k1.max(self.k2).sqrt()
    }
    fn is_time_invariant(&self) -> bool {
        self.k1 == self.k2
    }
    fn breakpoints(&self) -> Vec<f64> {
        if self.declare && self.declare_start {
            vec![0.0, self.switch * self.period]
        } else if self.declare {
            vec![self.switch * self.period]
        } else {
            Vec::new()
        }
    }
}

fn stepped(declare: bool, affine: bool) -> Stepped {
    Stepped {
        k1: 1.6,
        k2: 1.0,
        switch: 0.37,
        zeta: 0.05,
        f: 0.1,
        period: 2.0 * std::f64::consts::PI / 1.3,
        clearances: Vec::new(),
        declare,
        declare_start: true,
        affine,
    }
}

fn monodromy(sys: &Stepped) -> DMatrix<f64> {
    let mut engine = Engine::new(sys, FlowOptions::default()).unwrap();
    let mut st = engine.state(&[0.2, 0.0], 0).unwrap();
    let rec = Record {
        segments: false,
        monodromy: true,
    };
    engine.advance(&mut st, 1, rec).unwrap().monodromy.unwrap()
}

fn exact(sys: &Stepped) -> DMatrix<f64> {
    let (mut a1, mut a2) = (DMatrix::zeros(3, 3), DMatrix::zeros(3, 3));
    sys.matrix_at(0, sys.k1, &mut a1);
    sys.matrix_at(0, sys.k2, &mut a2);
    let a = sys.switch * sys.period;
    (a2 * (sys.period - a)).exp() * (a1 * a).exp()
}

#[test]
fn a_stepped_stiffness_is_exact_when_its_switch_is_a_cell_boundary() {
    for affine in [true, false] {
        let sys = stepped(true, affine);
        let err = (monodromy(&sys) - exact(&sys)).amax();
        assert!(err < 1e-12, "affine {affine}: |engine - exact| = {err:e}");
    }
    // the start of the period need not be declared: the pieces are cyclic, so the
    // switch alone makes the same two pieces
    for affine in [true, false] {
        let sys = Stepped {
            declare_start: false,
            ..stepped(true, affine)
        };
        let err = (monodromy(&sys) - exact(&sys)).amax();
        assert!(
            err < 1e-12,
            "affine {affine}, switch only: |engine - exact| = {err:e}"
        );
    }
    // the same system without its breakpoints: Magnus steps straddle the jump
    let undeclared = stepped(false, true);
    let err = (monodromy(&undeclared) - exact(&undeclared)).amax();
    assert!(err > 1e-8, "a straddled jump should show, got {err:e}");
}

#[test]
fn the_grid_keeps_the_breakpoints_and_halves_for_the_error_estimate() {
    let sys = stepped(true, true);
    let engine = Engine::new(&sys, FlowOptions::default()).unwrap();
    // every piece has an even number of cells, so the coarse grid is every other node
    assert_eq!(engine.grid_cells() % 2, 0);
    assert!(engine.grid_cells() >= engine.n_cells());
    // the count parameter rebuilds the same cells
    let opts = FlowOptions {
        cells: Some(engine.n_cells()),
        ..FlowOptions::default()
    };
    let again = Engine::new(&sys, opts).unwrap();
    assert_eq!(again.grid_cells(), engine.grid_cells());
}

#[test]
fn unsorted_breakpoints_are_refused() {
    struct Bad(Stepped);
    impl PwlSystem for Bad {
        fn dim(&self) -> usize {
            3
        }
        fn n_phys(&self) -> usize {
            2
        }
        fn period(&self) -> f64 {
            self.0.period
        }
        fn clearances(&self) -> &[Clearance] {
            &[]
        }
        fn matrix(&self, r: Region, t: f64, a: &mut DMatrix<f64>) {
            self.0.matrix(r, t, a)
        }
        fn set_aux(&self, t: f64, z: &mut DVector<f64>) {
            self.0.set_aux(t, z)
        }
        fn max_frequency(&self) -> f64 {
            1.0
        }
        fn is_time_invariant(&self) -> bool {
            false
        }
        fn breakpoints(&self) -> Vec<f64> {
            vec![1.0, 0.5]
        }
    }
    let err = Engine::new(&Bad(stepped(true, false)), FlowOptions::default())
        .err()
        .expect("refused");
    assert!(
        err.is_bad_input() && err.to_string().contains("breakpoints"),
        "{err}"
    );
}

/// The trajectory of `x` sampled at the ends of `periods` periods.
fn samples(sys: &Stepped, x0: [f64; 2], periods: usize) -> Vec<[f64; 2]> {
    let mut engine = Engine::new(sys, FlowOptions::default()).unwrap();
    let mut st = engine.state(&x0, 0).unwrap();
    (0..periods)
        .map(|_| {
            engine.advance(&mut st, 1, Record::default()).unwrap();
            [st.z[0], st.z[1]]
        })
        .collect()
}

#[test]
fn an_off_centre_dead_zone_is_the_symmetric_one_moved() {
    let (b, c) = (0.3, 0.12);
    let mut off = stepped(true, true);
    off.f = 0.02;
    off.clearances = vec![Clearance {
        coord: 0,
        half_gap: b,
        center: c,
    }];
    let mut centred = stepped(true, true);
    centred.f = 0.02;
    centred.clearances = vec![Clearance::symmetric(0, b)];
    // x = s + c: the same motion, shifted
    let a = samples(&off, [0.9 + c, 0.4], 12);
    let s = samples(&centred, [0.9, 0.4], 12);
    for (x, y) in a.iter().zip(&s) {
        assert!((x[0] - c - y[0]).abs() < 1e-12, "{x:?} vs {y:?}");
        assert!((x[1] - y[1]).abs() < 1e-12, "{x:?} vs {y:?}");
    }
    // and both sides are reached: the crossings sit on c +- b
    let mut engine = Engine::new(&off, FlowOptions::default()).unwrap();
    let mut st = engine.state(&[0.9 + c, 0.4], 0).unwrap();
    let adv = engine.advance(&mut st, 12, Record::default()).unwrap();
    let (mut up, mut down) = (0, 0);
    for x in &adv.crossings {
        if x.from == 1 || x.to == 1 {
            up += 1;
        } else {
            down += 1;
        }
    }
    assert!(up > 0 && down > 0, "crossings {up} up, {down} down");
}
