//! Where a step's time goes: each kernel in its own pass with GPU timestamps.
//!
//! Used by `lindblad bench`. The production loop records all kernels of an interval
//! in one pass; here each dispatch gets its own pass so the timestamps bracket
//! exactly one kernel. The state advances as in a run (same kernels, same data). With
//! multirate stepping a step is the multirate step, and a kernel's time is the sum
//! over its dispatches in it (every level's).

use super::Ensemble;
use crate::error::{Error, Result};

impl Ensemble {
    /// Mean GPU seconds per step of each kernel the step runs, by name in the order
    /// each first runs, over `steps` steps of the next interval's plan, or `None`
    /// without TIMESTAMP_QUERY.
    pub fn profile_kernels(&mut self, steps: u32) -> Result<Option<Vec<(&'static str, f64)>>> {
        if !self.gpu.features.contains(wgpu::Features::TIMESTAMP_QUERY) {
            return Ok(None);
        }
        // Two timestamps per dispatch, at most 4096 in a query set (wgpu's limit).
        let per_step = self.step_dispatches(0).len().max(1) as u32;
        let steps = steps.clamp(1, 64).min((4096 / (2 * per_step)).max(1));
        // A software adapter compiles a pipeline at its first dispatch: keep that out.
        self.advance(1, &mut |_| Ok(()))?;
        let gpu = self.gpu.clone();
        let d = &gpu.device;
        let count = 2 * per_step * steps;
        let qs = d.create_query_set(&wgpu::QuerySetDescriptor {
            label: Some("profile"),
            ty: wgpu::QueryType::Timestamp,
            count,
        });
        let bytes = count as u64 * 8;
        let resolve = d.create_buffer(&wgpu::BufferDescriptor {
            label: Some("profile-resolve"),
            size: bytes,
            usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        // Upload planets and uniforms for `steps` steps exactly as a run would.
        let (dt, _) = self.cfl.plan(
            self.interval,
            self.interval_len,
            &self.members,
            &self.radii,
            &self.bands.row_scale(),
        )?;
        self.upload_interval(self.t, dt, steps)?;
        let mut enc = d.create_command_encoder(&Default::default());
        let mut names: Vec<&'static str> = Vec::new();
        let mut which = Vec::new();
        let entries = self.bands.entries();
        for s in 0..steps as usize {
            for (k, offset, rows) in self.step_dispatches(s * entries) {
                let q = which.len() as u32 * 2;
                let name = k.kernel.name;
                let at = names.iter().position(|&n| n == name).unwrap_or_else(|| {
                    names.push(name);
                    names.len() - 1
                });
                which.push(at);
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some(name),
                    timestamp_writes: Some(wgpu::ComputePassTimestampWrites {
                        query_set: &qs,
                        beginning_of_pass_write_index: Some(q),
                        end_of_pass_write_index: Some(q + 1),
                    }),
                });
                self.dispatch(&mut pass, k, offset, rows);
            }
        }
        enc.resolve_query_set(&qs, 0..count, &resolve, 0);
        self.gpu.queue.submit([enc.finish()]);
        let raw = self.gpu.read_buffer(&resolve, 0, bytes);
        let ticks: Vec<u64> = bytemuck::pod_collect_to_vec(&raw);
        let period = self.gpu.queue.get_timestamp_period() as f64 * 1e-9;
        let mut out = vec![0.0; names.len()];
        for (i, &at) in which.iter().enumerate() {
            let dtk = ticks[2 * i + 1].wrapping_sub(ticks[2 * i]) as f64 * period;
            if !(0.0..1e3).contains(&dtk) {
                return Err(Error::Run("GPU timestamps out of order".into()));
            }
            out[at] += dtk / steps as f64;
        }
        self.t += steps as f64 * dt;
        self.steps += steps as u64;
        Ok(Some(names.into_iter().zip(out).collect()))
    }
}
