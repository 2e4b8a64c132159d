//! Absorbing sponge layers: damping of `drho` and `u` rising smoothly into a layer.

use crate::engine::{Continuity, Momentum, PairEquation, ParticleState};
use crate::equations::AcousticEquations;
use crate::error::{finite, positive, Result};
use crate::kernel::Kernel;
use crate::scalar::{dot, norm_squared, sub, Real};

/// A slab that starts at the plane through `point` (m) with unit `normal` pointing into
/// the layer, `thickness` (m) deep, with damping rate
///
/// $$ \sigma(s) = \sigma_{max} \min(1, s / L)^2, \qquad s = (\mathbf x - \mathbf x_0)\cdot\mathbf n \ge 0 $$
///
/// (1/s), zero in front of the layer and `sigma_max` beyond its far side.
///
/// With the same rate on `drho` and on `u`, a 1D plane wave in the continuum enters the
/// layer without reflection (the local impedance is unchanged) and decays as
/// $\exp(-\int \sigma\, ds / c_0)$; the discrete scheme reflects a little where `sigma`
/// changes fast on the scale of the particle spacing, and whatever reaches the far end
/// comes back attenuated twice.
///
/// The damping is explicit: keep `sigma_max dt <= 1` (an explicit integrator becomes
/// unstable above about 2); a thin layer with a small round-trip factor needs a large
/// `sigma_max`.
///
/// ```
/// use sph_acoustics::SpongeLayer;
///
/// // A 2 m layer at the right end of a pipe, from x = 10 m, returning 1e-4 of a wave
/// // after a round trip (in the continuum).
/// let layer = SpongeLayer::<f64, 1>::with_round_trip([10.0], [1.0], 2.0, 340.0, 1e-4).unwrap();
/// assert_eq!(layer.sigma(&[9.0]), 0.0);
/// assert!((layer.sigma(&[11.0]) - 0.25 * layer.sigma_max()).abs() < 1e-9);
/// let one_way = (-layer.sigma_max() * 2.0 / 3.0 / 340.0).exp();
/// assert!((one_way * one_way - 1e-4).abs() < 1e-12);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpongeLayer<T, const D: usize> {
    point: [T; D],
    normal: [T; D],
    thickness: T,
    sigma_max: T,
}

impl<T: Real, const D: usize> SpongeLayer<T, D> {
    /// A layer from the plane through `point` along `normal` (normalised here),
    /// `thickness` (m, > 0) deep, with the damping rate `sigma_max` (1/s, >= 0) at its
    /// far side.
    pub fn new(point: [T; D], normal: [T; D], thickness: T, sigma_max: T) -> Result<Self> {
        for c in point.iter() {
            finite("sponge point", c.as_f64())?;
        }
        for c in normal.iter() {
            finite("sponge normal", c.as_f64())?;
        }
        let norm = norm_squared(&normal).sqrt();
        positive("|sponge normal|", norm.as_f64())?;
        positive("sponge thickness", thickness.as_f64())?;
        finite("sigma_max", sigma_max.as_f64())?;
        if sigma_max < T::zero() {
            return Err(crate::Error::InvalidParameter {
                name: "sigma_max",
                value: sigma_max.as_f64(),
                reason: "must be >= 0",
            });
        }
        let mut unit = normal;
        for c in unit.iter_mut() {
            *c = *c / norm;
        }
        Ok(Self {
            point,
            normal: unit,
            thickness,
            sigma_max,
        })
    }

    /// A layer whose `sigma_max` makes the continuum amplitude factor of a round trip
    /// through it (in, and back after a reflection at its far side) equal to
    /// `round_trip` (in (0, 1)) for sound speed `c0` (m/s):
    /// `sigma_max = 3 c0 ln(1 / round_trip) / (2 thickness)`.
    pub fn with_round_trip(
        point: [T; D],
        normal: [T; D],
        thickness: T,
        c0: T,
        round_trip: T,
    ) -> Result<Self> {
        positive("c0", c0.as_f64())?;
        positive("sponge thickness", thickness.as_f64())?;
        if !(round_trip > T::zero() && round_trip < T::one()) {
            return Err(crate::Error::InvalidParameter {
                name: "round_trip",
                value: round_trip.as_f64(),
                reason: "must be in (0, 1)",
            });
        }
        let sigma_max = T::of(1.5) * c0 * (T::one() / round_trip).ln() / thickness;
        Self::new(point, normal, thickness, sigma_max)
    }

    /// Damping rate (1/s) at `x`.
    #[inline(always)]
    pub fn sigma(&self, x: &[T; D]) -> T {
        let s = dot(&sub(x, &self.point), &self.normal);
        if s <= T::zero() {
            return T::zero();
        }
        let q = (s / self.thickness).min(T::one());
        self.sigma_max * q * q
    }

    /// Damping rate at the far side (1/s).
    pub fn sigma_max(&self) -> T {
        self.sigma_max
    }

    /// Thickness (m).
    pub fn thickness(&self) -> T {
        self.thickness
    }
}

/// Equations `E` with sponge layers: `d(drho)/dt -= sigma(x) drho` and
/// `du/dt -= sigma(x) u` on fluid particles, `sigma` the sum over the [`SpongeLayer`]s.
/// The pair terms are those of `E`; the damping is added in the rows' finish.
///
/// With no layers the rates are exactly those of `E`.
///
/// ```
/// use sph_acoustics::*;
///
/// let layer = SpongeLayer::<f64, 1>::new([0.0], [1.0], 1.0, 100.0)?;
/// let eq = Sponge::new(LinearAcoustics::new(1.0, 340.0)?, vec![layer]);
/// let mut particles = Particles::<f64, 1>::at_rest(vec![[2.0]], 0.1, vec![Role::Fluid])?;
/// particles.fields_mut().drho[0] = 1e-3;
/// let state = ParticleState { x: [2.0], u: [0.0], drho: 1e-3, mass: 0.1, index: 0 };
/// let rate = PairEquation::<f64, 1, Continuity>::finish(&eq, &state, 0.0);
/// assert!((rate + 100.0 * 1e-3).abs() < 1e-15);
/// # Ok::<(), sph_acoustics::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Sponge<E, T, const D: usize> {
    inner: E,
    layers: Vec<SpongeLayer<T, D>>,
}

impl<E, T: Real, const D: usize> Sponge<E, T, D> {
    /// The equations `inner` with absorbing `layers`.
    pub fn new(inner: E, layers: Vec<SpongeLayer<T, D>>) -> Self {
        Self { inner, layers }
    }

    /// The wrapped equations.
    pub fn inner(&self) -> &E {
        &self.inner
    }

    /// The layers.
    pub fn layers(&self) -> &[SpongeLayer<T, D>] {
        &self.layers
    }

    /// Total damping rate (1/s) at `x`.
    #[inline(always)]
    pub fn sigma(&self, x: &[T; D]) -> T {
        self.layers
            .iter()
            .fold(T::zero(), |acc, layer| acc + layer.sigma(x))
    }
}

impl<E, T, const D: usize> PairEquation<T, D, Continuity> for Sponge<E, T, D>
where
    T: Real,
    E: AcousticEquations<T, D>,
{
    type Rate = T;
    crate::engine::forward_to_inner!(Continuity);

    #[inline(always)]
    fn finish(&self, particle: &ParticleState<T, D>, sum: Self::Sum) -> T {
        let rate = PairEquation::<T, D, Continuity>::finish(&self.inner, particle, sum);
        if self.layers.is_empty() {
            return rate;
        }
        rate - self.sigma(&particle.x) * particle.drho
    }
}

impl<E, T, const D: usize> PairEquation<T, D, Momentum> for Sponge<E, T, D>
where
    T: Real,
    E: AcousticEquations<T, D>,
{
    type Rate = [T; D];
    crate::engine::forward_to_inner!(Momentum);

    #[inline(always)]
    fn finish(&self, particle: &ParticleState<T, D>, sum: Self::Sum) -> [T; D] {
        let mut rate = PairEquation::<T, D, Momentum>::finish(&self.inner, particle, sum);
        if self.layers.is_empty() {
            return rate;
        }
        let sigma = self.sigma(&particle.x);
        for (rate, u) in rate.iter_mut().zip(&particle.u) {
            *rate = *rate - sigma * *u;
        }
        rate
    }
}

impl<E, T, const D: usize> AcousticEquations<T, D> for Sponge<E, T, D>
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

    fn supports_periodic(&self) -> bool {
        self.inner.supports_periodic()
    }

    fn update_geometry<K: Kernel<T, D>, B: crate::neighbor::Domain<T, D>>(
        &mut self,
        context: &crate::engine::GeometryContext<'_, T, D, K, B>,
    ) {
        self.inner.update_geometry(context);
    }

    fn warnings(&self) -> Vec<crate::stability::Warning> {
        self.inner.warnings()
    }

    /// Forwards the time to the inner equations (the layers do not change with it).
    fn set_time(&mut self, t: Option<T>) {
        self.inner.set_time(t);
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

    /// `sigma_max dt <= 1` for every layer (the explicit damping's limit); then the
    /// inner equations' checks.
    fn check_scene(&self, particles: &crate::Particles<T, D>, support: T, dt: T) -> Result<()> {
        for layer in &self.layers {
            let limit = 1.0 / layer.sigma_max().as_f64();
            if dt.as_f64() > limit {
                return Err(crate::Error::TimeStepAboveLimit {
                    dt: dt.as_f64(),
                    limit,
                });
            }
        }
        self.inner.check_scene(particles, support, dt)
    }
}
