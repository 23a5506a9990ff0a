//! The terms of a hydro step as bits: the kernels' `grid.terms` (their constants `T_*`
//! reach the kernels through the prelude, `kernels.rs`) and the reference's switches, so
//! that a test can run each term alone.

/// The terms of one step, as bits (the kernels' `grid.terms`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Terms(pub u32);

impl Terms {
    /// −∇(c_s² Σ)/Σ.
    pub const PRESSURE: Terms = Terms(1);
    /// The planets' softened potential and their indirect term.
    pub const PLANETS: Terms = Terms(2);
    /// The rotation balance on v_r: curvature v̄_φ²/r and the star's pull.
    pub const ROTATION: Terms = Terms(4);
    /// The full viscous stress tensor.
    pub const VISCOSITY: Terms = Terms(8);
    /// von Neumann–Richtmyer artificial pressure on compressive zones.
    pub const ARTIFICIAL: Terms = Terms(16);
    /// de Val-Borro et al. (2006) wave-killing zones.
    pub const DAMPING: Terms = Terms(32);
    /// Radial van Leer transport.
    pub const RADIAL: Terms = Terms(64);
    /// Azimuthal transport: residual (van Leer), uniform fraction (the spectral shift,
    /// PPM or WENO), whole cells.
    pub const AZIMUTHAL: Terms = Terms(128);
    /// Each term with its name and its constant in the kernels, in the order of the
    /// step.
    pub const EACH: [(Terms, &'static str, &'static str); 8] = [
        (Terms::PRESSURE, "pressure", "T_PRESSURE"),
        (Terms::PLANETS, "planets", "T_PLANETS"),
        (Terms::ROTATION, "rotation", "T_ROTATION"),
        (Terms::VISCOSITY, "viscosity", "T_VISCOSITY"),
        (Terms::ARTIFICIAL, "artificial viscosity", "T_ARTIFICIAL"),
        (Terms::DAMPING, "damping", "T_DAMPING"),
        (Terms::RADIAL, "radial transport", "T_RADIAL"),
        (Terms::AZIMUTHAL, "azimuthal transport", "T_AZIMUTHAL"),
    ];

    /// Every term of `EACH`.
    pub const ALL: Terms = {
        let mut bits = 0;
        let mut k = 0;
        while k < Terms::EACH.len() {
            bits |= Terms::EACH[k].0 .0;
            k += 1;
        }
        Terms(bits)
    };

    pub fn has(self, t: Terms) -> bool {
        self.0 & t.0 != 0
    }

    /// 1 if term t is on, else 0 (the kernels' `term`).
    pub(super) fn on(self, t: Terms) -> f64 {
        if self.has(t) {
            1.0
        } else {
            0.0
        }
    }
}
