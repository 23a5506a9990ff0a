//! The interval loop: one submission per sample interval (planets and step uniforms
//! uploaded once, every step recorded, nothing waited for inside), the readback ring
//! one interval late, and the decoding of the status words into errors.

use super::bodies::body_at;
use super::buffers::{real_bytes, real_values, Buf, Buffers, Life, StatusWord};
use super::kernels::{StepUniform, OBJECT_REALS, STEP_FIRST, STEP_STRIDE};
use super::multirate::Op;
use super::{limits, torque, Ensemble, IntervalReport, Pending, MAXOBJ, RING};
use crate::config::ORBIT;
use crate::error::{Error, Result};

impl Ensemble {
    fn ensure_capacity(&mut self, steps: usize) -> Result<()> {
        self.gpu.take_error()?;
        if steps <= self.capacity {
            return Ok(());
        }
        self.drain()?;
        let cap = steps.next_power_of_two();
        let scope = limits::open_capacity(self, cap)?;
        let bufs = Buffers::new(&self.gpu, &self.shape(cap), self.placement.nchunk);
        let old = std::mem::replace(&mut self.bufs, bufs);
        // Carry the state and the static data over.
        let mut enc = self.gpu.device.create_command_encoder(&Default::default());
        for b in Buf::ALL.into_iter().filter(|b| b.spec().life == Life::Kept) {
            enc.copy_buffer_to_buffer(&old[b], 0, &self.bufs[b], 0, old[b].size());
        }
        self.gpu.queue.submit([enc.finish()]);
        self.rebind();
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
            let submitted = self.submit_interval();
            // What a drain read back before it failed still reaches the caller.
            while let Some(r) = self.drained.pop_front() {
                on_report(&r)?;
            }
            submitted?;
            self.hand_over(1, on_report)?;
        }
        self.hand_over(0, on_report)
    }

    /// Give `on_report` every report read back (`drained`) and then every pending one
    /// but the last `keep`, oldest first.
    fn hand_over(
        &mut self,
        keep: usize,
        on_report: &mut dyn FnMut(&IntervalReport) -> Result<()>,
    ) -> Result<()> {
        while let Some(r) = self.drained.pop_front() {
            on_report(&r)?;
        }
        while self.pending.len() > keep {
            let r = self.complete_oldest()?;
            on_report(&r)?;
        }
        Ok(())
    }

    /// Wait for everything submitted, before the buffers are replaced (a readback
    /// ring slot is one of them); the reports wait in `drained` for `advance` to hand
    /// them over in order.
    pub(super) fn drain(&mut self) -> Result<()> {
        while !self.pending.is_empty() {
            let r = self.complete_oldest()?;
            self.drained.push_back(r);
        }
        Ok(())
    }

    fn submit_interval(&mut self) -> Result<()> {
        let k = self.interval + self.pending.len() as u64;
        let (dt, nsteps) = self.cfl.plan(
            k,
            self.interval_len,
            &self.members,
            &self.radii,
            &self.bands.row_scale(),
        )?;
        let t_start = self.t;
        // Host time is exact: interval k spans [kΔ, (k+1)Δ] in n steps of Δ/n; the
        // kernels take that dt as an f32 pair, dt_hi + dt_lo (good to about 4e-15).
        let dt_used = dt;
        self.upload_interval(t_start, dt, nsteps)?;
        let mut enc = self.gpu.device.create_command_encoder(&Default::default());
        {
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor {
                label: Some("interval"),
                timestamp_writes: None,
            });
            let entries = self.bands.entries();
            for s in 0..nsteps as usize {
                self.record_step(&mut pass, s * entries);
            }
        }
        // Everything the host needs from this interval, into the next ring buffer.
        let slot = self.next_ring;
        self.next_ring = (self.next_ring + 1) % RING;
        for b in Buf::read_back() {
            let at = self.bufs.sizes.read_back_range(b);
            let (buf, ring) = (&self.bufs[b], &self.bufs.ring[slot]);
            enc.copy_buffer_to_buffer(buf, 0, ring, at.start, at.end - at.start);
            enc.clear_buffer(buf, 0, None);
        }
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

    /// Each step uniform of an interval of `nsteps` (multirate) steps of dt from
    /// t_start, in order: its time, its dt and its level's step (`Op::Step`).
    fn entries(&self, t_start: f64, dt: f64, nsteps: u32) -> Vec<(f64, f64, Op)> {
        let dt0 = dt / (1u64 << self.bands.top) as f64;
        let steps: Vec<Op> = self
            .bands
            .schedule
            .iter()
            .copied()
            .filter(|op| matches!(op, Op::Step { .. }))
            .collect();
        let mut out = Vec::new();
        for s in 0..nsteps as usize {
            for &op in &steps {
                let Op::Step { level, substep, .. } = op else {
                    continue;
                };
                let t = t_start + s as f64 * dt + substep as f64 * dt0;
                out.push((t, dt0 * (1u64 << level) as f64, op));
            }
        }
        out
    }

    /// Planets for every step of an interval and the step uniforms, in one upload
    /// each: one per level's step (one per step at single rate).
    pub(super) fn upload_interval(&mut self, t_start: f64, dt: f64, nsteps: u32) -> Result<()> {
        let entries = self.entries(t_start, dt, nsteps);
        self.ensure_capacity(entries.len())?;
        let nm = self.members.len();
        let mut objs = vec![[0.0f64; OBJECT_REALS]; entries.len() * nm * MAXOBJ];
        let mut uniforms = vec![0u8; entries.len() * STEP_STRIDE as usize];
        let per_step = self.bands.entries();
        for (e, &(t, dt_e, op)) in entries.iter().enumerate() {
            let Op::Step {
                level,
                substep,
                part,
                ..
            } = op
            else {
                continue;
            };
            for (b, m) in self.members.iter().enumerate() {
                for (kk, o) in m.orbits.iter().enumerate() {
                    objs[(e * nm + b) * MAXOBJ + kk] =
                        body_at(o, &m.disc, m.cfg.numerics.frame_rotation, t).gpu();
                }
            }
            let dt32 = dt_e as f32;
            let (src, tr) = self.bands.dispatch_rows(level, part);
            // Every row's first step of the interval records its instantaneous pull.
            let first = e < per_step && substep == 0;
            let u = StepUniform {
                dt_hi: dt32,
                dt_lo: (dt_e - dt32 as f64) as f32,
                slot: e as u32,
                flags: if first { STEP_FIRST } else { 0 },
                level,
                substep,
                source_lo: src[0],
                source_hi: src[1],
                transport_lo: tr[0],
                transport_hi: tr[1],
            };
            let off = e * STEP_STRIDE as usize;
            uniforms[off..off + std::mem::size_of::<StepUniform>()]
                .copy_from_slice(bytemuck::bytes_of(&u));
        }
        let q = &self.gpu.queue;
        q.write_buffer(
            &self.bufs[Buf::Objects],
            0,
            &real_bytes(objs.as_flattened(), self.precision),
        );
        q.write_buffer(&self.bufs[Buf::Steps], 0, &uniforms);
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
        let part = |b: Buf| {
            let at = self.bufs.sizes.read_back_range(b);
            &bytes[at.start as usize..at.end as usize]
        };
        let torque = real_values(part(Buf::Torque), self.precision);
        let status: Vec<u32> = bytemuck::pod_collect_to_vec(part(Buf::Status));
        let word = |w: StatusWord, i: usize| w.index(nm as u64, i as u64) as usize;
        let words = |w: StatusWord| word(w, 0)..word(w, nm);
        if status[word(StatusWord::BadStep, 0)] != 0 {
            let e = u32::MAX - status[word(StatusWord::BadStep, 0)];
            let c = u32::MAX - status[word(StatusWord::BadCell, e as usize)];
            let cells = g.nr * g.nphi;
            let (b, rest) = (c as usize / cells, c as usize % cells);
            let (j, i) = (rest / g.nphi, rest % g.nphi);
            // the level's step of entry e, within multirate step s
            let s = e as usize / self.bands.entries();
            let (t_bad, dt_bad, _) = self.entries(p.t_start, p.dt, p.steps)[e as usize];
            // Later intervals are garbage: forget them.
            self.pending.clear();
            return Err(Error::Run(format!(
                "NaN or non-positive surface density at step {} (t = {:.6}, orbit {:.4}) in member {b}, \
                 cell (j = {j}, i = {i}) at r = {:.4}, phi = {:.4}",
                self.steps_before(&p) + s as u64 + 1,
                t_bad + dt_bad,
                (t_bad + dt_bad) / ORBIT,
                g.centre(j as i64),
                g.phi(i),
            )));
        }
        let cflv: Vec<f32> = status[words(StatusWord::Cfl)]
            .iter()
            .map(|&b| f32::from_bits(b))
            .collect();
        self.cfl.record(p.index, &cflv, 1);
        let fallback = status[words(StatusWord::Fallback)].to_vec();
        for (total, &n) in self.fallback.iter_mut().zip(&fallback) {
            *total += n as u64;
        }
        let bodies = torque::reduce(
            &torque,
            nm,
            self.nobj,
            g.nr,
            self.placement.nchunk,
            &self.members,
        );
        self.interval = p.index + 1;
        Ok(IntervalReport {
            index: p.index,
            t_start: p.t_start,
            t_end: p.t_end,
            dt: p.dt,
            steps: p.steps,
            bodies,
            fallback,
        })
    }

    fn steps_before(&self, p: &Pending) -> u64 {
        // Steps of the intervals still pending after p, plus p's own.
        let later: u64 = self.pending.iter().map(|q| q.steps as u64).sum();
        self.steps - later - p.steps as u64
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::config::Config;
    use crate::gpu::Gpu;

    /// Buffers that grow while intervals are in flight (a later interval needs more
    /// steps than any before) read those intervals back first: `advance` must still
    /// hand every report over, in order, none twice.
    #[test]
    fn growing_the_buffers_loses_no_report() {
        let gpu = Gpu::shared().unwrap_or_else(|e| panic!("{e}"));
        let mut c = Config::default();
        c.grid.nr = 16;
        c.grid.nphi = 32;
        c.run.torque_samples_per_orbit = 100;
        c.numerics.fixed_dt = Some(ORBIT / 200.0);
        let mut e = Ensemble::new(gpu, vec![c]).unwrap_or_else(|e| panic!("{e}"));
        e.submit_interval().unwrap();
        e.submit_interval().unwrap();
        assert_eq!(e.pending.len(), 2);
        let cap = e.capacity;
        e.ensure_capacity(4 * cap).unwrap();
        assert!(e.capacity > cap && e.pending.is_empty());
        let mut seen = Vec::new();
        e.advance(2, &mut |r| {
            seen.push((r.index, r.steps));
            Ok(())
        })
        .unwrap();
        assert_eq!(seen, [(0, 2), (1, 2), (2, 2), (3, 2)]);
        assert_eq!((e.interval, e.steps), (4, 8));
    }
}
