//! Host side of `shaders/transport.wgsl`: radial van Leer transport, then azimuthal
//! transport with FARGO orbital advection (residual with van Leer, row-uniform
//! fraction with PPM or a semi-Lagrangian WENO remap, whole-cell shift).

use super::buffers::Buf;
use super::kernels::{always, Access::*, Groups, Kernel};

/// Radial then azimuthal transport with orbital advection.
pub const TRANSPORT: Kernel = Kernel {
    name: "transport",
    file: "transport.wgsl",
    wgsl: include_str!("../../shaders/transport.wgsl"),
    bindings: &[
        (Buf::Grid, Uniform),
        (Buf::Profiles, Read),
        (Buf::Bands, Read),
        (Buf::Motion, ReadWrite),
        (Buf::Register, ReadWrite),
        (Buf::Before, ReadWrite),
        (Buf::BeforeL, ReadWrite),
        (Buf::Sourced, Read),
        (Buf::Rowsum, Read),
        (Buf::Cons, ReadWrite),
        (Buf::ConsL, ReadWrite),
        (Buf::Status, ReadWrite),
    ],
    generated: None,
    runs: always,
    groups: Groups::Runs,
};
