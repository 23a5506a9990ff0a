//! Host side of `shaders/reflux.wgsl`: the multirate step's refluxing at band faces.

use super::buffers::Buf;
use super::kernels::{Access::*, Groups, Kernel};
use crate::config::Numerics;

/// The ghost rows put back, then what crossed each band face in the finer steps in
/// place of the coarse step's.
pub const REFLUX: Kernel = Kernel {
    name: "reflux",
    file: "reflux.wgsl",
    wgsl: include_str!("../../shaders/reflux.wgsl"),
    bindings: &[
        (Buf::Grid, Uniform),
        (Buf::Profiles, Read),
        (Buf::Rowsum, Read),
        (Buf::Status, ReadWrite),
        (Buf::Bands, Read),
        (Buf::Motion, Read),
        (Buf::Register, Read),
        (Buf::Held, ReadWrite),
        (Buf::HeldL, ReadWrite),
        (Buf::Cons, ReadWrite),
        (Buf::ConsL, ReadWrite),
    ],
    generated: None,
    runs: Numerics::multirate_step,
    groups: Groups::Columns,
};
