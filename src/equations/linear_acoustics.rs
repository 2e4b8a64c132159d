//! The paper's SPH form of the linearised acoustic equations, eqs (10)-(12).

use super::AcousticEquations;
use crate::error::{positive, Result};
use crate::kernel::Kernel;
use crate::neighbor::NeighborList;
use crate::particles::{Particles, Role};
use crate::scalar::{dot, sub, Real};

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

    #[inline(always)]
    fn density(&self, drho: T) -> T {
        match self.linearisation {
            Linearisation::Paper => self.rho0 + drho,
            Linearisation::Strict => self.rho0,
        }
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

    fn density_rate<K: Kernel<T, D>>(
        &self,
        kernel: &K,
        h: T,
        particles: &Particles<T, D>,
        neighbors: &NeighborList,
        out: &mut [T],
    ) -> u64 {
        let (x, u, drho, mass, role) = (
            particles.x(),
            particles.u(),
            particles.drho(),
            particles.mass(),
            particles.role(),
        );
        let mut pairs = 0u64;
        for (i, out_i) in out.iter_mut().enumerate() {
            *out_i = T::zero();
            if role[i] != Role::Fluid {
                continue;
            }
            let mut sum = T::zero();
            let row = neighbors.neighbors(i);
            pairs += row.len() as u64;
            for &j in row {
                let j = j as usize;
                let xij = sub(&x[i], &x[j]);
                let rij = dot(&xij, &xij).sqrt();
                let grad = kernel.gradient(xij, rij, h);
                let uij = sub(&u[i], &u[j]);
                sum = sum + mass[j] / self.density(drho[j]) * dot(&uij, &grad);
            }
            *out_i = self.density(drho[i]) * sum;
        }
        pairs
    }

    fn velocity_rate<K: Kernel<T, D>>(
        &self,
        kernel: &K,
        h: T,
        particles: &Particles<T, D>,
        neighbors: &NeighborList,
        out: &mut [[T; D]],
    ) -> u64 {
        let (x, drho, mass, role) = (
            particles.x(),
            particles.drho(),
            particles.mass(),
            particles.role(),
        );
        let p_over_rho2 = |k: usize| {
            let rho = self.density(drho[k]);
            AcousticEquations::<T, D>::pressure(self, drho[k]) / (rho * rho)
        };
        let mut pairs = 0u64;
        for (i, out_i) in out.iter_mut().enumerate() {
            *out_i = [T::zero(); D];
            if role[i] != Role::Fluid {
                continue;
            }
            let pi = p_over_rho2(i);
            let row = neighbors.neighbors(i);
            pairs += row.len() as u64;
            for &j in row {
                let j = j as usize;
                let xij = sub(&x[i], &x[j]);
                let rij = dot(&xij, &xij).sqrt();
                let grad = kernel.gradient(xij, rij, h);
                let factor = mass[j] * (pi + p_over_rho2(j));
                for k in 0..D {
                    out_i[k] = out_i[k] - factor * grad[k];
                }
            }
        }
        pairs
    }
}
