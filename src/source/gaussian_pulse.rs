//! A Gaussian plane pulse: an exact travelling solution for initial conditions, drives
//! and references.

use crate::error::{finite, positive, Result};
use crate::scalar::{dot, norm_squared, Real};
use crate::source::Source;

/// A plane Gaussian pulse travelling along the unit vector $\mathbf n$,
///
/// $$ p(\mathbf x, t) = p_A \exp\left(-\frac{(\mathbf n\cdot\mathbf x - s_0 - c_0 t)^2}{2\sigma^2}\right), \qquad
///    \mathbf u = \frac{p}{\rho_0 c_0}\mathbf n, \qquad \delta\rho = \frac{p}{c_0^2}, $$
///
/// an exact solution of linear acoustics. Its spectrum has no carrier: the scheme's
/// dispersion affects it little once `sigma` spans 20 particle spacings or more (a
/// carrier-wave pulse needs more than 100 particles per wavelength).
///
/// It is a [`Source`] too, so it can set initial conditions (evaluate it at `t = 0`) or
/// drive a region.
///
/// ```
/// use sph_acoustics::{GaussianPulse, Source};
///
/// let pulse = GaussianPulse::<f64, 1>::new(1.0, 0.5, 0.1, [1.0], 340.0, 1.2).unwrap();
/// assert_eq!(pulse.pressure(&[0.5], 0.0), 1.0);
/// assert!((pulse.pressure(&[0.5 + 340.0 * 1e-3], 1e-3) - 1.0).abs() < 1e-12);
/// let (drho, u) = pulse.fields(&[0.5], 0.0);
/// assert!((drho - 1.0 / 340.0_f64.powi(2)).abs() < 1e-18 && (u[0] - 1.0 / (1.2 * 340.0)).abs() < 1e-15);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GaussianPulse<T, const D: usize> {
    amplitude: T,
    centre: T,
    sigma: T,
    direction: [T; D],
    c0: T,
    rho0: T,
}

impl<T: Real, const D: usize> GaussianPulse<T, D> {
    /// A pulse of peak pressure `amplitude` (Pa) centred at `n.x = centre` (m) at
    /// `t = 0`, of standard deviation `sigma` (m, > 0), travelling along `direction`
    /// (normalised here) at `c0` (m/s) in a medium of density `rho0` (kg/m^D).
    pub fn new(
        amplitude: T,
        centre: T,
        sigma: T,
        direction: [T; D],
        c0: T,
        rho0: T,
    ) -> Result<Self> {
        finite("amplitude", amplitude.as_f64())?;
        finite("centre", centre.as_f64())?;
        positive("sigma", sigma.as_f64())?;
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
            centre,
            sigma,
            direction: unit,
            c0,
            rho0,
        })
    }

    /// Pressure (Pa) at `x`, time `t`.
    #[inline]
    pub fn pressure(&self, x: &[T; D], t: T) -> T {
        let s = dot(&self.direction, x) - self.centre - self.c0 * t;
        self.amplitude * (-(s * s) / (T::of(2.0) * self.sigma * self.sigma)).exp()
    }

    /// Standard deviation (m).
    pub fn sigma(&self) -> T {
        self.sigma
    }

    /// Peak pressure (Pa).
    pub fn amplitude(&self) -> T {
        self.amplitude
    }
}

impl<T: Real, const D: usize> Source<T, D> for GaussianPulse<T, D> {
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
