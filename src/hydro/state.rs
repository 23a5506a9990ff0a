//! The conservative state on the GPU: the initial disc, uploads and readbacks of the
//! five planes, and the primitive fields for outputs.

use super::buffers::{real_bytes, real_values, Buf};
use super::profiles::Radii;
use super::timestep::CflHistory;
use super::{Ensemble, Member};
use crate::config::Precision;

impl Ensemble {
    /// The initial disc (docs/physics.md): Σ0 r^-s, v_r = 0, v_φ = v_φ0 (δv = 0), t = 0.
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
        let placed = self.placement.place(cons);
        let cons: &[f64] = &placed;
        let packed: Vec<f64> = (0..n)
            .flat_map(|c| (0..4).map(move |f| cons[c + f * n]))
            .collect();
        let q = &self.gpu.queue;
        q.write_buffer(
            &self.bufs[Buf::Cons],
            0,
            &real_bytes(&packed, self.precision),
        );
        q.write_buffer(
            &self.bufs[Buf::ConsL],
            0,
            &real_bytes(&cons[4 * n..], self.precision),
        );
    }

    /// Read the conservative state back as 5 planes (blocking; snapshots, checkpoints).
    pub fn download_cons(&self) -> Vec<f64> {
        let n = self.plane();
        let rs = self.real_size();
        let packed = real_values(
            &self
                .gpu
                .read_buffer(&self.bufs[Buf::Cons], 0, rs * 4 * n as u64),
            self.precision,
        );
        let last = real_values(
            &self
                .gpu
                .read_buffer(&self.bufs[Buf::ConsL], 0, rs * n as u64),
            self.precision,
        );
        let mut cons = vec![0.0; 5 * n];
        for c in 0..n {
            for f in 0..4 {
                cons[c + f * n] = packed[4 * c + f];
            }
        }
        cons[4 * n..].copy_from_slice(&last);
        self.placement.unplace(cons)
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
