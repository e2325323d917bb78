//! Boundary tracing through a saddle cell of the grid. The constant system
//! `A = [[x - x0, 1], [c, y - y0]]` has real eigenvalues of the sign product
//! `sign det A`, so `det(M - I) = (mu_1 - 1)(mu_2 - 1)` changes sign on the hyperbola
//! `(x - x0)(y - y0) = c`. Its centre lies inside one grid cell, off the cell's centre,
//! with all four edges crossed: only the value at the cell's centre tells which corners
//! connect, and each traced curve must stay on one branch of the hyperbola. The same map
//! from a family that integrates itself counts the monodromies the map asks for.

use geardyn_stability::{
    floquet_map, Axis, BoundaryTest, Excitation, LtvFamily, LtvMatrices, MapOptions, StabilityError,
};
use nalgebra::DMatrix;

/// Half the grid step (10 points on [-1, 1] in x: the cell around 0 is [-h, h]; on
/// [-0.4, 1.6] in y: the cell around 0.6 is [0.6 - h, 0.6 + h]).
const H: f64 = 1.0 / 9.0;
const CY: f64 = 0.6;
const X0: f64 = 0.3 * H;
const Y0: f64 = CY + 0.3 * H;
const C: f64 = 0.2 * H * H;

struct Hyperbola;

impl LtvFamily for Hyperbola {
    fn matrices(&self, x: f64, y: f64) -> Result<LtvMatrices, StabilityError> {
        Ok(LtvMatrices {
            a0: DMatrix::from_row_slice(2, 2, &[x - X0, 1.0, C, y - Y0]),
            a1: DMatrix::zeros(2, 2),
            natural_frequencies: vec![1.0],
        })
    }
    fn excitation(&self, _: f64, _: f64) -> Result<Excitation, StabilityError> {
        Ok(Excitation {
            omega: 1.0,
            e: vec![0.0],
            phases: vec![0.0],
        })
    }
    fn base(&self) -> Result<LtvMatrices, StabilityError> {
        self.matrices(0.5, 0.5)
    }
    fn fixed_matrices(&self) -> bool {
        false
    }
}

#[test]
fn curves_through_a_saddle_cell_stay_on_their_branch() {
    // the corners of the cell [-h, h] x [cy - h, cy + h] and its centre: the centre's
    // value is negative as on the corners (h, cy - h) and (-h, cy + h), so those connect
    // through the cell; points off the centre (an edge, a wrong average) do not decide so
    let g = |x: f64, y: f64| (x - X0) * (y - Y0) - C;
    assert!(g(H, CY + H) > 0.0 && g(-H, CY - H) > 0.0);
    assert!(g(H, CY - H) < 0.0 && g(-H, CY + H) < 0.0);
    assert!(g(0.0, CY) < 0.0, "the cell's centre decides");
    assert!(g(-H, CY) > 0.0 && g(0.0, CY - H) > 0.0);
    let (x, y) = (Axis::new("x", -1.0, 1.0, 10), Axis::new("y", -0.4, 1.6, 10));
    let map = floquet_map(&Hyperbola, &x, &y, &MapOptions::default()).unwrap();
    let curves: Vec<_> = map
        .boundaries
        .iter()
        .filter(|b| b.test == BoundaryTest::PlusOne)
        .collect();
    assert_eq!(curves.len(), 2, "{:?}", map.boundaries);
    let mut branches = Vec::new();
    for b in curves {
        assert!(b.points.len() >= 4, "{:?}", b.points);
        let side = (b.points[0][0] - X0).signum();
        for p in &b.points {
            assert!(g(p[0], p[1]).abs() < 1e-9, "{p:?} off the hyperbola");
            assert_eq!(
                (p[0] - X0).signum(),
                side,
                "a curve switches branch at {p:?}"
            );
            assert_eq!(
                (p[1] - Y0).signum(),
                side,
                "a curve switches branch at {p:?}"
            );
        }
        branches.push(side);
    }
    branches.sort_by(f64::total_cmp);
    assert_eq!(branches, [-1.0, 1.0]);
}

/// [`Hyperbola`] integrating itself ([`geardyn_stability::monodromy`]), counting the
/// monodromies it is asked for.
struct Counted(std::sync::atomic::AtomicU64);

impl LtvFamily for Counted {
    fn matrices(&self, x: f64, y: f64) -> Result<LtvMatrices, StabilityError> {
        Hyperbola.matrices(x, y)
    }
    fn excitation(&self, x: f64, y: f64) -> Result<Excitation, StabilityError> {
        Hyperbola.excitation(x, y)
    }
    fn base(&self) -> Result<LtvMatrices, StabilityError> {
        Hyperbola.base()
    }
    fn fixed_matrices(&self) -> bool {
        false
    }
    fn integrates_itself(&self) -> bool {
        true
    }
    fn own_monodromy(
        &self,
        x: f64,
        y: f64,
        tol: f64,
    ) -> Result<(DMatrix<f64>, usize), StabilityError> {
        self.0.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let m = geardyn_stability::monodromy(
            &Hyperbola.matrices(x, y)?,
            &Hyperbola.excitation(x, y)?,
            tol,
        )?;
        Ok((m.matrix, m.cells))
    }
}

#[test]
fn the_map_counts_every_monodromy_it_computes() {
    // the grid, the zeros refined on the edges and the saddle cell's centre: the
    // family counts its own calls
    let fam = Counted(std::sync::atomic::AtomicU64::new(0));
    let (x, y) = (Axis::new("x", -1.0, 1.0, 10), Axis::new("y", -0.4, 1.6, 10));
    let map = floquet_map(&fam, &x, &y, &MapOptions::default()).unwrap();
    assert!(map.stats.edge_zeros > 0, "{:?}", map.stats);
    assert_eq!(map.stats.monodromies, fam.0.into_inner());
}
