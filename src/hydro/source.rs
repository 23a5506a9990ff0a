//! Host side of `shaders/source.wgsl`: forces, viscosity, artificial viscosity,
//! damping, and the disc's force on every body (reduced per workgroup).

use super::Ensemble;

impl Ensemble {
    /// Record one `source` dispatch of the step whose uniforms sit at `offset`.
    pub(super) fn source(&self, pass: &mut wgpu::ComputePass<'_>, offset: u32) {
        self.dispatch(pass, &self.source, &self.bind_source, offset);
    }
}
