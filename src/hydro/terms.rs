//! The terms of a hydro step as bits: the kernels' `grid.terms` (their constants `T_*`
//! reach the kernels through the prelude, `kernels.rs`) and the reference's switches, so
//! that a test can run each term alone.

/// The terms of one step, as bits (the kernels' `grid.terms`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Terms(pub u32);

/// Declares each term's constant (bit k for the k-th), and `Terms::EACH` with its name
/// and its constant's name in the kernels, from one list in the order of the step.
macro_rules! terms {
    ($($(#[doc = $doc:literal])* $konst:ident = $name:literal,)*) => {
        #[allow(clippy::eq_op, clippy::identity_op)]
        impl Terms {
            terms!(@bits 0u32; $($(#[doc = $doc])* $konst,)*);
            /// Each term with its name and its constant in the kernels, in the order of
            /// the step.
            pub const EACH: [(Terms, &'static str, &'static str); [$($name),*].len()] = [
                $((Terms::$konst, $name, concat!("T_", stringify!($konst))),)*
            ];
        }
    };
    (@bits $k:expr; $(#[doc = $doc:literal])* $konst:ident, $($rest:tt)*) => {
        $(#[doc = $doc])*
        pub const $konst: Terms = Terms(1 << $k);
        terms!(@bits $k + 1; $($rest)*);
    };
    (@bits $k:expr;) => {};
}

terms! {
    /// −∇(c_s² Σ)/Σ.
    PRESSURE = "pressure",
    /// The planets' softened potential and their indirect term.
    PLANETS = "planets",
    /// The rotation balance on v_r: curvature v̄_φ²/r and the star's pull.
    ROTATION = "rotation",
    /// The full viscous stress tensor.
    VISCOSITY = "viscosity",
    /// von Neumann–Richtmyer artificial pressure on compressive zones.
    ARTIFICIAL = "artificial viscosity",
    /// de Val-Borro et al. (2006) wave-killing zones.
    DAMPING = "damping",
    /// Radial van Leer transport.
    RADIAL = "radial transport",
    /// Azimuthal transport: residual (van Leer), uniform fraction (the spectral shift,
    /// PPM or WENO), whole cells.
    AZIMUTHAL = "azimuthal transport",
}

impl Terms {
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

#[cfg(test)]
mod tests {
    use super::*;

    /// Bits by position in the list (a new term adds a line, nothing else), `ALL` their
    /// union, constants named `T_` + the name as the kernels spell it.
    #[test]
    fn each_term_has_its_own_bit_in_step_order() {
        let mut union = 0;
        for (k, (t, _, konst)) in Terms::EACH.iter().enumerate() {
            assert_eq!(t.0, 1 << k, "{konst}");
            assert!(konst.starts_with("T_"), "{konst}");
            union |= t.0;
        }
        assert_eq!(Terms::ALL.0, union);
        assert_eq!(Terms::EACH[0].2, "T_PRESSURE");
    }
}
