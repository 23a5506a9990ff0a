//! The contract between the host and the kernels, in one place: the buffers each
//! kernel binds (by name; the binding index is the position in the kernel's list, as
//! linebender/vello's `shaders.rs` declares them), the uniform and body layouts, and
//! every constant the kernels share with the host. The WGSL prelude of each kernel is
//! emitted from these declarations (`shader_source`), so neither side holds a copy.

use super::buffers::{Buf, StatusWord};
use super::profiles::{MISC, NPROF, PLANES};
use super::terms::Terms;
use super::torque::TORQUE_PLANES;
use super::MAXOBJ;
use crate::config::{Numerics, Precision, SubcellRemap};
use crate::gpu::Gpu;
use std::fmt::Write;

/// Declares a `#[repr(C)]` uniform struct and its WGSL twin from one field list.
macro_rules! uniform_struct {
    ($(#[doc = $doc:literal])* $name:ident as $wgsl:literal {
        $($(#[doc = $fdoc:literal])* $field:ident: $ty:ident,)*
    }) => {
        $(#[doc = $doc])*
        #[repr(C)]
        #[derive(Clone, Copy, Debug, Default, bytemuck::Pod, bytemuck::Zeroable)]
        pub struct $name {
            $($(#[doc = $fdoc])* pub $field: $ty,)*
        }

        impl $name {
            /// The same struct in WGSL.
            pub const WGSL: &'static str = concat!(
                "struct ", $wgsl, " {\n",
                $("    ", stringify!($field), ": ", stringify!($ty), ",\n",)*
                "}\n"
            );
        }
    };
}

uniform_struct! {
    /// What every kernel knows of the ensemble (`grid`, fixed for a run).
    GridUniform as "Grid" {
        nr: u32,
        nphi: u32,
        nmem: u32,
        nobj: u32,
        /// Runs per row.
        nchunk: u32,
        /// Cells per run.
        seg_len: u32,
        /// log2 of seg_len where the rows are run-interleaved (layout.rs).
        seg_shift: u32,
        /// The terms applied (`Terms`): all but in tests.
        terms: u32,
        /// Bit 0: orbital advection; bit 1: rows run-interleaved (layout.rs); bit 2:
        /// multirate stepping (`bands`).
        flags: u32,
        cfl: f32,
        cvnr: f32,
        /// The highest level of the multirate step (0: single rate).
        top: u32,
        /// Band faces (`multirate::Bands::faces`).
        nslot: u32,
    }
}

uniform_struct! {
    /// One step of an interval (`step`, at a dynamic offset of `STEP_STRIDE` bytes).
    StepUniform as "Step" {
        /// dt = dt_hi + dt_lo: exact enough for f64 kernels.
        dt_hi: f32,
        dt_lo: f32,
        /// Index of this step's body block in `objects`.
        slot: u32,
        /// Bit 0: first step of a sample interval (record instantaneous torques).
        flags: u32,
        /// The level whose rows this step advances, by 2^level dt0 (0: single rate).
        level: u32,
        /// Its start within the multirate step, in dt0.
        substep: u32,
        /// The rows `source` covers, [source_lo, source_hi), and `transport` and
        /// `spectral_shift`, [transport_lo, transport_hi) (`Bands::dispatch_rows`).
        source_lo: u32,
        source_hi: u32,
        transport_lo: u32,
        transport_hi: u32,
    }
}

/// Bytes per step entry in the dynamic-offset uniform buffer.
pub const STEP_STRIDE: u64 = 256;

/// The fields of one body at one step (`Object`, all `real`), in the grid's frame
/// at the step's start; `BodyStep::gpu` writes them in this order.
pub const OBJECT_FIELDS: [&str; 8] = [
    "x", "y", "vx", "vy",      // position and velocity in the grid frame
    "mu",      // G M_p / (G M): 0 for passive particles
    "eps2",    // softening length squared
    "ind",     // μ / |r_p|³, the indirect term's coefficient
    "present", // 1 if the slot is used
];
/// Reals per body in `objects`.
pub const OBJECT_REALS: usize = OBJECT_FIELDS.len();

/// Rows per kernel thread: a column is loaded once for two rows (on a software
/// adapter the load instructions, not the arithmetic, dominate). The kernels are
/// written for two.
pub const ROWS_PER_THREAD: usize = 2;

/// How a kernel uses a buffer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Access {
    Uniform,
    Read,
    ReadWrite,
}

/// How a kernel covers the grid: its workgroups along x (z is the member).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Groups {
    /// A thread per run of `ROWS_PER_THREAD` rows (`Placement::groups`): the marches.
    Runs,
    /// An invocation per row, `SPECTRAL_WG` rows a workgroup.
    Rows,
    /// An invocation per cell of the rows given (`WG` a workgroup): the ghost rows.
    Cells,
    /// An invocation per column (`WG` a workgroup): the refluxing.
    Columns,
}

impl Groups {
    /// Workgroups along x over `nr` rows of one member (the dispatch and the limits
    /// check both count them here).
    pub fn count(self, placement: &super::layout::Placement, nr: u64) -> u64 {
        let wg = placement.wg as u64;
        match self {
            Groups::Runs => placement.groups(nr),
            Groups::Rows => nr.div_ceil(SPECTRAL_WG as u64),
            Groups::Cells => (nr * placement.nphi as u64).div_ceil(wg),
            Groups::Columns => (placement.nphi as u64).div_ceil(wg),
        }
    }
}

/// One compute kernel of the step: its entry point, its file, its bindings of group 0
/// numbered in the order listed, when it runs and how it covers the grid. Each is
/// declared in the host file of its file's name (`source::SOURCE`,
/// `transport::TRANSPORT`, `spectral_shift::SPECTRAL_SHIFT`; the multirate step's
/// `ghost_rows::HOLD_GHOSTS`, `ghost_rows::BLEND_GHOSTS`, `reflux::REFLUX`) and listed
/// once in `STEP_KERNELS` or `BAND_KERNELS` (`all_kernels`), which the ensemble, the
/// interval, the profiler and the limits check iterate. Group 1 holds `step` for every
/// kernel.
pub struct Kernel {
    pub name: &'static str,
    /// Its file in `shaders/` and the file's text (kernels of one physical step may
    /// share a file: the ghost rows' two).
    pub file: &'static str,
    pub wgsl: &'static str,
    pub bindings: &'static [(Buf, Access)],
    /// WGSL the kernel's file calls, written for the variant (the FFT schedule of
    /// `spectral_shift`, unrolled for the row length).
    pub generated: Option<fn(Variant) -> String>,
    /// Whether a step with these numerics runs it.
    pub runs: fn(&Numerics) -> bool,
    pub groups: Groups,
}

/// For the kernels every step runs.
pub fn always(_: &Numerics) -> bool {
    true
}

use Access::{Read, ReadWrite, Uniform};

/// The kernels of a step, in order (each runs where its `runs` says).
pub const STEP_KERNELS: [&Kernel; 3] = [
    &super::source::SOURCE,
    &super::transport::TRANSPORT,
    &super::spectral_shift::SPECTRAL_SHIFT,
];

/// The kernels around a level's step in the multirate step (`multirate::Op`): its
/// ghost rows blended before it, its rows that are finer levels' ghost rows held
/// after it, and the refluxing at its band faces (which puts the ghost rows back).
pub const BAND_KERNELS: [&Kernel; 3] = [
    &super::ghost_rows::HOLD_GHOSTS,
    &super::ghost_rows::BLEND_GHOSTS,
    &super::reflux::REFLUX,
];

/// Every kernel: the step's, then the multirate step's.
pub fn all_kernels() -> impl Iterator<Item = &'static Kernel> {
    STEP_KERNELS.into_iter().chain(BAND_KERNELS)
}

/// The names of `STEP_KERNELS`, in order (the profiler's and the sweep's columns).
pub const STEP_KERNEL_NAMES: [&str; STEP_KERNELS.len()] = {
    let mut names = [""; STEP_KERNELS.len()];
    let mut k = 0;
    while k < STEP_KERNELS.len() {
        names[k] = STEP_KERNELS[k].name;
        k += 1;
    }
    names
};

/// What a pipeline is built for: fixed per ensemble, so the kernels' loops over
/// bodies unroll and the unused sub-cell remap compiles away.
#[derive(Debug, Clone, Copy)]
pub struct Variant {
    pub precision: Precision,
    /// Threads per workgroup (layout.rs).
    pub wg: u32,
    /// Bodies per member.
    pub nobj: usize,
    pub remap: SubcellRemap,
    /// Cells per row: the spectral shift's FFT schedule is fixed per pipeline.
    pub nphi: u32,
    /// The multirate step's kernels and registers are there (`numerics.multirate` >
    /// 0): without them, what only the multirate step does is compiled out of the
    /// single-rate kernels (`MULTIRATE`), not skipped at run time.
    pub multirate: bool,
}

/// The sub-cell remaps as the kernels name them.
const REMAPS: [(SubcellRemap, &str); 3] = [
    (SubcellRemap::Ppm, "REMAP_PPM"),
    (SubcellRemap::Weno, "REMAP_WENO"),
    (SubcellRemap::Spectral, "REMAP_SPECTRAL"),
];

/// Rows per workgroup of `spectral_shift` (one invocation per row): one SIMD group of
/// a software adapter's f32 lanes.
pub const SPECTRAL_WG: u32 = 8;

/// The spectral shift's floor (`shaders/spectral_shift.wgsl`, `needs_fallback`): a row
/// whose exact shift takes a cell below this fraction of its donor-cell value is moved
/// with PPM instead. A resolved row never comes near it (a shift by at most half a
/// cell changes a cell by a fraction of its neighbours' difference); a grid-scale
/// spike or a gap edge a few cells wide does, and there the exact shift rings below
/// zero.
pub const SHIFT_FLOOR: f64 = 0.5;

/// Where the fallback looks at velocities (`velocity_rings`): a cell whose Σ and its
/// neighbours' differ by more than this factor (a gap edge or a spike, not a resolved
/// wave, which varies by per cents from cell to cell).
pub const STEEP_RATIO: f64 = 2.0;

/// How far past the range of its cell's and neighbours' specific momenta the shifted
/// one may go, as a fraction of its size (round-off), beyond the range itself.
pub const RING_ROOM: f64 = 1e-3;

/// `Grid.flags`: orbital advection on.
pub const GRID_ORBITAL_ADVECTION: u32 = 1;
/// `Grid.flags`: rows run-interleaved (layout.rs).
pub const GRID_INTERLEAVED: u32 = 2;
/// `Grid.flags`: multirate stepping (rows at their own levels, `bands`).
pub const GRID_MULTIRATE: u32 = 4;
/// `Step.flags`: the first step of a sample interval (the instantaneous torques).
pub const STEP_FIRST: u32 = 1;

/// WENO-Z's ε (Borges et al. 2008; `transport`'s WENO remap and its reference): below
/// any squared difference of a field that matters, above f32's underflow.
pub const WENO_EPS: f32 = 1e-30;

/// The constants the host and the kernels share, by name.
fn shared_constants(v: Variant) -> Vec<(String, usize)> {
    let (wg, nobj) = (v.wg, v.nobj);
    let mut c: Vec<(String, usize)> = vec![
        ("WG".into(), wg as usize),
        ("MAXOBJ".into(), MAXOBJ),
        // Bodies per member in this ensemble, fixed when the pipeline is built: loops
        // over bodies unroll and the per-body sums live in registers.
        ("NOBJ".into(), nobj),
        ("ROWS".into(), ROWS_PER_THREAD),
        ("NPROF".into(), NPROF),
        ("TORQUE_PLANES".into(), TORQUE_PLANES.len()),
    ];
    c.extend(REMAPS.iter().map(|&(r, n)| (n.to_string(), r as usize)));
    c.push(("SUBCELL_REMAP".into(), v.remap as usize));
    c.push(("SPECTRAL_WG".into(), SPECTRAL_WG as usize));
    c.push(("NPHI".into(), v.nphi as usize));
    c.push((
        "GRID_ORBITAL_ADVECTION".into(),
        GRID_ORBITAL_ADVECTION as usize,
    ));
    c.push(("GRID_INTERLEAVED".into(), GRID_INTERLEAVED as usize));
    c.push(("GRID_MULTIRATE".into(), GRID_MULTIRATE as usize));
    c.push(("MULTIRATE".into(), v.multirate as usize));
    c.push(("NO_SLOT".into(), super::multirate::NO_SLOT as usize));
    c.push(("MAX_BAND_FACES".into(), super::multirate::MAX_BAND_FACES));
    c.push((
        "MULTIRATE_MAX".into(),
        crate::config::MULTIRATE_MAX as usize,
    ));
    c.push(("ROW_LISTS".into(), super::multirate::ROW_LISTS));
    c.push(("STEP_FIRST".into(), STEP_FIRST as usize));
    for list in [PLANES, MISC, TORQUE_PLANES] {
        c.extend(list.iter().map(|&(n, v)| (n.to_string(), v)));
    }
    c.extend(
        Terms::EACH
            .iter()
            .map(|(t, _, n)| (n.to_string(), t.0 as usize)),
    );
    c
}

/// WGSL source of one kernel: the prelude emitted from this module, the shared
/// functions of `common.wgsl`, then the kernel's own file.
pub fn shader_source(k: &Kernel, v: Variant) -> String {
    let common = include_str!("../../shaders/common.wgsl");
    // Development aid: LINDBLAD_SHADER_DIR=shaders reads the WGSL at run time.
    let (common, body) = match std::env::var_os("LINDBLAD_SHADER_DIR") {
        Some(dir) => {
            let dir = std::path::PathBuf::from(dir);
            let read = |f: &str| std::fs::read_to_string(dir.join(f)).unwrap_or_default();
            (read("common.wgsl"), read(k.file))
        }
        None => (common.to_string(), k.wgsl.to_string()),
    };
    let real = match v.precision {
        Precision::F32 => "f32",
        Precision::F64 => "f64",
    };
    let mut s = String::new();
    let _ = writeln!(
        s,
        "// Prelude of `{}`, emitted by src/hydro/kernels.rs.",
        k.name
    );
    let _ = writeln!(s, "alias real = {real};");
    for (name, value) in shared_constants(v) {
        let _ = writeln!(s, "const {name}: u32 = {value}u;");
    }
    let _ = writeln!(s, "const SHIFT_FLOOR: f32 = {SHIFT_FLOOR:?};");
    let _ = writeln!(s, "const WENO_EPS: f32 = {WENO_EPS:?};");
    // Abstract floats: `real(…)` of them is the nearest real, as of a literal.
    let _ = writeln!(s, "const STEEP_RATIO = {STEEP_RATIO:?};");
    let _ = writeln!(s, "const RING_ROOM = {RING_ROOM:?};");
    if let Some(generate) = k.generated {
        s.push_str(&generate(v));
    }
    s.push_str(GridUniform::WGSL);
    s.push_str(StepUniform::WGSL);
    for w in StatusWord::ALL {
        s.push_str(&w.wgsl());
    }
    s.push_str("struct Object {\n");
    for f in OBJECT_FIELDS {
        let _ = writeln!(s, "    {f}: real,");
    }
    s.push_str("}\n");
    for (i, &(buf, access)) in k.bindings.iter().enumerate() {
        let b = buf.spec();
        let space = match access {
            Uniform => "uniform",
            Read => "storage, read",
            ReadWrite => "storage, read_write",
        };
        let _ = writeln!(s, "// {}", b.holds);
        let _ = writeln!(
            s,
            "@group(0) @binding({i}) var<{space}> {}: {};",
            b.name, b.wgsl
        );
    }
    let step = Buf::Steps.spec();
    let _ = writeln!(s, "// {}", step.holds);
    let _ = writeln!(
        s,
        "@group(1) @binding(0) var<uniform> {}: {};",
        step.name, step.wgsl
    );
    format!(
        "{s}\n{}\n{}",
        expand_generic(&common),
        expand_generic(&body)
    )
}

/// The scalar and the vec4 case of a formula are written once, in a block of a WGSL
/// file between `// generic<T>` and `// end generic<T>`: each function there is emitted
/// with `T` = `real` and its name's `$` dropped, then with `T` = `vec4<real>` and `$`
/// read as `4` (`ppm_slope` and `ppm_slope4`). WGSL has no generics; its operators
/// and built-ins act on a vec4 lane by lane, so one text serves both.
pub fn expand_generic(src: &str) -> String {
    const BEGIN: &str = "// generic<T>";
    const END: &str = "// end generic<T>";
    let mut out = String::with_capacity(2 * src.len());
    let mut rest = src;
    while let Some(start) = rest.find(BEGIN) {
        out.push_str(&rest[..start]);
        let block = &rest[start..];
        let end = block.find(END).map_or(block.len(), |e| e + END.len());
        for (ty, suffix) in [("real", ""), ("vec4<real>", "4")] {
            out.push_str(&substitute_t(&block[..end], ty).replace('$', suffix));
        }
        rest = &block[end..];
    }
    out.push_str(rest);
    out
}

/// `src` with every identifier `T` replaced by `ty`.
fn substitute_t(src: &str, ty: &str) -> String {
    let ident = |c: char| c.is_ascii_alphanumeric() || c == '_';
    let chars: Vec<char> = src.chars().collect();
    let mut out = String::with_capacity(src.len());
    for (i, &c) in chars.iter().enumerate() {
        let alone = c == 'T'
            && (i == 0 || !ident(chars[i - 1]))
            && chars.get(i + 1).is_none_or(|&n| !ident(n));
        if alone {
            out.push_str(ty);
        } else {
            out.push(c);
        }
    }
    out
}

/// A kernel's pipeline and the layout of its group 0.
pub struct Pipeline {
    pub pipeline: wgpu::ComputePipeline,
    pub layout0: wgpu::BindGroupLayout,
}

/// The layout of group 1, `step`, shared by every kernel.
pub fn step_layout(gpu: &Gpu) -> wgpu::BindGroupLayout {
    gpu.device
        .create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("step"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::COMPUTE,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: true,
                    min_binding_size: wgpu::BufferSize::new(
                        std::mem::size_of::<StepUniform>() as u64
                    ),
                },
                count: None,
            }],
        })
}

impl Kernel {
    /// Build the kernel's pipeline for this ensemble.
    pub fn pipeline(&self, gpu: &Gpu, step_layout: &wgpu::BindGroupLayout, v: Variant) -> Pipeline {
        let d = &gpu.device;
        let entries: Vec<wgpu::BindGroupLayoutEntry> = self
            .bindings
            .iter()
            .enumerate()
            .map(|(i, &(_, access))| wgpu::BindGroupLayoutEntry {
                binding: i as u32,
                visibility: wgpu::ShaderStages::COMPUTE,
                ty: wgpu::BindingType::Buffer {
                    ty: match access {
                        Uniform => wgpu::BufferBindingType::Uniform,
                        Read => wgpu::BufferBindingType::Storage { read_only: true },
                        ReadWrite => wgpu::BufferBindingType::Storage { read_only: false },
                    },
                    has_dynamic_offset: false,
                    min_binding_size: None,
                },
                count: None,
            })
            .collect();
        let layout0 = d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some(self.name),
            entries: &entries,
        });
        let layout = d.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some(self.name),
            bind_group_layouts: &[Some(&layout0), Some(step_layout)],
            immediate_size: 0,
        });
        let desc = wgpu::ShaderModuleDescriptor {
            label: Some(self.name),
            source: wgpu::ShaderSource::Wgsl(shader_source(self, v).into()),
        };
        let module = if std::env::var_os("LINDBLAD_CHECKED").is_some() {
            d.create_shader_module(desc)
        } else {
            // SAFETY: every index is in range by construction (rows clamped, columns
            // wrapped, runs cut at the row's end); the checked build
            // (LINDBLAD_CHECKED=1) is the same code with runtime bounds checks.
            unsafe { d.create_shader_module_trusted(desc, wgpu::ShaderRuntimeChecks::unchecked()) }
        };
        let pipeline = d.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
            label: Some(self.name),
            layout: Some(&layout),
            module: &module,
            entry_point: Some(self.name),
            compilation_options: Default::default(),
            cache: None,
        });
        Pipeline { pipeline, layout0 }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_step_kernel_has_its_own_name_and_entry_point() {
        for (i, k) in STEP_KERNELS.iter().enumerate() {
            assert_eq!(STEP_KERNEL_NAMES[i], k.name);
        }
        let all: Vec<&Kernel> = all_kernels().collect();
        for (i, k) in all.iter().enumerate() {
            assert!(
                k.wgsl.contains(&format!("fn {}(", k.name)),
                "{}: no entry point of its name",
                k.name
            );
            for other in &all[i + 1..] {
                assert_ne!(k.name, other.name);
            }
        }
    }

    #[test]
    fn every_kernel_binds_each_buffer_once_and_grid_first() {
        for k in all_kernels() {
            assert_eq!(k.bindings[0], (Buf::Grid, Uniform), "{}", k.name);
            for (i, (a, _)) in k.bindings.iter().enumerate() {
                for (b, _) in &k.bindings[i + 1..] {
                    assert_ne!(a, b, "{} binds {} twice", k.name, a.name());
                }
            }
        }
    }

    #[test]
    fn the_prelude_declares_each_shared_constant_once() {
        let v = Variant {
            precision: Precision::F32,
            wg: 64,
            nobj: 2,
            remap: SubcellRemap::Weno,
            nphi: 320,
            multirate: true,
        };
        let src = shader_source(&super::super::source::SOURCE, v);
        for (name, v) in shared_constants(v) {
            let decl = format!("const {name}: u32 = {v}u;");
            assert_eq!(src.matches(&decl).count(), 1, "{decl}");
            // ... and neither WGSL file declares it again
            assert_eq!(
                src.matches(&format!("const {name}:")).count(),
                1,
                "{name} declared twice"
            );
        }
    }

    #[test]
    fn a_generic_block_is_emitted_for_the_scalar_and_the_vec4() {
        let src = "fn a() {}\n// generic<T>\nfn f$(x: T) -> T { return T(0.0) + x; }\n\
                   // end generic<T>\nfn Tb(t: real) {}\n";
        let out = expand_generic(src);
        assert!(out.contains("fn f(x: real) -> real { return real(0.0) + x; }"));
        assert!(out.contains("fn f4(x: vec4<real>) -> vec4<real> { return vec4<real>(0.0) + x; }"));
        assert!(out.starts_with("fn a() {}\n") && out.ends_with("fn Tb(t: real) {}\n"));
        for k in all_kernels() {
            let v = Variant {
                precision: Precision::F32,
                wg: 64,
                nobj: 2,
                remap: SubcellRemap::Ppm,
                nphi: 320,
                multirate: false,
            };
            let s = shader_source(k, v);
            assert!(!s.contains('$'), "{}: a `$` left after expansion", k.name);
        }
    }

    #[test]
    fn uniform_structs_match_their_wgsl() {
        assert!(GridUniform::WGSL.starts_with("struct Grid {\n    nr: u32,\n"));
        assert_eq!(
            GridUniform::WGSL.matches(',').count() * 4,
            std::mem::size_of::<GridUniform>()
        );
        assert_eq!(
            StepUniform::WGSL.matches(',').count() * 4,
            std::mem::size_of::<StepUniform>()
        );
    }
}
