//! A monopole moving through the medium: mass injected through a kernel around a point
//! that travels a straight path at constant velocity.

use super::RampedTone;
use crate::engine::{Continuity, Momentum, PairEquation, ParticleState};
use crate::equations::AcousticEquations;
use crate::error::{finite, positive, Error, Result};
use crate::kernel::{CubicSpline, Kernel};
use crate::neighbor::Domain;
use crate::particles::{Particles, Role};
use crate::scalar::{norm_squared, sub, Real};

/// A straight path at constant velocity: `x(t) = start + velocity min(max(t, 0), duration)`
/// (m), the source staying at its ends outside `[0, duration]`.
///
/// ```
/// use sph_acoustics::SourcePath;
/// let path = SourcePath::new([0.0, 1.0], [10.0, 0.0], 0.5).unwrap();
/// assert_eq!(path.position(0.1), [1.0, 1.0]);
/// assert_eq!(path.position(2.0), path.end());
/// assert!(SourcePath::new([0.0], [f64::NAN], 1.0).is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SourcePath<T, const D: usize> {
    start: [T; D],
    velocity: [T; D],
    duration: T,
}

impl<T: Real, const D: usize> SourcePath<T, D> {
    /// From `start` (m) at `velocity` (m/s) for `duration` (s, at least 0), all finite.
    pub fn new(start: [T; D], velocity: [T; D], duration: T) -> Result<Self> {
        for c in start {
            finite("source start", c.as_f64())?;
        }
        for c in velocity {
            finite("source velocity", c.as_f64())?;
        }
        finite("source duration", duration.as_f64())?;
        if duration.as_f64() < 0.0 {
            return Err(Error::InvalidParameter {
                name: "source duration",
                value: duration.as_f64(),
                reason: "must be at least 0",
            });
        }
        let path = Self {
            start,
            velocity,
            duration,
        };
        for c in path.end() {
            finite("source path end", c.as_f64())?;
        }
        Ok(path)
    }

    /// A source at rest at `point` (m).
    pub fn at_rest(point: [T; D]) -> Result<Self> {
        Self::new(point, [T::zero(); D], T::zero())
    }

    /// The position (m) at time `t` (s).
    pub fn position(&self, t: T) -> [T; D] {
        let t = t.max(T::zero()).min(self.duration);
        core::array::from_fn(|k| self.start[k] + self.velocity[k] * t)
    }

    /// Where the path ends (m).
    pub fn end(&self) -> [T; D] {
        self.position(self.duration)
    }

    /// The speed (m/s).
    pub fn speed(&self) -> T {
        norm_squared(&self.velocity).sqrt()
    }
}

/// Equations `E` with a moving monopole: the continuity rate of every fluid particle
/// gains the mass injection
///
/// $$ \dot\rho_i \mathrel{+}= q(t)\, W(|\mathbf x_i - \mathbf x_s(t)|, b/2), \qquad
///    \mathbf x_s(t) = \mathbf x_0 + \mathbf v \min(t, T), $$
///
/// with `q(t)` a [`RampedTone`] (kg/s; per unit area in 1D, per unit length in 2D), `W`
/// the cubic spline of support `b` (the source radius) and the path ending at its
/// duration `T`, where the source stays. The medium does not flow with the source: in
/// linear acoustics a moving mass source is a faithful model of a small body pulsating
/// as it moves at Mach `|v| / c0 < 1` through still fluid, and radiates at the
/// Doppler-shifted frequencies `f / (1 - M cos theta)`. In 1D the exact field ahead is
/// `p = c0 q(tau) / (2 (1 - M))` and behind `c0 q(tau) / (2 (1 + M))`, `tau` the time
/// of emission.
///
/// The injection is the continuous distribution sampled at the particles; its lattice
/// sum `sum_i V_i W_i` differs from 1 by a ripple at the frequency `|v| / dx` with which
/// the source passes particles, far above the tone's. Only particles within `b` of the
/// source gain anything.
///
/// Time: the simulation tells the equations the time of each rate
/// ([`AcousticEquations::set_time`]); before that, and in the builder's stability
/// estimate, the source is off.
///
/// ```
/// use sph_acoustics::*;
///
/// let signal = RampedTone::new(1.0, 2.0 * std::f64::consts::PI * 340.0, 0.0)?;
/// let linear = LinearAcoustics::new(1.0, 340.0)?.with_linearisation(Linearisation::Strict);
/// // From x = 0 along +x at Mach 0.5 for 10 ms, with a source radius of 2 cm.
/// let path = SourcePath::new([0.0], [170.0], 0.01)?;
/// let mut source = MovingMonopole::new(linear, signal, path, 0.02, 340.0)?;
/// assert_eq!(source.mach(), 0.5);
/// assert_eq!(source.position(0.004), [0.68]);
/// assert_eq!(source.position(1.0), [1.7]); // the path's end
/// source.set_time(Some(1.0 / 1360.0)); // a quarter period: q = 1
/// let at = |x: f64| ParticleState { x: [x], u: [0.0], drho: 0.0, mass: 1e-3, index: 0 };
/// let centre = PairEquation::<f64, 1, Continuity>::finish(&source, &at(0.125), 0.0);
/// assert!((centre - Kernel::<f64, 1>::value(&CubicSpline, 0.0, 0.01)).abs() < 1e-9);
/// assert_eq!(PairEquation::<f64, 1, Continuity>::finish(&source, &at(0.2), 0.0), 0.0);
/// # Ok::<(), sph_acoustics::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct MovingMonopole<E, T, const D: usize> {
    inner: E,
    signal: RampedTone<T>,
    path: SourcePath<T, D>,
    radius: T,
    mach: f64,
    /// Where the source is at the latest time.
    centre: [T; D],
    /// `q` at the latest time (kg/s), zero in the `None` state.
    strength: T,
}

impl<E, T: Real, const D: usize> MovingMonopole<E, T, D> {
    /// A monopole of mass rate `signal` (kg/s) on `path`, spread over `radius` (m), in
    /// `inner` equations of sound speed `c0` (m/s). The Mach number `|velocity| / c0`
    /// must be below 1.
    pub fn new(
        inner: E,
        signal: RampedTone<T>,
        path: SourcePath<T, D>,
        radius: T,
        c0: T,
    ) -> Result<Self> {
        positive("source radius", radius.as_f64())?;
        positive("c0", c0.as_f64())?;
        let mach = path.speed().as_f64() / c0.as_f64();
        if mach >= 1.0 {
            return Err(Error::InvalidParameter {
                name: "mach",
                value: mach,
                reason: "must be below 1: a source at or above the speed of sound drives \
                         shocks, which linear acoustics does not hold",
            });
        }
        Ok(Self {
            inner,
            signal,
            centre: path.position(T::zero()),
            path,
            radius,
            mach,
            strength: T::zero(),
        })
    }

    /// The source's position (m) at time `t` (s) ([`SourcePath::position`]).
    pub fn position(&self, t: T) -> [T; D] {
        self.path.position(t)
    }

    /// The path.
    pub fn path(&self) -> SourcePath<T, D> {
        self.path
    }

    /// `|velocity| / c0`.
    pub fn mach(&self) -> f64 {
        self.mach
    }

    /// The mass rate signal (kg/s).
    pub fn signal(&self) -> RampedTone<T> {
        self.signal
    }

    /// The radius of the source's distribution (m).
    pub fn radius(&self) -> T {
        self.radius
    }

    /// The wrapped equations.
    pub fn inner(&self) -> &E {
        &self.inner
    }

    /// The injection rate (kg/m^D/s) at `x` (m) now.
    #[inline(always)]
    fn injection(&self, x: &[T; D]) -> T {
        // Off (the `None` state, or before the tone starts): no distance to measure.
        if self.strength == T::zero() {
            return T::zero();
        }
        let r2 = norm_squared(&sub(x, &self.centre));
        if r2 >= self.radius * self.radius {
            return T::zero();
        }
        let h = self.radius * T::of(0.5);
        self.strength * Kernel::<T, D>::value(&CubicSpline, r2.sqrt(), h)
    }
}

impl<E, T, const D: usize> PairEquation<T, D, Continuity> for MovingMonopole<E, T, D>
where
    T: Real,
    E: AcousticEquations<T, D>,
{
    type Rate = T;
    crate::engine::forward_to_inner!(Continuity);

    #[inline(always)]
    fn finish(&self, particle: &ParticleState<T, D>, sum: Self::Sum) -> T {
        PairEquation::<T, D, Continuity>::finish(&self.inner, particle, sum)
            + self.injection(&particle.x)
    }
}

impl<E, T, const D: usize> PairEquation<T, D, Momentum> for MovingMonopole<E, T, D>
where
    T: Real,
    E: AcousticEquations<T, D>,
{
    type Rate = [T; D];
    crate::engine::forward_to_inner!(Momentum);

    #[inline(always)]
    fn finish(&self, particle: &ParticleState<T, D>, sum: Self::Sum) -> [T; D] {
        PairEquation::<T, D, Momentum>::finish(&self.inner, particle, sum)
    }
}

impl<E, T, const D: usize> AcousticEquations<T, D> for MovingMonopole<E, T, D>
where
    T: Real,
    E: AcousticEquations<T, D>,
{
    #[inline(always)]
    fn pressure(&self, drho: T) -> T {
        self.inner.pressure(drho)
    }

    fn advects(&self) -> bool {
        self.inner.advects()
    }

    /// The source's distance is measured in open space.
    fn supports_periodic(&self) -> bool {
        false
    }

    fn update_geometry<K: Kernel<T, D>, B: Domain<T, D>>(
        &mut self,
        context: &crate::engine::GeometryContext<'_, T, D, K, B>,
    ) {
        self.inner.update_geometry(context);
    }

    fn warnings(&self) -> Vec<crate::stability::Warning> {
        self.inner.warnings()
    }

    fn keeps_geometry(&self) -> bool {
        self.inner.keeps_geometry()
    }

    fn halo_depth(&self) -> usize {
        self.inner.halo_depth()
    }

    fn density_rate_reads(&self) -> crate::equations::HaloFields {
        self.inner.density_rate_reads()
    }

    fn velocity_rate_reads(&self) -> crate::equations::HaloFields {
        self.inner.velocity_rate_reads()
    }

    /// Moves the source to where it is at `t` and sets its strength; `None` turns it off.
    fn set_time(&mut self, t: Option<T>) {
        match t {
            Some(t) => {
                self.centre = self.position(t);
                self.strength = self.signal.value(t);
            }
            None => self.strength = T::zero(),
        }
        self.inner.set_time(t);
    }

    /// Refuses a path that leaves the fluid: both ends must lie inside the fluid
    /// particles' bounding box, or at most half the source radius outside it (a source
    /// on a mirror wall through its path, half of it imaged), and the start must have at
    /// least two fluid particles within the radius.
    fn check_scene(&self, particles: &Particles<T, D>, support: T, dt: T) -> Result<()> {
        let fluid = || {
            particles
                .x()
                .iter()
                .zip(particles.role())
                .filter(|(_, role)| **role == Role::Fluid)
                .map(|(x, _)| x)
        };
        let mut lo = [f64::INFINITY; D];
        let mut hi = [f64::NEG_INFINITY; D];
        for x in fluid() {
            for k in 0..D {
                lo[k] = lo[k].min(x[k].as_f64());
                hi[k] = hi[k].max(x[k].as_f64());
            }
        }
        let radius = self.radius.as_f64();
        let start = self.path.position(T::zero());
        for end in [start, self.path.end()] {
            for k in 0..D {
                let c = end[k].as_f64();
                if !(c >= lo[k] - 0.5 * radius && c <= hi[k] + 0.5 * radius) {
                    return Err(Error::InvalidParameter {
                        name: "source path",
                        value: c,
                        reason: "the path must stay inside the fluid (its start and end \
                                 within half the source radius of the fluid particles' \
                                 bounding box on every axis)",
                    });
                }
            }
        }
        let r2 = self.radius * self.radius;
        let inside = fluid()
            .filter(|x| norm_squared(&sub(x, &start)) < r2)
            .count();
        if inside < 2 {
            return Err(Error::InvalidParameter {
                name: "source radius",
                value: radius,
                reason: "must hold at least two fluid particles",
            });
        }
        self.inner.check_scene(particles, support, dt)
    }
}
