//! The ensemble's GPU buffers by name (`kernels::Buf`), their sizes, and the bind
//! group each kernel gets from its declared bindings.

use super::kernels::{Buf, Kernel, Pipeline};
use super::{limits, RING};
use crate::config::Precision;
use crate::gpu::Gpu;

pub(super) struct Buffers {
    pub(super) grid: wgpu::Buffer,
    pub(super) profiles: wgpu::Buffer,
    /// (Σ, Σv_r⁻, Σv_r⁺, Σδℓ⁻) per cell, then Σδℓ⁺ (`kernels::Buf`).
    pub(super) cons: wgpu::Buffer,
    pub(super) cons_l: wgpu::Buffer,
    pub(super) sourced: wgpu::Buffer,
    pub(super) angles: wgpu::Buffer,
    pub(super) objects: wgpu::Buffer,
    pub(super) torque: wgpu::Buffer,
    /// Σ of δv* per run of each row: the source step's share of the row means.
    pub(super) rowsum: wgpu::Buffer,
    pub(super) status: wgpu::Buffer,
    /// The spectral shift's banks (`kernels::Buf::Spectrum`, `SpectrumL`).
    pub(super) spectrum: wgpu::Buffer,
    pub(super) spectrum_l: wgpu::Buffer,
    pub(super) steps: wgpu::Buffer,
    pub(super) ring: Vec<wgpu::Buffer>,
}

impl Buffers {
    /// The buffers of `shape`, marched in runs of `nchunk` per row.
    pub(super) fn new(gpu: &Gpu, shape: &limits::Shape, nchunk: usize) -> Buffers {
        let sz = limits::BufferSizes::of(shape, nchunk as u64);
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
            profiles: mk("profiles", sz.profiles, storage),
            cons: mk("cons", sz.cons, storage),
            cons_l: mk("cons_l", sz.cons_l, storage),
            sourced: mk("sourced", sz.sourced, storage),
            angles: mk("angles", sz.angles, storage),
            objects: mk("objects", sz.objects, storage),
            torque: mk("torque", sz.torque, storage),
            rowsum: mk("rowsum", sz.rowsum, storage),
            status: mk("status", sz.status, storage),
            spectrum: mk("spectrum", sz.spectrum, storage),
            spectrum_l: mk("spectrum_l", sz.spectrum_l, storage),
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

    pub(super) fn status_len(&self) -> u64 {
        self.status.size()
    }

    /// The buffer a kernel binds as `b`.
    fn get(&self, b: Buf) -> &wgpu::Buffer {
        match b {
            Buf::Grid => &self.grid,
            Buf::Profiles => &self.profiles,
            Buf::Cons => &self.cons,
            Buf::ConsL => &self.cons_l,
            Buf::Sourced => &self.sourced,
            Buf::Objects => &self.objects,
            Buf::Torque => &self.torque,
            Buf::Rowsum => &self.rowsum,
            Buf::Status => &self.status,
            Buf::Angles => &self.angles,
            Buf::Spectrum => &self.spectrum,
            Buf::SpectrumL => &self.spectrum_l,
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
                resource: self.get(b).as_entire_binding(),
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
                    buffer: &self.steps,
                    offset: 0,
                    size: wgpu::BufferSize::new(
                        std::mem::size_of::<super::kernels::StepUniform>() as u64
                    ),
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
