//! What the device allows: every buffer an ensemble allocates and every dispatch it
//! records, against the device's limits, before anything is created or written.
//!
//! Design: `check` is a pure function of the ensemble's shape (grid, members, bodies,
//! precision, steps per interval) and a `wgpu::Limits`, so it is tested without a
//! device; `check_ensemble` reads the device's limits and the configurations. Commands
//! call it as soon as the configuration and the GPU are known, before their output
//! folder exists; `Ensemble::new` calls it again, so no path builds an ensemble that
//! wgpu would refuse. A refusal names the limit and its value, what was asked, the
//! largest grid that fits and, for an ensemble, how many members fit at this grid.
//! What the check cannot foresee (out of memory, a driver's refusal) is caught by
//! error scopes around resource creation and by the device's uncaptured-error handler
//! (`Gpu::take_error`), and reaches the user as a run error, never as a panic.

use super::buffers::{mul, Sizes};
use super::kernels::{Access, Groups};
use super::layout::Placement;
use super::profiles::Radii;
use super::timestep::CflHistory;
use super::torque::TORQUE_PLANES;
use super::WORKGROUP_SIZE;
use crate::config::{Config, Precision, MIN_NR, NPHI_BLOCK, ORBIT};
use crate::error::{Error, Result};
use crate::gpu::Gpu;

/// What an ensemble's buffers and dispatches depend on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shape {
    pub nr: u64,
    pub nphi: u64,
    pub members: u64,
    /// Bodies per member the kernels hold.
    pub nobj: u64,
    pub precision: Precision,
    /// A software adapter marches along longer runs of a row (`seg_len`).
    pub software: bool,
    /// Steps per sample interval the per-step buffers hold.
    pub capacity: u64,
    /// The spectral shift's `spectrum` and `spectrum_l` are allocated (`subcell_remap = "spectral"`).
    pub spectral: bool,
    /// The multirate step's buffers are allocated (`numerics.multirate` > 0).
    pub multirate: bool,
}

impl Shape {
    /// The shape of an ensemble of `members` members, each with `nobj` bodies, on the
    /// grid and numerics of `first` (the ensemble's shared configuration), on `gpu`,
    /// with per-step buffers for `capacity` steps.
    pub fn of(first: &Config, members: usize, nobj: usize, gpu: &Gpu, capacity: u64) -> Shape {
        Shape {
            nr: first.grid.nr as u64,
            nphi: first.grid.nphi as u64,
            members: members as u64,
            nobj: nobj as u64,
            precision: first.numerics.precision,
            software: gpu.is_software(),
            capacity,
            spectral: first.numerics.spectral_shift(),
            multirate: first.numerics.multirate_step(),
        }
    }

    /// The runs and workgroups `Ensemble::new` would choose.
    pub fn placement(&self) -> Placement {
        let size = |v: u64| v.min(usize::MAX as u64) as usize;
        Placement::for_adapter(
            self.software,
            size(self.nr),
            size(self.nphi),
            size(self.members),
        )
    }

    pub fn seg_len(&self) -> u64 {
        self.placement().seg_len as u64
    }

    pub fn nchunk(&self) -> u64 {
        self.placement().nchunk as u64
    }

    pub fn sizes(&self) -> Sizes {
        Sizes::of(self, self.nchunk())
    }

    /// Workgroups of the largest kernel dispatch of a step: (x, z); x covers a member's
    /// rows, z the members (`Ensemble::dispatch`). The spectral shift's one invocation
    /// per row counts where the shape has it.
    pub fn workgroups(&self) -> (u64, u64) {
        let p = self.placement();
        let runs = Groups::Runs.count(&p, self.nr);
        let rows = if self.spectral {
            Groups::Rows.count(&p, self.nr)
        } else {
            0
        };
        (runs.max(rows), self.members)
    }

    fn with_grid(&self, nr: u64, nphi: u64) -> Shape {
        Shape { nr, nphi, ..*self }
    }

    fn grid_text(&self) -> String {
        format!("{}x{}", self.nr, self.nphi)
    }
}

/// One limit exceeded: which, its value, and what the ensemble asks for.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Excess {
    /// The limit's name (wgpu's, or the kernels' own for 32-bit indices).
    pub limit: &'static str,
    pub allowed: u64,
    pub asked: u64,
    /// What asks: "buffer `cons` (a storage binding)", "the x workgroups of a dispatch".
    pub what: String,
    pub unit: &'static str,
    /// The device cannot run any ensemble (not the input's fault).
    pub device: bool,
}

/// The most storage buffers one step kernel binds.
fn storage_per_kernel() -> u32 {
    super::kernels::all_kernels()
        .map(|k| {
            k.bindings
                .iter()
                .filter(|(_, a)| *a != Access::Uniform)
                .count() as u32
        })
        .max()
        .unwrap_or(0)
}

/// The kernels index cells and array elements with 32-bit integers.
const U32_INDEX: &str = "32-bit kernel index";

/// The first limit `shape` exceeds, if any: one check per limit, in the order they
/// are reported, so the function is the list.
pub fn excess(shape: &Shape, limits: &wgpu::Limits) -> Option<Excess> {
    let device = |limit, allowed: u32, asked: u32, what: &str| {
        (asked > allowed).then(|| Excess {
            limit,
            allowed: allowed as u64,
            asked: asked as u64,
            what: what.to_string(),
            unit: "",
            device: true,
        })
    };
    let sizes = shape.sizes();
    let storage = sizes.storage();
    let checks = [
        device(
            "max_storage_buffers_per_shader_stage",
            limits.max_storage_buffers_per_shader_stage,
            storage_per_kernel(),
            "storage buffers of a hydro kernel",
        ),
        device(
            "max_compute_workgroup_size_x",
            limits.max_compute_workgroup_size_x,
            WORKGROUP_SIZE,
            "the kernels' workgroup size",
        ),
        device(
            "max_compute_invocations_per_workgroup",
            limits.max_compute_invocations_per_workgroup,
            WORKGROUP_SIZE,
            "the kernels' workgroup size",
        ),
    ];
    if let Some(e) = checks.into_iter().flatten().next() {
        return Some(e);
    }
    let input = |limit, allowed: u64, asked: u64, what: String, unit| {
        (asked > allowed).then_some(Excess {
            limit,
            allowed,
            asked,
            what,
            unit,
            device: false,
        })
    };
    let u32_max = u32::MAX as u64;
    let mut found = Vec::new();
    for (name, bytes) in storage {
        found.push(input(
            "max_storage_buffer_binding_size",
            limits.max_storage_buffer_binding_size,
            bytes,
            format!("buffer `{name}` (a storage binding)"),
            "bytes",
        ));
    }
    for (name, bytes) in sizes.all() {
        found.push(input(
            "max_buffer_size",
            limits.max_buffer_size,
            bytes,
            format!("buffer `{name}`"),
            "bytes",
        ));
    }
    // Reached after the bindings only on a device that binds more than 16 GiB at once.
    found.extend([
        input(
            U32_INDEX,
            u32_max,
            mul(&[shape.members, shape.nr, shape.nphi]),
            "cells of all members".into(),
            "cells",
        ),
        input(
            U32_INDEX,
            u32_max,
            mul(&[
                TORQUE_PLANES.len() as u64,
                shape.members,
                shape.nobj,
                shape.nr,
                shape.nchunk(),
            ]),
            "elements of the torque buffer".into(),
            "elements",
        ),
    ]);
    let (x, z) = shape.workgroups();
    let wmax = limits.max_compute_workgroups_per_dimension as u64;
    found.push(input(
        "max_compute_workgroups_per_dimension",
        wmax,
        x,
        "workgroups along x of a kernel dispatch".into(),
        "workgroups",
    ));
    found.push(input(
        "max_compute_workgroups_per_dimension",
        wmax,
        z,
        "workgroups along z of a kernel dispatch (one per member)".into(),
        "workgroups",
    ));
    found.into_iter().flatten().next()
}

pub fn fits(shape: &Shape, limits: &wgpu::Limits) -> bool {
    excess(shape, limits).is_none()
}

/// The largest n ≥ lo with `ok(n)`, for `ok` true up to some n and false after.
fn largest(lo: u64, ok: impl Fn(u64) -> bool) -> Option<u64> {
    if !ok(lo) {
        return None;
    }
    let (mut good, mut bad) = (lo, lo.saturating_mul(2).max(lo + 1));
    while ok(bad) {
        good = bad;
        if bad >= u64::MAX / 2 {
            return Some(good);
        }
        bad *= 2;
    }
    while bad - good > 1 {
        let mid = good + (bad - good) / 2;
        if ok(mid) {
            good = mid;
        } else {
            bad = mid;
        }
    }
    Some(good)
}

/// The largest NR that fits at this NPHI.
pub fn largest_nr(shape: &Shape, limits: &wgpu::Limits) -> Option<u64> {
    largest(MIN_NR as u64, |nr| {
        fits(&shape.with_grid(nr, shape.nphi), limits)
    })
}

/// The largest NPHI (a multiple of `NPHI_BLOCK`) that fits at this NR.
pub fn largest_nphi(shape: &Shape, limits: &wgpu::Limits) -> Option<u64> {
    let b = NPHI_BLOCK as u64;
    largest(1, |k| fits(&shape.with_grid(shape.nr, k * b), limits)).map(|k| k * b)
}

/// The largest grid of (about) the same aspect NR:NPHI that fits: NPHI a multiple of
/// `NPHI_BLOCK`, NR = NPHI·nr/nphi rounded down (at least `MIN_NR`).
pub fn largest_same_aspect(shape: &Shape, limits: &wgpu::Limits) -> Option<(u64, u64)> {
    let b = NPHI_BLOCK as u64;
    let grid = |k: u64| {
        let nphi = k.saturating_mul(b);
        let nr = (nphi as u128 * shape.nr as u128 / shape.nphi.max(1) as u128).min(u64::MAX as u128)
            as u64;
        (nr.max(MIN_NR as u64), nphi)
    };
    largest(1, |k| {
        let (nr, nphi) = grid(k);
        fits(&shape.with_grid(nr, nphi), limits)
    })
    .map(grid)
}

/// How many members fit at this grid (0: not even one).
pub fn members_that_fit(shape: &Shape, limits: &wgpu::Limits) -> u64 {
    largest(1, |m| {
        fits(
            &Shape {
                members: m,
                ..*shape
            },
            limits,
        )
    })
    .unwrap_or(0)
}

/// Ok, or the input error (exit code 2) that names the limit, its value, what was
/// asked, the largest grid that fits and how many members fit.
pub fn check(shape: &Shape, limits: &wgpu::Limits) -> Result<()> {
    let Some(e) = excess(shape, limits) else {
        return Ok(());
    };
    let amount = |v: u64| {
        if e.unit.is_empty() {
            v.to_string()
        } else {
            format!("{v} {}", e.unit)
        }
    };
    let asked = format!(
        "{} needs {}, over {} {}",
        e.what,
        amount(e.asked),
        e.limit,
        amount(e.allowed)
    );
    if e.device {
        return Err(Error::NoAdapter(format!(
            "this device cannot run the hydro kernels: {asked}"
        )));
    }
    // The largest grids keep the asked grid's steps per interval: a smaller grid takes
    // fewer, so what is named fits at least as well as said.
    let precision = match shape.precision {
        Precision::F32 => "f32",
        Precision::F64 => "f64",
    };
    let plural = if shape.members == 1 { "" } else { "s" };
    let mut fit = Vec::new();
    if let Some((nr, nphi)) = largest_same_aspect(shape, limits) {
        fit.push(format!("{nr}x{nphi} (about the same aspect)"));
    }
    if let Some(nr) = largest_nr(shape, limits) {
        fit.push(format!(
            "{nr}x{} (largest NR at NPHI = {})",
            shape.nphi, shape.nphi
        ));
    }
    if let Some(nphi) = largest_nphi(shape, limits) {
        fit.push(format!(
            "{}x{nphi} (largest NPHI at NR = {})",
            shape.nr, shape.nr
        ));
    }
    let grids = if fit.is_empty() {
        format!("no grid fits with {} member{plural}", shape.members)
    } else {
        format!(
            "the largest grid that fits with {} member{plural}: {}",
            shape.members,
            fit.join(", ")
        )
    };
    let members = if shape.members > 1 {
        match members_that_fit(shape, limits) {
            0 => format!("; not even one member fits at {}", shape.grid_text()),
            n => format!(
                "; at {} {n} of the {} members fit",
                shape.grid_text(),
                shape.members
            ),
        }
    } else {
        String::new()
    };
    Err(Error::Input(format!(
        "grid {} with {} member{plural} in {precision} does not fit this device: {asked}; \
         {grids}{members}",
        shape.grid_text(),
        shape.members
    )))
}

/// The shape of the ensemble `configs` would build on `gpu`, with the per-step
/// buffers sized for the steps its first interval takes.
pub fn shape_of(gpu: &Gpu, configs: &[Config]) -> Result<Option<Shape>> {
    let Some(first) = configs.first() else {
        return Ok(None);
    };
    let (members, nobj) = super::members_of(configs)?;
    let radii = Radii::of(first);
    let interval = ORBIT / first.run.torque_samples_per_orbit.max(1) as f64;
    // The run grows the per-step buffers as the timestep needs; its first interval's
    // plan is known now (a plan that fails here fails the run later, with its own
    // message).
    let steps = CflHistory::new(members.len())
        .plan(0, interval, &members, &radii, &[])
        .map_or(1, |(_, n)| n as u64);
    Ok(Some(Shape::of(
        first,
        configs.len(),
        nobj,
        gpu,
        steps.next_power_of_two(),
    )))
}

/// `check` for the ensemble `configs` would build, against `gpu`'s limits.
pub fn check_ensemble(gpu: &Gpu, configs: &[Config]) -> Result<()> {
    match shape_of(gpu, configs)? {
        Some(shape) => check(&shape, &gpu.device.limits()),
        None => Ok(()),
    }
}

/// How many members like `configs` (their grid, their most bodies) fit in one
/// ensemble on `gpu` (0: not even one).
pub fn members_on(gpu: &Gpu, configs: &[Config]) -> Result<u64> {
    Ok(shape_of(gpu, configs)?.map_or(0, |s| members_that_fit(&s, &gpu.device.limits())))
}

/// Error scopes around resource creation: a validation or out-of-memory error of the
/// calls between `open` and `close` becomes a run error (exit code 1) instead of the
/// device's panic. Scopes are per thread; open and close on the same one.
pub struct Scope {
    guards: Vec<wgpu::ErrorScopeGuard>,
    what: &'static str,
}

impl Scope {
    pub fn open(gpu: &Gpu, what: &'static str) -> Scope {
        let d = &gpu.device;
        let guards = [
            wgpu::ErrorFilter::Validation,
            wgpu::ErrorFilter::OutOfMemory,
            wgpu::ErrorFilter::Internal,
        ]
        .into_iter()
        .map(|f| d.push_error_scope(f))
        .collect();
        Scope { guards, what }
    }

    pub fn close(mut self) -> Result<()> {
        let mut first = None;
        // Innermost first: scopes pop in the reverse order of their pushes.
        while let Some(g) = self.guards.pop() {
            if let Some(e) = pollster::block_on(g.pop()) {
                first.get_or_insert(e);
            }
        }
        match first {
            None => Ok(()),
            Some(e) => Err(Error::Run(format!("GPU refused {}: {e}", self.what))),
        }
    }
}

impl Drop for Scope {
    fn drop(&mut self) {
        // Left early (an error return): still pop innermost first.
        while let Some(g) = self.guards.pop() {
            drop(g);
        }
    }
}

/// `check_ensemble`, then the error scopes around the ensemble's creation.
pub fn open(gpu: &Gpu, configs: &[Config]) -> Result<Scope> {
    check_ensemble(gpu, configs)?;
    Ok(Scope::open(gpu, "the ensemble's buffers or pipelines"))
}

/// Before the per-step buffers grow to `capacity` steps: the check (a run error now,
/// the run has begun), then the error scopes around the new buffers.
pub(crate) fn open_capacity(e: &super::Ensemble, capacity: usize) -> Result<Scope> {
    let shape = e.shape(capacity);
    check(&shape, &e.gpu.device.limits()).map_err(|err| {
        let err = match err {
            Error::Input(m) | Error::NoAdapter(m) | Error::Run(m) => m,
        };
        Error::Run(format!(
            "the timestep asks for {capacity} steps per sample interval, more than this \
             device holds: {err} (fewer members, a coarser grid or more \
             run.torque_samples_per_orbit)"
        ))
    })?;
    Ok(Scope::open(&e.gpu, "the per-step buffers"))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// lavapipe's limits where they matter here.
    fn lavapipe() -> wgpu::Limits {
        wgpu::Limits {
            max_storage_buffer_binding_size: 1 << 27,
            max_buffer_size: 1 << 31,
            max_storage_buffers_per_shader_stage: 16,
            max_compute_workgroups_per_dimension: 65535,
            ..wgpu::Limits::default()
        }
    }

    fn shape(nr: u64, nphi: u64, members: u64, precision: Precision) -> Shape {
        Shape {
            nr,
            nphi,
            members,
            nobj: 3,
            precision,
            software: true,
            capacity: 256,
            spectral: false,
            multirate: false,
        }
    }

    #[test]
    fn the_conservative_state_is_the_largest_binding_of_one_member() {
        let l = lavapipe();
        let s = shape(4096, 8192, 1, Precision::F32);
        let e = excess(&s, &l).expect("4096x8192 in f32 exceeds 128 MiB");
        assert_eq!(e.limit, "max_storage_buffer_binding_size");
        assert_eq!(e.asked, 4 * 4096 * 8192 * 4);
        assert_eq!(e.allowed, 1 << 27);
        // 4 reals per cell in f32: 2^27 / 16 cells, 2048x4096 exactly.
        assert_eq!(largest_same_aspect(&s, &l), Some((2048, 4096)));
        assert_eq!(largest_nr(&s, &l), Some(1024));
        assert_eq!(largest_nphi(&s, &l), Some(2048));
    }

    #[test]
    fn the_largest_grid_fits_and_one_row_or_column_more_does_not() {
        let l = lavapipe();
        for (nr, nphi, m, p) in [
            (4096, 8192, 1, Precision::F32),
            (4096, 8192, 1, Precision::F64),
            (100_000, 100_000, 1, Precision::F32),
            (1000, 3000, 4, Precision::F64),
            (384, 640, 64, Precision::F32),
        ] {
            let s = shape(nr, nphi, m, p);
            let nr_max = largest_nr(&s, &l).expect("some NR fits");
            assert!(fits(&s.with_grid(nr_max, nphi), &l));
            assert!(!fits(&s.with_grid(nr_max + 1, nphi), &l), "{nr_max}+1");
            let nphi_max = largest_nphi(&s, &l).expect("some NPHI fits");
            assert_eq!(nphi_max % NPHI_BLOCK as u64, 0);
            assert!(fits(&s.with_grid(nr, nphi_max), &l));
            assert!(!fits(&s.with_grid(nr, nphi_max + NPHI_BLOCK as u64), &l));
            let (ar, ap) = largest_same_aspect(&s, &l).expect("some grid fits");
            assert!(fits(&s.with_grid(ar, ap), &l));
            let ap1 = ap + NPHI_BLOCK as u64;
            let ar1 = (ap1 * nr / nphi).max(MIN_NR as u64);
            assert!(!fits(&s.with_grid(ar1, ap1), &l));
            let k = members_that_fit(&s, &l);
            assert!(k == 0 || fits(&Shape { members: k, ..s }, &l));
            assert!(!fits(
                &Shape {
                    members: k + 1,
                    ..s
                },
                &l
            ));
        }
    }

    #[test]
    fn an_ensemble_that_fits_alone_reports_how_many_members_fit() {
        let l = lavapipe();
        let s = shape(384, 640, 64, Precision::F32);
        assert!(fits(&Shape { members: 1, ..s }, &l));
        // 16 bytes per cell: 2^27 / (16 · 384 · 640) = 34.1.
        assert_eq!(members_that_fit(&s, &l), 34);
        let msg = check(&s, &l).unwrap_err().to_string();
        assert!(
            msg.contains("max_storage_buffer_binding_size 134217728 bytes"),
            "{msg}"
        );
        assert!(msg.contains("at 384x640 34 of the 64 members fit"), "{msg}");
        assert_eq!(check(&s, &l).unwrap_err().exit_code(), 2);
    }

    #[test]
    fn cell_counts_past_u64_and_u32_are_refused_not_wrapped() {
        let l = wgpu::Limits {
            max_storage_buffer_binding_size: u64::MAX,
            max_buffer_size: u64::MAX,
            max_compute_workgroups_per_dimension: u32::MAX,
            ..lavapipe()
        };
        let s = shape(u32::MAX as u64, u32::MAX as u64, 1 << 20, Precision::F64);
        let e = excess(&s, &l).expect("refused");
        assert_eq!(e.limit, U32_INDEX);
        let small = shape(1 << 16, 1 << 16, 1, Precision::F32);
        assert_eq!(excess(&small, &l).map(|e| e.limit), Some(U32_INDEX));
        assert!(fits(&shape(1 << 15, 1 << 16, 1, Precision::F32), &l));
    }

    #[test]
    fn dispatches_past_the_workgroup_limit_are_refused() {
        let l = wgpu::Limits {
            max_storage_buffer_binding_size: u64::MAX,
            max_buffer_size: u64::MAX,
            max_compute_workgroups_per_dimension: 100,
            ..lavapipe()
        };
        // ⌈nr/2⌉ · nphi/256 threads, 64 per workgroup.
        let s = shape(1024, 256 * 13, 1, Precision::F32);
        assert_eq!(s.workgroups(), (104, 1));
        let e = excess(&s, &l).expect("104 workgroups > 100");
        assert_eq!(e.limit, "max_compute_workgroups_per_dimension");
        let m = shape(16, 16, 101, Precision::F32);
        assert_eq!(
            excess(&m, &l).map(|e| (e.limit, e.asked)),
            Some(("max_compute_workgroups_per_dimension", 101))
        );
        // The spectral shift dispatches one invocation per row, 8 rows a workgroup:
        // 128 groups for 1024 rows, more than the marches' 104.
        let l = wgpu::Limits {
            max_compute_workgroups_per_dimension: 120,
            ..l
        };
        assert!(excess(&s, &l).is_none());
        let sp = Shape {
            spectral: true,
            ..s
        };
        assert_eq!(sp.workgroups(), (128, 1));
        let e = excess(&sp, &l).expect("128 workgroups > 120");
        assert_eq!(
            (e.limit, e.asked),
            ("max_compute_workgroups_per_dimension", 128)
        );
    }

    #[test]
    fn a_device_without_enough_storage_bindings_is_the_environment_not_the_input() {
        let l = wgpu::Limits {
            max_storage_buffers_per_shader_stage: 8,
            ..lavapipe()
        };
        let e = check(&shape(24, 48, 1, Precision::F32), &l).unwrap_err();
        assert!(matches!(e, Error::NoAdapter(_)), "{e}");
        assert!(e
            .to_string()
            .contains("max_storage_buffers_per_shader_stage 8"));
    }
}
