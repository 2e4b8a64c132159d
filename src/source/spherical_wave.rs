//! The exact outgoing spherical wave of a pulsating sphere, switched on at `t = 0`.

use crate::error::{positive, Result};
use crate::scalar::{norm_squared, sub, Real};
use crate::source::RampedTone;
use crate::source::Source;

/// The outgoing spherical wave in 3D, exact from `t = 0` (not only in steady state):
///
/// $$ p(r, t) = \frac{a}{r}\, f(\tau), \qquad
///    \rho_0\, u_r(r, t) = \frac{a}{r^2}\, F(\tau) + \frac{a}{r c_0}\, f(\tau), \qquad
///    \tau = t - \frac{r - a}{c_0}, $$
///
/// with the signal `f` a [`RampedTone`] (pressure at the reference radius `a`, Pa) and
/// `F` its running integral; `drho = p / c0^2`. It solves the linear acoustic equations
/// `dp/dt = -rho0 c0^2 div u`, `rho0 du/dt = -grad p` for every `r > 0` (a point source
/// at the centre), so a driven shell just inside `r = a` prescribes the exact field. The
/// near-field term `a F / r^2` falls as `1/r^2`; for a sine switched on at `t = 0`, `F`
/// has a non-zero mean, i.e. a steady outflow `rho0 u_r = a <F> / r^2` (the volume the
/// source has pushed out), which the driven particles must carry too. At large `r`
/// `u_r -> p / (rho0 c0)` and `p` falls as `1/r`.
///
/// ```
/// use sph_acoustics::{RampedTone, SphericalWave, Source};
/// let w = 2.0 * std::f64::consts::PI * 340.0; // 1 m wavelength at c0 = 340 m/s
/// let tone = RampedTone::new(1.0, w, 1.0 / 340.0).unwrap();
/// let wave = SphericalWave::new(tone, 0.5, [0.0; 3], 340.0, 1.2).unwrap();
/// // Before the front arrives: at rest.
/// assert_eq!(wave.fields(&[2.0, 0.0, 0.0], 0.001), (0.0, [0.0; 3]));
/// // After the ramp, the amplitude at r = 2 m is a / r = 1/4 of that at a.
/// let t = 4.0 / 340.0 + 1.5 / 340.0 + 0.25 / 340.0; // a crest reaches r = 2 m
/// assert!((wave.pressure(2.0, t) - 0.25).abs() < 1e-9);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SphericalWave<T> {
    signal: RampedTone<T>,
    radius: T,
    centre: [T; 3],
    c0: T,
    rho0: T,
}

impl<T: Real> SphericalWave<T> {
    /// The wave whose pressure at the reference radius `radius` (m, > 0) about `centre`
    /// is `signal(t)` (Pa), in a medium of sound speed `c0` (m/s) and density `rho0`
    /// (kg/m^3).
    pub fn new(signal: RampedTone<T>, radius: T, centre: [T; 3], c0: T, rho0: T) -> Result<Self> {
        positive("radius", radius.as_f64())?;
        for c in centre {
            crate::error::finite("centre", c.as_f64())?;
        }
        positive("c0", c0.as_f64())?;
        positive("rho0", rho0.as_f64())?;
        Ok(Self {
            signal,
            radius,
            centre,
            c0,
            rho0,
        })
    }

    /// The time signal at the reference radius.
    pub fn signal(&self) -> &RampedTone<T> {
        &self.signal
    }

    /// Reference radius `a` (m).
    pub fn radius(&self) -> T {
        self.radius
    }

    /// Centre (m).
    pub fn centre(&self) -> [T; 3] {
        self.centre
    }

    /// Retarded time `t - (r - a) / c0` (s).
    #[inline]
    fn retarded(&self, r: T, t: T) -> T {
        t - (r - self.radius) / self.c0
    }

    /// Acoustic pressure (Pa) at distance `r` (m, > 0) from the centre, time `t` (s).
    #[inline]
    pub fn pressure(&self, r: T, t: T) -> T {
        self.radius / r * self.signal.value(self.retarded(r, t))
    }

    /// Radial velocity (m/s) at distance `r` (m, > 0) from the centre, time `t` (s).
    #[inline]
    pub fn radial_velocity(&self, r: T, t: T) -> T {
        let tau = self.retarded(r, t);
        if tau <= T::zero() {
            return T::zero();
        }
        let a = self.radius;
        (a / (r * r) * self.signal.integral(tau) + a / (r * self.c0) * self.signal.value(tau))
            / self.rho0
    }
}

impl<T: Real> Source<T, 3> for SphericalWave<T> {
    /// The exact fields at `x`; at the centre itself (where they are singular) zero.
    #[inline]
    fn fields(&self, x: &[T; 3], t: T) -> (T, [T; 3]) {
        let d = sub(x, &self.centre);
        let r = norm_squared(&d).sqrt();
        if r == T::zero() {
            return (T::zero(), [T::zero(); 3]);
        }
        let p = self.pressure(r, t);
        let ur = self.radial_velocity(r, t) / r;
        (p / (self.c0 * self.c0), [d[0] * ur, d[1] * ur, d[2] * ur])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The fields satisfy `dp/dt = -rho0 c0^2 (1/r^2) d(r^2 u)/dr` and
    /// `rho0 du/dt = -dp/dr` (central differences), during and after the ramp.
    #[test]
    fn solves_the_linear_acoustic_equations() {
        let (c0, rho0) = (340.0, 1.2);
        let w = 2.0 * core::f64::consts::PI * 340.0;
        let tone = RampedTone::new(1.0, w, 1.0 / 340.0).unwrap();
        let wave = SphericalWave::new(tone, 0.3, [0.0; 3], c0, rho0).unwrap();
        let (et, er) = (1e-8, 1e-5);
        let mut checked = 0;
        for i in 0..40 {
            let r = 0.1 + 0.07 * i as f64;
            for j in 0..40 {
                let t = 0.0002 * j as f64;
                let tau = t - (r - 0.3) / c0;
                if tau.abs() < 1e-4 || (tau - 1.0 / 340.0).abs() < 1e-4 {
                    continue; // the third derivative jumps there
                }
                let dpdt = (wave.pressure(r, t + et) - wave.pressure(r, t - et)) / (2.0 * et);
                let flux = |r: f64| r * r * wave.radial_velocity(r, t);
                let div = (flux(r + er) - flux(r - er)) / (2.0 * er) / (r * r);
                let scale = w / r;
                assert!(
                    (dpdt + rho0 * c0 * c0 * div).abs() < 1e-5 * scale,
                    "{r} {t}"
                );
                let dudt = (wave.radial_velocity(r, t + et) - wave.radial_velocity(r, t - et))
                    / (2.0 * et);
                let dpdr = (wave.pressure(r + er, t) - wave.pressure(r - er, t)) / (2.0 * er);
                assert!((rho0 * dudt + dpdr).abs() < 1e-5 * scale / c0, "{r} {t}");
                checked += 1;
            }
        }
        assert!(checked > 1000);
    }
}
