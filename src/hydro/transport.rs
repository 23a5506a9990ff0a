//! Host side of `shaders/transport.wgsl`: radial and azimuthal van Leer transport
//! with FARGO orbital advection.

use super::Ensemble;

impl Ensemble {
    /// Record one `transport` dispatch of the step whose uniforms sit at `offset`.
    pub(super) fn transport(&self, pass: &mut wgpu::ComputePass<'_>, offset: u32) {
        self.dispatch(pass, &self.pipes.transport, offset);
    }
}
