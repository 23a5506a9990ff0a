//! Host side of `shaders/source.wgsl`: forces, viscosity, artificial viscosity,
//! damping, and the disc's force on every body (summed along each thread's run).

use super::buffers::Buf;
use super::kernels::{always, Access::*, Groups, Kernel};

/// Forces, viscosity, damping, the disc's pull on the bodies, the CFL measure and
/// the row sums of δv*.
pub const SOURCE: Kernel = Kernel {
    name: "source",
    file: "source.wgsl",
    wgsl: include_str!("../../shaders/source.wgsl"),
    bindings: &[
        (Buf::Grid, Uniform),
        (Buf::Profiles, Read),
        (Buf::Bands, Read),
        (Buf::Register, ReadWrite),
        (Buf::Cons, Read),
        (Buf::ConsL, Read),
        (Buf::Objects, Read),
        (Buf::Angles, Read),
        (Buf::Sourced, ReadWrite),
        (Buf::Torque, ReadWrite),
        (Buf::Rowsum, ReadWrite),
        (Buf::Status, ReadWrite),
    ],
    generated: None,
    runs: always,
    groups: Groups::Runs,
};
