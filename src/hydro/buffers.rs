//! The ensemble's GPU buffers, in one table: each `Buf` knows its name in the
//! kernels, its WGSL type, what it holds, how it is used and its size for a `Shape`
//! (`Buf::spec`). `Buffers` allocates them all from that table and is indexed by
//! `Buf`; the limits check (`limits.rs`) reads the same sizes; the kernels' preludes
//! declare them from the same names and types (`kernels::shader_source`). Adding a
//! buffer is its name in `buffers!` and its arm of `spec` (name, type, role and life,
//! size, what it holds).

use super::kernels::{GridUniform, Kernel, Pipeline, StepUniform, OBJECT_REALS, STEP_STRIDE};
use super::limits::Shape;
use super::torque::TORQUE_PLANES;
use super::{MAXOBJ, RING};
use crate::config::Precision;
use crate::gpu::Gpu;

/// Declares `Buf` and `Buf::ALL` (in declaration order, the order `Buffers` holds
/// them) from one list.
macro_rules! buffers {
    ($($b:ident),* $(,)?) => {
        /// Every buffer of an ensemble, by name.
        #[derive(Clone, Copy, Debug, PartialEq, Eq)]
        pub enum Buf {
            $($b),*
        }

        impl Buf {
            /// Every buffer, in declaration order.
            pub const ALL: [Buf; [$(Buf::$b),*].len()] = [$(Buf::$b),*];
        }
    };
}

buffers! {
    Grid,
    Profiles,
    Cons,
    ConsL,
    Sourced,
    Objects,
    Torque,
    Rowsum,
    Status,
    Angles,
    Spectrum,
    SpectrumL,
    Bands,
    Motion,
    Register,
    Before,
    BeforeL,
    Held,
    HeldL,
    Steps,
}

/// How a buffer is used.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Role {
    /// Group 0 of every kernel, `var<uniform>`, written once by the host.
    Uniform,
    /// Group 0, `var<storage>`: bound whole by the kernels that list it, and copied.
    Storage,
    /// Group 1, one step's uniforms at a dynamic offset of `STEP_STRIDE`.
    Steps,
}

/// How long a buffer's bytes live.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Life {
    /// The run's state or its constants: carried over when the buffers grow
    /// (`Ensemble::ensure_capacity`).
    Kept,
    /// Rewritten every interval or every step.
    Interval,
    /// An output of the interval: read back through the readback ring and cleared for
    /// the next (`Ensemble::submit_interval`, `complete_oldest`, at
    /// `Sizes::read_back_range`).
    ReadBack,
}

/// One row of the table.
pub struct BufSpec {
    /// Its name in the kernels and its label.
    pub name: &'static str,
    /// Its WGSL type (`real` is the ensemble's precision).
    pub wgsl: &'static str,
    /// What it holds, as the prelude's comment says.
    pub holds: &'static str,
    pub role: Role,
    pub life: Life,
    /// Bytes before rounding up (`Sizes::of`): of `shape` marched in `nchunk` runs per
    /// row.
    pub bytes: fn(&Shape, u64) -> u64,
}

/// Products saturate: a size past u64 is refused like any size past the limit.
pub(super) fn mul(factors: &[u64]) -> u64 {
    factors.iter().fold(1u64, |a, &b| a.saturating_mul(b))
}

fn real(s: &Shape) -> u64 {
    match s.precision {
        Precision::F32 => 4,
        Precision::F64 => 8,
    }
}

/// Cells of every member.
fn plane(s: &Shape) -> u64 {
    mul(&[s.members, s.nr, s.nphi])
}

/// The spectral shift's rows in transform (`spectrum`, `spectrum_l`) exist only where
/// it runs.
fn spectral_rows(s: &Shape) -> u64 {
    if s.spectral {
        mul(&[4, plane(s), real(s)])
    } else {
        0
    }
}

/// A plane of the multirate step's (the rows' state at their step's start, the ghost
/// rows held) exists only where it runs, `per_cell` reals per cell.
fn multirate_plane(s: &Shape, per_cell: u64) -> u64 {
    if s.multirate {
        mul(&[per_cell, plane(s), real(s)])
    } else {
        0
    }
}

/// The words of `status`, in order: what the kernels report that the host decodes
/// (`complete_oldest`). Word i of each is `index(nmem, i)` on the host and
/// `status_<name>(i)` in the kernels, both from `first`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StatusWord {
    /// One word: the first step of the interval with a bad cell (Σ ≤ 0 or NaN), as
    /// its complement (atomicMax keeps the first).
    BadStep,
    /// Per member: the CFL inverse time, as f32 bits (positive floats order as u32).
    Cfl,
    /// Per member: the faces the spectral shift moved with its PPM fallback.
    Fallback,
    /// Per step: its first bad cell, as the complement of its index.
    BadCell,
}

impl StatusWord {
    pub const ALL: [StatusWord; 4] = [
        StatusWord::BadStep,
        StatusWord::Cfl,
        StatusWord::Fallback,
        StatusWord::BadCell,
    ];

    /// Its name in the kernels and its first word, as a + k·nmem.
    fn first(self) -> (&'static str, u64, u64) {
        match self {
            StatusWord::BadStep => ("bad_step", 0, 0),
            StatusWord::Cfl => ("cfl", 1, 0),
            StatusWord::Fallback => ("fallback", 1, 1),
            StatusWord::BadCell => ("bad_cell", 1, 2),
        }
    }

    /// Word i of it, with `nmem` members.
    pub fn index(self, nmem: u64, i: u64) -> u64 {
        let (_, a, k) = self.first();
        a.saturating_add(k.saturating_mul(nmem)).saturating_add(i)
    }

    /// The kernels' `status_<name>(i)`, emitted in the prelude.
    pub fn wgsl(self) -> String {
        let (name, a, k) = self.first();
        format!("fn status_{name}(i: u32) -> u32 {{\n    return {a}u + {k}u * grid.nmem + i;\n}}\n")
    }
}

impl Buf {
    /// Its row of the table: one arm per buffer, so the function is as long as the
    /// table.
    pub fn spec(self) -> BufSpec {
        use Life::{Interval, Kept, ReadBack};
        use Role::{Steps, Storage, Uniform};
        let b = |name, wgsl, (role, life), bytes, holds| BufSpec {
            name,
            wgsl,
            holds,
            role,
            life,
            bytes,
        };
        match self {
            Buf::Grid => b(
                "grid",
                "Grid",
                (Uniform, Kept),
                |_, _| size_of::<GridUniform>() as u64,
                "the ensemble's constants",
            ),
            Buf::Profiles => b(
                "profiles",
                "array<real>",
                (Storage, Kept),
                |s, _| mul(&[s.members, super::profiles::NPROF as u64, s.nr, real(s)]),
                "radial profiles: NPROF planes of nr values per member (profiles.rs)",
            ),
            Buf::Cons => b(
                "cons",
                "array<vec4<real>>",
                (Storage, Kept),
                |s, _| mul(&[4, plane(s), real(s)]),
                "the conservative state between steps: (Σ, Σ v_r⁻, Σ v_r⁺, Σ δℓ⁻) per cell",
            ),
            Buf::ConsL => b(
                "cons_l",
                "array<real>",
                (Storage, Kept),
                |s, _| mul(&[plane(s), real(s)]),
                "Σ δℓ⁺ per cell",
            ),
            Buf::Sourced => b(
                "sourced",
                "array<vec4<real>>",
                (Storage, Interval),
                |s, _| mul(&[4, plane(s), real(s)]),
                "after the source step: (Σ*, v_r* on the inner face, δv* on the left face, 0)",
            ),
            Buf::Objects => b(
                "objects",
                "array<Object>",
                (Storage, Interval),
                |s, _| {
                    mul(&[
                        s.capacity,
                        s.members,
                        MAXOBJ as u64,
                        OBJECT_REALS as u64,
                        real(s),
                    ])
                },
                "the bodies of every step of the interval [step][member][MAXOBJ]",
            ),
            Buf::Torque => b(
                "torque",
                "array<real>",
                (Storage, ReadBack),
                |s, nchunk| {
                    mul(&[
                        TORQUE_PLANES.len() as u64,
                        s.members,
                        s.nobj,
                        s.nr,
                        nchunk,
                        real(s),
                    ])
                },
                "TORQUE_PLANES planes of [member][body][row][run] (torque.rs)",
            ),
            Buf::Rowsum => b(
                "rowsum",
                "array<real>",
                (Storage, Interval),
                |s, nchunk| mul(&[s.members, s.nr, nchunk, real(s)]),
                "Σ of δv* over each run of each row [member][row][run], for the row means",
            ),
            Buf::Status => b(
                "status",
                "array<atomic<u32>>",
                (Storage, ReadBack),
                |s, _| mul(&[StatusWord::BadCell.index(s.members, s.capacity), 4]),
                "the status words (`StatusWord`); cleared every interval",
            ),
            Buf::Angles => b(
                "angles",
                "array<vec4<real>>",
                (Storage, Kept),
                |s, _| mul(&[4, s.nphi, real(s)]),
                "per column: (cos φ, sin φ) at the cell centre and at the left face φ_i = iΔφ",
            ),
            Buf::Spectrum => b(
                "spectrum",
                "array<vec4<real>>",
                (Storage, Interval),
                |s, _| spectral_rows(s),
                "the spectral shift's row in transform, one plane: (Σv_r⁻ + iΣv_r⁺, \
                 Σδℓ⁻ + iΣδℓ⁺) per cell, then the momenta of the shifted row",
            ),
            Buf::SpectrumL => b(
                "spectrum_l",
                "array<vec2<real>>",
                (Storage, Interval),
                |s, _| spectral_rows(s) / 2,
                "the spectral shift's row in transform, one plane: Σ (complex) per cell, \
                 then the shifted row's Σ",
            ),
            Buf::Bands => b(
                "bands",
                "array<u32>",
                (Storage, Kept),
                |s, _| mul(&[4, super::multirate::Bands::words_for(s.nr as usize) as u64]),
                "the multirate step's rows (`multirate::Bands::words`): per row its level, \
                 per face its band slot, per slot its face, per level its ghost rows",
            ),
            Buf::Motion => b(
                "motion",
                "array<real>",
                (Storage, Interval),
                |s, _| mul(&[s.members, s.nr, real(s)]),
                "each row's uniform motion in its latest step, in cells [member][row]",
            ),
            Buf::Register => b(
                "crossed",
                "array<vec4<real>>",
                (Storage, Interval),
                |s, _| {
                    if s.multirate {
                        mul(&[
                            s.members,
                            super::multirate::MAX_BAND_FACES as u64,
                            4,
                            s.nphi,
                            4,
                            real(s),
                        ])
                    } else {
                        0
                    }
                },
                "what crossed each band face per column [member][slot][4][column]: in the \
                 coarse row's step (mass, ·v_r⁻, ·v_r⁺, ·ℓ⁻; ·ℓ⁺, the viscous stress's \
                 angular momentum at the column's left corner), and so far in the finer \
                 row's steps (the same), ℓ from ℓ0 of the row below the face",
            ),
            Buf::Before => b(
                "before",
                "array<vec4<real>>",
                (Storage, Interval),
                |s, _| multirate_plane(s, 4),
                "each row's `cons` at its latest step's start",
            ),
            Buf::BeforeL => b(
                "before_l",
                "array<real>",
                (Storage, Interval),
                |s, _| multirate_plane(s, 1),
                "each row's `cons_l` at its latest step's start",
            ),
            Buf::Held => b(
                "held",
                "array<vec4<real>>",
                (Storage, Interval),
                |s, _| multirate_plane(s, 4),
                "the ghost rows' `cons` while a finer level steps",
            ),
            Buf::HeldL => b(
                "held_l",
                "array<real>",
                (Storage, Interval),
                |s, _| multirate_plane(s, 1),
                "the ghost rows' `cons_l` while a finer level steps",
            ),
            Buf::Steps => b(
                "step",
                "Step",
                (Steps, Interval),
                |s, _| mul(&[s.capacity, STEP_STRIDE]),
                "one step of the interval, at a dynamic offset",
            ),
        }
    }

    pub fn name(self) -> &'static str {
        self.spec().name
    }

    /// The buffers the host reads back every interval, in the ring's order.
    pub fn read_back() -> impl Iterator<Item = Buf> {
        Buf::ALL
            .into_iter()
            .filter(|b| b.spec().life == Life::ReadBack)
    }

    fn usage(self) -> wgpu::BufferUsages {
        use wgpu::BufferUsages as U;
        match self.spec().role {
            Role::Uniform => U::UNIFORM | U::COPY_DST | U::COPY_SRC,
            Role::Storage => U::STORAGE | U::COPY_DST | U::COPY_SRC,
            Role::Steps => U::UNIFORM | U::COPY_DST,
        }
    }
}

/// Bytes of every buffer of an ensemble, as allocated (at least 32, one vec4 of f64, a
/// multiple of 16).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Sizes {
    bytes: [u64; Buf::ALL.len()],
}

fn allocated(bytes: u64) -> u64 {
    bytes
        .max(32)
        .checked_next_multiple_of(16)
        .unwrap_or(u64::MAX)
}

impl Sizes {
    /// The buffers of `shape` marched in runs of `nchunk` per row.
    pub fn of(shape: &Shape, nchunk: u64) -> Sizes {
        Sizes {
            bytes: Buf::ALL.map(|b| allocated((b.spec().bytes)(shape, nchunk))),
        }
    }

    pub fn get(&self, b: Buf) -> u64 {
        self.bytes[b as usize]
    }

    /// Each of the `RING` readback buffers: every buffer read back, in `Buf::ALL`'s
    /// order (the torques, then the status words).
    pub fn readback(&self) -> u64 {
        Buf::read_back()
            .map(|b| self.get(b))
            .fold(0u64, |a, n| a.saturating_add(n))
    }

    /// Where buffer `b` lies in a readback ring buffer (`Buf::read_back`'s order).
    pub(super) fn read_back_range(&self, b: Buf) -> std::ops::Range<u64> {
        let mut start = 0;
        for r in Buf::read_back() {
            if r == b {
                return start..start + self.get(r);
            }
            start += self.get(r);
        }
        panic!("`{}` is not read back (Buf::spec)", b.name())
    }

    /// The buffers the kernels bind whole as storage.
    pub fn storage(&self) -> impl Iterator<Item = (&'static str, u64)> + '_ {
        Buf::ALL
            .into_iter()
            .filter(|b| b.spec().role == Role::Storage)
            .map(|b| (b.name(), self.get(b)))
    }

    /// Every buffer (the readback ring once: its `RING` buffers are alike).
    pub fn all(&self) -> impl Iterator<Item = (&'static str, u64)> + '_ {
        Buf::ALL
            .into_iter()
            .map(|b| (b.name(), self.get(b)))
            .chain([("readback", self.readback())])
    }
}

/// The ensemble's buffers, indexed by `Buf`, and the readback ring the host maps.
pub(super) struct Buffers {
    bufs: Vec<wgpu::Buffer>,
    pub(super) ring: Vec<wgpu::Buffer>,
    /// Their sizes, from which the ring's layout is read.
    pub(super) sizes: Sizes,
}

impl std::ops::Index<Buf> for Buffers {
    type Output = wgpu::Buffer;

    fn index(&self, b: Buf) -> &wgpu::Buffer {
        &self.bufs[b as usize]
    }
}

impl Buffers {
    /// The buffers of `shape`, marched in runs of `nchunk` per row.
    pub(super) fn new(gpu: &Gpu, shape: &Shape, nchunk: usize) -> Buffers {
        let sizes = Sizes::of(shape, nchunk as u64);
        let mk = |label: &str, size: u64, usage: wgpu::BufferUsages| {
            gpu.device.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage,
                mapped_at_creation: false,
            })
        };
        Buffers {
            bufs: Buf::ALL
                .iter()
                .map(|&b| mk(b.name(), sizes.get(b), b.usage()))
                .collect(),
            ring: (0..RING)
                .map(|_| {
                    mk(
                        "readback",
                        sizes.readback(),
                        wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                    )
                })
                .collect(),
            sizes,
        }
    }

    /// Group 0 of kernel `k`: its declared buffers, in its order.
    pub(super) fn bind_group(&self, gpu: &Gpu, k: &Kernel, p: &Pipeline) -> wgpu::BindGroup {
        let entries: Vec<wgpu::BindGroupEntry> = k
            .bindings
            .iter()
            .enumerate()
            .map(|(i, &(b, _))| wgpu::BindGroupEntry {
                binding: i as u32,
                resource: self[b].as_entire_binding(),
            })
            .collect();
        gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some(k.name),
            layout: &p.layout0,
            entries: &entries,
        })
    }

    /// Group 1: one step's uniforms, at a dynamic offset.
    pub(super) fn bind_step(&self, gpu: &Gpu, layout: &wgpu::BindGroupLayout) -> wgpu::BindGroup {
        gpu.device.create_bind_group(&wgpu::BindGroupDescriptor {
            label: Some("step"),
            layout,
            entries: &[wgpu::BindGroupEntry {
                binding: 0,
                resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                    buffer: &self[Buf::Steps],
                    offset: 0,
                    size: wgpu::BufferSize::new(size_of::<StepUniform>() as u64),
                }),
            }],
        })
    }
}

pub(super) fn real_bytes(values: &[f64], precision: Precision) -> Vec<u8> {
    match precision {
        Precision::F32 => {
            let v: Vec<f32> = values.iter().map(|&x| x as f32).collect();
            bytemuck::cast_slice(&v).to_vec()
        }
        Precision::F64 => bytemuck::cast_slice(values).to_vec(),
    }
}

pub(super) fn real_values(bytes: &[u8], precision: Precision) -> Vec<f64> {
    match precision {
        Precision::F32 => bytemuck::pod_collect_to_vec::<u8, f32>(bytes)
            .into_iter()
            .map(f64::from)
            .collect(),
        Precision::F64 => bytemuck::pod_collect_to_vec::<u8, f64>(bytes),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_buffer_is_in_the_table_once_in_its_place() {
        for (i, b) in Buf::ALL.iter().enumerate() {
            assert_eq!(*b as usize, i, "{b:?} out of place in Buf::ALL");
            for other in &Buf::ALL[i + 1..] {
                assert_ne!(b.name(), other.name());
            }
        }
    }

    #[test]
    fn every_group_0_buffer_is_bound_by_a_kernel() {
        for b in Buf::ALL
            .into_iter()
            .filter(|b| b.spec().role != Role::Steps)
        {
            assert!(
                super::super::kernels::all_kernels()
                    .any(|k| k.bindings.iter().any(|&(x, _)| x == b)),
                "no kernel binds `{}`",
                b.name()
            );
        }
    }
}
