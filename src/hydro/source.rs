//! Host side of `shaders/source.wgsl`: forces, viscosity, artificial viscosity,
//! damping, and the disc's force on every body (reduced per workgroup).

use super::Ensemble;

/// Rows per thread: a column is loaded once for two rows (the load instructions,
/// not the arithmetic, dominate on a software adapter).
pub(super) const SOURCE_ROWS: usize = 2;

impl Ensemble {
    /// Record one `source` dispatch of the step whose uniforms sit at `offset`.
    pub(super) fn source(&self, pass: &mut wgpu::ComputePass<'_>, offset: u32) {
        self.dispatch(pass, &self.pipes.source, offset, SOURCE_ROWS);
    }
}
