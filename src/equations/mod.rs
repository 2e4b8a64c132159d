//! The acoustic equations: rates of change of the fields from particles and neighbours.
//!
//! An [`AcousticEquations`] is two [`PairEquation`]s, one per rate, that the
//! [`PairEngine`](crate::PairEngine) runs separately so that a symplectic integrator can
//! interleave them:
//!
//! - [`Continuity`]: the density rate $d(\delta\rho_i)/dt$,
//! - [`Momentum`]: the velocity rate $d\mathbf u_i/dt$,
//!
//! plus the equation of state $p(\delta\rho)$. [`LinearAcoustics`] is the paper's
//! eqs (10)-(12); [`CorrectedAcoustics`] adds the kernel gradient correction;
//! [`AdjointCorrectedAcoustics`] pairs the corrected gradient with its adjoint
//! divergence, so that the scheme conserves energy with every boundary;
//! [`MediaAcoustics`] carries several media, set by region, across interfaces.

mod adjoint_corrected;
mod corrected_acoustics;
mod linear_acoustics;
mod media;
mod operators;

pub use adjoint_corrected::AdjointCorrectedAcoustics;
pub use corrected_acoustics::{CorrectedAcoustics, CorrectedSum};
pub use linear_acoustics::{LinearAcoustics, Linearisation};
pub use media::{MediaAcoustics, Medium, MAX_MEDIA};
pub use operators::Operators;

/// Which fields of its neighbours a rate evaluation reads
/// ([`AcousticEquations::density_rate_reads`], [`AcousticEquations::velocity_rate_reads`]):
/// the halo of a distributed run carries only these before that evaluation.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct HaloFields {
    /// The density perturbation (and with it the pressure and, in the paper's
    /// linearisation, the density).
    pub drho: bool,
    /// The velocity.
    pub u: bool,
}

impl HaloFields {
    /// Both fields.
    pub const BOTH: Self = Self {
        drho: true,
        u: true,
    };

    /// Both fields where either is read.
    pub fn or(self, other: Self) -> Self {
        Self {
            drho: self.drho || other.drho,
            u: self.u || other.u,
        }
    }
}

use crate::engine::{Continuity, GeometryContext, Momentum, PairEquation};
use crate::error::Result;
use crate::kernel::Kernel;
use crate::neighbor::Domain;
use crate::particles::Particles;
use crate::scalar::Real;

/// A set of acoustic equations: the continuity and momentum rates as pair equations,
/// and the equation of state.
///
/// An implementation gives the two [`PairEquation`]s (for [`Continuity`] with rate `T`,
/// for [`Momentum`] with rate `[T; D]`) and [`pressure`](Self::pressure); the
/// [`PairEngine`](crate::PairEngine) evaluates them, and the simulation driver runs
/// them with every gradient storage, SIMD copy and the `parallel` feature. See
/// [`PairEquation`] for a user-defined set written outside the crate.
///
/// # Example: the rates of a two-particle system
///
/// ```
/// use sph_acoustics::*;
///
/// let eq = LinearAcoustics::new(1.0_f64, 340.0)?;
/// assert_eq!(AcousticEquations::<f64, 1>::pressure(&eq, 1e-3), 340.0 * 340.0 * 1e-3);
///
/// let mut particles = Particles::<f64, 1>::at_rest(vec![[0.0], [0.1]], 0.1, vec![Role::Fluid; 2])?;
/// particles.fields_mut().u[1] = [0.01]; // particle 1 moves away from particle 0
/// let mut neighbors = NeighborList::new();
/// AllPairs.find(particles.x(), 0.26, &mut neighbors);
/// let mut pairs = PairList::new();
/// pairs.build(&neighbors, particles.role());
/// pairs.update_gradients(&CubicSpline, 0.13, &Open, particles.x());
/// let context = PairContext { kernel: &CubicSpline, h: 0.13, neighbors: &neighbors, pairs: &pairs };
/// let mut rate = vec![0.0; 2];
/// PairEngine::new().density_rate(&eq, &context, &particles, &mut rate);
/// // The two particles separate: both densities fall, at the same rate.
/// assert!(rate[0] < 0.0 && (rate[0] - rate[1]).abs() < 1e-15);
/// # Ok::<(), sph_acoustics::Error>(())
/// ```
pub trait AcousticEquations<T: Real, const D: usize>:
    PairEquation<T, D, Continuity, Rate = T> + PairEquation<T, D, Momentum, Rate = [T; D]>
{
    /// Acoustic pressure `p` (Pa) of a density perturbation `drho` (kg/m^D).
    fn pressure(&self, drho: T) -> T;

    /// Whether particles move with their velocity (`dx/dt = u`). Strictly linear
    /// acoustics keeps them fixed.
    fn advects(&self) -> bool {
        true
    }

    /// Whether the rates hold in a periodic box. The engine measures every pair's
    /// separation in the simulation's [`Domain`], so the default is
    /// `true`; equations that place partners in open space (mirror images) say `false`,
    /// and the simulation builder then refuses a periodic box.
    fn supports_periodic(&self) -> bool {
        true
    }

    /// Checks the equations against the scene they will run on: the particles, the
    /// support radius (m) of the kernel actually used and the time step `dt` (s). The
    /// simulation builder calls it with the final kernel and time step; the default
    /// accepts every scene. [`MirrorWalls`](crate::MirrorWalls) refuses particles within
    /// the support of two walls that are not perpendicular, [`Sponge`](crate::Sponge) a
    /// `dt` above `1 / sigma_max`.
    fn check_scene(&self, particles: &Particles<T, D>, support: T, dt: T) -> Result<()> {
        let _ = (particles, support, dt);
        Ok(())
    }

    /// Recomputes what the equations keep per particle that depends on the positions
    /// only (the correction matrices of [`AdjointCorrectedAcoustics`]). The simulation
    /// calls it after the neighbour list and pair gradients are brought up to the
    /// positions: once for fixed particles, after every move for moving ones. The
    /// default keeps nothing.
    fn update_geometry<K: Kernel<T, D>, B: Domain<T, D>>(
        &mut self,
        context: &GeometryContext<'_, T, D, K, B>,
    ) {
        let _ = context;
    }

    /// Whether [`update_geometry`](Self::update_geometry) keeps something per particle
    /// (the correction matrices of [`AdjointCorrectedAcoustics`]): such equations see
    /// the geometry of their latest update only, so moving walls, whose images change
    /// between updates, are refused over them. The default keeps nothing.
    fn keeps_geometry(&self) -> bool {
        false
    }

    /// How many neighbour-search radii a particle's rates reach: 1 when a row reads
    /// only its neighbours' fields (the default), 2 when it also reads what each
    /// neighbour computed from its own neighbours (the correction matrices of
    /// [`AdjointCorrectedAcoustics`]). A distributed run's halo is this deep
    /// ([`distributed`](crate::distributed)).
    fn halo_depth(&self) -> usize {
        1
    }

    /// The neighbours' fields the density rate reads (what a distributed run's halo
    /// exchange sends before it); the default is both, which is always safe.
    fn density_rate_reads(&self) -> HaloFields {
        HaloFields::BOTH
    }

    /// The neighbours' fields the velocity rate reads (as
    /// [`density_rate_reads`](Self::density_rate_reads)); the default is both.
    fn velocity_rate_reads(&self) -> HaloFields {
        HaloFields::BOTH
    }

    /// Tells time-dependent equations (a moving wall, a moving source) when the next
    /// rates are for: `Some(t)` (s) before every rate evaluation of a run, `None`
    /// before a linearisation about rest (the builder's stability estimate and
    /// [`Simulation::estimate_max_frequency`](crate::Simulation::estimate_max_frequency)),
    /// where forcing terms must vanish and moving boundaries stay where they were last
    /// put. Equations start in the `None` state. The default has nothing that depends
    /// on time.
    fn set_time(&mut self, t: Option<T>) {
        let _ = t;
    }

    /// What makes these equations' answer on the current particles unreliable without
    /// making it invalid, from the latest geometry update
    /// ([`Simulation::warnings`](crate::Simulation::warnings)); the default has none.
    fn warnings(&self) -> Vec<crate::stability::Warning> {
        Vec::new()
    }
}
