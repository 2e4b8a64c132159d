//! Driven sources: fields prescribed on [`Role::Driven`](crate::Role::Driven) particles.
//!
//! A [`Source`] gives the density perturbation and velocity at a point and time. Every
//! step the driver writes them into the driven particles, as the paper does for its
//! `x < 0` region.
//!
//! | source | what it drives |
//! |---|---|
//! | [`PlaneWave`] | the paper's plane wave (its driven region) |
//! | [`NoSource`] | nothing: an initial-value problem |
//! | [`GaussianPulse`] | a travelling Gaussian pulse |
//! | [`RampedTone`] | not a source itself: the tone switched on smoothly that the two below radiate |
//! | [`SphericalWave`], [`CylindricalWave`] | the exact outgoing wave of a pulsating sphere or line, imposed on a driven core |
//! | [`SplitSource`] | different sources in different regions |
//!
//! A source that is not a driven region but a term of the equations lives here too:
//! [`MovingMonopole`] injects mass around a point moving through the medium.

mod cylindrical_wave;
mod gaussian_pulse;
mod moving_monopole;
mod ramped_tone;
mod spherical_wave;
mod split_source;

pub use cylindrical_wave::CylindricalWave;
pub use gaussian_pulse::GaussianPulse;
pub use moving_monopole::{MovingMonopole, SourcePath};
pub use ramped_tone::RampedTone;
pub use spherical_wave::SphericalWave;
pub use split_source::SplitSource;

use crate::error::{positive, Result};
use crate::scalar::{dot, norm_squared, Real};

/// Prescribed acoustic fields as a function of position (m) and time (s).
///
/// # Example
///
/// ```
/// use sph_acoustics::{PlaneWave, Source};
/// let wave = PlaneWave::<f64, 1>::new(50.0, 50.0, 340.0, 1.0, [1.0]).unwrap();
/// let (drho, u) = wave.fields(&[0.0], 0.0);
/// assert_eq!((drho, u[0]), (0.0, 0.0));
/// assert!((wave.pressure(&[0.0], std::f64::consts::FRAC_PI_2 / 50.0) - 50.0).abs() < 1e-12);
/// ```
pub trait Source<T: Real, const D: usize> {
    /// Density perturbation (kg/m^D) and velocity (m/s) at `x`, time `t`.
    fn fields(&self, x: &[T; D], t: T) -> (T, [T; D]);
}

/// No source: every driven particle is held at rest (`drho = 0`, `u = 0`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct NoSource;

impl<T: Real, const D: usize> Source<T, D> for NoSource {
    fn fields(&self, _x: &[T; D], _t: T) -> (T, [T; D]) {
        (T::zero(), [T::zero(); D])
    }
}

/// A plane wave $p = p_A \sin(\omega t - k\, \mathbf n \cdot \mathbf x)$ travelling along the
/// unit vector $\mathbf n$, with $k = \omega / c_0$, $\mathbf u = p / (\rho_0 c_0)\, \mathbf n$ and
/// $\delta\rho = p / c_0^2$: the paper's eq (14).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlaneWave<T, const D: usize> {
    amplitude: T,
    omega: T,
    c0: T,
    rho0: T,
    direction: [T; D],
}

impl<T: Real, const D: usize> PlaneWave<T, D> {
    /// A plane wave of pressure amplitude `amplitude` (Pa), angular frequency `omega`
    /// (rad/s), in a medium of sound speed `c0` (m/s) and density `rho0` (kg/m^D),
    /// travelling along `direction` (normalised here; must be non-zero).
    pub fn new(amplitude: T, omega: T, c0: T, rho0: T, direction: [T; D]) -> Result<Self> {
        crate::error::finite("amplitude", amplitude.as_f64())?;
        crate::error::finite("omega", omega.as_f64())?;
        positive("c0", c0.as_f64())?;
        positive("rho0", rho0.as_f64())?;
        let norm = norm_squared(&direction).sqrt();
        positive("|direction|", norm.as_f64())?;
        let mut unit = direction;
        for c in unit.iter_mut() {
            *c = *c / norm;
        }
        Ok(Self {
            amplitude,
            omega,
            c0,
            rho0,
            direction: unit,
        })
    }

    /// Acoustic pressure (Pa) at `x`, time `t`.
    #[inline]
    pub fn pressure(&self, x: &[T; D], t: T) -> T {
        let k = self.omega / self.c0;
        self.amplitude * (self.omega * t - k * dot(&self.direction, x)).sin()
    }

    /// Pressure amplitude (Pa).
    pub fn amplitude(&self) -> T {
        self.amplitude
    }

    /// Angular frequency (rad/s).
    pub fn omega(&self) -> T {
        self.omega
    }

    /// Unit direction of travel.
    pub fn direction(&self) -> [T; D] {
        self.direction
    }
}

impl<T: Real, const D: usize> Source<T, D> for PlaneWave<T, D> {
    #[inline]
    fn fields(&self, x: &[T; D], t: T) -> (T, [T; D]) {
        let p = self.pressure(x, t);
        let speed = p / (self.rho0 * self.c0);
        let mut u = self.direction;
        for c in u.iter_mut() {
            *c = *c * speed;
        }
        (p / (self.c0 * self.c0), u)
    }
}
