//! A sine switched on smoothly at `tau = 0`: the time signal of the radiating sources.

use crate::error::{finite, positive, Result};
use crate::scalar::Real;

/// The signal $s(\tau) = A\, r(\tau) \sin(\omega \tau)$, zero for $\tau \le 0$, with the ramp
/// $r(\tau) = (1 - \cos(\pi \tau / T_r)) / 2$ for $0 < \tau < T_r$ and $r = 1$ after
/// ($T_r = 0$: switched on abruptly). Gives its value, its derivative and its running
/// integral $S(\tau) = \int_0^\tau s$ in closed form, which the exact radiated fields
/// need ([`SphericalWave`](crate::SphericalWave), [`CylindricalWave`](crate::CylindricalWave)).
///
/// With a ramp of a whole number of half periods the signal has two continuous
/// derivatives everywhere (the third jumps at `0` and `T_r`). Units: `tau` in s, `omega`
/// in rad/s; `A` in whatever the source needs (Pa for a pressure signal, m^2/s for a line
/// source's volume flow).
///
/// ```
/// use sph_acoustics::RampedTone;
/// let w = 2.0 * std::f64::consts::PI * 100.0;
/// let s = RampedTone::new(2.0, w, 0.01).unwrap();
/// assert_eq!(s.value(-1.0), 0.0);
/// // After the ramp: a plain sine of amplitude 2.
/// assert!((s.value(0.0125) - 2.0).abs() < 1e-12);
/// // The integral agrees with a midpoint sum.
/// let n = 20_000;
/// let sum: f64 = (0..n).map(|i| s.value((i as f64 + 0.5) * 0.03 / n as f64) * 0.03 / n as f64).sum();
/// assert!((s.integral(0.03) - sum).abs() < 1e-9);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RampedTone<T> {
    amplitude: T,
    omega: T,
    ramp: T,
}

/// `(1 - cos(b tau)) / b`, the integral of `sin(b s)` over `[0, tau]`, without cancellation
/// (and 0 for `b = 0`).
#[inline]
fn one_minus_cos_over<T: Real>(b: T, tau: T) -> T {
    if b == T::zero() {
        return T::zero();
    }
    let s = (b * tau * T::of(0.5)).sin();
    T::of(2.0) * s * s / b
}

impl<T: Real> RampedTone<T> {
    /// The shortest non-zero ramp, in periods of the tone.
    pub const MIN_RAMP_PERIODS: f64 = 0.05;

    /// A tone of amplitude `amplitude`, angular frequency `omega` (rad/s, > 0) and ramp
    /// duration `ramp` (s): zero (a sudden start) or at least
    /// [`MIN_RAMP_PERIODS`](Self::MIN_RAMP_PERIODS) periods. A shorter ramp is a jump
    /// whose bandwidth `pi / ramp` no time step or quadrature resolves.
    pub fn new(amplitude: T, omega: T, ramp: T) -> Result<Self> {
        finite("amplitude", amplitude.as_f64())?;
        positive("omega", omega.as_f64())?;
        finite("ramp", ramp.as_f64())?;
        let period = 2.0 * core::f64::consts::PI / omega.as_f64();
        let ramp_f = ramp.as_f64();
        if ramp_f < 0.0 || (ramp_f > 0.0 && ramp_f < Self::MIN_RAMP_PERIODS * period) {
            return Err(crate::Error::InvalidParameter {
                name: "ramp",
                value: ramp_f,
                reason: "must be 0 or at least 0.05 periods",
            });
        }
        Ok(Self {
            amplitude,
            omega,
            ramp,
        })
    }

    /// Amplitude after the ramp.
    pub fn amplitude(&self) -> T {
        self.amplitude
    }

    /// Angular frequency (rad/s).
    pub fn omega(&self) -> T {
        self.omega
    }

    /// Ramp duration (s).
    pub fn ramp(&self) -> T {
        self.ramp
    }

    /// The highest angular frequency (rad/s) with much energy: `omega + pi / T_r` (the
    /// ramp's sidebands), `omega` without a ramp.
    pub fn max_omega(&self) -> T {
        if self.ramp > T::zero() {
            self.omega + T::PI() / self.ramp
        } else {
            self.omega
        }
    }

    /// `s(tau)`.
    #[inline]
    pub fn value(&self, tau: T) -> T {
        if tau <= T::zero() {
            return T::zero();
        }
        let sine = (self.omega * tau).sin();
        if tau < self.ramp {
            let r = T::of(0.5) * (T::one() - (T::PI() * tau / self.ramp).cos());
            self.amplitude * r * sine
        } else {
            self.amplitude * sine
        }
    }

    /// `ds/dtau` (per s).
    #[inline]
    pub fn derivative(&self, tau: T) -> T {
        if tau <= T::zero() {
            return T::zero();
        }
        let (sine, cosine) = (self.omega * tau).sin_cos();
        if tau < self.ramp {
            let a = T::PI() / self.ramp;
            let (rs, rc) = (a * tau).sin_cos();
            let r = T::of(0.5) * (T::one() - rc);
            let dr = T::of(0.5) * a * rs;
            self.amplitude * (dr * sine + r * self.omega * cosine)
        } else {
            self.amplitude * self.omega * cosine
        }
    }

    /// `S(tau) = integral of s over [0, tau]` (signal units times s).
    pub fn integral(&self, tau: T) -> T {
        if tau <= T::zero() {
            return T::zero();
        }
        let half = T::of(0.5);
        let w = self.omega;
        // Over the ramp: (1/2) int sin(w s) - (1/4) int [sin((w + a) s) + sin((w - a) s)].
        let ramp_part = |t: T| {
            let a = T::PI() / self.ramp;
            half * one_minus_cos_over(w, t)
                - half * half * (one_minus_cos_over(w + a, t) + one_minus_cos_over(w - a, t))
        };
        if tau < self.ramp {
            self.amplitude * ramp_part(tau)
        } else {
            let at_ramp = if self.ramp > T::zero() {
                ramp_part(self.ramp)
            } else {
                T::zero()
            };
            self.amplitude * (at_ramp + ((w * self.ramp).cos() - (w * tau).cos()) / w)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn derivative_and_integral_agree_with_the_value() {
        let w = 2.0 * core::f64::consts::PI * 3.0;
        for ramp in [0.0, 1.0 / 3.0, 0.5 / 3.0, 0.37] {
            let s = RampedTone::new(1.5, w, ramp).unwrap();
            let e = 1e-6;
            for i in 1..200 {
                let tau = i as f64 * 0.0071;
                let fd = (s.value(tau + e) - s.value(tau - e)) / (2.0 * e);
                assert!((fd - s.derivative(tau)).abs() < 1e-6 * w, "{ramp} {tau}");
                let fd = (s.integral(tau + e) - s.integral(tau - e)) / (2.0 * e);
                assert!((fd - s.value(tau)).abs() < 1e-7, "{ramp} {tau}");
            }
            assert_eq!(s.integral(0.0), 0.0);
        }
        assert!(RampedTone::new(1.0, 0.0, 0.1).is_err());
        assert!(RampedTone::new(1.0, 1.0, -0.1).is_err());
    }
}
