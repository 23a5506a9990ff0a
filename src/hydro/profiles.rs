//! Radial profiles the kernels read instead of evaluating transcendentals: the
//! initial disc (docs/physics.md), the background terms of the residual formulation, the
//! damping rates (de Val-Borro et al. 2006 with FARGO3D's defaults) and the angle
//! tables. Computed once per member in f64; the kernels get the plane and slot numbers
//! from `PLANES` and `MISC`.

use crate::config::{Boundary, Config, Viscosity};

indices! { PLANES:
    /// Cell-centre radius r_j.
    P_RC = 0;
    /// Inner-face radius r_{j−1/2}.
    P_RF = 1;
    /// c_s² at r_j.
    P_CS2 = 2;
    /// ν at r_j.
    P_NUC = 3;
    /// ν at r_{j−1/2}.
    P_NUF = 4;
    /// Initial Σ at r_j.
    P_SIG0 = 5;
    /// Initial v_φ at r_j.
    P_VPHI0 = 6;
    /// Background radial acceleration at r_{j−1/2}: v̄_φ0²/r plus the star's pull.
    P_A0F = 7;
    /// ½(v_φ0(r_{j−1}) + v_φ0(r_j)).
    P_VBAR0 = 8;
    /// r ∂(v_φ0/r)/∂r at r_{j−1/2}.
    P_SHEAR0 = 9;
    /// Damping rate 1/τ at r_j (0 outside the zones), for every field of row j.
    P_DAMP = 10;
    /// ℓ0(r_j) − ℓ0(r_{j−1}), ℓ0 = r v_φ0.
    P_DL0 = 11;
    /// dℓ0/dr at r_j.
    P_LSLOPE = 12;
    /// v_φ0(r_j) − Ω_f r_j: the row's initial velocity over the grid.
    P_VROW0 = 13;
    /// 1 where row j's uniform fraction takes the spectral shift, 0 where PPM moves
    /// it (`spectral_rows`; read only with `subcell_remap = "spectral"`).
    P_SPECTRAL = 14;
    /// Scalars of the member, at the slots `MISC` names.
    P_MISC = 15;
}

/// Profile planes per member.
pub const NPROF: usize = PLANES.len();

indices! { MISC:
    /// Σ ghost ratio inside r_min (row −1 over row 0).
    M_GHOST_IN = 0;
    /// Σ ghost ratio outside r_max.
    M_GHOST_OUT = 1;
    /// r ∂(v_φ0/r)/∂r at r_max.
    M_SHEAR_OUT = 2;
    /// ν at r_max.
    M_NU_OUT = 3;
    /// Δr in the kernels' precision.
    M_DR = 4;
    /// Δφ in the kernels' precision.
    M_DPHI = 5;
    /// The von Neumann–Richtmyer constant C.
    M_CVNR = 6;
}

/// The disc of one member, as functions of radius.
#[derive(Debug, Clone)]
pub struct Disc {
    pub h0: f64,
    pub flaring: f64,
    pub sigma0: f64,
    pub slope: f64,
    pub viscosity: Viscosity,
}

impl Disc {
    pub fn of(cfg: &Config) -> Disc {
        Disc {
            h0: cfg.disc.aspect_ratio,
            flaring: cfg.disc.flaring_index,
            sigma0: cfg.disc.sigma0,
            slope: cfg.disc.sigma_slope,
            viscosity: cfg.viscosity(),
        }
    }
    pub fn omega_k(r: f64) -> f64 {
        r.powf(-1.5)
    }
    /// h = H/r = h0 r^f.
    pub fn aspect(&self, r: f64) -> f64 {
        self.h0 * r.powf(self.flaring)
    }
    /// c_s = h r Ω_K (locally isothermal).
    pub fn cs2(&self, r: f64) -> f64 {
        let c = self.aspect(r) * r * Disc::omega_k(r);
        c * c
    }
    /// ν = α c_s H, or constant.
    pub fn nu(&self, r: f64) -> f64 {
        match self.viscosity {
            Viscosity::Alpha(a) => a * self.cs2(r) / Disc::omega_k(r),
            Viscosity::Constant(nu) => nu,
        }
    }
    /// Σ = Σ0 r^-s.
    pub fn sigma(&self, r: f64) -> f64 {
        self.sigma0 * r.powf(-self.slope)
    }
    /// Pressure-supported rotation v_φ = r Ω_K sqrt(1 + h² (2f − 1 − s)).
    pub fn vphi(&self, r: f64) -> f64 {
        let h = self.aspect(r);
        r * Disc::omega_k(r) * (1.0 + h * h * (2.0 * self.flaring - 1.0 - self.slope)).sqrt()
    }
    /// Specific angular momentum of the initial rotation, ℓ0 = r v_φ0.
    pub fn ell0(&self, r: f64) -> f64 {
        r * self.vphi(r)
    }
}

/// dℓ0/dr, by a centred difference (ℓ0 is smooth: the difference is exact to 1e-9).
pub fn ell0_slope(disc: &Disc, r: f64) -> f64 {
    let d = 1e-4 * r;
    (disc.ell0(r + d) - disc.ell0(r - d)) / (2.0 * d)
}

/// Radii of the grid: cell centres and inner faces.
#[derive(Debug, Clone)]
pub struct Radii {
    pub nr: usize,
    pub nphi: usize,
    pub r_min: f64,
    pub r_max: f64,
    pub dr: f64,
    pub dphi: f64,
}

impl Radii {
    pub fn of(cfg: &Config) -> Radii {
        let g = &cfg.grid;
        Radii {
            nr: g.nr as usize,
            nphi: g.nphi as usize,
            r_min: g.r_min,
            r_max: g.r_max,
            dr: (g.r_max - g.r_min) / g.nr as f64,
            dphi: std::f64::consts::TAU / g.nphi as f64,
        }
    }
    pub fn centre(&self, j: i64) -> f64 {
        self.r_min + (j as f64 + 0.5) * self.dr
    }
    pub fn face(&self, j: i64) -> f64 {
        self.r_min + j as f64 * self.dr
    }
    /// φ at cell centres.
    pub fn phi(&self, i: usize) -> f64 {
        (i as f64 + 0.5) * self.dphi
    }
}

/// Damping rate 1/τ at radius r: zero outside the zones, x² Ω_K(r)/TauDamp inside,
/// x rising linearly from the zone's inner side to the edge, with the local Ω_K
/// (de Val-Borro et al. 2006; FARGO3D's `stockholm.c`). The kernels take it at the
/// cell centre for every field of the row, v_r of its inner face included, as
/// FARGO3D does.
pub fn damping_rate(cfg: &Config, r: f64) -> f64 {
    let d = &cfg.damping;
    if !d.enabled {
        return 0.0;
    }
    let (r_min, r_max) = (cfg.grid.r_min, cfg.grid.r_max);
    let r_in = r_min * d.zone.powf(2.0 / 3.0);
    let r_out = r_max * d.zone.powf(-2.0 / 3.0);
    if r < r_in {
        let x = (r_in - r) / (r_in - r_min);
        x * x * Disc::omega_k(r) / d.tau
    } else if r > r_out {
        let x = (r - r_out) / (r_max - r_out);
        x * x * Disc::omega_k(r) / d.tau
    } else {
        0.0
    }
}

/// The NPROF planes of one member (nr values each).
pub fn member_profiles(cfg: &Config) -> Vec<f64> {
    let g = Radii::of(cfg);
    let disc = Disc::of(cfg);
    let nr = g.nr;
    let mut p = vec![0.0; NPROF * nr];
    let omega0 = |r: f64| disc.vphi(r) / r;
    let shear0 = |jf: i64| g.face(jf) * (omega0(g.centre(jf)) - omega0(g.centre(jf - 1))) / g.dr;
    for j in 0..nr {
        let ji = j as i64;
        let (rc, rf, rcm) = (g.centre(ji), g.face(ji), g.centre(ji - 1));
        p[P_RC * nr + j] = rc;
        p[P_RF * nr + j] = rf;
        p[P_CS2 * nr + j] = disc.cs2(rc);
        p[P_NUC * nr + j] = disc.nu(rc);
        p[P_NUF * nr + j] = disc.nu(rf);
        p[P_SIG0 * nr + j] = disc.sigma(rc);
        p[P_VPHI0 * nr + j] = disc.vphi(rc);
        let vbar = 0.5 * (disc.vphi(rcm) + disc.vphi(rc));
        p[P_VBAR0 * nr + j] = vbar;
        // v̄_φ0²/r plus the star's pull as a potential difference, −(Φ_j − Φ_{j−1})/Δr.
        p[P_A0F * nr + j] = vbar * vbar / rf - 1.0 / (rcm * rc);
        p[P_SHEAR0 * nr + j] = shear0(ji);
        p[P_DAMP * nr + j] = damping_rate(cfg, rc);
        p[P_DL0 * nr + j] = disc.ell0(rc) - disc.ell0(rcm);
        p[P_LSLOPE * nr + j] = ell0_slope(&disc, rc);
        // The row's initial azimuthal velocity over the grid, turning at Ω_f.
        p[P_VROW0 * nr + j] = disc.vphi(rc) - cfg.numerics.frame_rotation * rc;
    }
    for (j, &on) in super::spectral_shift::spectral_rows(cfg).iter().enumerate() {
        p[P_SPECTRAL * nr + j] = if on { 1.0 } else { 0.0 };
    }
    let misc = P_MISC * nr;
    let (ghost_in, ghost_out) = match cfg.numerics.boundary {
        Boundary::Fargo => (
            disc.sigma(g.centre(-1)) / disc.sigma(g.centre(0)),
            disc.sigma(g.centre(nr as i64)) / disc.sigma(g.centre(nr as i64 - 1)),
        ),
        Boundary::Closed => (1.0, 1.0),
    };
    // The configuration allows nr ≥ 8: room for every slot.
    let slots = [
        (M_GHOST_IN, ghost_in),
        (M_GHOST_OUT, ghost_out),
        (M_SHEAR_OUT, shear0(nr as i64)),
        (M_NU_OUT, disc.nu(g.face(nr as i64))),
        (M_DR, g.dr),
        (M_DPHI, g.dphi),
        (M_CVNR, cfg.numerics.artificial_viscosity),
    ];
    for (slot, v) in slots {
        p[misc + slot] = v;
    }
    p
}

/// Per column: cos, sin at the cell centre, then at the left face φ = iΔφ (one vec4,
/// read in one load).
pub fn angle_tables(g: &Radii) -> Vec<f64> {
    (0..g.nphi)
        .flat_map(|i| {
            let (fc, ff) = (g.phi(i), i as f64 * g.dphi);
            [fc.cos(), fc.sin(), ff.cos(), ff.sin()]
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The scalars share one plane of nr values: every grid the configuration accepts
    /// (nr ≥ MIN_NR) holds them all. A new scalar past MIN_NR − 1 needs a plane of its
    /// own.
    #[test]
    fn the_scalars_fit_the_smallest_grid() {
        let fits = MISC.len() <= crate::config::MIN_NR as usize;
        assert!(
            fits,
            "{} scalars in MISC, nr may be {}",
            MISC.len(),
            crate::config::MIN_NR
        );
        assert!(MISC.iter().all(|&(_, slot)| slot < MISC.len()));
    }

    #[test]
    fn rotation_balances_pressure_and_gravity() {
        // v_φ²/r = GM/r² + (1/Σ) dP/dr for the analytic initial state.
        let cfg = Config::default();
        let d = Disc::of(&cfg);
        for &r in &[0.3, 1.0, 2.7] {
            let e = 1e-5;
            let p = |r: f64| d.cs2(r) * d.sigma(r);
            let dpdr = (p(r + e) - p(r - e)) / (2.0 * e);
            let lhs = d.vphi(r).powi(2) / r;
            let rhs = 1.0 / (r * r) + dpdr / d.sigma(r);
            assert!((lhs - rhs).abs() < 1e-9 * lhs, "r = {r}: {lhs} vs {rhs}");
        }
    }

    #[test]
    fn damping_zones_follow_fargo3d_defaults() {
        let cfg = Config::default();
        let r_in = 0.2 * 1.15f64.powf(2.0 / 3.0);
        assert_eq!(damping_rate(&cfg, r_in + 1e-9), 0.0);
        assert_eq!(damping_rate(&cfg, 1.0), 0.0);
        let edge = damping_rate(&cfg, 0.2);
        assert!((edge - 0.2f64.powf(-1.5) / 0.3).abs() < 1e-9 * edge);
        let r_out = 4.0 * 1.15f64.powf(-2.0 / 3.0);
        assert!(damping_rate(&cfg, r_out + 0.5 * (4.0 - r_out)) > 0.0);
    }

    #[test]
    fn damping_rate_uses_the_local_keplerian_frequency() {
        // Halfway into each zone x = 1/2: 1/τ = x² Ω_K(r)/TauDamp with Ω_K at r, not at
        // the zone's edge (stockholm.c: τ = TauDamp sqrt(r³/GM) at the cell).
        let cfg = Config::default();
        let r_in = 0.2 * 1.15f64.powf(2.0 / 3.0);
        let r_out = 4.0 * 1.15f64.powf(-2.0 / 3.0);
        for r in [0.5 * (0.2 + r_in), 0.5 * (r_out + 4.0)] {
            let want = 0.25 * r.powf(-1.5) / 0.3;
            let got = damping_rate(&cfg, r);
            assert!(
                (got - want).abs() < 1e-12 * want,
                "r = {r}: {got} vs {want}"
            );
        }
    }
}
