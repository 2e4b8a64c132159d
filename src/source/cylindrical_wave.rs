//! The exact outgoing cylindrical wave of a line source switched on at `t = 0`, by
//! quadrature of the 2D Green's function.

use crate::error::{positive, Result};
use crate::scalar::{norm_squared, sub, Real};
use crate::source::RampedTone;
use crate::source::Source;

/// Five-point Gauss-Legendre nodes and weights on `[-1, 1]`.
const GAUSS5: [(f64, f64); 5] = [
    (0.0, 0.568_888_888_888_888_9),
    (-0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
    (0.538_469_310_105_683_1, 0.478_628_670_499_366_5),
    (-0.906_179_845_938_664, 0.236_926_885_056_189_1),
    (0.906_179_845_938_664, 0.236_926_885_056_189_1),
];

/// The outgoing wave in 2D of a line source of volume flow `q(t)` per unit length
/// (m^2/s, a [`RampedTone`]) at `centre`, exact from `t = 0`. There is no closed form (2D
/// waves have tails); the fields are the free-space Green's function convolutions
///
/// $$ p(r,t) = \frac{\rho_0}{2\pi} \int_{r/c_0}^{t} \frac{q'(t-s)\,ds}{\sqrt{s^2 - r^2/c_0^2}}, \qquad
///    u_r(r,t) = \frac{1}{2\pi r} \int_{r/c_0}^{t} \frac{q'(t-s)\, s\,ds}{\sqrt{s^2 - r^2/c_0^2}}, $$
///
/// (`u = grad phi`, `p = -rho0 dphi/dt` with the velocity potential
/// `phi = -(1/2pi) int q(t-s) / sqrt(s^2 - r^2/c0^2) ds`), evaluated after the
/// substitution `s = r/c0 + w^2`, which removes the inverse square root at the front:
/// the integrands `2 q'(t - r/c0 - w^2) / sqrt(2r/c0 + w^2)` (times `(r/c0 + w^2)/r` for
/// `u_r`, over `pi`) are smooth on `[0, sqrt(t - r/c0)]`. The quadrature is composite
/// five-point Gauss-Legendre, split at the end of the ramp, with panels of at most
/// `1 / panels_per_radian` radians of the signal's highest frequency
/// ([`RampedTone::max_omega`]) and at most an eighth of the width `sqrt(2 r / c0)` of
/// the front factor; at the default 2 panels per radian
/// the fields agree with a quadrature of twice as many panels to 1e-9 of their
/// amplitude (unit tests). Cost: about `20 max_omega (t - r/c0)` evaluations of `q'`
/// per point and time (five per panel).
///
/// In steady state (after the switch-on, which leaves a slowly decaying tail) the wave
/// tends to `p = (rho0 omega Q / 4) H0^(2)(k r) e^(i omega t)` for `q = Q sin(omega t)`;
/// far from the source its amplitude is
/// [`far_field_amplitude`](Self::far_field_amplitude) `(rho0 omega Q / 4) sqrt(2 / (pi k r))`,
/// falling as `r^(-1/2)`. Near the source `u_r -> q(t) / (2 pi r)`.
///
/// ```
/// use sph_acoustics::{CylindricalWave, RampedTone, Source};
/// let w = 2.0 * std::f64::consts::PI * 340.0; // 1 m wavelength at c0 = 340 m/s
/// let q = RampedTone::new(1e-3, w, 1.0 / 340.0).unwrap();
/// let wave = CylindricalWave::new(q, [0.0; 2], 340.0, 1.2).unwrap();
/// assert_eq!(wave.fields(&[2.0, 0.0], 0.005), (0.0, [0.0; 2])); // front not there yet
/// // A few wavelengths out, after the switch-on, the swing of p over a period is close
/// // to the far-field amplitude (the tail of the start-up is small by then).
/// let (r, t0) = (3.0, 8.0 / 340.0);
/// let peak = (0..200).map(|i| wave.pressure(r, t0 + i as f64 / 200.0 / 340.0).abs()).fold(0.0, f64::max);
/// assert!((peak / wave.far_field_amplitude(r) - 1.0).abs() < 0.02);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CylindricalWave<T> {
    signal: RampedTone<T>,
    centre: [T; 2],
    c0: T,
    rho0: T,
    panels_per_radian: T,
}

impl<T: Real> CylindricalWave<T> {
    /// The wave of a line source at `centre` (m) with volume flow per unit length
    /// `signal(t)` (m^2/s), in a medium of sound speed `c0` (m/s) and density `rho0`
    /// (kg/m^2), with the default quadrature (2 panels per radian).
    pub fn new(signal: RampedTone<T>, centre: [T; 2], c0: T, rho0: T) -> Result<Self> {
        for c in centre {
            crate::error::finite("centre", c.as_f64())?;
        }
        positive("c0", c0.as_f64())?;
        positive("rho0", rho0.as_f64())?;
        Ok(Self {
            signal,
            centre,
            c0,
            rho0,
            panels_per_radian: T::of(2.0),
        })
    }

    /// The same wave with another quadrature density (Gauss-Legendre panels per radian
    /// of the signal's highest frequency, finite and > 0).
    pub fn with_panels_per_radian(mut self, panels_per_radian: T) -> Result<Self> {
        positive("panels_per_radian", panels_per_radian.as_f64())?;
        self.panels_per_radian = panels_per_radian;
        Ok(self)
    }

    /// The volume-flow amplitude `Q` (m^2/s) for which the steady far-field pressure
    /// amplitude `(rho0 omega Q / 4) sqrt(2 / (pi k r))` is `amplitude` (Pa) at `radius`
    /// (m), `k = omega / c0`.
    pub fn strength_for(amplitude: T, radius: T, omega: T, c0: T, rho0: T) -> T {
        let k = omega / c0;
        T::of(4.0) * amplitude / (rho0 * omega) / (T::of(2.0) / (T::PI() * k * radius)).sqrt()
    }

    /// Steady far-field pressure amplitude (Pa) at distance `r` (m):
    /// `(rho0 omega Q / 4) sqrt(2 / (pi k r))`.
    pub fn far_field_amplitude(&self, r: T) -> T {
        let omega = self.signal.omega();
        let k = omega / self.c0;
        self.rho0
            * omega
            * self.signal.amplitude().abs()
            * T::of(0.25)
            * (T::of(2.0) / (T::PI() * k * r)).sqrt()
    }

    /// The source's volume-flow signal.
    pub fn signal(&self) -> &RampedTone<T> {
        &self.signal
    }

    /// Sound speed (m/s).
    pub fn c0(&self) -> T {
        self.c0
    }

    /// Centre (m).
    pub fn centre(&self) -> [T; 2] {
        self.centre
    }

    /// Pressure (Pa) and radial velocity (m/s) at distance `r` (m, > 0), time `t` (s).
    pub fn pressure_and_radial_velocity(&self, r: T, t: T) -> (T, T) {
        let front = r / self.c0;
        let span = t - front;
        if span <= T::zero() {
            return (T::zero(), T::zero());
        }
        let top = span.sqrt();
        let two_front = front + front;
        // The signal's third derivative jumps at the end of the ramp: a panel edge there.
        let ramp = self.signal.ramp();
        let split = if ramp > T::zero() && span > ramp {
            (span - ramp).sqrt()
        } else {
            T::zero()
        };
        let (ip, iu) = self.integrate(span, two_front, T::zero(), split);
        let (jp, ju) = self.integrate(span, two_front, split, top);
        (self.rho0 * (ip + jp) / T::PI(), (iu + ju) / (T::PI() * r))
    }

    /// `int_lo^hi q'(span - w^2) / sqrt(2r/c0 + w^2) dw` and the same with the factor
    /// `r/c0 + w^2`, by composite Gauss-Legendre.
    fn integrate(&self, span: T, two_front: T, lo: T, hi: T) -> (T, T) {
        let length = hi - lo;
        if length <= T::zero() {
            return (T::zero(), T::zero());
        }
        let front = two_front * T::of(0.5);
        // The signal's phase changes at most at the rate 2 max_omega hi per unit of w.
        let by_phase = T::of(2.0) * self.signal.max_omega() * hi * length * self.panels_per_radian;
        let by_front = T::of(8.0) * length / two_front.sqrt();
        let panels = by_phase.max(by_front).ceil().as_f64().max(1.0) as usize;
        let width = length / T::of(panels as f64);
        let half = width * T::of(0.5);
        let (mut ip, mut iu) = (T::zero(), T::zero());
        for m in 0..panels {
            let mid = lo + (T::of(m as f64) + T::of(0.5)) * width;
            for &(node, weight) in GAUSS5.iter() {
                let w = mid + half * T::of(node);
                let w2 = w * w;
                let g = T::of(weight) * self.signal.derivative(span - w2) / (two_front + w2).sqrt();
                ip = ip + g;
                iu = iu + g * (front + w2);
            }
        }
        (ip * half, iu * half)
    }

    /// Acoustic pressure (Pa) at distance `r` (m, > 0) from the centre, time `t` (s).
    pub fn pressure(&self, r: T, t: T) -> T {
        self.pressure_and_radial_velocity(r, t).0
    }

    /// Radial velocity (m/s) at distance `r` (m, > 0) from the centre, time `t` (s).
    pub fn radial_velocity(&self, r: T, t: T) -> T {
        self.pressure_and_radial_velocity(r, t).1
    }
}

impl<T: Real> Source<T, 2> for CylindricalWave<T> {
    /// The exact fields at `x`; at the centre itself (where they are singular) zero.
    fn fields(&self, x: &[T; 2], t: T) -> (T, [T; 2]) {
        let d = sub(x, &self.centre);
        let r = norm_squared(&d).sqrt();
        if r == T::zero() {
            return (T::zero(), [T::zero(); 2]);
        }
        let (p, ur) = self.pressure_and_radial_velocity(r, t);
        let ur = ur / r;
        (p / (self.c0 * self.c0), [d[0] * ur, d[1] * ur])
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn wave(panels_per_radian: f64) -> CylindricalWave<f64> {
        let w = 2.0 * core::f64::consts::PI * 340.0;
        let q = RampedTone::new(1e-3, w, 1.0 / 340.0).unwrap();
        CylindricalWave::new(q, [0.0; 2], 340.0, 1.2)
            .unwrap()
            .with_panels_per_radian(panels_per_radian)
            .unwrap()
    }

    /// The default quadrature against one of twice the panels, relative to the
    /// far-field amplitude at the point.
    #[test]
    fn quadrature_converged() {
        let (coarse, fine) = (wave(2.0), wave(4.0));
        let mut worst = 0.0f64;
        for i in 0..30 {
            let r = 0.02 + 0.1 * i as f64;
            for j in 1..60 {
                let t = 0.0002 * j as f64;
                let (p0, u0) = coarse.pressure_and_radial_velocity(r, t);
                let (p1, u1) = fine.pressure_and_radial_velocity(r, t);
                let scale = coarse.far_field_amplitude(r);
                worst = worst
                    .max((p0 - p1).abs() / scale)
                    .max((u0 - u1).abs() * 340.0 * 1.2 / scale);
            }
        }
        assert!(worst < 1e-9, "{worst}");
    }

    /// The fields satisfy `dp/dt = -rho0 c0^2 (1/r) d(r u)/dr` and `rho0 du/dt = -dp/dr`
    /// (central differences), during and after the ramp, near and far.
    #[test]
    fn solves_the_linear_acoustic_equations() {
        let (c0, rho0) = (340.0, 1.2);
        let wave = wave(8.0);
        let w = wave.signal().omega();
        let (et, er) = (1e-3 / w, 1e-3 * c0 / w);
        let mut checked = 0;
        for i in 0..25 {
            let r = 0.05 + 0.11 * i as f64;
            for j in 0..30 {
                let t = 0.0003 * j as f64;
                let tau = t - r / c0;
                if tau < 1e-4 || (tau - 1.0 / 340.0).abs() < 1e-4 {
                    continue; // at the front and the end of the ramp the third derivative jumps
                }
                let scale = wave.far_field_amplitude(r);
                let dpdt = (wave.pressure(r, t + et) - wave.pressure(r, t - et)) / (2.0 * et);
                let flux = |r: f64| r * wave.radial_velocity(r, t);
                let div = (flux(r + er) - flux(r - er)) / (2.0 * er) / r;
                assert!(
                    (dpdt + rho0 * c0 * c0 * div).abs() < 1e-5 * w * scale,
                    "{r} {t}: {dpdt} {}",
                    -rho0 * c0 * c0 * div
                );
                let dudt = (wave.radial_velocity(r, t + et) - wave.radial_velocity(r, t - et))
                    / (2.0 * et);
                let dpdr = (wave.pressure(r + er, t) - wave.pressure(r - er, t)) / (2.0 * er);
                assert!(
                    (rho0 * dudt + dpdr).abs() < 1e-5 * w * scale / c0,
                    "{r} {t}: {} {}",
                    rho0 * dudt,
                    -dpdr
                );
                checked += 1;
            }
        }
        assert!(checked > 300, "{checked}");
    }

    /// Near the source the flow is incompressible: `u_r -> q(t) / (2 pi r)`.
    #[test]
    fn near_field_is_the_volume_flow() {
        let wave = wave(2.0);
        let (r, t) = (1e-4, 0.0123);
        let u = wave.radial_velocity(r, t);
        let q = wave.signal().value(t);
        assert!(
            (u - q / (2.0 * core::f64::consts::PI * r)).abs() < 2e-3 * u.abs(),
            "{u}"
        );
    }
}
