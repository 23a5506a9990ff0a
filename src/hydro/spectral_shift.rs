//! Host side of `shaders/spectral_shift.wgsl`: with `subcell_remap = "spectral"`,
//! each row's whole uniform motion (whole cells and fraction) as an exact shift of its
//! trigonometric interpolant, one workgroup per row.

use super::kernels::{Access::*, Buf, Kernel, Variant};
use super::Ensemble;
use std::fmt::Write;

/// The row-uniform shift of the orbital advection, in Fourier space.
pub const SPECTRAL_SHIFT: Kernel = Kernel {
    name: "spectral_shift",
    wgsl: include_str!("../../shaders/spectral_shift.wgsl"),
    bindings: &[
        (Buf::Grid, Uniform),
        (Buf::Geom, Read),
        (Buf::Rowsum, Read),
        (Buf::Angles, Read),
        (Buf::Cons, ReadWrite),
        (Buf::ConsL, ReadWrite),
        (Buf::Spectrum, ReadWrite),
        (Buf::SpectrumL, ReadWrite),
        (Buf::Status, ReadWrite),
    ],
    generated: Some(fft_schedule),
};

/// The FFT's stages for rows of `v.nphi` cells (`config::spectral_radices`; none where
/// the remap cannot run: the configuration refuses it there) as WGSL: `FFT_STAGES`,
/// each stage's radix `FFT_RADIX` and the length `FFT_NS` of the transforms before it,
/// and `fft_passes`, the 2 FFT_STAGES − 1 passes of a row with a barrier between each
/// two. Unrolled here, not in the WGSL, so that only the passes that run are
/// compiled: a software adapter's compiler takes about 0.4 s per pass.
fn fft_schedule(v: Variant) -> String {
    let radices = crate::config::spectral_radices(v.nphi).unwrap_or_default();
    let mut ns = Vec::with_capacity(radices.len());
    let mut done = 1;
    for &p in &radices {
        ns.push(done);
        done *= p;
    }
    let list = |v: &[u32]| {
        let mut v = v.to_vec();
        v.resize(crate::config::SPECTRAL_MAX_STAGES, 1);
        v.iter()
            .map(|x| format!("{x}u"))
            .collect::<Vec<_>>()
            .join(", ")
    };
    let m = crate::config::SPECTRAL_MAX_STAGES;
    let mut s = format!(
        "const FFT_STAGES: u32 = {}u;\nconst FFT_RADIX = array<u32, {m}>({});\n\
         const FFT_NS = array<u32, {m}>({});\n\
         fn fft_passes(b: u32, j: u32, lid: u32, sh: Shift) {{\n",
        radices.len(),
        list(&radices),
        list(&ns)
    );
    for pass in 0..(2 * radices.len()).saturating_sub(1) {
        if pass > 0 {
            s.push_str("    storageBarrier();\n");
        }
        let _ = writeln!(s, "    fft_pass(b, j, lid, sh, {pass}u);");
    }
    s.push_str("}\n");
    s
}

impl Ensemble {
    /// Kernel dispatches per step: `source`, `transport` and, with the spectral
    /// shift, `spectral_shift`.
    pub fn kernels_per_step(&self) -> usize {
        2 + self.spectral.is_some() as usize
    }

    /// Record one `spectral_shift` dispatch (one workgroup per row and member) of the
    /// step whose uniforms sit at `offset`, if this ensemble's scheme has one.
    pub(super) fn spectral_shift(&self, pass: &mut wgpu::ComputePass<'_>, offset: u32) {
        let Some((pipeline, bind)) = &self.spectral else {
            return;
        };
        pass.set_pipeline(&pipeline.pipeline);
        pass.set_bind_group(0, bind, &[]);
        pass.set_bind_group(1, &self.bind_step, &[offset]);
        pass.dispatch_workgroups(self.radii.nr as u32, 1, self.members.len() as u32);
    }
}
