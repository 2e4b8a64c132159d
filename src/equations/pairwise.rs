//! Equations that are sums of pair terms, so that a boundary can add the pairs of
//! particles it invents (mirror images) without knowing the formulas.

use super::{AcousticEquations, LinearAcoustics, Linearisation};
use crate::scalar::{dot, sub, Real};

/// The state of one particle as a pair formula sees it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PairState<T, const D: usize> {
    /// Velocity (m/s).
    pub u: [T; D],
    /// Density perturbation (kg/m^D).
    pub drho: T,
    /// Mass (kg).
    pub mass: T,
}

/// [`AcousticEquations`] whose rates are sums over neighbours `b` of a term that depends
/// only on the two particles' states and the kernel gradient $\nabla_a W_{ab}$:
///
/// $$ \frac{d\,\delta\rho_a}{dt} = \sum_b f_\rho(a, b, \nabla_a W_{ab}), \qquad
///    \frac{d\mathbf u_a}{dt} = \sum_b \mathbf f_u(a, b, \nabla_a W_{ab}). $$
///
/// Summing the terms over a particle's neighbour row must give the full-row rates of
/// [`AcousticEquations`] (up to rounding). Boundaries such as
/// [`MirrorWalls`](crate::MirrorWalls) use the terms to add the contributions of mirror
/// images.
///
/// # Example: the pair terms add up to the full-row rate
///
/// ```
/// use sph_acoustics::*;
///
/// let eq = LinearAcoustics::new(1.0_f64, 340.0).unwrap();
/// let mut particles = Particles::<f64, 1>::at_rest(vec![[0.0], [0.1]], 0.1, vec![Role::Fluid; 2]).unwrap();
/// particles.fields_mut().u[1] = [0.01];
/// let mut neighbors = NeighborList::new();
/// AllPairs.find(particles.x(), 0.26, &mut neighbors);
/// let mut rate = vec![0.0; 2];
/// eq.density_rate(&CubicSpline, 0.13, &particles, &neighbors, &mut rate);
///
/// let state = |i: usize| PairState { u: particles.u()[i], drho: particles.drho()[i], mass: particles.mass()[i] };
/// let grad = Kernel::<f64, 1>::gradient(&CubicSpline, [-0.1], 0.1, 0.13);
/// let term = eq.density_pair(&state(0), &state(1), &grad);
/// assert!((term - rate[0]).abs() <= 1e-12 * rate[0].abs());
/// ```
pub trait PairwiseEquations<T: Real, const D: usize>: AcousticEquations<T, D> {
    /// Contribution of neighbour `b` to `d(drho_a)/dt` (kg m^-D s^-1), with
    /// `grad` $= \nabla_a W(\mathbf x_a - \mathbf x_b)$ (m^-(D+1)).
    fn density_pair(&self, a: &PairState<T, D>, b: &PairState<T, D>, grad: &[T; D]) -> T;

    /// Contribution of neighbour `b` to `du_a/dt` (m/s^2).
    fn velocity_pair(&self, a: &PairState<T, D>, b: &PairState<T, D>, grad: &[T; D]) -> [T; D];
}

impl<T: Real> LinearAcoustics<T> {
    #[inline(always)]
    fn pair_density(&self, drho: T) -> T {
        match self.linearisation() {
            Linearisation::Paper => self.rho0() + drho,
            Linearisation::Strict => self.rho0(),
        }
    }
}

impl<T: Real, const D: usize> PairwiseEquations<T, D> for LinearAcoustics<T> {
    #[inline(always)]
    fn density_pair(&self, a: &PairState<T, D>, b: &PairState<T, D>, grad: &[T; D]) -> T {
        let uab = sub(&a.u, &b.u);
        self.pair_density(a.drho) * (b.mass / self.pair_density(b.drho)) * dot(&uab, grad)
    }

    #[inline(always)]
    fn velocity_pair(&self, a: &PairState<T, D>, b: &PairState<T, D>, grad: &[T; D]) -> [T; D] {
        let p_over_rho2 = |s: &PairState<T, D>| {
            let rho = self.pair_density(s.drho);
            AcousticEquations::<T, D>::pressure(self, s.drho) / (rho * rho)
        };
        let factor = b.mass * (p_over_rho2(a) + p_over_rho2(b));
        let mut out = [T::zero(); D];
        for k in 0..D {
            out[k] = -factor * grad[k];
        }
        out
    }
}
