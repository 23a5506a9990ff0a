//! The hydro engine: B members on one polar grid, advanced on one shared clock by the
//! step's WGSL kernels (`kernels::STEP_KERNELS`: `source` and `transport`, and
//! `spectral_shift` where the numerics choose it).
//!
//! Design (FARGO3D-class, Benítez-Llambay & Masset 2016; docs/physics.md):
//! - State between steps is cell-centred and conservative: Σ and four momenta
//!   (`cons`, packed as one vec4 per cell plus Σδℓ⁺). Each step runs `source` (face
//!   velocities from the momenta, all forces, viscosity, artificial viscosity,
//!   damping, plus the disc's force on every planet and passive particle and the CFL
//!   measure, and each row's sum of the new δv) and `transport` (radial van Leer
//!   transport, then azimuthal in FARGO3D's three stages: the residual from the row's
//!   mean with van Leer, the row-uniform fraction of a cell with PPM or a
//!   semi-Lagrangian WENO remap (`numerics.subcell_remap`), the whole-cell shift);
//!   with `subcell_remap = "spectral"`, `transport` stops after the residual and
//!   `spectral_shift` moves each row's fraction exactly in Fourier space (PPM for a
//!   row that shift would ring), then its whole cells.
//!   Each kernel is a `kernels::Kernel` of its name in the host file of its name
//!   (`source.rs`, …), listed once in `STEP_KERNELS`; `reference/` is the same step
//!   as plain per-cell loops, one file per shader, the kernels' specification. A kernel thread marches along φ over a run of cells of two rows,
//!   loading each column once for both (a software adapter pays per load).
//! - The host owns time (f64) and the planets: it writes the planets' positions for
//!   every step of a sample interval in one upload, records the interval's steps
//!   into one submission, and never waits inside it. The disc's forces, integrated
//!   over the interval on the GPU, and the CFL measure come back through a ring of
//!   readback buffers one interval late; the timestep of interval k uses the CFL
//!   measure of interval k−2 — a fixed lag, so the dt sequence is deterministic.
//! - Members share dt (the smallest of their limits), so runs compared with each
//!   other (pair vs single) see the same dt sequence.
//! - With `numerics.multirate`, each row steps at its own level's dt, 2^L dt0, the
//!   coarsest first (`multirate::Bands`: the levels, their schedule and the rows
//!   each dispatch covers; Berger & Colella 1989): a step of the interval is then the
//!   multirate step, each level's step a uniform entry of its own, and the ghost
//!   rows and the refluxing are the `BAND_KERNELS` around the levels' steps.

/// Declares constants and the (name, value) list the kernels' prelude emits, so a
/// plane or slot is numbered in one place for the host and the kernels alike.
macro_rules! indices {
    ($list:ident: $($(#[doc = $doc:literal])* $name:ident = $value:literal;)*) => {
        $($(#[doc = $doc])* pub const $name: usize = $value;)*
        /// Every constant of this list by name, as the kernels see them.
        pub const $list: &[(&str, usize)] = &[$((stringify!($name), $name)),*];
    };
}

mod bodies;
mod buffers;
mod ghost_rows;
mod interval;
pub mod kernel_timing;
pub mod kernels;
pub mod layout;
pub mod limits;
pub mod multirate;
pub mod profiles;
pub mod reference;
mod reflux;
mod source;
mod spectral_shift;
mod state;
pub mod terms;
pub mod timestep;
pub mod torque;
mod transport;

pub use bodies::{body_at, to_grid_frame, BodyStep};
pub use spectral_shift::{spectral_row_count, spectral_rows};
pub use state::primitives;

use crate::config::{Config, Precision, ORBIT};
use crate::error::{Error, Result};
use crate::gpu::Gpu;
use crate::planets::{orbits_of, Orbit};
use buffers::{real_bytes, Buf, Buffers};
use kernels::{GridUniform, Pipeline, STEP_STRIDE};
use profiles::{angle_tables, member_profiles, Disc, Radii, NPROF};
use std::sync::Arc;
use timestep::CflHistory;

/// Objects (planets + passive particles) per member the kernels hold.
pub const MAXOBJ: usize = 16;
/// Readback buffers in the ring: one being filled, one read back, one spare (`advance`
/// keeps at most one interval pending while it submits the next).
const RING: usize = 3;
/// The most threads per workgroup the kernels use (`layout::Placement::wg`).
const WORKGROUP_SIZE: u32 = 64;

/// One run of an ensemble: its configuration and the bodies on fixed orbits.
#[derive(Debug, Clone)]
pub struct Member {
    pub cfg: Config,
    pub orbits: Vec<Orbit>,
    pub disc: Disc,
}

impl Member {
    pub fn new(cfg: Config) -> Result<Member> {
        let orbits = orbits_of(&cfg)?;
        let disc = Disc::of(&cfg);
        Ok(Member { cfg, orbits, disc })
    }
}

/// The members of `configs` and the bodies per member the kernels hold (the largest
/// member's count, at least one).
pub(crate) fn members_of(configs: &[Config]) -> Result<(Vec<Member>, usize)> {
    let members = configs
        .iter()
        .cloned()
        .map(Member::new)
        .collect::<Result<Vec<_>>>()?;
    let nobj = members
        .iter()
        .map(|m| m.orbits.len())
        .max()
        .unwrap_or(0)
        .max(1);
    Ok((members, nobj))
}

/// The disc's force on one body, per unit body mass, reduced on the GPU.
#[derive(Debug, Clone, Default)]
pub struct BodyForces {
    /// Instantaneous torque and power at the interval's first step.
    pub torque: f64,
    pub power: f64,
    /// ∫τ dt and ∫P dt over the interval.
    pub torque_dt: f64,
    pub power_dt: f64,
    /// ∫(dτ/dr Δr) dt per row over the interval.
    pub torque_dt_rows: Vec<f64>,
    /// Instantaneous torque per row at the interval's first step.
    pub torque_rows: Vec<f64>,
}

/// What one sample interval measured.
#[derive(Debug, Clone)]
pub struct IntervalReport {
    pub index: u64,
    pub t_start: f64,
    pub t_end: f64,
    pub dt: f64,
    pub steps: u32,
    /// [member][body]
    pub bodies: Vec<Vec<BodyForces>>,
    /// Per member: the faces the spectral shift moved with its PPM fallback in the
    /// interval.
    pub fallback: Vec<u32>,
}

/// A submitted interval whose readback is pending.
struct Pending {
    index: u64,
    t_start: f64,
    t_end: f64,
    dt: f64,
    steps: u32,
    ring_slot: usize,
    submission: wgpu::SubmissionIndex,
}

pub struct Ensemble {
    pub gpu: Arc<Gpu>,
    pub radii: Radii,
    pub members: Vec<Member>,
    pub precision: Precision,
    /// Bodies per member held by the kernels (the largest member's count).
    pub nobj: usize,
    /// The runs the kernels' threads march along and the order of a row's cells.
    pub placement: layout::Placement,
    /// Code time (f64, host).
    pub t: f64,
    /// Steps taken.
    pub steps: u64,
    /// Sample intervals completed.
    pub interval: u64,
    /// Length of a sample interval in code time.
    pub interval_len: f64,
    pub cfl: CflHistory,
    /// Per member: the faces the spectral shift moved with its PPM fallback, over every
    /// step taken (0 with the other remaps).
    pub fallback: Vec<u64>,
    /// The terms every step applies (all but in tests of single terms).
    pub terms: terms::Terms,
    bufs: Buffers,
    /// The kernels of `kernels::STEP_KERNELS` that these numerics run, in order.
    step_kernels: Vec<StepKernel>,
    /// The rows' levels and the multirate step's schedule (one level: single rate).
    pub bands: multirate::Bands,
    /// `kernels::BAND_KERNELS`, where the multirate step runs (else empty).
    band_kernels: Vec<StepKernel>,
    /// The rows some member's spectral shift moves (`spectral_rows`).
    spectral: Vec<bool>,
    step_layout: wgpu::BindGroupLayout,
    /// Group 1 (`step`) of every kernel.
    bind_step: wgpu::BindGroup,
    capacity: usize,
    pending: std::collections::VecDeque<Pending>,
    /// Reports read back early (`drain`), not yet handed to `advance`'s caller.
    drained: std::collections::VecDeque<IntervalReport>,
    next_ring: usize,
}

/// The configuration every member of an ensemble shares (the first; the others must
/// have its grid and numerics), checked against the adapter's precision.
fn shared_setup(gpu: &Gpu, configs: &[Config]) -> Result<Config> {
    let first = configs
        .first()
        .ok_or_else(|| Error::Input("an ensemble needs at least one member".into()))?
        .clone();
    for (k, c) in configs.iter().enumerate() {
        if c.grid != first.grid {
            return Err(Error::Input(format!(
                "ensemble member {k}: grid differs from member 0 (members share one grid)"
            )));
        }
        if c.numerics != first.numerics {
            return Err(Error::Input(format!(
                "ensemble member {k}: numerics differ from member 0 (members share one scheme)"
            )));
        }
    }
    let precision = first.numerics.precision;
    if precision == Precision::F64 && !gpu.has_f64() {
        return Err(Error::field(
            "numerics.precision",
            "\"f64\"",
            &format!("adapter `{}` has no SHADER_F64; use \"f32\"", gpu.info.name),
        ));
    }
    Ok(first)
}

impl Ensemble {
    /// Build an ensemble; every member must share the grid and numerics.
    pub fn new(gpu: Arc<Gpu>, configs: Vec<Config>) -> Result<Ensemble> {
        let scope = limits::open(&gpu, &configs)?;
        let first = shared_setup(&gpu, &configs)?;
        let precision = first.numerics.precision;
        let (members, nobj) = members_of(&configs)?;
        if nobj > MAXOBJ {
            return Err(Error::Input(format!(
                "a member has {nobj} planets and passive particles; at most {MAXOBJ}"
            )));
        }
        let radii = Radii::of(&first);
        let placement =
            layout::Placement::for_adapter(gpu.is_software(), radii.nr, radii.nphi, members.len());
        let wg = placement.wg;
        let nchunk = placement.nchunk;
        let step_layout = kernels::step_layout(&gpu);
        let variant = kernels::Variant {
            precision,
            wg,
            nobj,
            remap: first.numerics.subcell_remap,
            nphi: radii.nphi as u32,
            multirate: first.numerics.multirate_step(),
        };
        let pipelines: Vec<_> = kernels::STEP_KERNELS
            .into_iter()
            .filter(|k| (k.runs)(&first.numerics))
            .map(|k| (k, k.pipeline(&gpu, &step_layout, variant)))
            .collect();
        let band_pipelines: Vec<_> = kernels::BAND_KERNELS
            .into_iter()
            .filter(|k| (k.runs)(&first.numerics))
            .map(|k| (k, k.pipeline(&gpu, &step_layout, variant)))
            .collect();
        let spectral = members.iter().fold(vec![false; radii.nr], |acc, m| {
            acc.iter()
                .zip(spectral_rows(&m.cfg))
                .map(|(&a, b)| a || b)
                .collect()
        });
        let bands = match first.numerics.multirate {
            0 => multirate::Bands::single(radii.nr),
            top => multirate::Bands::plan(&members, &radii, top)?,
        };
        let interval_len = ORBIT / first.run.torque_samples_per_orbit as f64;
        let cfl = CflHistory::new(members.len());
        let nmembers = members.len();
        let shape = limits::Shape::of(&first, members.len(), nobj, &gpu, 1);
        let bufs = Buffers::new(&gpu, &shape, nchunk);
        let bind = |list: Vec<(&'static kernels::Kernel, Pipeline)>| -> Vec<StepKernel> {
            list.into_iter()
                .map(|(kernel, pipeline)| StepKernel {
                    kernel,
                    bind: bufs.bind_group(&gpu, kernel, &pipeline),
                    pipeline,
                })
                .collect()
        };
        let step_kernels = bind(pipelines);
        let band_kernels = bind(band_pipelines);
        let bind_step = bufs.bind_step(&gpu, &step_layout);
        let mut e = Ensemble {
            gpu,
            radii,
            members,
            precision,
            nobj,
            placement,
            t: 0.0,
            steps: 0,
            interval: 0,
            interval_len,
            cfl,
            fallback: vec![0; nmembers],
            terms: terms::Terms::ALL,
            bufs,
            step_kernels,
            bands,
            band_kernels,
            spectral,
            step_layout,
            bind_step,
            capacity: 1,
            drained: Default::default(),
            pending: Default::default(),
            next_ring: 0,
        };
        e.upload_static();
        e.reset_to_initial();
        scope.close()?;
        Ok(e)
    }

    fn upload_static(&self) {
        let g = &self.radii;
        let nm = self.members.len();
        let grid = GridUniform {
            nr: g.nr as u32,
            nphi: g.nphi as u32,
            nmem: nm as u32,
            nobj: self.nobj as u32,
            nchunk: self.placement.nchunk as u32,
            seg_len: self.placement.seg_len as u32,
            seg_shift: self.placement.seg_shift(),
            terms: self.terms.0,
            flags: if self.members[0].cfg.numerics.orbital_advection {
                kernels::GRID_ORBITAL_ADVECTION
            } else {
                0
            } | if self.placement.layout == layout::Layout::Interleaved {
                kernels::GRID_INTERLEAVED
            } else {
                0
            } | if self.bands.multirate() {
                kernels::GRID_MULTIRATE
            } else {
                0
            },
            cfl: self.members[0].cfg.numerics.cfl as f32,
            cvnr: self.members[0].cfg.numerics.artificial_viscosity as f32,
            top: self.bands.top,
            nslot: self.bands.faces.len() as u32,
        };
        let q = &self.gpu.queue;
        q.write_buffer(&self.bufs[Buf::Grid], 0, bytemuck::bytes_of(&grid));
        let mut profiles = Vec::with_capacity(nm * NPROF * g.nr);
        for m in &self.members {
            profiles.extend(member_profiles(&m.cfg));
        }
        q.write_buffer(
            &self.bufs[Buf::Profiles],
            0,
            &real_bytes(&profiles, self.precision),
        );
        q.write_buffer(
            &self.bufs[Buf::Angles],
            0,
            &real_bytes(&angle_tables(g), self.precision),
        );
        q.write_buffer(
            &self.bufs[Buf::Bands],
            0,
            bytemuck::cast_slice(&self.bands.words()),
        );
    }

    /// Step the rows at `levels` from the next interval on (tests of band faces
    /// against `reference::multirate_step`; the planner's levels otherwise). The
    /// multirate step's buffers must exist: `numerics.multirate` > 0.
    pub fn set_levels(&mut self, levels: Vec<u32>) -> Result<()> {
        if !self.members[0].cfg.numerics.multirate_step() {
            return Err(Error::Input(
                "levels need the multirate step: numerics.multirate > 0".into(),
            ));
        }
        if levels.len() != self.radii.nr {
            return Err(Error::Input(format!(
                "{} levels for {} rows",
                levels.len(),
                self.radii.nr
            )));
        }
        self.drain()?;
        self.bands = multirate::Bands::of_levels(levels)?;
        self.upload_static();
        Ok(())
    }

    /// Apply only `terms` from the next interval on (tests of one term against
    /// `reference::step`).
    pub fn set_terms(&mut self, terms: terms::Terms) {
        self.terms = terms;
        self.upload_static();
    }

    /// March runs of `seg_len` cells and store the rows in `layout` from now on (the
    /// state is carried over): tests of both layouts on one adapter, benchmarks of
    /// run lengths. An error if the runs do not tile the rows as `layout` needs.
    pub fn set_runs(&mut self, seg_len: usize, layout: layout::Layout) -> Result<()> {
        let nphi = self.radii.nphi;
        if seg_len == 0 || seg_len > nphi {
            return Err(Error::Input(format!(
                "runs of {seg_len} cells: allowed 1 to nphi = {nphi}"
            )));
        }
        let p = layout::Placement {
            layout: layout::Layout::Natural,
            seg_len,
            nchunk: nphi.div_ceil(seg_len),
            nphi,
            wg: self.placement.wg,
        }
        .with_layout(layout)
        .ok_or_else(|| {
            Error::Input(format!(
                "layout {layout:?} needs runs of a power-of-two length tiling nphi = {nphi}, not {seg_len}"
            ))
        })?;
        self.drain()?;
        let cons = self.download_cons();
        self.placement = p;
        self.bufs = Buffers::new(&self.gpu, &self.shape(self.capacity), p.nchunk);
        self.rebind();
        self.upload_static();
        self.upload_cons(&cons);
        Ok(())
    }

    /// Cells of one field plane (all members).
    pub fn plane(&self) -> usize {
        self.members.len() * self.radii.nr * self.radii.nphi
    }

    /// Positions of every body of member `b` at the current time, in the grid's
    /// frame (the one the fields, snapshots and frames are in).
    pub fn body_positions(&self, b: usize) -> Vec<(String, f64, f64)> {
        let m = &self.members[b];
        m.orbits
            .iter()
            .map(|o| {
                let s = to_grid_frame(o.state(self.t), m.cfg.numerics.frame_rotation, self.t);
                (o.name.clone(), s.pos.x, s.pos.y)
            })
            .collect()
    }

    /// What this ensemble's buffers depend on, with per-step buffers for `capacity`
    /// steps.
    pub(crate) fn shape(&self, capacity: usize) -> limits::Shape {
        let first = &self.members[0].cfg;
        limits::Shape::of(
            first,
            self.members.len(),
            self.nobj,
            &self.gpu,
            capacity as u64,
        )
    }

    /// Angle of the grid's x axis in the inertial frame at the current time.
    pub fn frame_angle(&self) -> f64 {
        self.members[0].cfg.numerics.frame_rotation * self.t
    }
}

/// One kernel of the step as an ensemble runs it.
struct StepKernel {
    kernel: &'static kernels::Kernel,
    pipeline: Pipeline,
    /// Its group 0, over the ensemble's buffers.
    bind: wgpu::BindGroup,
}

impl Ensemble {
    /// Kernel dispatches per step: the step kernels these numerics run.
    pub fn kernels_per_step(&self) -> usize {
        self.step_kernels.len()
    }

    /// Member b's faces moved by the spectral shift's PPM fallback, as a fraction of
    /// every face of every step taken (one face per cell and step).
    pub fn fallback_fraction(&self, b: usize) -> f64 {
        let faces = self.cell_updates_per_step() / self.members.len() as f64;
        self.fallback[b] as f64 / (faces * self.steps.max(1) as f64)
    }

    /// Cells of every member a step updates: each row 2^{top − L} times in a
    /// multirate step (nr·nφ·B at single rate).
    pub fn cell_updates_per_step(&self) -> f64 {
        let rows: f64 = self.bands.row_scale().iter().map(|s| 1.0 / s).sum();
        rows * (self.radii.nphi * self.members.len()) as f64
    }

    /// The names of the kernels of a step, in order.
    pub fn step_kernel_names(&self) -> Vec<&'static str> {
        self.step_kernels.iter().map(|k| k.kernel.name).collect()
    }

    /// Record one multirate step (`Bands::schedule`; at single rate, the step's
    /// kernels once) whose first step uniform is entry `first` of the interval.
    fn record_step(&self, pass: &mut wgpu::ComputePass<'_>, first: usize) {
        for (k, offset, rows) in self.step_dispatches(first) {
            self.dispatch(pass, k, offset, rows);
        }
    }

    /// The dispatches of one multirate step, in order: each kernel, its step
    /// uniform's offset and the rows it covers.
    fn step_dispatches(&self, first: usize) -> Vec<(&StepKernel, u32, [u32; 2])> {
        let offset = |entry: u32| ((first + entry as usize) as u64 * STEP_STRIDE) as u32;
        let band = |name: &str| {
            self.band_kernels
                .iter()
                .find(|k| k.kernel.name == name)
                .expect("the multirate step's kernels are built with its buffers")
        };
        let mut out = Vec::new();
        for op in &self.bands.schedule {
            match *op {
                multirate::Op::Step {
                    level, part, entry, ..
                } => {
                    let (src, tr) = self.bands.dispatch_rows(level, part);
                    let o = offset(entry);
                    // the ghost kernels cover the rows they list (`Bands::row_lists`),
                    // before the level's first part and after its last
                    let [ghosts, held, _] = self
                        .bands
                        .row_lists(level)
                        .each_ref()
                        .map(|l| l.len() as u32);
                    let last = part as usize + 1 == self.bands.parts[level as usize].len();
                    if ghosts > 0 && part == 0 {
                        out.push((band("blend_ghosts"), o, [0, ghosts]));
                    }
                    for k in &self.step_kernels {
                        let rows = if k.kernel.name == source::SOURCE.name {
                            src
                        } else {
                            tr
                        };
                        // a level with no row of the spectral shift leaves it out
                        let shifts = (tr[0]..tr[1]).any(|j| self.spectral[j as usize]);
                        if k.kernel.name != spectral_shift::SPECTRAL_SHIFT.name || shifts {
                            out.push((k, o, rows));
                        }
                    }
                    if held > 0 && last {
                        out.push((band("hold_ghosts"), o, [0, held]));
                    }
                }
                multirate::Op::Reflux { entry, .. } => {
                    out.push((band("reflux"), offset(entry), [0, 0]));
                }
            }
        }
        out
    }

    /// Record one dispatch of a kernel over `rows` for the step whose uniforms sit at
    /// `offset`.
    fn dispatch(
        &self,
        pass: &mut wgpu::ComputePass<'_>,
        k: &StepKernel,
        offset: u32,
        rows: [u32; 2],
    ) {
        // The limits check has held the group counts to the device's, far below u32.
        let nrows = (rows[1] - rows[0]) as u64;
        let groups = k.kernel.groups.count(&self.placement, nrows) as u32;
        pass.set_pipeline(&k.pipeline.pipeline);
        pass.set_bind_group(0, &k.bind, &[]);
        pass.set_bind_group(1, &self.bind_step, &[offset]);
        pass.dispatch_workgroups(groups, 1, self.members.len() as u32);
    }

    /// Rebuild every bind group (after the buffers grew).
    fn rebind(&mut self) {
        for k in self.step_kernels.iter_mut().chain(&mut self.band_kernels) {
            k.bind = self.bufs.bind_group(&self.gpu, k.kernel, &k.pipeline);
        }
        self.bind_step = self.bufs.bind_step(&self.gpu, &self.step_layout);
    }
}
