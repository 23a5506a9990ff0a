//! Host side of `shaders/ghost_rows.wgsl`: the multirate step's ghost rows, coarser
//! rows near a level's rows interpolated in time while it steps (held after their
//! own step, blended before each finer one; `reflux` puts them back).

use super::buffers::Buf;
use super::kernels::{Access::*, Groups, Kernel};
use crate::config::Numerics;

const GHOST_BINDINGS: &[(Buf, super::kernels::Access)] = &[
    (Buf::Grid, Uniform),
    (Buf::Profiles, Read),
    (Buf::Rowsum, Read),
    (Buf::Status, ReadWrite),
    (Buf::Bands, Read),
    (Buf::Motion, Read),
    (Buf::Before, Read),
    (Buf::BeforeL, Read),
    (Buf::Cons, ReadWrite),
    (Buf::ConsL, ReadWrite),
    (Buf::Held, ReadWrite),
    (Buf::HeldL, ReadWrite),
];

/// A level's rows that finer levels blend, at the end of its step, into `held`.
pub const HOLD_GHOSTS: Kernel = Kernel {
    name: "hold_ghosts",
    file: "ghost_rows.wgsl",
    wgsl: include_str!("../../shaders/ghost_rows.wgsl"),
    bindings: GHOST_BINDINGS,
    generated: None,
    runs: Numerics::multirate_step,
    groups: Groups::Cells,
};

/// The ghost rows at the step's time, into `cons`.
pub const BLEND_GHOSTS: Kernel = Kernel {
    name: "blend_ghosts",
    ..HOLD_GHOSTS
};
