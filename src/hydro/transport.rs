//! Host side of `shaders/transport.wgsl`: radial van Leer transport, then azimuthal
//! transport with FARGO orbital advection (residual with van Leer, row-uniform
//! fraction with PPM or a semi-Lagrangian WENO remap, whole-cell shift).

use super::kernels::{Access::*, Buf, Kernel};
use super::Ensemble;

/// Radial then azimuthal transport with orbital advection.
pub const TRANSPORT: Kernel = Kernel {
    name: "transport",
    wgsl: include_str!("../../shaders/transport.wgsl"),
    bindings: &[
        (Buf::Grid, Uniform),
        (Buf::Profiles, Read),
        (Buf::Sourced, Read),
        (Buf::Rowsum, Read),
        (Buf::Cons, ReadWrite),
        (Buf::ConsL, ReadWrite),
        (Buf::Status, ReadWrite),
    ],
    generated: None,
};

impl Ensemble {
    /// Record one `transport` dispatch of the step whose uniforms sit at `offset`.
    pub(super) fn transport(&self, pass: &mut wgpu::ComputePass<'_>, offset: u32) {
        self.dispatch(pass, &self.transport, &self.bind_transport, offset);
    }
}
