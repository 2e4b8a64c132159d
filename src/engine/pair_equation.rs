//! What an equation tells the pair engine: per-particle values, one pair's terms, and
//! each row's finish.

use crate::kernel::Kernel;
use crate::neighbor::NeighborList;
use crate::particles::Particles;
use crate::scalar::Real;

/// Marks the continuity equation's loop, which gives `d(drho)/dt` (kg m^-D s^-1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Continuity;

/// Marks the momentum equation's loop, which gives `du/dt` (m/s^2).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Momentum;

/// One particle's state as [`PairEquation::initialize`] and [`PairEquation::finish`]
/// see it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ParticleState<T, const D: usize> {
    /// Position (m).
    pub x: [T; D],
    /// Velocity (m/s).
    pub u: [T; D],
    /// Density perturbation (kg/m^D).
    pub drho: T,
    /// Mass (kg, per unit cross-section in 1D, per unit depth in 2D).
    pub mass: T,
    /// The particle's index in the simulation (for mirror images: the index of the
    /// particle imaged), for equations that keep per-particle geometry
    /// ([`AcousticEquations::update_geometry`](crate::AcousticEquations::update_geometry)).
    pub index: usize,
}

/// The geometry of one pair `(i, j)`: the separation and the kernel gradient at `i`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pair<T, const D: usize> {
    /// $\mathbf x_{ij} = \mathbf x_i - \mathbf x_j$ (m), measured in the simulation's
    /// domain (minimum image in a periodic box).
    pub xij: [T; D],
    /// $\nabla_i W_{ij}$ (m^-(D+1)); $\nabla_j W_{ji} = -\nabla_i W_{ij}$.
    pub grad: [T; D],
}

/// What [`PairEquation::add_images`] may read: the kernel, `h` (m), the particles and the
/// full neighbour list (a Verlet list: a superset of the pairs within the support).
#[derive(Debug)]
pub struct RowContext<'a, T, const D: usize, K> {
    /// The kernel.
    pub kernel: &'a K,
    /// Smoothing length (m).
    pub h: T,
    /// The particles.
    pub particles: &'a Particles<T, D>,
    /// Every particle's neighbours, both directions.
    pub neighbors: &'a NeighborList,
}

/// One rate of an SPH equation, written as the pair engine runs it: `initialize` every
/// particle, visit every pair once, `finish` every fluid row. The marker `R`
/// ([`Continuity`] or [`Momentum`]) says which rate; an equation set implements both
/// (see [`AcousticEquations`](crate::AcousticEquations)).
///
/// The engine ([`PairEngine`](crate::PairEngine)) evaluates
///
/// $$ S_i = \sum_{j} \text{terms of pair } (i, j), \qquad \text{rate}_i = \text{finish}(i, S_i) $$
///
/// in three passes:
///
/// 1. **initialize**: `values[k] = initialize(state_k)` for every particle, driven ones
///    too (they are the partners of fluid rows). The values must depend on the
///    particle's own state only.
/// 2. **pair loop**: for every pair `(i, j)` of the half list (`j > i`, each pair once,
///    pairs of two driven particles left out) `pair(geometry, values_i, values_j,
///    S_i, S_j)` adds the pair's terms to both rows' sums. Row `i` receives its terms in
///    ascending `j`.
/// 3. **finish**: for every fluid particle, `rate_i = finish(state_i, S_i)` (after the
///    terms of [`add_images`](Self::add_images)); driven rows are zero.
///
/// Inside `pair` an equation may read the two values and the geometry and update the two
/// sums; it must not depend on the order of the pairs beyond rounding, keep state of its
/// own, or touch other particles. That is what lets one engine run every equation with
/// stored or evaluated gradients, in AVX-512/AVX2 copies and in parallel blocks, at the
/// same speed as a loop written by hand for it.
///
/// # Example: a damped linear acoustics, from outside the crate
///
/// Linear acoustics with a volume damping `-gamma drho` and `-gamma u`: the pair terms
/// are those of [`LinearAcoustics`](crate::LinearAcoustics), the damping goes into
/// `finish`.
///
/// ```
/// use sph_acoustics::*;
///
/// #[derive(Clone, Copy)]
/// struct Damped { inner: LinearAcoustics<f64>, gamma: f64 }
///
/// impl PairEquation<f64, 2, Continuity> for Damped {
///     type Values = <LinearAcoustics<f64> as PairEquation<f64, 2, Continuity>>::Values;
///     type Sum = <LinearAcoustics<f64> as PairEquation<f64, 2, Continuity>>::Sum;
///     type Rate = f64;
///     fn initialize(&self, p: &ParticleState<f64, 2>) -> Self::Values {
///         PairEquation::<f64, 2, Continuity>::initialize(&self.inner, p)
///     }
///     fn empty_sum(&self) -> Self::Sum {
///         PairEquation::<f64, 2, Continuity>::empty_sum(&self.inner)
///     }
///     #[inline(always)]
///     fn pair(&self, pair: &Pair<f64, 2>, a: &Self::Values, b: &Self::Values,
///             sum_a: &mut Self::Sum, sum_b: &mut Self::Sum) {
///         PairEquation::<f64, 2, Continuity>::pair(&self.inner, pair, a, b, sum_a, sum_b)
///     }
///     fn finish(&self, p: &ParticleState<f64, 2>, sum: Self::Sum) -> f64 {
///         PairEquation::<f64, 2, Continuity>::finish(&self.inner, p, sum) - self.gamma * p.drho
///     }
/// }
///
/// impl PairEquation<f64, 2, Momentum> for Damped {
///     type Values = <LinearAcoustics<f64> as PairEquation<f64, 2, Momentum>>::Values;
///     type Sum = [f64; 2];
///     type Rate = [f64; 2];
///     fn initialize(&self, p: &ParticleState<f64, 2>) -> Self::Values {
///         PairEquation::<f64, 2, Momentum>::initialize(&self.inner, p)
///     }
///     fn empty_sum(&self) -> [f64; 2] {
///         [0.0; 2]
///     }
///     #[inline(always)]
///     fn pair(&self, pair: &Pair<f64, 2>, a: &Self::Values, b: &Self::Values,
///             sum_a: &mut [f64; 2], sum_b: &mut [f64; 2]) {
///         PairEquation::<f64, 2, Momentum>::pair(&self.inner, pair, a, b, sum_a, sum_b)
///     }
///     fn finish(&self, p: &ParticleState<f64, 2>, sum: [f64; 2]) -> [f64; 2] {
///         let a = PairEquation::<f64, 2, Momentum>::finish(&self.inner, p, sum);
///         [a[0] - self.gamma * p.u[0], a[1] - self.gamma * p.u[1]]
///     }
/// }
///
/// impl AcousticEquations<f64, 2> for Damped {
///     fn pressure(&self, drho: f64) -> f64 {
///         AcousticEquations::<f64, 2>::pressure(&self.inner, drho)
///     }
/// }
///
/// // A uniform overpressure in a periodic box: no pair term acts, the damping decays it.
/// let (side, dx) = (20, 0.01);
/// let x: Vec<[f64; 2]> = (0..side * side)
///     .map(|k| [(k % side) as f64 * dx, (k / side) as f64 * dx])
///     .collect();
/// let mut particles = Particles::at_rest(x, 1.2 * dx * dx, vec![Role::Fluid; side * side])?;
/// particles.fields_mut().drho.fill(1e-3);
/// let inner = LinearAcoustics::new(1.2, 343.0)?.with_linearisation(Linearisation::Strict);
/// let length = side as f64 * dx;
/// let h = 1.3 * dx;
/// let mut sim = SimulationBuilder::new(particles, Damped { inner, gamma: 50.0 }, NoSource, h, 0.2 * h / 343.0)
///     .domain(PeriodicBox::new([0.0; 2], [length; 2], [true; 2])?)
///     .build()?;
/// sim.run(2e-3)?;
/// let decay = sim.particles().drho()[0] / 1e-3;
/// assert!((decay - (-50.0 * sim.t()).exp()).abs() < 1e-3);
/// # Ok::<(), sph_acoustics::Error>(())
/// ```
pub trait PairEquation<T: Real, const D: usize, R>: Sync {
    /// What the pair loop reads of each particle (computed once per evaluation).
    type Values: Copy + Send + Sync;
    /// What each row sums over its pairs.
    type Sum: Copy + Send + Sync;
    /// The rate of one particle: `T` for [`Continuity`], `[T; D]` for [`Momentum`].
    type Rate: Copy + Send + Sync;

    /// The values the pair loop reads of a particle in state `particle`.
    fn initialize(&self, particle: &ParticleState<T, D>) -> Self::Values;

    /// The sum of a row with no pairs.
    fn empty_sum(&self) -> Self::Sum;

    /// Adds the terms of pair `(i, j)` to row `i`'s sum `sum_i` and row `j`'s sum
    /// `sum_j`, from the particles' values `a` (of `i`) and `b` (of `j`) and the pair's
    /// geometry (separation `x_i - x_j`, gradient $\nabla_i W_{ij}$). Called once per
    /// pair; mark it `#[inline(always)]`.
    fn pair(
        &self,
        pair: &Pair<T, D>,
        a: &Self::Values,
        b: &Self::Values,
        sum_i: &mut Self::Sum,
        sum_j: &mut Self::Sum,
    );

    /// The rate of a fluid particle in state `particle` from its row's sum.
    fn finish(&self, particle: &ParticleState<T, D>, sum: Self::Sum) -> Self::Rate;

    /// The values of a mirror image of a particle, for wall wrappers such as
    /// [`MirrorWalls`](crate::MirrorWalls): `image` is the image's state (position,
    /// velocity and density perturbation as the wall mirrors them, the index of the
    /// particle imaged), `original` the particle's own state, and `reflect` the wall's
    /// linear map of velocities (`image.u == reflect(original.u)`). The default,
    /// `initialize(image)`, is right for values that depend on the state pointwise; values
    /// that apply per-particle geometry to a velocity (a correction matrix `L_j u_j`) must
    /// mirror the product instead, `reflect(L_j u_j)`, since the image's own matrix is the
    /// mirrored one.
    #[inline(always)]
    fn image_values(
        &self,
        image: &ParticleState<T, D>,
        original: &ParticleState<T, D>,
        reflect: &dyn Fn([T; D]) -> [T; D],
    ) -> Self::Values {
        let _ = (original, reflect);
        self.initialize(image)
    }

    /// Whether the equation adds terms of partners that are not particles
    /// ([`add_images`](Self::add_images)); the engine skips that pass when `false` (the
    /// default).
    #[inline(always)]
    fn has_images(&self) -> bool {
        false
    }

    /// Adds to fluid row `i`'s sum, after the pair loop and before `finish`, the terms of
    /// partners the equation invents (the mirror images of a wall), with `values` the
    /// row's own; returns the number of such terms. The default adds none.
    #[inline(always)]
    fn add_images<K: Kernel<T, D>>(
        &self,
        context: &RowContext<'_, T, D, K>,
        i: usize,
        values: &Self::Values,
        sum: &mut Self::Sum,
    ) -> u64 {
        let _ = (context, i, values, sum);
        0
    }
}
