//! Where a step's time goes: each kernel in its own pass with GPU timestamps.
//!
//! Used by `lindblad bench`. The production loop records all kernels of an interval
//! in one pass; here each dispatch gets its own pass so the timestamps bracket
//! exactly one kernel. The state advances as in a run (same kernels, same data).

use super::kernels::STEP_STRIDE;
use super::Ensemble;
use crate::error::{Error, Result};

impl Ensemble {
    /// Mean GPU seconds per step of each kernel of the step, by name in step order
    /// (`step_kernel_names`), over `steps` steps of the next interval's plan, or
    /// `None` without TIMESTAMP_QUERY or with multirate stepping (whose levels' steps
    /// each cover a part of the grid).
    pub fn profile_kernels(&mut self, steps: u32) -> Result<Option<Vec<(&'static str, f64)>>> {
        if !self.gpu.features.contains(wgpu::Features::TIMESTAMP_QUERY) || self.bands.multirate() {
            return Ok(None);
        }
        let steps = steps.clamp(1, 64);
        // A software adapter compiles a pipeline at its first dispatch: keep that out.
        self.advance(1, &mut |_| Ok(()))?;
        let gpu = self.gpu.clone();
        let d = &gpu.device;
        let nk = self.step_kernels.len();
        let count = 2 * nk as u32 * steps;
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
            &[],
        )?;
        self.upload_interval(self.t, dt, steps)?;
        let mut enc = d.create_command_encoder(&Default::default());
        for s in 0..steps {
            let offset = (s as u64 * STEP_STRIDE) as u32;
            for (k, sk) in self.step_kernels.iter().enumerate() {
                let q = (s * nk as u32 + k as u32) * 2;
                let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                    label: Some(sk.kernel.name),
                    timestamp_writes: Some(wgpu::ComputePassTimestampWrites {
                        query_set: &qs,
                        beginning_of_pass_write_index: Some(q),
                        end_of_pass_write_index: Some(q + 1),
                    }),
                });
                self.dispatch(&mut pass, sk, offset, [0, self.radii.nr as u32]);
            }
        }
        enc.resolve_query_set(&qs, 0..count, &resolve, 0);
        self.gpu.queue.submit([enc.finish()]);
        let raw = self.gpu.read_buffer(&resolve, 0, bytes);
        let ticks: Vec<u64> = bytemuck::pod_collect_to_vec(&raw);
        let period = self.gpu.queue.get_timestamp_period() as f64 * 1e-9;
        let mut out = vec![0.0; nk];
        for s in 0..steps as usize {
            for (k, o) in out.iter_mut().enumerate() {
                let q = (s * nk + k) * 2;
                let dtk = ticks[q + 1].wrapping_sub(ticks[q]) as f64 * period;
                if !(0.0..1e3).contains(&dtk) {
                    return Err(Error::Run("GPU timestamps out of order".into()));
                }
                *o += dtk / steps as f64;
            }
        }
        self.t += steps as f64 * dt;
        self.steps += steps as u64;
        Ok(Some(
            self.step_kernel_names().into_iter().zip(out).collect(),
        ))
    }
}
