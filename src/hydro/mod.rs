//! The hydro engine: B members on one polar grid, advanced by two WGSL kernels
//! per step on one shared clock.
//!
//! Design (FARGO3D-class, Benítez-Llambay & Masset 2016; PHYSICS.md):
//! - State between steps is cell-centred and conservative: Σ and four momenta
//!   (`cons`, packed as one vec4 per cell plus Σδℓ⁺). Each step runs `source` (face
//!   velocities from the momenta, all forces, viscosity, artificial viscosity,
//!   damping, plus the disc's force on every planet and passive particle and the CFL
//!   measure, and each row's sum of the new δv) and `transport` (radial van Leer
//!   transport, then azimuthal in FARGO3D's three stages: the residual from the row's
//!   mean with van Leer, the row-uniform fraction of a cell with PPM, the whole-cell
//!   shift). One host function per kernel, same name, in the module of the same
//!   name; `reference` is the same step as plain per-cell loops, the kernels'
//!   specification. A kernel thread marches along φ over a run of cells of two rows,
//!   loading each column once for both (a software adapter pays per load).
//! - The host owns time (f64) and the planets: it writes the planets' positions for
//!   every step of a sample interval in one upload, records the interval's steps
//!   into one submission, and never waits inside it. The disc's forces, integrated
//!   over the interval on the GPU, and the CFL measure come back through a ring of
//!   readback buffers one interval late; the timestep of interval k uses the CFL
//!   measure of interval k−2 — a fixed lag, so the dt sequence is deterministic.
//! - Members share dt (the smallest of their limits), so runs compared with each
//!   other (pair vs single) see the same dt sequence.

pub mod limits;
pub mod profile;
pub mod profiles;
pub mod reference;
mod source;
pub mod timestep;
pub mod torque;
mod transport;

use crate::config::{Config, Precision, ORBIT};
use crate::error::{Error, Result};
use crate::gpu::Gpu;
use crate::planets::{orbits_of, Orbit};
use profiles::{angle_tables, member_profiles, Disc, Radii, NPROF};
use std::sync::Arc;
use timestep::CflHistory;

/// Objects (planets + passive particles) per member the kernels hold.
pub const MAXOBJ: usize = 16;
/// Bytes per step entry in the dynamic-offset uniform buffer.
const STEP_STRIDE: u64 = 256;
/// Rows per kernel thread: a column is loaded once for two rows (on a software
/// adapter the load instructions, not the arithmetic, dominate). The kernels are
/// written for two (common.wgsl `ROWS`).
const ROWS_PER_THREAD: usize = 2;
/// Readback buffers in flight.
const RING: usize = 3;
/// Threads per workgroup of both kernels (WG_SIZE in the WGSL).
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
}

struct Buffers {
    grid: wgpu::Buffer,
    geom: wgpu::Buffer,
    /// (Σ, Σv_r⁻, Σv_r⁺, Σδℓ⁻) per cell, then Σδℓ⁺ (common.wgsl).
    cons: wgpu::Buffer,
    cons_l: wgpu::Buffer,
    star: wgpu::Buffer,
    angles: wgpu::Buffer,
    objects: wgpu::Buffer,
    torque: wgpu::Buffer,
    /// Σ of δv* per run of each row: the source step's share of the row means.
    rowsum: wgpu::Buffer,
    status: wgpu::Buffer,
    steps: wgpu::Buffer,
    ring: Vec<wgpu::Buffer>,
}

struct Pipelines {
    source: wgpu::ComputePipeline,
    transport: wgpu::ComputePipeline,
    layout0: wgpu::BindGroupLayout,
    layout1: wgpu::BindGroupLayout,
}

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct GridUniform {
    nr: u32,
    nphi: u32,
    nmem: u32,
    nobj: u32,
    nchunk: u32,
    seg_len: u32,
    terms: u32,
    flags: u32,
    dr: f32,
    dphi: f32,
    cfl: f32,
    cvnr: f32,
}

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct StepUniform {
    dt_hi: f32,
    dt_lo: f32,
    slot: u32,
    flags: u32,
}

/// Reals per body in the kernels' `Object` (common.wgsl).
const OBJECT_REALS: usize = 8;

/// One body at the start of a step as the kernels see it, in the grid's frame: where
/// its potential kicks the gas and where the disc's pull on it is measured.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BodyStep {
    pub x: f64,
    pub y: f64,
    pub vx: f64,
    pub vy: f64,
    /// μ = M_p / M: 0 for passive particles.
    pub mu: f64,
    /// Softening length squared.
    pub eps2: f64,
    /// μ / |r_p|³, the indirect term's coefficient.
    pub ind: f64,
}

impl BodyStep {
    /// The kernels' `Object` (common.wgsl).
    fn gpu(&self) -> [f64; OBJECT_REALS] {
        [
            self.x, self.y, self.vx, self.vy, self.mu, self.eps2, self.ind, 1.0,
        ]
    }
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
    /// Runs per row (each thread marches along one run of `seg_len` cells).
    pub nchunk: usize,
    pub seg_len: usize,
    pub wg: u32,
    /// Code time (f64, host).
    pub t: f64,
    /// Steps taken.
    pub steps: u64,
    /// Sample intervals completed.
    pub interval: u64,
    /// Length of a sample interval in code time.
    pub interval_len: f64,
    pub cfl: CflHistory,
    /// The terms every step applies (all but in tests of single terms).
    pub terms: reference::Terms,
    bufs: Buffers,
    pipes: Pipelines,
    bg0: wgpu::BindGroup,
    bg1: wgpu::BindGroup,
    capacity: usize,
    pending: std::collections::VecDeque<Pending>,
    next_ring: usize,
}

fn real_bytes(values: &[f64], precision: Precision) -> Vec<u8> {
    match precision {
        Precision::F32 => {
            let v: Vec<f32> = values.iter().map(|&x| x as f32).collect();
            bytemuck::cast_slice(&v).to_vec()
        }
        Precision::F64 => bytemuck::cast_slice(values).to_vec(),
    }
}

fn real_values(bytes: &[u8], precision: Precision) -> Vec<f64> {
    match precision {
        Precision::F32 => bytemuck::pod_collect_to_vec::<u8, f32>(bytes)
            .into_iter()
            .map(f64::from)
            .collect(),
        Precision::F64 => bytemuck::pod_collect_to_vec::<u8, f64>(bytes),
    }
}

/// WGSL source of one kernel: the shared module, then the kernel's file.
pub fn shader_source(kernel: &str, precision: Precision, wg: u32, nobj: usize) -> String {
    let common = include_str!("../../shaders/common.wgsl");
    let body = match kernel {
        "source" => include_str!("../../shaders/source.wgsl"),
        "transport" => include_str!("../../shaders/transport.wgsl"),
        other => panic!("no kernel {other}"),
    };
    // Development aid: LINDBLAD_SHADER_DIR=shaders reads the WGSL at run time.
    let (common, body) = match std::env::var_os("LINDBLAD_SHADER_DIR") {
        Some(dir) => {
            let dir = std::path::PathBuf::from(dir);
            let read = |f: &str| std::fs::read_to_string(dir.join(f)).expect("shader file");
            (read("common.wgsl"), read(&format!("{kernel}.wgsl")))
        }
        None => (common.to_string(), body.to_string()),
    };
    let real = match precision {
        Precision::F32 => "f32",
        Precision::F64 => "f64",
    };
    format!("{common}\n{body}")
        .replace("REAL", real)
        .replace("WG_SIZE", &format!("{wg}u"))
        .replace("NOBJ_COUNT", &format!("{nobj}u"))
        .replace("ROWS_PER_THREAD", &format!("{ROWS_PER_THREAD}u"))
}

impl Ensemble {
    /// Build an ensemble; every member must share the grid and numerics.
    pub fn new(gpu: Arc<Gpu>, configs: Vec<Config>) -> Result<Ensemble> {
        let scope = limits::open(&gpu, &configs)?;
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
        let members = configs
            .into_iter()
            .map(Member::new)
            .collect::<Result<Vec<_>>>()?;
        let nobj = members
            .iter()
            .map(|m| m.orbits.len())
            .max()
            .unwrap_or(0)
            .max(1);
        if nobj > MAXOBJ {
            return Err(Error::Input(format!(
                "a member has {nobj} planets and passive particles; at most {MAXOBJ}"
            )));
        }
        let radii = Radii::of(&first);
        let wg = WORKGROUP_SIZE;
        let seg_len = seg_len(gpu.is_software(), radii.nphi);
        let nchunk = radii.nphi.div_ceil(seg_len);
        let pipes = Pipelines::new(&gpu, precision, wg, nobj);
        let interval_len = ORBIT / first.run.torque_samples_per_orbit as f64;
        let cfl = CflHistory::new(members.len());
        let bufs = Buffers::new(&gpu, &radii, members.len(), nobj, nchunk, precision, 1);
        let (bg0, bg1) = bind_groups(&gpu, &pipes, &bufs);
        let mut e = Ensemble {
            gpu,
            radii,
            members,
            precision,
            nobj,
            nchunk,
            seg_len,
            wg,
            t: 0.0,
            steps: 0,
            interval: 0,
            interval_len,
            cfl,
            terms: reference::Terms::ALL,
            bufs,
            pipes,
            bg0,
            bg1,
            capacity: 1,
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
            nchunk: self.nchunk as u32,
            seg_len: self.seg_len as u32,
            terms: self.terms.0,
            flags: self.members[0].cfg.numerics.orbital_advection as u32,
            dr: g.dr as f32,
            dphi: g.dphi as f32,
            cfl: self.members[0].cfg.numerics.cfl as f32,
            cvnr: self.members[0].cfg.numerics.artificial_viscosity as f32,
        };
        let q = &self.gpu.queue;
        q.write_buffer(&self.bufs.grid, 0, bytemuck::bytes_of(&grid));
        let mut geom = Vec::with_capacity(nm * NPROF * g.nr);
        for m in &self.members {
            geom.extend(member_profiles(&m.cfg));
        }
        q.write_buffer(&self.bufs.geom, 0, &real_bytes(&geom, self.precision));
        q.write_buffer(
            &self.bufs.angles,
            0,
            &real_bytes(&angle_tables(g), self.precision),
        );
    }

    /// Apply only `terms` from the next interval on (tests of one term against
    /// `reference::step`).
    pub fn set_terms(&mut self, terms: reference::Terms) {
        self.terms = terms;
        self.upload_static();
    }

    /// Cells of one field plane (all members).
    pub fn plane(&self) -> usize {
        self.members.len() * self.radii.nr * self.radii.nphi
    }

    /// The initial disc (PHYSICS.md): Σ0 r^-s, v_r = 0, v_φ = v_φ0 (δv = 0), t = 0.
    pub fn reset_to_initial(&mut self) {
        let g = &self.radii;
        let n = self.plane();
        let mut cons = vec![0.0f64; 5 * n];
        for (b, m) in self.members.iter().enumerate() {
            for j in 0..g.nr {
                let s = m.disc.sigma(g.centre(j as i64));
                let base = (b * g.nr + j) * g.nphi;
                cons[base..base + g.nphi].fill(s);
            }
        }
        self.upload_cons(&cons);
        self.t = 0.0;
        self.steps = 0;
        self.interval = 0;
        self.cfl = CflHistory::new(self.members.len());
    }

    /// Replace the conservative state (5 planes: Σ, Σv_r⁻, Σv_r⁺, Σδℓ⁻, Σδℓ⁺).
    pub fn upload_cons(&self, cons: &[f64]) {
        let n = self.plane();
        assert_eq!(cons.len(), 5 * n);
        let packed: Vec<f64> = (0..n)
            .flat_map(|c| (0..4).map(move |f| cons[c + f * n]))
            .collect();
        let q = &self.gpu.queue;
        q.write_buffer(&self.bufs.cons, 0, &real_bytes(&packed, self.precision));
        q.write_buffer(
            &self.bufs.cons_l,
            0,
            &real_bytes(&cons[4 * n..], self.precision),
        );
    }

    /// Read the conservative state back as 5 planes (blocking; snapshots, checkpoints).
    pub fn download_cons(&self) -> Vec<f64> {
        let n = self.plane();
        let rs = self.real_size();
        let packed = real_values(
            &self.gpu.read_buffer(&self.bufs.cons, 0, rs * 4 * n as u64),
            self.precision,
        );
        let last = real_values(
            &self.gpu.read_buffer(&self.bufs.cons_l, 0, rs * n as u64),
            self.precision,
        );
        let mut cons = vec![0.0; 5 * n];
        for c in 0..n {
            for f in 0..4 {
                cons[c + f * n] = packed[4 * c + f];
            }
        }
        cons[4 * n..].copy_from_slice(&last);
        cons
    }

    /// Σ, v_r (inner faces) and v_φ (azimuthal faces) of every member, in f64.
    pub fn primitive_fields(&self) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
        let cons = self.download_cons();
        primitives(&cons, &self.radii, &self.members)
    }

    fn real_size(&self) -> u64 {
        match self.precision {
            Precision::F32 => 4,
            Precision::F64 => 8,
        }
    }

    fn ensure_capacity(&mut self, steps: usize) -> Result<()> {
        self.gpu.take_error()?;
        if steps <= self.capacity {
            return Ok(());
        }
        self.drain().ok();
        let cap = steps.next_power_of_two();
        let scope = limits::open_capacity(self, cap)?;
        let g = &self.radii;
        let old = std::mem::replace(
            &mut self.bufs,
            Buffers::new(
                &self.gpu,
                g,
                self.members.len(),
                self.nobj,
                self.nchunk,
                self.precision,
                cap,
            ),
        );
        // Carry the state and the static data over.
        let mut enc = self.gpu.device.create_command_encoder(&Default::default());
        for (a, b) in [
            (&old.cons, &self.bufs.cons),
            (&old.cons_l, &self.bufs.cons_l),
            (&old.angles, &self.bufs.angles),
            (&old.geom, &self.bufs.geom),
            (&old.grid, &self.bufs.grid),
        ] {
            enc.copy_buffer_to_buffer(a, 0, b, 0, a.size());
        }
        self.gpu.queue.submit([enc.finish()]);
        let (bg0, bg1) = bind_groups(&self.gpu, &self.pipes, &self.bufs);
        self.bg0 = bg0;
        self.bg1 = bg1;
        self.capacity = cap;
        scope.close()
    }

    /// Advance `count` sample intervals; `on_report` sees each interval's measurements
    /// in order (one interval late while the GPU works on the next). Returns after all
    /// of them are read back.
    pub fn advance(
        &mut self,
        count: u64,
        on_report: &mut dyn FnMut(&IntervalReport) -> Result<()>,
    ) -> Result<()> {
        for _ in 0..count {
            self.submit_interval()?;
            while self.pending.len() > 1 {
                let r = self.complete_oldest()?;
                on_report(&r)?;
            }
        }
        while !self.pending.is_empty() {
            let r = self.complete_oldest()?;
            on_report(&r)?;
        }
        Ok(())
    }

    /// Wait for everything submitted; discard nothing (reports are lost only if
    /// the caller drains without a callback, which `advance` never does).
    fn drain(&mut self) -> Result<()> {
        while !self.pending.is_empty() {
            self.complete_oldest()?;
        }
        Ok(())
    }

    fn submit_interval(&mut self) -> Result<()> {
        let k = self.interval + self.pending.len() as u64;
        let (dt, nsteps) = self
            .cfl
            .plan(k, self.interval_len, &self.members, &self.radii)?;
        let t_start = self.t;
        // Host time is exact: interval k spans [kΔ, (k+1)Δ] in n steps of Δ/n; the
        // kernels take that dt rounded to f32 (relative 6e-8, never accumulated).
        let dt_used = dt;
        self.upload_interval(t_start, dt, nsteps)?;
        let mut enc = self.gpu.device.create_command_encoder(&Default::default());
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("interval"),
                timestamp_writes: None,
            });
            for s in 0..nsteps {
                let offset = (s as u64 * STEP_STRIDE) as u32;
                self.source(&mut pass, offset);
                self.transport(&mut pass, offset);
            }
        }
        // Everything the host needs from this interval, into the next ring buffer.
        let slot = self.next_ring;
        self.next_ring = (self.next_ring + 1) % RING;
        let tb = self.bufs.torque.size();
        let sb = self.bufs.status_len();
        enc.copy_buffer_to_buffer(&self.bufs.torque, 0, &self.bufs.ring[slot], 0, tb);
        enc.copy_buffer_to_buffer(&self.bufs.status, 0, &self.bufs.ring[slot], tb, sb);
        enc.clear_buffer(&self.bufs.torque, 0, None);
        enc.clear_buffer(&self.bufs.status, 0, Some(sb));
        let submission = self.gpu.queue.submit([enc.finish()]);
        let t_end = (k + 1) as f64 * self.interval_len;
        self.t = t_end;
        self.steps += nsteps as u64;
        self.pending.push_back(Pending {
            index: k,
            t_start,
            t_end,
            dt: dt_used,
            steps: nsteps,
            ring_slot: slot,
            submission,
        });
        Ok(())
    }

    /// Planets for every step of an interval, the step uniforms and the per-row
    /// shifts, in one upload each.
    fn upload_interval(&mut self, t_start: f64, dt: f64, nsteps: u32) -> Result<()> {
        self.ensure_capacity(nsteps as usize)?;
        let dt32 = dt as f32;
        let dt_used = dt;
        let nm = self.members.len();
        let mut objs = vec![[0.0f64; OBJECT_REALS]; nsteps as usize * nm * MAXOBJ];
        let mut uniforms = vec![0u8; nsteps as usize * STEP_STRIDE as usize];
        for s in 0..nsteps as usize {
            let t = t_start + s as f64 * dt_used;
            for (b, m) in self.members.iter().enumerate() {
                for (kk, o) in m.orbits.iter().enumerate() {
                    objs[(s * nm + b) * MAXOBJ + kk] =
                        body_at(o, &m.disc, m.cfg.numerics.frame_rotation, t).gpu();
                }
            }
            let u = StepUniform {
                dt_hi: dt32,
                dt_lo: (dt - dt32 as f64) as f32,
                slot: s as u32,
                flags: (s == 0) as u32,
            };
            let off = s * STEP_STRIDE as usize;
            uniforms[off..off + 16].copy_from_slice(bytemuck::bytes_of(&u));
        }
        let q = &self.gpu.queue;
        q.write_buffer(
            &self.bufs.objects,
            0,
            &real_bytes(objs.as_flattened(), self.precision),
        );
        q.write_buffer(&self.bufs.steps, 0, &uniforms);
        Ok(())
    }

    fn complete_oldest(&mut self) -> Result<IntervalReport> {
        let p = self.pending.pop_front().expect("a pending interval");
        let ring = &self.bufs.ring[p.ring_slot];
        let slice = ring.slice(..);
        let (tx, rx) = std::sync::mpsc::channel();
        slice.map_async(wgpu::MapMode::Read, move |r| {
            let _ = tx.send(r);
        });
        let _ = self.gpu.device.poll(wgpu::PollType::Wait {
            submission_index: Some(p.submission.clone()),
            timeout: None,
        });
        rx.recv()
            .map_err(|_| Error::Run("GPU readback lost".into()))?
            .map_err(|e| Error::Run(format!("GPU readback failed: {e}")))?;
        let bytes = slice
            .get_mapped_range()
            .map_err(|e| Error::Run(format!("GPU readback failed: {e:?}")))?
            .to_vec();
        ring.unmap();
        let nm = self.members.len();
        let g = &self.radii;
        let tb = self.bufs.torque.size() as usize;
        let torque = real_values(&bytes[..tb], self.precision);
        let status: Vec<u32> = bytemuck::pod_collect_to_vec(&bytes[tb..]);
        if status[0] != 0 {
            let s = u32::MAX - status[0];
            let c = u32::MAX - status[1 + nm + s as usize];
            let cells = g.nr * g.nphi;
            let (b, rest) = (c as usize / cells, c as usize % cells);
            let (j, i) = (rest / g.nphi, rest % g.nphi);
            let t_bad = p.t_start + s as f64 * p.dt;
            // Later intervals are garbage: forget them.
            self.pending.clear();
            return Err(Error::Run(format!(
                "NaN or non-positive surface density at step {} (t = {:.6}, orbit {:.4}) in member {b}, \
                 cell (j = {j}, i = {i}) at r = {:.4}, phi = {:.4}",
                self.steps_before(&p) + s as u64 + 1,
                t_bad + p.dt,
                (t_bad + p.dt) / ORBIT,
                g.centre(j as i64),
                g.phi(i),
            )));
        }
        let cflv: Vec<f32> = status[1..1 + nm]
            .iter()
            .map(|&b| f32::from_bits(b))
            .collect();
        self.cfl.record(p.index, &cflv, 1);
        let bodies = torque::reduce(&torque, nm, self.nobj, g.nr, self.nchunk, &self.members);
        self.interval = p.index + 1;
        Ok(IntervalReport {
            index: p.index,
            t_start: p.t_start,
            t_end: p.t_end,
            dt: p.dt,
            steps: p.steps,
            bodies,
        })
    }

    fn steps_before(&self, p: &Pending) -> u64 {
        // Steps of the intervals still pending after p, plus p's own.
        let later: u64 = self.pending.iter().map(|q| q.steps as u64).sum();
        self.steps - later - p.steps as u64
    }

    /// Positions of every body of member `b` at the current time, in the grid's
    /// frame (the one the fields, snapshots and frames are in).
    pub fn body_positions(&self, b: usize) -> Vec<(String, f64, f64)> {
        let m = &self.members[b];
        m.orbits
            .iter()
            .map(|o| {
                let s = to_grid_frame(o.state(self.t), m.cfg.numerics.frame_rotation, self.t);
                (o.name.clone(), s.x, s.y)
            })
            .collect()
    }

    /// Angle of the grid's x axis in the inertial frame at the current time.
    pub fn frame_angle(&self) -> f64 {
        self.members[0].cfg.numerics.frame_rotation * self.t
    }
}

/// Cells per run of a row: each thread marches along one. Long runs on a CPU adapter
/// (the transport's three stages cost ten columns of warm-up per run: 128 cells run
/// 5% faster than 64 at 384×640), short ones on a GPU (more threads).
pub(crate) fn seg_len(software: bool, nphi: usize) -> usize {
    if software { 128 } else { 16 }.min(nphi)
}

/// A body's inertial state seen in the grid frame, which has turned by Ω_f t.
pub fn to_grid_frame(s: crate::planets::State, omega_f: f64, t: f64) -> crate::planets::State {
    let (sn, cs) = (-omega_f * t).sin_cos();
    // Inertial velocity, rotated with the position: torque and power are unchanged.
    crate::planets::State {
        x: cs * s.x - sn * s.y,
        y: sn * s.x + cs * s.y,
        vx: cs * s.vx - sn * s.vy,
        vy: sn * s.vx + cs * s.vy,
    }
}

/// One body at time t, the start of a step. Its potential kicks the gas from where it
/// is then: the kick is followed by the transport, which carries it with the gas, so
/// the split step's error depends only on the gas's motion relative to the planet,
/// not on how the planet moves over the grid (a kick from mid-step would lag the gas
/// by its own motion over the grid instead).
pub fn body_at(o: &Orbit, disc: &Disc, omega_f: f64, t: f64) -> BodyStep {
    let s = to_grid_frame(o.state(t), omega_f, t);
    let r = (s.x * s.x + s.y * s.y).sqrt();
    // ε = softening · h(r_p) · r_p at the body's current distance (PHYSICS.md).
    let eps = o.softening * disc.aspect(r) * r;
    BodyStep {
        x: s.x,
        y: s.y,
        vx: s.vx,
        vy: s.vy,
        mu: o.mu,
        eps2: eps * eps,
        ind: o.mu / (r * r * r),
    }
}

/// Σ, v_r, v_φ from the conservative state (the face velocities the `source` kernel
/// forms, plus the rotation curve back on v_φ).
pub fn primitives(cons: &[f64], g: &Radii, members: &[Member]) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let n = members.len() * g.nr * g.nphi;
    let mut sig = vec![0.0; n];
    let mut vr = vec![0.0; n];
    let mut vphi = vec![0.0; n];
    for (b, m) in members.iter().enumerate() {
        for j in 0..g.nr {
            let rc = g.centre(j as i64);
            let v0 = m.disc.vphi(rc);
            for i in 0..g.nphi {
                let c = (b * g.nr + j) * g.nphi + i;
                sig[c] = cons[c];
                if j > 0 {
                    let cm = c - g.nphi;
                    vr[c] = (cons[cm + 2 * n] + cons[c + n]) / (cons[cm] + cons[c]);
                }
                let cl = (b * g.nr + j) * g.nphi + (i + g.nphi - 1) % g.nphi;
                vphi[c] = v0 + (cons[cl + 4 * n] + cons[c + 3 * n]) / (rc * (cons[cl] + cons[c]));
            }
        }
    }
    (sig, vr, vphi)
}

impl Buffers {
    fn new(
        gpu: &Gpu,
        g: &Radii,
        nm: usize,
        nobj: usize,
        nchunk: usize,
        precision: Precision,
        capacity: usize,
    ) -> Buffers {
        let sz = limits::BufferSizes::of(
            g.nr as u64,
            g.nphi as u64,
            nm as u64,
            nobj as u64,
            nchunk as u64,
            precision,
            capacity as u64,
        );
        let d = &gpu.device;
        let storage = wgpu::BufferUsages::STORAGE
            | wgpu::BufferUsages::COPY_DST
            | wgpu::BufferUsages::COPY_SRC;
        let mk = |label: &str, size: u64, usage: wgpu::BufferUsages| {
            d.create_buffer(&wgpu::BufferDescriptor {
                label: Some(label),
                size,
                usage,
                mapped_at_creation: false,
            })
        };
        Buffers {
            grid: mk(
                "grid",
                sz.grid,
                wgpu::BufferUsages::UNIFORM
                    | wgpu::BufferUsages::COPY_DST
                    | wgpu::BufferUsages::COPY_SRC,
            ),
            geom: mk("geom", sz.geom, storage),
            cons: mk("cons", sz.cons, storage),
            cons_l: mk("cons_l", sz.cons_l, storage),
            star: mk("star", sz.star, storage),
            angles: mk("angles", sz.angles, storage),
            objects: mk("objects", sz.objects, storage),
            torque: mk("torque", sz.torque, storage),
            rowsum: mk("rowsum", sz.rowsum, storage),
            status: mk("status", sz.status, storage),
            steps: mk(
                "steps",
                sz.steps,
                wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
            ),
            ring: (0..RING)
                .map(|_| {
                    mk(
                        "readback",
                        sz.ring,
                        wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST,
                    )
                })
                .collect(),
        }
    }

    fn status_len(&self) -> u64 {
        self.status.size()
    }
}

impl Pipelines {
    fn new(gpu: &Gpu, precision: Precision, wg: u32, nobj: usize) -> Pipelines {
        let d = &gpu.device;
        let storage = |binding: u32, read_only: bool| wgpu::BindGroupLayoutEntry {
            binding,
            visibility: wgpu::ShaderStages::COMPUTE,
            ty: wgpu::BindingType::Buffer {
                ty: wgpu::BufferBindingType::Storage { read_only },
                has_dynamic_offset: false,
                min_binding_size: None,
            },
            count: None,
        };
        let layout0 = d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("hydro"),
            entries: &[
                wgpu::BindGroupLayoutEntry {
                    binding: 0,
                    visibility: wgpu::ShaderStages::COMPUTE,
                    ty: wgpu::BindingType::Buffer {
                        ty: wgpu::BufferBindingType::Uniform,
                        has_dynamic_offset: false,
                        min_binding_size: None,
                    },
                    count: None,
                },
                storage(1, true),
                storage(2, false),
                storage(3, false),
                storage(4, false),
                storage(5, true),
                storage(6, false),
                storage(7, false),
                storage(8, false),
                storage(9, true),
            ],
        });
        let layout1 = d.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
            label: Some("step"),
            entries: &[wgpu::BindGroupLayoutEntry {
                binding: 0,
                visibility: wgpu::ShaderStages::COMPUTE,
                ty: wgpu::BindingType::Buffer {
                    ty: wgpu::BufferBindingType::Uniform,
                    has_dynamic_offset: true,
                    min_binding_size: wgpu::BufferSize::new(16),
                },
                count: None,
            }],
        });
        let layout = d.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
            label: Some("hydro"),
            bind_group_layouts: &[Some(&layout0), Some(&layout1)],
            immediate_size: 0,
        });
        let make = |name: &str| {
            let desc = wgpu::ShaderModuleDescriptor {
                label: Some(name),
                source: wgpu::ShaderSource::Wgsl(shader_source(name, precision, wg, nobj).into()),
            };
            let module = if std::env::var_os("LINDBLAD_CHECKED").is_some() {
                d.create_shader_module(desc)
            } else {
                // SAFETY: every index is in range by construction (rows clamped,
                // columns wrapped, tiles sized to the workgroup); the checked build
                // (LINDBLAD_CHECKED=1) is the same code with runtime bounds checks.
                unsafe {
                    d.create_shader_module_trusted(desc, wgpu::ShaderRuntimeChecks::unchecked())
                }
            };
            d.create_compute_pipeline(&wgpu::ComputePipelineDescriptor {
                label: Some(name),
                layout: Some(&layout),
                module: &module,
                entry_point: Some(name),
                // Every workgroup array is written before it is read.
                compilation_options: wgpu::PipelineCompilationOptions {
                    zero_initialize_workgroup_memory: false,
                    ..Default::default()
                },
                cache: None,
            })
        };
        Pipelines {
            source: make("source"),
            transport: make("transport"),
            layout0,
            layout1,
        }
    }
}

fn bind_groups(gpu: &Gpu, p: &Pipelines, b: &Buffers) -> (wgpu::BindGroup, wgpu::BindGroup) {
    let d = &gpu.device;
    fn entry(binding: u32, buf: &wgpu::Buffer) -> wgpu::BindGroupEntry<'_> {
        wgpu::BindGroupEntry {
            binding,
            resource: buf.as_entire_binding(),
        }
    }
    let bg0 = d.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("hydro"),
        layout: &p.layout0,
        entries: &[
            entry(0, &b.grid),
            entry(1, &b.geom),
            entry(2, &b.cons),
            entry(3, &b.cons_l),
            entry(4, &b.star),
            entry(5, &b.objects),
            entry(6, &b.torque),
            entry(7, &b.rowsum),
            entry(8, &b.status),
            entry(9, &b.angles),
        ],
    });
    let bg1 = d.create_bind_group(&wgpu::BindGroupDescriptor {
        label: Some("step"),
        layout: &p.layout1,
        entries: &[wgpu::BindGroupEntry {
            binding: 0,
            resource: wgpu::BindingResource::Buffer(wgpu::BufferBinding {
                buffer: &b.steps,
                offset: 0,
                size: wgpu::BufferSize::new(16),
            }),
        }],
    });
    (bg0, bg1)
}

impl Ensemble {
    fn dispatch(
        &self,
        pass: &mut wgpu::ComputePass<'_>,
        pipeline: &wgpu::ComputePipeline,
        offset: u32,
    ) {
        // One thread per run of cells of two rows: ⌈nr/2⌉ × nchunk per member.
        let threads = (self.radii.nr.div_ceil(ROWS_PER_THREAD) * self.nchunk) as u32;
        let groups = (threads.div_ceil(self.wg), 1, self.members.len() as u32);
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, &self.bg0, &[]);
        pass.set_bind_group(1, &self.bg1, &[offset]);
        pass.dispatch_workgroups(groups.0, groups.1, groups.2);
    }
}
