//! The paper's SPH form of the linearised acoustic equations, eqs (10)-(12).

use super::AcousticEquations;
use crate::engine::{Continuity, Momentum, Pair, PairEquation, ParticleState};
use crate::error::{positive, Result};
use crate::scalar::{sub, Real};

/// Which density factors the discrete equations keep.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Linearisation {
    /// The paper's eqs (10)-(11): densities `rho0 + drho` in the factors, and particles
    /// move with their velocity. The error then rises a little with the amplitude.
    #[default]
    Paper,
    /// Strictly linear: every density factor is `rho0` and particles stay at their
    /// initial positions, so the solution scales exactly with the amplitude.
    Strict,
}

/// Linearised acoustics in SPH form, with quiescent density `rho0` (kg/m^D) and sound
/// speed `c0` (m/s):
///
/// $$ \frac{d\,\delta\rho_i}{dt} = \rho_i \sum_j \frac{m_j}{\rho_j}\, \mathbf u_{ij}\cdot\nabla_i W_{ij}, \qquad
///    \frac{d\mathbf u_i}{dt} = -\sum_j m_j \left(\frac{p_i}{\rho_i^2} + \frac{p_j}{\rho_j^2}\right) \nabla_i W_{ij}, \qquad
///    p_i = c_0^2\, \delta\rho_i, $$
///
/// with $\rho_i = \rho_0 + \delta\rho_i$ ([`Linearisation::Paper`]) or $\rho_i = \rho_0$
/// ([`Linearisation::Strict`]). The momentum equation is antisymmetric in each pair, so
/// total momentum is conserved to round-off. The paper prints eq (11) without the minus
/// sign; the sign here is the physical one.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LinearAcoustics<T> {
    rho0: T,
    c0: T,
    linearisation: Linearisation,
}

impl<T: Real> LinearAcoustics<T> {
    /// The paper's form with `rho0` (kg/m^D) and `c0` (m/s), both finite and positive.
    pub fn new(rho0: T, c0: T) -> Result<Self> {
        positive("rho0", rho0.as_f64())?;
        positive("c0", c0.as_f64())?;
        Ok(Self {
            rho0,
            c0,
            linearisation: Linearisation::Paper,
        })
    }

    /// The same equations with another [`Linearisation`].
    pub fn with_linearisation(mut self, linearisation: Linearisation) -> Self {
        self.linearisation = linearisation;
        self
    }

    /// Quiescent density (kg/m^D).
    pub fn rho0(&self) -> T {
        self.rho0
    }

    /// Speed of sound (m/s).
    pub fn c0(&self) -> T {
        self.c0
    }

    /// The density factors in use.
    pub fn linearisation(&self) -> Linearisation {
        self.linearisation
    }

    /// The density `rho0 + drho` (paper) or `rho0` (strict) that the factors use.
    #[inline(always)]
    pub(crate) fn density(&self, drho: T) -> T {
        match self.linearisation {
            Linearisation::Paper => self.rho0 + drho,
            Linearisation::Strict => self.rho0,
        }
    }
}

/// Dot product that starts from the first product instead of adding it to zero (the
/// same value, except that `-0` stays `-0`; one dependent addition fewer per pair).
#[inline(always)]
pub(crate) fn dot_nonzero<T: Real, const D: usize>(a: &[T; D], b: &[T; D]) -> T {
    let mut sum = a[0] * b[0];
    for k in 1..D {
        sum = sum + a[k] * b[k];
    }
    sum
}

/// The divergence terms of one pair, `(u_i, V_i)` and `(u_j, V_j)`: with
/// $s = \mathbf u_{ij}\cdot\nabla_i W_{ij}$, row `i` gains $V_j s$ and row `j` $V_i s$.
#[inline(always)]
pub(crate) fn divergence_pair<T: Real, const D: usize>(
    grad: &[T; D],
    a: &([T; D], T),
    b: &([T; D], T),
    sum_i: &mut T,
    sum_j: &mut T,
) {
    let s = dot_nonzero(&sub(&a.0, &b.0), grad);
    *sum_i = *sum_i + b.1 * s;
    *sum_j = *sum_j + a.1 * s;
}

/// The symmetric gradient terms of one pair, `(P_i, w_i)` and `(P_j, w_j)`: row `i`
/// gains $-w_j (P_i + P_j)\nabla_i W_{ij}$ and row `j` $+w_i (P_i + P_j)\nabla_i W_{ij}$.
#[inline(always)]
pub(crate) fn symmetric_gradient_pair<T: Real, const D: usize>(
    grad: &[T; D],
    a: &(T, T),
    b: &(T, T),
    sum_i: &mut [T; D],
    sum_j: &mut [T; D],
) {
    let sum = a.0 + b.0;
    let (factor_i, factor_j) = (b.1 * sum, a.1 * sum);
    for k in 0..D {
        sum_i[k] = sum_i[k] - factor_i * grad[k];
        sum_j[k] = sum_j[k] + factor_j * grad[k];
    }
}

impl<T: Real> LinearAcoustics<T> {
    /// `p / rho^2` of a particle with density perturbation `drho`.
    #[inline(always)]
    pub(crate) fn p_over_rho2(&self, drho: T) -> T {
        let rho = self.density(drho);
        self.c0 * self.c0 * drho / (rho * rho)
    }
}

/// The continuity equation, once per pair: with $s_{ij} = \mathbf u_{ij} \cdot \nabla_i
/// W_{ij} = s_{ji}$, row `i` gains $V_j s_{ij}$ and row `j` gains $V_i s_{ij}$ ($V =
/// m/\rho$); the finish multiplies by $\rho_i$.
impl<T: Real, const D: usize> PairEquation<T, D, Continuity> for LinearAcoustics<T> {
    /// Velocity (m/s) and volume `m / rho` (m^D).
    type Values = ([T; D], T);
    type Sum = T;
    type Rate = T;

    #[inline(always)]
    fn initialize(&self, particle: &ParticleState<T, D>) -> ([T; D], T) {
        (particle.u, particle.mass / self.density(particle.drho))
    }

    #[inline(always)]
    fn empty_sum(&self) -> T {
        T::zero()
    }

    #[inline(always)]
    fn pair(
        &self,
        pair: &Pair<T, D>,
        a: &([T; D], T),
        b: &([T; D], T),
        sum_i: &mut T,
        sum_j: &mut T,
    ) {
        divergence_pair(&pair.grad, a, b, sum_i, sum_j);
    }

    #[inline(always)]
    fn finish(&self, particle: &ParticleState<T, D>, sum: T) -> T {
        self.density(particle.drho) * sum
    }
}

/// The momentum equation, once per pair: the force factor $m_j (P_i + P_j)$, $P =
/// p/\rho^2$, acts along $-\nabla_i W_{ij}$ on `i` and along $+\nabla_i W_{ij}$ on `j`.
impl<T: Real, const D: usize> PairEquation<T, D, Momentum> for LinearAcoustics<T> {
    /// `p / rho^2` (m^(D+2) kg^-1 s^-2) and mass (kg).
    type Values = (T, T);
    type Sum = [T; D];
    type Rate = [T; D];

    #[inline(always)]
    fn initialize(&self, particle: &ParticleState<T, D>) -> (T, T) {
        (self.p_over_rho2(particle.drho), particle.mass)
    }

    #[inline(always)]
    fn empty_sum(&self) -> [T; D] {
        [T::zero(); D]
    }

    #[inline(always)]
    fn pair(
        &self,
        pair: &Pair<T, D>,
        a: &(T, T),
        b: &(T, T),
        sum_i: &mut [T; D],
        sum_j: &mut [T; D],
    ) {
        symmetric_gradient_pair(&pair.grad, a, b, sum_i, sum_j);
    }

    #[inline(always)]
    fn finish(&self, _particle: &ParticleState<T, D>, sum: [T; D]) -> [T; D] {
        sum
    }
}

impl<T: Real, const D: usize> AcousticEquations<T, D> for LinearAcoustics<T> {
    #[inline(always)]
    fn pressure(&self, drho: T) -> T {
        self.c0 * self.c0 * drho
    }

    fn advects(&self) -> bool {
        self.linearisation == Linearisation::Paper
    }

    /// The velocities, and the densities in the paper's linearisation (`rho_j = rho0 +
    /// drho_j`).
    fn density_rate_reads(&self) -> super::HaloFields {
        super::HaloFields {
            drho: self.linearisation == Linearisation::Paper,
            u: true,
        }
    }

    /// The pressures (and densities) only.
    fn velocity_rate_reads(&self) -> super::HaloFields {
        super::HaloFields {
            drho: true,
            u: false,
        }
    }
}
