//! Grids and ensembles past the device's limits: refused with exit code 2 before any
//! output exists, with the limit, the largest grid and the members that fit; and a
//! resource wgpu refuses becomes an error, not a panic.
//!
//! The CLI cases name `--adapter software` (lavapipe, whose largest storage binding is
//! 128 MiB): each grid below fits one member there and not the ensemble, or not even
//! one member.
mod common;

use common::{bin, fresh_dir, gpu_lock, input_error};
use lindblad::hydro::limits::Scope;
use std::path::Path;
use std::process::Output;

/// `lindblad ARGS --adapter software`, one at a time.
fn lindblad(args: &[&str]) -> Output {
    let _g = gpu_lock();
    bin()
        .args(args)
        .args(["--adapter", "software"])
        .output()
        .expect("the lindblad binary runs")
}

/// Exit code 2, no folder, and the message's parts.
fn refused(args: &[&str], out: &Path, parts: &[&str]) {
    let err = input_error(&lindblad(args), parts);
    assert!(!out.exists(), "{} was created:\n{err}", out.display());
}

#[test]
fn run_refuses_a_grid_past_the_storage_binding_and_names_the_largest_that_fits() {
    let dir = fresh_dir("run-binding");
    let d = dir.to_str().unwrap();
    refused(
        &[
            "run",
            "--preset",
            "demo",
            "--grid",
            "4096x8192",
            "--out",
            d,
            "--quiet",
        ],
        &dir,
        &[
            "grid 4096x8192",
            "buffer `cons`",
            "536870912 bytes",
            "max_storage_buffer_binding_size 134217728 bytes",
            "the largest grid that fits with 1 member: 2048x4096",
            "1024x8192 (largest NR at NPHI = 8192)",
        ],
    );
}

#[test]
fn run_refuses_a_grid_whose_cell_count_overflows() {
    let dir = fresh_dir("run-huge");
    let d = dir.to_str().unwrap();
    refused(
        &[
            "run",
            "--preset",
            "demo",
            "--grid",
            "100000x100000",
            "--out",
            d,
            "--quiet",
        ],
        &dir,
        &[
            "grid 100000x100000",
            "max_storage_buffer_binding_size 134217728 bytes",
            "the largest grid that fits with 1 member: 2896x2896",
            "83x100000 (largest NR at NPHI = 100000)",
        ],
    );
}

#[test]
fn interference_refuses_four_members_that_fit_alone_before_its_folder() {
    let dir = fresh_dir("interference");
    let d = dir.to_str().unwrap();
    refused(
        &[
            "interference",
            "--grid",
            "1024x4096",
            "--orbits",
            "0.01",
            "--out",
            d,
            "--quiet",
        ],
        &dir,
        &[
            "grid 1024x4096 with 4 members",
            "max_storage_buffer_binding_size 134217728 bytes",
            "512x4096 (largest NR at NPHI = 4096)",
            "at 1024x4096 2 of the 4 members fit",
        ],
    );
}

#[test]
fn scan_refuses_a_point_that_does_not_fit_before_its_folder() {
    let dir = fresh_dir("scan");
    let d = dir.to_str().unwrap();
    refused(
        &[
            "scan",
            "--q-points",
            "4",
            "--grid",
            "1024x8192",
            "--out",
            d,
            "--quiet",
        ],
        &dir,
        &[
            "grid 1024x8192 with 2 members",
            "max_storage_buffer_binding_size 134217728 bytes",
            "at 1024x8192 1 of the 2 members fit",
        ],
    );
}

#[test]
fn bench_refuses_members_past_the_binding_and_says_how_many_fit() {
    // bench writes no folder; the check is that it refuses before its warm-up.
    let none = fresh_dir("bench");
    refused(
        &["bench", "--members", "64", "--grid", "384x640"],
        &none,
        &[
            "grid 384x640 with 64 members",
            "max_storage_buffer_binding_size 134217728 bytes",
            "204x640 (largest NR at NPHI = 640)",
            "at 384x640 34 of the 64 members fit",
        ],
    );
}

#[test]
fn a_buffer_the_device_refuses_is_an_error_not_a_panic() {
    let _g = gpu_lock();
    let gpu = common::gpu();
    let too_big = gpu.device.limits().max_buffer_size + 16;
    let make = || {
        gpu.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("too big"),
            size: too_big,
            usage: wgpu::BufferUsages::STORAGE,
            mapped_at_creation: false,
        })
    };
    // Inside a scope: the scope's error.
    let scope = Scope::open(&gpu, "a test buffer");
    let _b = make();
    let e = scope.close().expect_err("the scope saw the refusal");
    assert_eq!(e.exit_code(), 1, "{e}");
    assert!(e.to_string().contains("a test buffer"), "{e}");
    gpu.take_error().expect("the scope took the error");
    // Outside any scope: the device's handler keeps it for take_error.
    let _c = make();
    let e = gpu.take_error().expect_err("the handler kept the refusal");
    assert_eq!(e.exit_code(), 1, "{e}");
    gpu.take_error().expect("taken once");
}
