//! The acoustic equations: rates of change of the fields from particles and neighbours.
//!
//! An [`AcousticEquations`] evaluates the two rates the integrators need, separately so
//! that a symplectic integrator can interleave them:
//!
//! - the density rate $d(\delta\rho_i)/dt$ (continuity),
//! - the velocity rate $d\mathbf u_i/dt$ (momentum),
//!
//! and the equation of state $p(\delta\rho)$. [`LinearAcoustics`] is the paper's
//! eqs (10)-(12); [`CorrectedAcoustics`] adds the kernel gradient correction.

mod corrected_acoustics;
mod linear_acoustics;
mod pairwise;

pub use corrected_acoustics::CorrectedAcoustics;
pub use linear_acoustics::{LinearAcoustics, Linearisation};
pub use pairwise::{PairState, PairwiseEquations};

use crate::kernel::Kernel;
use crate::neighbor::{NeighborList, PairList};
use crate::particles::Particles;
use crate::scalar::Real;

/// What a pair-based rate evaluation reads besides the particles: the kernel and `h`
/// (m), the full neighbour list and the half [`PairList`] with its gradients, both for
/// the current positions.
#[derive(Debug)]
pub struct PairContext<'a, T, const D: usize, K> {
    /// The kernel.
    pub kernel: &'a K,
    /// Smoothing length (m).
    pub h: T,
    /// The full neighbour list (a Verlet list: a superset of the pairs in support).
    pub neighbors: &'a NeighborList,
    /// Every pair once, with $\nabla_i W_{ij}$ at the current positions.
    pub pairs: &'a PairList<T, D>,
}

/// The rates of change of the acoustic fields.
///
/// Both rate methods write one entry per particle into `out` (rows of driven particles
/// are written as zero) and return the number of pair interactions evaluated. They read
/// `neighbors` as built for the current positions (or a superset of them: pairs beyond
/// the kernel support contribute nothing).
///
/// # Example: the rates of a two-particle system
///
/// ```
/// use sph_acoustics::*;
///
/// let eq = LinearAcoustics::new(1.0_f64, 340.0).unwrap();
/// let mut particles = Particles::<f64, 1>::at_rest(vec![[0.0], [0.1]], 0.1, vec![Role::Fluid; 2]).unwrap();
/// particles.fields_mut().drho[0] = 1e-4; // a small overpressure at particle 0
/// let mut neighbors = NeighborList::new();
/// AllPairs.find(particles.x(), 0.26, &mut neighbors);
///
/// let mut du_dt = vec![[0.0]; 2];
/// let pairs = eq.velocity_rate(&CubicSpline, 0.13, &particles, &neighbors, &mut du_dt);
/// assert_eq!(pairs, 2);
/// // The overpressure pushes the particles apart, with equal and opposite forces.
/// assert!(du_dt[0][0] < 0.0 && du_dt[1][0] > 0.0);
/// assert!((du_dt[0][0] + du_dt[1][0]).abs() < 1e-12);
/// ```
pub trait AcousticEquations<T: Real, const D: usize> {
    /// Acoustic pressure `p` (Pa) of a density perturbation `drho` (kg/m^D).
    fn pressure(&self, drho: T) -> T;

    /// Whether particles move with their velocity (`dx/dt = u`). Strictly linear
    /// acoustics keeps them fixed.
    fn advects(&self) -> bool {
        true
    }

    /// Writes `d(drho)/dt` (kg m^-D s^-1) of every particle into `out`.
    fn density_rate<K: Kernel<T, D>>(
        &self,
        kernel: &K,
        h: T,
        particles: &Particles<T, D>,
        neighbors: &NeighborList,
        out: &mut [T],
    ) -> u64;

    /// Writes `du/dt` (m/s^2) of every particle into `out`.
    fn velocity_rate<K: Kernel<T, D>>(
        &self,
        kernel: &K,
        h: T,
        particles: &Particles<T, D>,
        neighbors: &NeighborList,
        out: &mut [[T; D]],
    ) -> u64;

    /// Whether the rates take their separations from the pair list's gradients (and so
    /// from the simulation's [`Domain`](crate::Domain), periodic boxes included). The
    /// default `false` is right for equations that keep the default
    /// [`density_rate_pairs`](Self::density_rate_pairs) and
    /// [`velocity_rate_pairs`](Self::velocity_rate_pairs), which measure separations in
    /// open space; the simulation builder refuses a periodic box for them.
    fn supports_periodic(&self) -> bool {
        false
    }

    /// The density rate from the half pair list (each pair once, gradients
    /// precomputed), with `scratch` for per-particle values; the simulation driver
    /// calls this one. It must give the same rates as
    /// [`density_rate`](Self::density_rate) up to round-off and return the same count.
    ///
    /// The default ignores the pair list and calls `density_rate` (so equations that
    /// do not override it measure separations in open space only).
    fn density_rate_pairs<K: Kernel<T, D>>(
        &self,
        context: &PairContext<'_, T, D, K>,
        particles: &Particles<T, D>,
        scratch: &mut Vec<T>,
        out: &mut [T],
    ) -> u64 {
        let _ = scratch;
        self.density_rate(context.kernel, context.h, particles, context.neighbors, out)
    }

    /// The velocity rate from the half pair list; see
    /// [`density_rate_pairs`](Self::density_rate_pairs).
    fn velocity_rate_pairs<K: Kernel<T, D>>(
        &self,
        context: &PairContext<'_, T, D, K>,
        particles: &Particles<T, D>,
        scratch: &mut Vec<T>,
        out: &mut [[T; D]],
    ) -> u64 {
        let _ = scratch;
        self.velocity_rate(context.kernel, context.h, particles, context.neighbors, out)
    }
}
