//! Resolution of a scene: points per wavelength, neighbours per support, amplitude.
//!
//! The thresholds below come from measurements on the pipe (cubic spline, leap-frog,
//! `examples/stability.rs`, table in `docs/stability.md`).

/// Points per wavelength below which the pipe's RMS error exceeds about 10% of the
/// amplitude: measured at `dx = 0.04`, `h/dx = 3.25`, `C = 0.5` over 34 m (17 wavelengths
/// at 100 points per wavelength) of travel, RMS/pA = 0.021, 0.069, 0.12, 0.36, 0.88 at
/// 200, 120, 100, 70, 50 points per wavelength. The error is a phase error from the
/// lattice dispersion (the phase speed is 0.53% slow at 100 points per wavelength, from
/// [`lattice_symbol`](super::lattice_symbol)), so it grows with the distance travelled:
/// shorter runs tolerate fewer points.
pub const MIN_POINTS_PER_WAVELENGTH: f64 = 100.0;

/// Neighbours per support below which the cubic-spline scheme is badly inaccurate:
/// measured RMS/pA on Table 1 (C = 0.5) is 0.11, 0.046, 0.026 at `h/dx` = 1, 1.3, 1.5
/// (2, 4, 4 neighbours in 1D) against 0.0024 to 0.0072 for `h/dx` from 2 to 6.
pub const MIN_NEIGHBOURS_1D: usize = 5;

/// `pA / (rho0 c0^2)` (the acoustic Mach number) above which the paper's density
/// factors make the answer depend on the amplitude: on the pipe at dx 0.1 the RMS error
/// rises by 0.16%, 2.2% and 62% at 1e-4, 1e-3 and 1e-2 over its small-amplitude value.
/// [`Linearisation::Strict`](crate::Linearisation::Strict) does not depend on it.
pub const MAX_LINEAR_AMPLITUDE: f64 = 1e-3;

/// The disorder ([`AdjointCorrectedAcoustics::disorder`](crate::AdjointCorrectedAcoustics::disorder))
/// above which the adjoint corrected operators are less accurate than on a lattice by
/// more than their own error. On `plane_wave_2d` at 40 points per wavelength (the
/// lattice-tuned kernel, h/dx 1.3, 3 periods) the disorder is 2.6 times the jitter (in
/// spacings) and `rel_err` about `3.2e-3 + 4.9 disorder`: a jitter of 0.03% of dx gives
/// 7.9e-4 and 5.0e-3, 0.1% gives 2.6e-3 and 1.3e-2, 1% gives 2.6e-2 and 0.127.
pub const MAX_DISORDER: f64 = 1e-3;

/// `epsilon max |x| / h` above which the coordinates' round-off spoils the separations:
/// a pair's `x_i - x_j` carries an absolute error of about `epsilon max |x|`, a relative
/// error of the kernel gradient of that over `h`. An `f32` scene 1e4 m from the origin
/// with dx 1 cm and h/dx 1.3 has 0.09 (reported 29% off `f64`); at the origin, 2e-6.
pub const MAX_COORDINATE_ROUNDING: f64 = 1e-3;

/// The largest [`Simulation::disorder`](crate::Simulation::disorder) of moving particles
/// (the relative change of a nearest-neighbour distance) before [`Warning::Displaced`]:
/// half the distance, where particles have paired up. In `piston_1d` it is 0.35 where
/// the radiated amplitude is still within 5e-4 of the linear result (displacement
/// 0.03 dx) and 0.96 where it is 4% off (0.05 dx; `docs/validation.md`, "Moving
/// sources and boundaries").
pub const MAX_MOVED_DISORDER: f64 = 0.5;

/// [`Warning::CoarseCoordinates`] for particles at `x` (m) with smoothing length `h`
/// (m), when the scalar's round-off exceeds [`MAX_COORDINATE_ROUNDING`].
pub fn coordinate_warnings<T: crate::scalar::Real, const D: usize>(
    x: &[[T; D]],
    h: T,
) -> Vec<Warning> {
    let largest = x
        .iter()
        .flatten()
        .fold(0.0_f64, |m, v| m.max(v.as_f64().abs()));
    let rounding = T::epsilon().as_f64() * largest / h.as_f64();
    if rounding > MAX_COORDINATE_ROUNDING {
        vec![Warning::CoarseCoordinates {
            rounding,
            threshold: MAX_COORDINATE_ROUNDING,
        }]
    } else {
        Vec::new()
    }
}

/// The resolution of a scene, for a wave of angular frequency `omega`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Resolution {
    /// Wavelength over spacing, `2 pi c0 / (omega dx)`.
    pub points_per_wavelength: f64,
    /// Lattice neighbours strictly inside the kernel support.
    pub neighbours_per_support: usize,
    /// `h / dx`.
    pub h_over_dx: f64,
    /// Acoustic Mach number `pA / (rho0 c0^2) = |u| / c0 = |drho| / rho0`.
    pub mach: f64,
}

/// Something about a scene that makes its answer unreliable without making it invalid.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Warning {
    /// Fewer points per wavelength than [`MIN_POINTS_PER_WAVELENGTH`].
    UnderResolved {
        /// Points per wavelength of the scene.
        points_per_wavelength: f64,
        /// The threshold.
        threshold: f64,
    },
    /// Fewer neighbours per support than the threshold.
    FewNeighbours {
        /// Neighbours of the scene.
        neighbours: usize,
        /// The threshold.
        threshold: usize,
    },
    /// The amplitude is past the linear regime ([`MAX_LINEAR_AMPLITUDE`]).
    LargeAmplitude {
        /// `pA / (rho0 c0^2)`.
        mach: f64,
        /// The threshold.
        threshold: f64,
    },
    /// The particles are off the lattice where an operator needs them on it
    /// ([`MAX_DISORDER`]; see
    /// [`AdjointCorrectedAcoustics::disorder`](crate::AdjointCorrectedAcoustics::disorder)).
    Disordered {
        /// The median over the fluid particles of `h |L_i sum_j V_j grad W_ij|`.
        disorder: f64,
        /// The threshold.
        threshold: f64,
    },
    /// Moving particles have left their arrangement ([`MAX_MOVED_DISORDER`]; see
    /// [`Simulation::disorder`](crate::Simulation::disorder)): they have paired up,
    /// opened gaps or crossed a boundary.
    Displaced {
        /// The largest relative change of a nearest-neighbour distance since the build.
        disorder: f64,
        /// The threshold.
        threshold: f64,
    },
    /// The scalar resolves the coordinates too coarsely for the spacing
    /// ([`MAX_COORDINATE_ROUNDING`]): `f32` far from the origin.
    CoarseCoordinates {
        /// `epsilon max |x| / h`: the round-off of a pair's separation over `h`.
        rounding: f64,
        /// The threshold.
        threshold: f64,
    },
}

impl core::fmt::Display for Warning {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            Warning::UnderResolved {
                points_per_wavelength,
                threshold,
            } => write!(
                f,
                "under-resolved: {points_per_wavelength:.3e} points per wavelength, below \
                 {threshold}; the result is not a converged answer"
            ),
            Warning::FewNeighbours {
                neighbours,
                threshold,
            } => write!(
                f,
                "few neighbours: {neighbours} per support, below {threshold}"
            ),
            Warning::LargeAmplitude { mach, threshold } => write!(
                f,
                "large amplitude: pA / (rho0 c0^2) = {mach:.3e}, above {threshold:.1e}: \
                 past the linear regime"
            ),
            Warning::Disordered {
                disorder,
                threshold,
            } => write!(
                f,
                "disordered particles: zeroth-moment error {disorder:.3e}, above \
                 {threshold:.1e}: the adjoint corrected operators lose their accuracy off \
                 a lattice (use standard SPH, or particles on a lattice)"
            ),
            Warning::Displaced {
                disorder,
                threshold,
            } => write!(
                f,
                "displaced particles: a nearest-neighbour distance changed by {disorder:.3e} \
                 of itself, above {threshold}: the moving particles have paired up, opened \
                 gaps or crossed a boundary, and the kernel sums have lost accuracy (use \
                 fixed particles, a smaller amplitude or a shorter run)"
            ),
            Warning::CoarseCoordinates {
                rounding,
                threshold,
            } => write!(
                f,
                "coarse coordinates: epsilon max|x| / h = {rounding:.3e}, above \
                 {threshold:.1e}: the separations lose that fraction of a smoothing length \
                 to round-off (use f64, or coordinates centred on the scene)"
            ),
        }
    }
}

impl Resolution {
    /// The warnings for this resolution (empty when none applies), for a scene in `D`
    /// dimensions (the neighbour threshold scales like `MIN_NEIGHBOURS_1D^D`, a guess for
    /// `D > 1`: only 1D was measured).
    pub fn warnings(&self, dimension: usize) -> Vec<Warning> {
        let mut warnings = Vec::new();
        if self.points_per_wavelength < MIN_POINTS_PER_WAVELENGTH {
            warnings.push(Warning::UnderResolved {
                points_per_wavelength: self.points_per_wavelength,
                threshold: MIN_POINTS_PER_WAVELENGTH,
            });
        }
        let threshold = MIN_NEIGHBOURS_1D.pow(dimension.max(1) as u32);
        if self.neighbours_per_support < threshold {
            warnings.push(Warning::FewNeighbours {
                neighbours: self.neighbours_per_support,
                threshold,
            });
        }
        if self.mach > MAX_LINEAR_AMPLITUDE {
            warnings.push(Warning::LargeAmplitude {
                mach: self.mach,
                threshold: MAX_LINEAR_AMPLITUDE,
            });
        }
        warnings
    }
}
