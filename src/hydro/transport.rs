//! Host side of `shaders/transport.wgsl`: radial and azimuthal van Leer transport
//! with FARGO orbital advection.

use super::Ensemble;

/// Rows per thread: a column is loaded once for two rows (the load instructions,
/// not the arithmetic, dominate on a software adapter).
pub(super) const TRANSPORT_ROWS: usize = 2;

impl Ensemble {
    /// Record one `transport` dispatch of the step whose uniforms sit at `offset`.
    pub(super) fn transport(&self, pass: &mut wgpu::ComputePass<'_>, offset: u32) {
        self.dispatch(pass, &self.pipes.transport, offset, TRANSPORT_ROWS);
    }
}
