//! The saltation matrix: the jump of the monodromy where the vector field jumps at a
//! crossing.

use super::*;

impl<'s, S: PwlSystem + ?Sized> Engine<'s, S> {
    /// `mono = S mono` with the saltation matrix at a switch `from -> to` at
    /// `(phase, z)`: `S = I + (f_to - f_from) n^T / (n^T f_from)`, the identity (left
    /// out) for a continuous field. Works in the engine's scratch buffers.
    #[allow(clippy::too_many_arguments)]
    pub(super) fn apply_saltation(
        &mut self,
        from: Region,
        to: Region,
        phase: f64,
        z: &DVector<f64>,
        bd: &Boundary,
        t_abs: f64,
        mono: &mut DMatrix<f64>,
    ) -> Result<(), FlowError> {
        let Salt { a, f_from, jump } = &mut self.salt;
        self.sys.matrix(from, phase, a);
        f_from.gemv(1.0, a, z, 0.0);
        self.sys.matrix(to, phase, a);
        jump.gemv(1.0, a, z, 0.0);
        *jump -= &*f_from;
        if jump.amax() <= 1e-13 * f_from.amax().max(1.0) {
            return Ok(());
        }
        let v = f_from[bd.pos];
        if v.abs() < 1e-300 {
            return Err(FlowError::TangentialSaltation {
                clearance: bd.clearance,
                t: t_abs,
            });
        }
        a.fill_with_identity();
        for i in 0..a.nrows() {
            a[(i, bd.pos)] += jump[i] / v;
        }
        self.prod.gemm(1.0, a, mono, 0.0);
        std::mem::swap(mono, &mut self.prod);
        Ok(())
    }
}
