//! The simulation driver: a scene's parts assembled, advanced to an end time.
//!
//! [`Simulation`] owns the particles, the kernel, the neighbour search and its list, the
//! equations, the integrator and the source. [`Simulation::run_with`] advances it to an
//! end time, calls an observer after every step (for output, probes or progress: the
//! library itself never prints) and returns [`RunStats`].
//!
//! The neighbour list is a Verlet list: it is built with radius `support + skin` and
//! rebuilt only when some particle has moved more than `skin / 2` since the last build,
//! so it always contains every pair within the support. A scene whose particles do not
//! move builds it once.
//!
//! The rates are evaluated by the [`PairEngine`] from a half list ([`PairList`]): each
//! interacting pair once, with its kernel gradient computed once per change of
//! positions, and each equation's per-particle values in buffers the engine owns, so no
//! step allocates. Pairs of two driven particles are left out.
//!
//! Driven particles are prescribed in two groups. Those that some fluid particle's
//! neighbour list names (the only ones a rate can read until the next list build; in
//! the paper's pipe 6 of 250) are driven whenever the integrator asks for the fields the
//! rates read ([`AcousticSystem::drive_interacting`]). The others are driven only when
//! the integrator needs every driven particle, that is for the velocity that moves them
//! ([`AcousticSystem::drive`], once per step in a scene that advects particles and never
//! in one that does not), and are brought up to the current time before anyone can read
//! them: before every observer call and every check of the fields, at the end of a run
//! and in [`Simulation::with_particles_mut`]. Their fields are a pure function of their
//! position and the time, so what a user reads is bitwise what driving every particle
//! at every call gives. In the paper's pipe a step evaluates the source 250 + 6 times
//! instead of 500: the quiet particles' positions need their velocity at every half
//! step, whoever reads them (trimming, [`Trim`], leaves them out altogether).

use core::ops::ControlFlow;
use std::time::{Duration, Instant};

use crate::distributed::Reduce;
use crate::engine::{GeometryContext, PairContext, PairEngine};
use crate::equations::{AcousticEquations, LinearAcoustics};
use crate::error::{positive, Error, Result};
use crate::integrator::{AcousticSystem, Integrator, LeapFrog};
use crate::kernel::{CubicSpline, Kernel};
use crate::neighbor::{
    AllPairs, Domain, GradientStorage, NeighborList, NeighborSearch, Open, PairList,
};
use crate::particles::{Particles, Role};
use crate::scalar::{norm_squared, sub, Real};
use crate::source::{PlaneWave, Source};
use crate::stability::guard::{check_pairs, choose_dt, GrowthGuard, Safety};
use crate::stability::{StabilityCheck, StabilityLimit};
use crate::trim::Trim;

/// Particles per block of the skin test: small enough to stay in cache between the drift
/// and the test, large enough to vectorise.
const MOVE_BLOCK: usize = 256;

/// Whether some particle of `x` is farther than `sqrt(limit)` from its position `x0`
/// at the last build (no early exit, so that it vectorises).
#[inline(always)]
fn moved_past<T: Real, const D: usize>(x: &[[T; D]], x0: &[[T; D]], limit: T) -> bool {
    x.iter().zip(x0).fold(false, |far, (x, x0)| {
        far | (norm_squared(&sub(x, x0)) > limit)
    })
}

/// `block` (drift and skin test) over blocks of [`MOVE_BLOCK`] particles, in order:
/// whether some block reports a particle past the limit.
#[inline(always)]
fn drift_serial<T, const D: usize>(
    x: &mut [[T; D]],
    u: &[[T; D]],
    x0: &[[T; D]],
    block: impl Fn(&mut [[T; D]], &[[T; D]], &[[T; D]]) -> bool,
) -> bool {
    let mut moved_too_far = false;
    for ((x, u), x0) in x
        .chunks_mut(MOVE_BLOCK)
        .zip(u.chunks(MOVE_BLOCK))
        .zip(x0.chunks(MOVE_BLOCK))
    {
        moved_too_far |= block(x, u, x0);
    }
    moved_too_far
}

/// The most steps one run may take unless the builder says otherwise
/// ([`SimulationBuilder::max_steps`]): ten million, hours of a small scene's steps.
pub const DEFAULT_MAX_STEPS: u64 = 10_000_000;

/// The most work one run may do unless the builder says otherwise
/// ([`SimulationBuilder::max_pair_steps`]): 10^10 neighbour-list entries times steps,
/// about 10 s of a 1D scene's and 50 s of a 3D scene's work on one core of a 2-core
/// laptop-class machine (1-5 ns an entry and step).
pub const DEFAULT_MAX_PAIR_STEPS: f64 = 1e10;

/// Refuses a NaN or non-positive work limit (`f64::INFINITY` lifts it).
fn check_max_pair_steps(pair_steps: f64) -> Result<()> {
    if pair_steps.is_nan() || pair_steps <= 0.0 {
        return Err(Error::InvalidParameter {
            name: "max_pair_steps",
            value: pair_steps,
            reason: "must be positive (f64::INFINITY lifts the limit)",
        });
    }
    Ok(())
}

/// What a run did and what it cost.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RunStats {
    /// Time steps taken.
    pub steps: u64,
    /// Particles in the scene (all roles; in a distributed run, over all ranks, each
    /// counted once by its owner).
    pub particles: usize,
    /// Particles integrated in time ([`Role::Fluid`]; over all ranks).
    pub fluid_particles: usize,
    /// The ranks that ran it (1 for one process; see
    /// [`distributed`](crate::distributed)).
    pub ranks: usize,
    /// Pair interactions evaluated (neighbour-list entries visited by the rate loops).
    pub interactions: u64,
    /// Neighbour-list builds during the run.
    pub neighbor_builds: u64,
    /// The time step used (s): the requested one, shortened so that whole steps reach
    /// the end time.
    pub dt: f64,
    /// Simulated time at the end of the run (s).
    pub t_end: f64,
    /// Wall-clock time of the run.
    pub wall_time: Duration,
}

impl RunStats {
    /// Wall-clock time in seconds.
    pub fn wall_s(&self) -> f64 {
        self.wall_time.as_secs_f64()
    }
}

/// What the observer sees after each step: the state, and what it takes to interpolate
/// it (the kernel, `h` and the equation of state), so that an observer can record
/// [`Probes`](crate::Probes) from the view alone ([`Probes::record_view`](crate::Probes::record_view)).
pub struct StepView<'a, T, const D: usize> {
    /// Steps completed in this run ([`Simulation::view`]: since the build).
    pub step: u64,
    /// Simulated time (s).
    pub t: T,
    /// The particles at time `t`.
    pub particles: &'a Particles<T, D>,
    /// Smoothing length (m).
    pub h: T,
    /// The simulation's kernel.
    pub kernel: &'a dyn Kernel<T, D>,
    /// The equation of state: pressure (Pa) of a density perturbation (kg/m^D).
    pub pressure: &'a (dyn Fn(T) -> T + Sync),
}

impl<T: Real, const D: usize> core::fmt::Debug for StepView<'_, T, D> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("StepView")
            .field("step", &self.step)
            .field("t", &self.t)
            .field("particles", &self.particles.len())
            .field("h", &self.h)
            .finish_non_exhaustive()
    }
}

/// One rate of an `SphSystem` into `out`: the halo refreshed with the fields the rate
/// reads, the engine's first part (values and the pairs of `pairs`), then the pairs with
/// a halo particle and every row's finish. When overlapping, the first part runs while
/// the halo travels.
macro_rules! system_rate {
    ($system:ident, $out:ident, $reads:ident, $begin:ident, $end:ident) => {{
        let fields = $system.equations.$reads();
        let overlapping = $system.overlapping();
        if !overlapping {
            $system.refresh_halo(fields);
        }
        $system.update_gradients();
        let Self {
            particles,
            kernel,
            h,
            domain,
            neighbors,
            pairs,
            outer,
            halo,
            overlap,
            engine,
            equations,
            ..
        } = $system;
        let context = PairContext {
            kernel: &*kernel,
            h: *h,
            neighbors: &*neighbors,
            pairs: &*pairs,
        };
        match domain.distribution().filter(|_| overlapping) {
            Some(distribution) => {
                distribution.refresh_while(particles, fields, false, &mut |local| {
                    engine.$begin(&*equations, &context, local)
                })
            }
            None => engine.$begin(&*equations, &context, particles),
        }
        let outer = overlap.then_some((&*outer, &halo[..]));
        engine.$end(&*equations, &context, outer, particles, $out)
    }};
}

/// The physical part of a simulation: what the integrator sees through [`AcousticSystem`].
#[derive(Debug, Clone)]
struct SphSystem<T, const D: usize, K, N, E, S, B>
where
    T: Real,
    E: AcousticEquations<T, D>,
{
    particles: Particles<T, D>,
    kernel: K,
    h: T,
    search: N,
    domain: B,
    neighbors: NeighborList,
    pairs: PairList<T, D>,
    /// Distributed runs with [`Distributed::overlap`](crate::distributed::Distributed::overlap):
    /// the pairs with a halo particle, kept apart from `pairs` (empty otherwise).
    outer: PairList<T, D>,
    /// Whether `pairs` and `outer` are split so.
    overlap: bool,
    /// With `overlap`: the halo particles, whose values the rates form again once the
    /// halo has arrived.
    halo: Vec<u32>,
    gradients_valid: bool,
    engine: PairEngine<T, D, E>,
    skin: T,
    x_at_build: Vec<[T; D]>,
    builds: u64,
    /// Set by `drift` and `positions_changed`: whether the current step moved the
    /// particles (checked by the driver when the equations advect).
    moved: bool,
    /// Driven particles that some fluid particle's neighbour list names: those a rate
    /// can read.
    driven_interacting: Vec<u32>,
    /// The other driven particles.
    driven_quiet: Vec<u32>,
    /// The time of the latest drive; `driven_quiet` may be behind it when set.
    quiet_behind: Option<T>,
    /// Distributed runs: whether the halo is refreshed before every rate evaluation
    /// (off while the builder estimates the stability limit on each rank's part).
    live_halo: bool,
    /// Distributed runs: whether the particles moved since the halo's last refresh.
    halo_moved: bool,
    equations: E,
    source: S,
}

impl<T, const D: usize, K, N, E, S, B> SphSystem<T, D, K, N, E, S, B>
where
    T: Real,
    E: AcousticEquations<T, D>,
    K: Kernel<T, D>,
    N: NeighborSearch<T, D>,
    B: Domain<T, D>,
{
    fn rebuild_neighbors(&mut self) {
        let radius = self.kernel.support_radius(self.h) + self.skin;
        self.search.find_in(
            &self.domain,
            self.particles.x(),
            radius,
            &mut self.neighbors,
        );
        if self.overlap {
            self.pairs
                .build_split(&mut self.outer, &self.neighbors, self.particles.role());
            let role = self.particles.role();
            self.halo.clear();
            self.halo
                .extend((0..role.len() as u32).filter(|&i| role[i as usize] == Role::Halo));
        } else {
            self.pairs.build(&self.neighbors, self.particles.role());
        }
        self.split_driven();
        self.gradients_valid = false;
        self.x_at_build.clear();
        self.x_at_build.extend_from_slice(self.particles.x());
        self.builds += 1;
    }

    /// Sorts the driven particles into those a fluid particle's list names and the rest.
    fn split_driven(&mut self) {
        let role = self.particles.role();
        let mut named = core::mem::take(&mut self.driven_interacting);
        named.clear();
        named.resize(role.len(), 0);
        for i in (0..role.len()).filter(|&i| role[i] == Role::Fluid) {
            for &j in self.neighbors.neighbors(i) {
                named[j as usize] = 1;
            }
        }
        self.driven_quiet.clear();
        let mut kept = 0;
        for i in 0..role.len() {
            if role[i] == Role::Driven {
                if named[i] == 1 {
                    named[kept] = i as u32;
                    kept += 1;
                } else {
                    self.driven_quiet.push(i as u32);
                }
            }
        }
        named.truncate(kept);
        self.driven_interacting = named;
    }

    /// Prescribes the driven particles `which` at time `t`.
    fn drive_some(particles: &mut Particles<T, D>, source: &S, which: &[u32], t: T)
    where
        S: Source<T, D>,
    {
        let fields = particles.fields_mut();
        for &i in which {
            let i = i as usize;
            let (drho, u) = source.fields(&fields.x[i], t);
            fields.drho[i] = drho;
            fields.u[i] = u;
        }
    }

    /// Brings the driven particles no rate reads up to the time of the latest drive.
    fn catch_up(&mut self)
    where
        S: Source<T, D>,
    {
        if let Some(t) = self.quiet_behind.take() {
            Self::drive_some(&mut self.particles, &self.source, &self.driven_quiet, t);
        }
    }

    /// Each fluid particle's distance (m) to its nearest neighbour (infinite for a
    /// driven particle or one without neighbours).
    fn nearest_distances(&self) -> Vec<f64> {
        let x = self.particles.x();
        let role = self.particles.role();
        (0..x.len())
            .map(|i| {
                if role[i] != Role::Fluid {
                    return f64::INFINITY;
                }
                self.neighbors
                    .neighbors(i)
                    .iter()
                    .map(|&j| norm_squared(&self.domain.xij(&x[i], &x[j as usize])).as_f64())
                    .fold(f64::INFINITY, f64::min)
                    .sqrt()
            })
            .collect()
    }

    /// The squared displacement since the last build beyond which the list is rebuilt:
    /// `(skin / 2)^2`.
    fn rebuild_limit(&self) -> T {
        let half_skin = self.skin * T::of(0.5);
        half_skin * half_skin
    }

    /// Brings the pair gradients up to the current positions.
    fn update_gradients(&mut self) {
        if !self.gradients_valid {
            self.pairs
                .update_gradients(&self.kernel, self.h, &self.domain, self.particles.x());
            if self.overlap {
                self.outer
                    .update_gradients(&self.kernel, self.h, &self.domain, self.particles.x());
            }
            self.equations.update_geometry(&GeometryContext {
                kernel: &self.kernel,
                h: self.h,
                domain: &self.domain,
                particles: &self.particles,
                neighbors: &self.neighbors,
                images: None,
            });
            self.gradients_valid = true;
        }
    }

    /// Whether the next rate evaluation sums the pairs without a halo particle while
    /// the halo travels: a live halo split apart, whose positions need not travel.
    fn overlapping(&self) -> bool {
        self.overlap && self.live_halo && !self.halo_moved
    }

    /// Distributed runs: brings the halo's `fields` to the owners' (and the positions,
    /// when the particles moved since the last refresh).
    fn refresh_halo(&mut self, fields: crate::equations::HaloFields) {
        if !self.live_halo {
            return;
        }
        let positions = self.halo_moved;
        if let Some(distribution) = self.domain.distribution() {
            distribution.refresh(&mut self.particles, fields, positions);
        }
        if positions {
            self.halo_moved = false;
            self.gradients_valid = false;
        }
    }
}

impl<T, const D: usize, K, N, E, S, B> AcousticSystem<T, D> for SphSystem<T, D, K, N, E, S, B>
where
    T: Real,
    K: Kernel<T, D>,
    N: NeighborSearch<T, D>,
    E: AcousticEquations<T, D>,
    S: Source<T, D>,
    B: Domain<T, D>,
{
    fn particles(&self) -> &Particles<T, D> {
        &self.particles
    }

    fn particles_mut(&mut self) -> &mut Particles<T, D> {
        &mut self.particles
    }

    fn drive(&mut self, t: T) {
        self.equations.set_time(Some(t));
        Self::drive_some(
            &mut self.particles,
            &self.source,
            &self.driven_interacting,
            t,
        );
        Self::drive_some(&mut self.particles, &self.source, &self.driven_quiet, t);
        self.quiet_behind = None;
    }

    fn drive_interacting(&mut self, t: T) {
        self.equations.set_time(Some(t));
        Self::drive_some(
            &mut self.particles,
            &self.source,
            &self.driven_interacting,
            t,
        );
        if !self.driven_quiet.is_empty() {
            self.quiet_behind = Some(t);
        }
    }

    fn advects(&self) -> bool {
        self.equations.advects()
    }

    fn positions_changed(&mut self) {
        self.moved = true;
        self.halo_moved = true;
        let limit = self.rebuild_limit();
        // Blocks without an early exit inside, so that the comparison vectorises.
        let moved_too_far = self
            .particles
            .x()
            .chunks(MOVE_BLOCK)
            .zip(self.x_at_build.chunks(MOVE_BLOCK))
            .any(|(x, x0)| moved_past(x, x0, limit));
        self.gradients_valid = false;
        if moved_too_far {
            self.rebuild_neighbors();
        }
    }

    /// The drift and the skin test in one pass.
    fn drift(&mut self, dt: T) {
        self.moved = true;
        self.halo_moved = true;
        let limit = self.rebuild_limit();
        let fields = self.particles.fields_mut();
        let block = |x: &mut [[T; D]], u: &[[T; D]], x0: &[[T; D]]| {
            for (x, u) in x.iter_mut().zip(u) {
                for k in 0..D {
                    x[k] = x[k] + dt * u[k];
                }
            }
            moved_past(x, x0, limit)
        };
        #[cfg(feature = "parallel")]
        let moved_too_far = if fields.x.len() >= crate::integrator::PARALLEL_MIN_PARTICLES {
            use rayon::prelude::*;
            // An `or` over the blocks: the same answer in any order.
            fields
                .x
                .par_chunks_mut(MOVE_BLOCK)
                .zip(fields.u.par_chunks(MOVE_BLOCK))
                .zip(self.x_at_build.par_chunks(MOVE_BLOCK))
                .map(|((x, u), x0)| block(x, u, x0))
                .reduce(|| false, |a, b| a | b)
        } else {
            drift_serial(fields.x, fields.u, &self.x_at_build, block)
        };
        #[cfg(not(feature = "parallel"))]
        let moved_too_far = drift_serial(fields.x, fields.u, &self.x_at_build, block);
        self.gradients_valid = false;
        if moved_too_far {
            self.rebuild_neighbors();
        }
    }

    fn density_rate(&mut self, out: &mut [T]) -> u64 {
        system_rate!(
            self,
            out,
            density_rate_reads,
            begin_density_rate,
            end_density_rate
        )
    }

    fn velocity_rate(&mut self, out: &mut [[T; D]]) -> u64 {
        system_rate!(
            self,
            out,
            velocity_rate_reads,
            begin_velocity_rate,
            end_velocity_rate
        )
    }
}

/// A scene ready to run: particles, kernel `K`, neighbour search `N`, equations `E`,
/// integrator `I`, source `S` and domain `B` ([`Open`] space unless a periodic box is
/// given), with smoothing length `h` (m) and time step `dt` (s).
///
/// Build one with [`SimulationBuilder`] (or a scene such as [`Pipe1d`](crate::Pipe1d)).
#[derive(Debug, Clone)]
pub struct Simulation<
    T,
    const D: usize,
    K = CubicSpline,
    N = AllPairs,
    E = LinearAcoustics<T>,
    I = LeapFrog<T, D>,
    S = PlaneWave<T, D>,
    B = Open,
> where
    T: Real,
    E: AcousticEquations<T, D>,
{
    system: SphSystem<T, D, K, N, E, S, B>,
    integrator: I,
    original_indices: Vec<usize>,
    valid_until: Option<T>,
    t: T,
    dt: T,
    steps: u64,
    check_interval: u64,
    max_steps: u64,
    max_pair_steps: f64,
    limit: Option<StabilityLimit>,
    growth: GrowthGuard,
    /// What the build found unreliable in the scene itself (the scalar's resolution of
    /// the coordinates).
    build_warnings: Vec<crate::stability::Warning>,
    /// Each fluid particle's nearest-neighbour distance (m) at the build, for the
    /// disorder of moving particles ([`Simulation::disorder`]); empty for fixed ones.
    nearest_at_build: Vec<f64>,
    /// Distributed runs of moving particles: how often the particles changed ranks.
    migrations: u64,
}

/// A [`Simulation`] of a lattice scene ([`LatticeScene::builder`](crate::LatticeScene::builder),
/// [`SceneParts::into_builder`](crate::SceneParts::into_builder)) with the default
/// kernel, search and integrator: equations `E`, source `S`, domain `B`.
pub type LatticeSimulation<T, const D: usize, E, S, B = Open> =
    Simulation<T, D, CubicSpline, AllPairs, E, LeapFrog<T, D>, S, B>;

/// Assembles a [`Simulation`]: particles, equations, source, `h` and `dt` are required;
/// the kernel, search and integrator default to [`CubicSpline`], [`AllPairs`] and
/// [`LeapFrog`].
///
/// ```
/// use sph_acoustics::*;
///
/// let dx = 0.1_f64;
/// let x: Vec<[f64; 1]> = (-20..200).map(|i| [i as f64 * dx]).collect();
/// let role = x.iter().map(|x| if x[0] < 0.0 { Role::Driven } else { Role::Fluid }).collect();
/// let particles = Particles::at_rest(x, 1.0 * dx, role).unwrap();
/// let h = 3.25 * dx;
/// let mut sim = SimulationBuilder::new(
///     particles,
///     LinearAcoustics::new(1.0, 340.0).unwrap(),
///     PlaneWave::new(50.0, 50.0, 340.0, 1.0, [1.0]).unwrap(),
///     h,
///     0.1 * h / 340.0,
/// )
/// .integrator(PredictorCorrector::new())
/// .build()
/// .unwrap();
/// let stats = sim.run(0.01).unwrap();
/// assert_eq!(stats.fluid_particles, 200);
/// assert!((sim.t() - 0.01).abs() < 1e-15);
/// ```
#[derive(Debug, Clone)]
pub struct SimulationBuilder<T, const D: usize, K, N, E, I, S, B = Open> {
    particles: Particles<T, D>,
    kernel: K,
    search: N,
    domain: B,
    equations: E,
    integrator: I,
    source: S,
    settings: BuilderSettings<T>,
}

/// The builder's settings that do not depend on its type parameters, so that the
/// methods that swap a part carry them over in one move.
#[derive(Debug, Clone)]
struct BuilderSettings<T> {
    h: T,
    dt: T,
    t0: T,
    skin: Option<T>,
    check_interval: u64,
    max_steps: u64,
    max_pair_steps: f64,
    safety: Safety,
    trim: Trim<T>,
    spatial_order: bool,
    gradient_storage: GradientStorage,
}

impl<T: Real, const D: usize, E, S>
    SimulationBuilder<T, D, CubicSpline, AllPairs, E, LeapFrog<T, D>, S>
{
    /// Starts a builder with the default kernel, search and integrator.
    pub fn new(particles: Particles<T, D>, equations: E, source: S, h: T, dt: T) -> Self {
        Self {
            particles,
            kernel: CubicSpline,
            search: AllPairs,
            domain: Open,
            equations,
            integrator: LeapFrog::new(),
            source,
            settings: BuilderSettings {
                h,
                dt,
                t0: T::zero(),
                skin: None,
                check_interval: 16,
                max_steps: DEFAULT_MAX_STEPS,
                max_pair_steps: DEFAULT_MAX_PAIR_STEPS,
                safety: Safety::default(),
                trim: Trim::none(),
                spatial_order: false,
                gradient_storage: GradientStorage::Auto,
            },
        }
    }
}

impl<T: Real, const D: usize, K, N, E, I, S, B> SimulationBuilder<T, D, K, N, E, I, S, B> {
    /// Uses another kernel.
    pub fn kernel<K2: Kernel<T, D>>(
        self,
        kernel: K2,
    ) -> SimulationBuilder<T, D, K2, N, E, I, S, B> {
        SimulationBuilder {
            particles: self.particles,
            kernel,
            search: self.search,
            domain: self.domain,
            equations: self.equations,
            integrator: self.integrator,
            source: self.source,
            settings: self.settings,
        }
    }

    /// Uses another neighbour search.
    pub fn search<N2: NeighborSearch<T, D>>(
        self,
        search: N2,
    ) -> SimulationBuilder<T, D, K, N2, E, I, S, B> {
        SimulationBuilder {
            particles: self.particles,
            kernel: self.kernel,
            search,
            domain: self.domain,
            equations: self.equations,
            integrator: self.integrator,
            source: self.source,
            settings: self.settings,
        }
    }

    /// Uses another integrator.
    pub fn integrator<I2: Integrator<T, D>>(
        self,
        integrator: I2,
    ) -> SimulationBuilder<T, D, K, N, E, I2, S, B> {
        SimulationBuilder {
            particles: self.particles,
            kernel: self.kernel,
            search: self.search,
            domain: self.domain,
            equations: self.equations,
            integrator,
            source: self.source,
            settings: self.settings,
        }
    }

    /// Measures separations in `domain`, for example a [`PeriodicBox`](crate::PeriodicBox)
    /// (the default is [`Open`] space). The search and the rates both use it; the
    /// search radius (support + skin) must stay below half of every periodic length.
    pub fn domain<B2: Domain<T, D>>(
        self,
        domain: B2,
    ) -> SimulationBuilder<T, D, K, N, E, I, S, B2> {
        self.map_domain(|_| domain)
    }

    /// The particles the simulation will be built from (on a rank of a scene generated
    /// per rank, its share only).
    pub fn particles(&self) -> &Particles<T, D> {
        &self.particles
    }

    /// The builder with its domain replaced by `f(domain)`: for example the domain made
    /// distributed with options,
    /// `.map_domain(|inner| Distributed::over(inner, comm).overlap(true))`.
    pub fn map_domain<B2: Domain<T, D>>(
        self,
        f: impl FnOnce(B) -> B2,
    ) -> SimulationBuilder<T, D, K, N, E, I, S, B2> {
        SimulationBuilder {
            particles: self.particles,
            kernel: self.kernel,
            search: self.search,
            domain: f(self.domain),
            equations: self.equations,
            integrator: self.integrator,
            source: self.source,
            settings: self.settings,
        }
    }

    /// Runs the scene over the ranks of `comm`: the current domain becomes a
    /// [`Distributed`](crate::distributed::Distributed) one with its default slabs
    /// (give [`map_domain`](Self::map_domain) or [`domain`](Self::domain) a
    /// `Distributed` to choose the axis, the margin, the memory limit or the overlap).
    /// Every rank builds the same scene; see
    /// [`distributed`](crate::distributed).
    pub fn distributed<C: crate::distributed::Communicator>(
        self,
        comm: C,
    ) -> SimulationBuilder<T, D, K, N, E, I, S, crate::distributed::Distributed<C, B>>
    where
        B: Domain<T, D>,
    {
        self.map_domain(|inner| crate::distributed::Distributed::over(inner, comm))
    }

    /// Verlet skin (m) added to the search radius; default `0.1 h`. Zero rebuilds the
    /// list after every move.
    pub fn skin(mut self, skin: T) -> Self {
        self.settings.skin = Some(skin);
        self
    }

    /// Leaves out the particles `trim` names when the simulation is built (default:
    /// none); [`Simulation::original_indices`] maps the kept particles to the input.
    pub fn trim(mut self, trim: Trim<T>) -> Self {
        self.settings.trim = trim;
        self
    }

    /// Sorts the particles into a cache-friendly order when the simulation is built
    /// ([`spatial_order`](crate::spatial_order) with cells of `h / 2`: neighbours in
    /// space become neighbours in memory); default off, since scenes built on a lattice
    /// already are. [`Simulation::original_indices`] maps the sorted particles to the
    /// input. Pays for particles given in an arbitrary order: a shuffled lattice costs
    /// up to 7x per pair at 1e6 particles, and 0-10 % more than lattice order once
    /// sorted (`docs/performance.md`).
    pub fn spatial_order(mut self, on: bool) -> Self {
        self.settings.spatial_order = on;
        self
    }

    /// Whether the pair list stores its kernel gradients or the rate loops evaluate
    /// them ([`GradientStorage`]; default [`GradientStorage::Auto`], which stores them
    /// up to [`AUTO_STORED_MAX_BYTES`](crate::AUTO_STORED_MAX_BYTES)). The rates are
    /// bitwise the same either way; only the cost differs. A scene whose particles do
    /// not move computes stored gradients once, so [`GradientStorage::Stored`] pays for
    /// it at any size that fits in memory (2D, 1e6 particles: 6.2 against 8.9 ns per
    /// pair, `docs/performance.md`).
    pub fn gradient_storage(mut self, storage: GradientStorage) -> Self {
        self.settings.gradient_storage = storage;
        self
    }

    /// Start time (s); default 0.
    pub fn start_time(mut self, t0: T) -> Self {
        self.settings.t0 = t0;
        self
    }

    /// Steps between checks of the fields for non-finite values (default 16; the last
    /// step of a run is always checked).
    pub fn check_interval(mut self, steps: u64) -> Self {
        self.settings.check_interval = steps;
        self
    }

    /// The most steps one call of [`Simulation::run`] or [`Simulation::run_with`] may
    /// take (default [`DEFAULT_MAX_STEPS`]): a run that would need more is refused
    /// before its first step with [`Error::TooManySteps`], so that a tiny `dt` or a huge
    /// end time cannot run for hours. At least 1.
    pub fn max_steps(mut self, steps: u64) -> Self {
        self.settings.max_steps = steps;
        self
    }

    /// The most work one call of [`Simulation::run`] or [`Simulation::run_with`] may do,
    /// counted as neighbour-list entries (each pair twice) times steps (default
    /// [`DEFAULT_MAX_PAIR_STEPS`]): a run that would do more is refused before its first
    /// step with [`Error::TooMuchWork`], so that many particles and many steps together
    /// cannot run for hours either. Each entry and step costs 1-5 ns on one core
    /// (1D to 3D). Positive; `f64::INFINITY` lifts the limit.
    pub fn max_pair_steps(mut self, pair_steps: f64) -> Self {
        self.settings.max_pair_steps = pair_steps;
        self
    }

    /// How the time step is checked against the stability limit (default
    /// [`StabilityCheck::Default`]: a growth factor 2 over 1000 steps of the fastest
    /// mode); [`StabilityCheck::Off`] skips the check.
    pub fn stability_check(mut self, check: StabilityCheck) -> Self {
        self.settings.safety.check = check;
        self
    }

    /// Uses `fraction` times the stability limit as the time step, instead of the `dt`
    /// given to [`new`](SimulationBuilder::new) (which must still be positive). Fails at
    /// [`build`](Self::build) for an integrator without a known amplification factor.
    pub fn dt_fraction(mut self, fraction: f64) -> Self {
        self.settings.safety.dt_fraction = Some(fraction);
        self
    }

    /// Stops a run with [`Error::Unbounded`] when a fluid `|drho|` or `|u|` exceeds
    /// `factor` times the largest driven or initial value (default
    /// [`DEFAULT_GROWTH_FACTOR`](crate::stability::DEFAULT_GROWTH_FACTOR) = 100; `None`
    /// disables the check, for example for a resonance that grows physically). `build`
    /// refuses a factor that is not finite or below 1 (a NaN would disable the check
    /// silently, one below 1 would stop a run that does not grow).
    pub fn growth_bound(mut self, factor: Option<f64>) -> Self {
        self.settings.safety.growth_factor = factor;
        self
    }

    /// The checks of the parameters and parts that need no neighbour search; returns
    /// the skin (m).
    fn validate(&self) -> Result<T>
    where
        K: Kernel<T, D>,
        E: AcousticEquations<T, D>,
        B: Domain<T, D>,
    {
        positive("h", self.settings.h.as_f64())?;
        positive("dt", self.settings.dt.as_f64())?;
        crate::error::finite("t0", self.settings.t0.as_f64())?;
        let skin = self.settings.skin.unwrap_or(self.settings.h * T::of(0.1));
        if !(skin.is_finite() && skin >= T::zero()) {
            return Err(Error::InvalidParameter {
                name: "skin",
                value: skin.as_f64(),
                reason: "must be finite and >= 0",
            });
        }
        if let Some(factor) = self.settings.safety.growth_factor {
            if !(factor.is_finite() && factor >= 1.0) {
                return Err(Error::InvalidParameter {
                    name: "growth_bound",
                    value: factor,
                    reason: "must be finite and at least 1 (None disables the check)",
                });
            }
        }
        check_max_pair_steps(self.settings.max_pair_steps)?;
        if self.settings.max_steps == 0 {
            return Err(Error::InvalidParameter {
                name: "max_steps",
                value: 0.0,
                reason: "must be at least 1 step",
            });
        }
        if self.settings.check_interval == 0 {
            return Err(Error::InvalidParameter {
                name: "check_interval",
                value: 0.0,
                reason: "must be at least 1 step",
            });
        }
        if self.particles.fluid_count() == 0 {
            return Err(Error::EmptyDomain {
                what: "no fluid particles to integrate",
            });
        }
        if let Some(b) = self.domain.periodic_box() {
            b.check_radius(self.kernel.support_radius(self.settings.h) + skin)?;
            if !self.equations.supports_periodic() {
                return Err(Error::InvalidParameter {
                    name: "domain",
                    value: f64::NAN,
                    reason: "these equations measure separations in open space only",
                });
            }
        }
        if self.particles.role().contains(&Role::Halo) {
            return Err(Error::InvalidParameter {
                name: "role",
                value: f64::NAN,
                reason: "Role::Halo is made by a distributed build, not given to one",
            });
        }
        Ok(skin)
    }

    /// Validates the parts and builds the simulation (the first neighbour search runs
    /// here).
    ///
    /// Besides the parameters, it fails with [`Error::OverlappingParticles`] for two
    /// particles closer than `1e-6 h`, with [`Error::InvalidParameter`] (`h`) when no two
    /// particles are within the kernel support, and with [`Error::TimeStepAboveLimit`] when `dt`
    /// is above the limit for the scene's fastest mode
    /// ([`operator_max_frequency`](crate::stability::operator_max_frequency)) and the
    /// integrator's [`amplification`](Integrator::amplification) (skipped for an
    /// integrator that returns `None`, and with [`StabilityCheck::Off`]).
    pub fn build(self) -> Result<Simulation<T, D, K, N, E, I, S, B>>
    where
        K: Kernel<T, D>,
        N: NeighborSearch<T, D>,
        E: AcousticEquations<T, D>,
        I: Integrator<T, D>,
        S: Source<T, D>,
        B: Domain<T, D>,
    {
        if let Some(distribution) = self.domain.distribution_ref() {
            agree_on_scene(distribution, &self.particles, &self.settings)?;
        }
        let skin = agree_ranks(
            &self.domain,
            self.validate().and_then(|skin| {
                // A share made for this rank keeps its particles and their order.
                match self.domain.distribution_ref().and_then(|d| d.share()) {
                    Some(_) if self.settings.trim != Trim::none() => Err(Error::InvalidParameter {
                        name: "trim",
                        value: f64::NAN,
                        reason: "a scene generated per rank (parts_on_rank) cannot be trimmed",
                    }),
                    Some(_) if self.settings.spatial_order => Err(Error::InvalidParameter {
                        name: "spatial_order",
                        value: 1.0,
                        reason:
                            "a scene generated per rank (parts_on_rank) keeps the lattice order",
                    }),
                    Some((original, _)) if original.len() != self.particles.len() => {
                        Err(Error::InvalidParameter {
                            name: "particles",
                            value: self.particles.len() as f64,
                            reason: "the particles of a rank's share were added to or removed",
                        })
                    }
                    _ => Ok(skin),
                }
            }),
        )?;
        let untrimmed = self.particles.len();
        let (mut particles, mut original_indices) = self.settings.trim.apply(
            self.particles,
            self.kernel.support_radius(self.settings.h) + skin,
            &self.domain,
        )?;
        if let Some((original, _)) = self.domain.distribution_ref().and_then(|d| d.share()) {
            original_indices = original.to_vec();
        }
        let trimmed = original_indices.len() < untrimmed;
        if self.settings.spatial_order {
            let order =
                crate::neighbor::spatial_order(particles.x(), self.settings.h * T::of(0.5))?;
            particles = particles.select(&order)?;
            original_indices = crate::neighbor::permuted(&original_indices, &order);
        }
        let reach = self.kernel.support_radius(self.settings.h) + skin;
        let entries_per_particle = crate::stability::guard::check_support(
            &particles,
            &self.domain,
            self.settings.h,
            reach,
        )?;
        let mut domain = self.domain;
        let part = match domain.distribution() {
            None => {
                let entries = entries_per_particle * particles.len() as f64;
                crate::stability::guard::check_entries(entries).map(|_| None)
            }
            Some(distribution) => distribution
                .decompose(
                    &particles,
                    &original_indices,
                    reach,
                    self.equations.halo_depth(),
                    self.equations.advects().then_some(self.settings.h),
                    bytes_per_particle::<T, D>(entries_per_particle),
                )
                .and_then(|part| {
                    let entries = entries_per_particle * part.0.len() as f64;
                    crate::stability::guard::check_entries(entries).map(|_| Some(part))
                }),
        };
        // Distributed builds keep the whole scene until its checks have run on it.
        let (particles, original_indices, whole) = match agree_ranks(&domain, part)? {
            None => (particles, original_indices, None),
            Some((part, original)) => (part, original, Some(particles)),
        };
        let mut system = SphSystem {
            particles,
            kernel: self.kernel,
            h: self.settings.h,
            search: self.search,
            domain,
            neighbors: NeighborList::new(),
            pairs: PairList::with_storage(self.settings.gradient_storage),
            outer: PairList::with_storage(self.settings.gradient_storage),
            overlap: false,
            halo: Vec::new(),
            gradients_valid: false,
            engine: PairEngine::new(),
            skin,
            x_at_build: Vec::new(),
            builds: 0,
            moved: false,
            driven_interacting: Vec::new(),
            driven_quiet: Vec::new(),
            quiet_behind: None,
            live_halo: false,
            halo_moved: false,
            equations: self.equations,
            source: self.source,
        };
        system.overlap = system
            .domain
            .distribution_ref()
            .is_some_and(|distribution| distribution.overlaps());
        system.rebuild_neighbors();
        // The pair gradients and the equations' geometry now, so that the warnings and
        // the geometry are there whether or not the stability estimate runs.
        system.update_gradients();
        let support = system.kernel.support_radius(system.h);
        let checked = check_pairs(
            &system.particles,
            &system.neighbors,
            &system.domain,
            system.h,
            support,
        )
        .and_then(|_| {
            // The estimate linearises about rest: no forcing, walls where they are.
            system.equations.set_time(None);
            choose_dt(
                &mut system,
                &self.integrator,
                self.settings.dt,
                &self.settings.safety,
            )
        });
        let (dt, limit) = agree_ranks(&system.domain, checked)?;
        let (dt, limit) = match system.domain.distribution_ref() {
            None => (dt, limit),
            Some(distribution) => share_limit(distribution, dt, limit),
        };
        // The scene's checks see the whole scene on every rank (a moving source's path
        // lies in one rank's part only).
        let scene =
            system
                .equations
                .check_scene(whole.as_ref().unwrap_or(&system.particles), support, dt);
        drop(whole);
        agree_ranks(&system.domain, scene)?;
        let mut growth = GrowthGuard::new(self.settings.safety.growth_factor, &system.particles);
        growth.share(|references| reduce_ranks(&system.domain, references, Reduce::Max));
        system.live_halo = system.domain.distribution_ref().is_some();
        let build_warnings =
            crate::stability::resolution::coordinate_warnings(system.particles.x(), system.h);
        system.drive(self.settings.t0);
        let nearest_at_build = if system.equations.advects() {
            system.nearest_distances()
        } else {
            Vec::new()
        };
        Ok(Simulation {
            system,
            integrator: self.integrator,
            valid_until: if trimmed {
                self.settings.trim.valid_until
            } else {
                None
            },
            original_indices,
            t: self.settings.t0,
            dt,
            steps: 0,
            check_interval: self.settings.check_interval,
            max_steps: self.settings.max_steps,
            max_pair_steps: self.settings.max_pair_steps,
            limit,
            growth,
            build_warnings,
            nearest_at_build,
            migrations: 0,
        })
    }
}

/// Reduces `values` over the ranks of a distributed domain (leaves them for one
/// process).
fn reduce_ranks<T: Real, const D: usize, B: Domain<T, D>>(
    domain: &B,
    values: &mut [f64],
    op: Reduce,
) {
    if let Some(distribution) = domain.distribution_ref() {
        distribution.reduce(values, op);
    }
}

/// `local` when every rank of a distributed domain succeeded; otherwise an error on
/// every rank ([`Distribution::agree`](crate::distributed::Distribution::agree)). For one
/// process, `local` itself.
fn agree_ranks<T: Real, const D: usize, B: Domain<T, D>, X>(
    domain: &B,
    local: Result<X>,
) -> Result<X> {
    match domain.distribution_ref() {
        None => local,
        Some(distribution) => distribution
            .agree(local.as_ref().map(|_| ()).map_err(Clone::clone))
            .and(local),
    }
}

/// Distributed builds: fails with [`Error::MismatchedRanks`] on every rank unless every
/// rank was given the same scene (particle count and positions, `h`, `dt`, `t0`, the
/// dimension and the scalar's size).
fn agree_on_scene<T: Real, const D: usize>(
    distribution: &dyn crate::distributed::Distribution<T, D>,
    particles: &Particles<T, D>,
    settings: &BuilderSettings<T>,
) -> Result<()> {
    let (count, positions) = match distribution.share() {
        // A share made for this rank: the generator's fingerprint of the whole scene.
        Some((_, [count, checksum])) => (count, checksum),
        None => (
            particles.len() as f64,
            particles
                .x()
                .iter()
                .enumerate()
                .map(|(i, p)| (i % 7 + 1) as f64 * p.iter().map(|v| v.as_f64()).sum::<f64>())
                .sum(),
        ),
    };
    let fingerprint = [
        ("particles", count),
        ("positions", positions),
        ("h", settings.h.as_f64()),
        ("dt", settings.dt.as_f64()),
        ("t0", settings.t0.as_f64()),
        ("dimension", D as f64),
        ("scalar", core::mem::size_of::<T>() as f64),
    ];
    let mut low: Vec<f64> = fingerprint.iter().map(|f| f.1).collect();
    let mut high = low.clone();
    distribution.reduce(&mut low, Reduce::Min);
    distribution.reduce(&mut high, Reduce::Max);
    for ((what, _), (lo, hi)) in fingerprint.iter().zip(low.iter().zip(&high)) {
        // NaN settings are refused by the checks that follow on every rank alike.
        if lo != hi && !(lo.is_nan() && hi.is_nan()) {
            return Err(Error::MismatchedRanks { what });
        }
    }
    Ok(())
}

/// Distributed builds: the smallest step and the fastest mode over the ranks.
fn share_limit<T: Real, const D: usize>(
    distribution: &dyn crate::distributed::Distribution<T, D>,
    dt: T,
    limit: Option<StabilityLimit>,
) -> (T, Option<StabilityLimit>) {
    let Some(mut limit) = limit else {
        let mut step = [dt.as_f64()];
        distribution.reduce(&mut step, Reduce::Min);
        return (T::of(step[0]), None);
    };
    let mut values = [
        dt.as_f64(),
        limit.dt_max,
        if limit.self_adjoint { 0.0 } else { 1.0 },
        -limit.omega_max,
        -limit.omega_lower,
        -(limit.iterations as f64),
    ];
    distribution.reduce(&mut values, Reduce::Min);
    limit.dt_max = values[1];
    limit.self_adjoint = values[2] == 0.0;
    limit.omega_max = -values[3];
    limit.omega_lower = -values[4];
    limit.iterations = -values[5] as usize;
    (T::of(values[0]), Some(limit))
}

/// The memory a particle of a rank's part takes (bytes, an estimate): its fields, the
/// driver's and integrator's copies, and its share of the neighbour and pair lists at
/// `entries` neighbour-list entries a particle.
fn bytes_per_particle<T, const D: usize>(entries: f64) -> f64 {
    let scalar = core::mem::size_of::<T>() as f64;
    let fields = (4 * D + 4) as f64 * scalar + 9.0;
    fields + entries * (4.0 + 0.5 * (8.0 + scalar))
}

impl<T, const D: usize, K, N, E, I, S, B> Simulation<T, D, K, N, E, I, S, B>
where
    T: Real,
    K: Kernel<T, D>,
    N: NeighborSearch<T, D>,
    E: AcousticEquations<T, D>,
    I: Integrator<T, D>,
    S: Source<T, D>,
    B: Domain<T, D>,
{
    /// What makes the answer on the current particles unreliable without making it
    /// invalid: the scalar's resolution of the coordinates
    /// ([`Warning::CoarseCoordinates`](crate::stability::Warning::CoarseCoordinates)),
    /// and what the equations see after their latest geometry update
    /// ([`AcousticEquations::warnings`]): for example
    /// [`Warning::Disordered`](crate::stability::Warning::Disordered) for the
    /// adjoint corrected operators off a lattice; and for moving particles
    /// [`Warning::Displaced`](crate::stability::Warning::Displaced) when their
    /// [`disorder`](Self::disorder) is above
    /// [`MAX_MOVED_DISORDER`](crate::stability::resolution::MAX_MOVED_DISORDER) (any
    /// scene whose equations advect, the paper's pipe included). Empty for the standard
    /// equations on fixed particles.
    pub fn warnings(&self) -> Vec<crate::stability::Warning> {
        let mut warnings = self.build_warnings.clone();
        warnings.extend(self.system.equations.warnings());
        if !self.nearest_at_build.is_empty() {
            let disorder = self.disorder();
            if disorder > crate::stability::resolution::MAX_MOVED_DISORDER {
                warnings.push(crate::stability::Warning::Displaced {
                    disorder,
                    threshold: crate::stability::resolution::MAX_MOVED_DISORDER,
                });
            }
        }
        warnings
    }

    /// How far moving particles have left the arrangement they started in: the
    /// largest relative change since the build of a fluid particle's distance to its
    /// nearest neighbour, `max |r_nn / r_nn(build) - 1|`. A sound wave changes it by the
    /// acoustic strain (`|drho| / rho0`, 1e-5 to 1e-3 at acoustic amplitudes); particles
    /// that pair up, open gaps or cross a boundary change it by far more, and SPH's
    /// kernel sums lose accuracy with it. 0 for fixed particles, which never leave
    /// their lattice. Above
    /// [`MAX_MOVED_DISORDER`](crate::stability::resolution::MAX_MOVED_DISORDER),
    /// [`warnings`](Self::warnings) reports
    /// [`Warning::Displaced`](crate::stability::Warning::Displaced). Costs one pass over
    /// the neighbour list per call.
    pub fn disorder(&self) -> f64 {
        self.system
            .nearest_distances()
            .iter()
            .zip(&self.nearest_at_build)
            .filter(|(_, r0)| r0.is_finite() && **r0 > 0.0)
            .fold(0.0f64, |worst, (r, r0)| {
                if r.is_finite() {
                    worst.max((r / r0 - 1.0).abs())
                } else {
                    // Alone: no neighbour left in the list's reach.
                    worst.max(1.0)
                }
            })
    }

    /// Whether this rank owns particle `i` of [`particles`](Self::particles): always for
    /// one process; in a distributed run, for the particles of its slab (the others are
    /// [`Role::Halo`] copies, or driven particles that it drives too).
    pub fn owns(&self, i: usize) -> bool {
        match self.system.domain.distribution_ref() {
            None => i < self.system.particles.len(),
            Some(distribution) => distribution.owned().get(i).copied().unwrap_or(false),
        }
    }

    /// This rank and the number of ranks (`(0, 1)` for one process).
    pub fn rank(&self) -> (usize, usize) {
        match self.system.domain.distribution_ref() {
            None => (0, 1),
            Some(distribution) => (distribution.rank(), distribution.ranks()),
        }
    }

    /// The rank whose part holds point `x` (m): where a probe at `x` is sampled (0 for
    /// one process).
    pub fn point_owner(&self, x: &[T; D]) -> usize {
        self.system
            .domain
            .distribution_ref()
            .map_or(0, |distribution| distribution.owner_of(x))
    }

    /// Reduces `values` element-wise over the ranks of a distributed run (every rank
    /// calls it with the same length); leaves them as they are for one process. For
    /// sums and extremes over the owned particles ([`owns`](Self::owns)).
    pub fn reduce(&self, values: &mut [f64], op: Reduce) {
        reduce_ranks(&self.system.domain, values, op);
    }

    /// Every rank's `values` (of any length), concatenated in rank order, on rank 0;
    /// `None` on the other ranks of a distributed run; `values` themselves for one
    /// process. Every rank calls it.
    pub fn gather(&self, values: &[f64]) -> Option<Vec<f64>> {
        match self.system.domain.distribution_ref() {
            None => Some(values.to_vec()),
            Some(distribution) => distribution.gather(values).map(|parts| parts.concat()),
        }
    }

    /// Every rank's `values` (of any length), concatenated in rank order, on every rank
    /// (`values` themselves for one process). Every rank calls it; meant for small
    /// sets, such as microphone results.
    pub fn all_gather(&self, values: &[f64]) -> Vec<f64> {
        let Some(distribution) = self.system.domain.distribution_ref() else {
            return values.to_vec();
        };
        let (rank, ranks) = (distribution.rank(), distribution.ranks());
        let mut counts = vec![0.0; ranks];
        counts[rank] = values.len() as f64;
        distribution.reduce(&mut counts, Reduce::Sum);
        let offset: usize = counts[..rank].iter().map(|&c| c as usize).sum();
        let total: usize = counts.iter().map(|&c| c as usize).sum();
        let mut all = vec![0.0; total];
        all[offset..offset + values.len()].copy_from_slice(values);
        distribution.reduce(&mut all, Reduce::Sum);
        all
    }

    /// Distributed runs of moving particles: how many times the particles were handed
    /// to the ranks whose slabs hold them now (0 for fixed particles and one process).
    pub fn migrations(&self) -> u64 {
        self.migrations
    }

    /// The halo traffic this rank has sent (zero for one process).
    pub fn traffic(&self) -> crate::distributed::Traffic {
        self.system
            .domain
            .distribution_ref()
            .map(|distribution| distribution.traffic())
            .unwrap_or_default()
    }

    /// Advances to `t_end` (s) without an observer.
    pub fn run(&mut self, t_end: T) -> Result<RunStats> {
        self.advance(t_end, |_| ControlFlow::Continue(()), false)
    }

    /// Advances to `t_end` (s) in whole steps of at most `dt`, calling `observer` after
    /// every step; the observer stops the run early by returning `ControlFlow::Break`.
    /// It sees every particle, driven ones included, at the current time.
    ///
    /// Fails with [`Error::NonFinite`] if a field becomes NaN or infinite, and with
    /// [`Error::Unbounded`] if it grows past the growth bound (both checked every
    /// `check_interval` steps and at the last step), naming the step, time and particle.
    pub fn run_with<F>(&mut self, t_end: T, observer: F) -> Result<RunStats>
    where
        F: FnMut(&StepView<'_, T, D>) -> ControlFlow<()>,
    {
        self.advance(t_end, observer, true)
    }

    /// [`run_with`](Self::run_with); `observed` says whether `observer` looks at the
    /// particles (the driven particles no rate reads are then brought up to date before
    /// every call).
    fn advance<F>(&mut self, t_end: T, mut observer: F, observed: bool) -> Result<RunStats>
    where
        F: FnMut(&StepView<'_, T, D>) -> ControlFlow<()>,
    {
        crate::error::finite("t_end", t_end.as_f64())?;
        if t_end < self.t {
            return Err(Error::InvalidParameter {
                name: "t_end",
                value: t_end.as_f64(),
                reason: "must not be before the current time",
            });
        }
        if let Some(limit) = self.valid_until {
            if t_end > limit + limit.abs() * T::of(1e-9) {
                return Err(Error::InvalidParameter {
                    name: "t_end",
                    value: t_end.as_f64(),
                    reason: "is past the end time the scene was trimmed for (Trim::valid_until)",
                });
            }
        }
        let start = Instant::now();
        let builds_before = self.system.builds;
        let t0 = self.t;
        let span = t_end - t0;
        let ratio = (span / self.dt).as_f64();
        let needed = (ratio * (1.0 - 1e-12)).ceil().max(0.0);
        // A NaN count is refused too; the cast below is then exact.
        if needed.is_nan() || needed > self.max_steps as f64 {
            return Err(Error::TooManySteps {
                steps: needed,
                limit: self.max_steps,
            });
        }
        let mut entries = [self.system.neighbors.entry_count().max(1) as f64];
        self.reduce(&mut entries, Reduce::Sum);
        let pair_steps = needed * entries[0];
        if pair_steps > self.max_pair_steps {
            return Err(Error::TooMuchWork {
                pair_steps,
                limit: self.max_pair_steps,
            });
        }
        let n = needed as u64;
        let dt = if n > 0 {
            span / T::of(n as f64)
        } else {
            self.dt
        };
        let mut stats = RunStats {
            particles: self.system.particles.len(),
            fluid_particles: self.system.particles.fluid_count(),
            ranks: 1,
            dt: dt.as_f64(),
            ..RunStats::default()
        };
        let advects = self.system.equations.advects();
        for k in 0..n {
            let t = t0 + T::of(k as f64) * dt;
            self.system.moved = false;
            stats.interactions += self.integrator.step(&mut self.system, t, dt);
            stats.steps += 1;
            self.steps += 1;
            if advects && !self.system.moved {
                return Err(Error::IntegratorIgnoresAdvection { step: self.steps });
            }
            self.t = if k + 1 == n { t_end } else { t + dt };
            let check = (k + 1) % self.check_interval == 0 || k + 1 == n;
            if check || observed {
                self.system.catch_up();
            }
            if advects {
                self.follow_particles()?;
            }
            if check {
                let (step, time) = (self.steps, self.t.as_f64());
                let domain = &self.system.domain;
                let share = |references: &mut [f64]| reduce_ranks(domain, references, Reduce::Max);
                let checked = self
                    .check_finite()
                    .and_then(|_| self.growth.check(&self.system.particles, step, time, share));
                agree_ranks(&self.system.domain, checked)?;
            }
            if observed {
                // The observer sees the halo as the owners have it now.
                self.system.refresh_halo(crate::equations::HaloFields::BOTH);
            }
            let equations = &self.system.equations;
            let pressure = |drho: T| equations.pressure(drho);
            let view = StepView {
                step: stats.steps,
                t: self.t,
                particles: &self.system.particles,
                h: self.system.h,
                kernel: &self.system.kernel,
                pressure: &pressure,
            };
            let mut stop = [if observer(&view).is_break() { 1.0 } else { 0.0 }];
            if observed {
                reduce_ranks(&self.system.domain, &mut stop, Reduce::Max);
            }
            if stop[0] != 0.0 {
                break;
            }
        }
        self.system.catch_up();
        stats.neighbor_builds = self.system.builds - builds_before;
        if let Some(distribution) = self.system.domain.distribution_ref() {
            let owned = distribution.owned();
            let role = self.system.particles.role();
            let fluid = (0..role.len())
                .filter(|&i| owned[i] && role[i] == Role::Fluid)
                .count();
            let mut sums = [
                owned.iter().filter(|&&o| o).count() as f64,
                fluid as f64,
                stats.interactions as f64,
            ];
            distribution.reduce(&mut sums, Reduce::Sum);
            let mut builds = [stats.neighbor_builds as f64];
            distribution.reduce(&mut builds, Reduce::Max);
            stats.particles = sums[0] as usize;
            stats.fluid_particles = sums[1] as usize;
            stats.interactions = sums[2] as u64;
            stats.neighbor_builds = builds[0] as u64;
            stats.ranks = distribution.ranks();
        }
        stats.t_end = self.t.as_f64();
        stats.wall_time = start.elapsed();
        Ok(stats)
    }

    /// Distributed runs of moving particles: once a particle has moved half the halo's
    /// margin since the ranks were last cut, every particle goes to the rank whose slab
    /// holds it now and the halo is rebuilt from the current positions (the slabs stay
    /// where they are). The local order stays the scene's, so the fields stay those of
    /// the one-process run. Collective.
    fn follow_particles(&mut self) -> Result<()> {
        let Some(distribution) = self.system.domain.distribution_ref() else {
            return Ok(());
        };
        let Some((moved, margin)) = distribution.displacement(&self.system.particles) else {
            return Ok(());
        };
        let mut worst = [moved];
        distribution.reduce(&mut worst, Reduce::Max);
        if worst[0] <= 0.5 * margin {
            return Ok(());
        }
        // What travels with each particle: its nearest-neighbour distance at the build
        // and the rates the integrator carries to the next step.
        let per = 1 + self.integrator.carried_per_particle();
        let mut carried = Vec::with_capacity(per * self.system.particles.len());
        for i in 0..self.system.particles.len() {
            carried.push(self.nearest_at_build.get(i).copied().unwrap_or(f64::NAN));
            self.integrator.carry(i, &mut carried);
        }
        let Some(distribution) = self.system.domain.distribution() else {
            return Ok(());
        };
        let (particles, original, carried) = distribution.migrate(
            &self.system.particles,
            &self.original_indices,
            &carried,
            per,
        )?;
        self.system.particles = particles;
        self.original_indices = original;
        if !self.nearest_at_build.is_empty() {
            self.nearest_at_build = carried.iter().step_by(per).copied().collect();
        }
        let rates: Vec<f64> = carried
            .chunks(per)
            .flat_map(|values| values[1..].iter().copied())
            .collect();
        if !self.integrator.adopt(self.system.particles.role(), &rates) {
            self.integrator.reset();
        }
        self.system.rebuild_neighbors();
        self.system.halo_moved = false;
        self.migrations += 1;
        Ok(())
    }

    /// Checks every fluid particle's fields for NaN or infinity.
    fn check_finite(&self) -> Result<()> {
        let p = &self.system.particles;
        let bad = |field: &'static str, particle: usize| Error::NonFinite {
            field,
            particle,
            step: self.steps,
            time: self.t.as_f64(),
        };
        for i in 0..p.len() {
            if !p.drho()[i].is_finite() {
                return Err(bad("drho", i));
            }
            if p.u()[i].iter().any(|v| !v.is_finite()) {
                return Err(bad("u", i));
            }
            if p.x()[i].iter().any(|v| !v.is_finite()) {
                return Err(bad("x", i));
            }
        }
        Ok(())
    }

    /// Estimates the angular frequency (rad/s) of the fastest mode of the scene now, with
    /// `iterations` Lanczos steps
    /// ([`operator_max_frequency`](crate::stability::operator_max_frequency); the builder
    /// uses [`BUILD_ITERATIONS`](crate::stability::BUILD_ITERATIONS)): the largest Ritz
    /// value, a lower bound that converges from below. Fields are left unchanged.
    ///
    /// In a distributed run each rank estimates its own part (the halo held at rest)
    /// and the ranks take the largest value; every rank must call it.
    pub fn estimate_max_frequency(&mut self, iterations: usize) -> f64 {
        self.system.equations.set_time(None);
        let live = core::mem::replace(&mut self.system.live_halo, false);
        let mut omega = [crate::stability::operator_max_frequency(
            &mut self.system,
            iterations,
        )];
        self.system.live_halo = live;
        reduce_ranks(&self.system.domain, &mut omega, Reduce::Max);
        omega[0]
    }

    /// Acoustic pressure of particle `i` (Pa), `i` in the simulation's order
    /// ([`original_indices`](Self::original_indices) maps it to the scene's).
    ///
    /// # Panics
    /// If `i` is not below `particles().len()`; [`pressure_checked`](Self::pressure_checked)
    /// returns `None` instead.
    pub fn pressure(&self, i: usize) -> T {
        self.system
            .equations
            .pressure(self.system.particles.drho()[i])
    }

    /// Acoustic pressure of particle `i` (Pa), `None` if there is no such particle.
    pub fn pressure_checked(&self, i: usize) -> Option<T> {
        let drho = *self.system.particles.drho().get(i)?;
        Some(self.system.equations.pressure(drho))
    }

    /// Mutable access to the particles; the integrator's cached rates are dropped, the
    /// neighbour list rebuilt and the growth check's reference raised to the new fields
    /// (the stability limit is not recomputed).
    pub fn with_particles_mut<R>(&mut self, edit: impl FnOnce(&mut Particles<T, D>) -> R) -> R {
        self.system.catch_up();
        let result = edit(&mut self.system.particles);
        self.growth.absorb(&self.system.particles);
        self.integrator.reset();
        self.system.rebuild_neighbors();
        self.build_warnings = crate::stability::resolution::coordinate_warnings(
            self.system.particles.x(),
            self.system.h,
        );
        result
    }
}

impl<T: Real, const D: usize, K, N, E: AcousticEquations<T, D>, I, S, B>
    Simulation<T, D, K, N, E, I, S, B>
{
    /// The particles.
    pub fn particles(&self) -> &Particles<T, D> {
        &self.system.particles
    }

    /// Calls `look` with a view of the current state, as an observer of
    /// [`run_with`](Self::run_with) sees it (`step` counts the steps since the build).
    pub fn view<R>(&self, look: impl FnOnce(&StepView<'_, T, D>) -> R) -> R
    where
        K: Kernel<T, D>,
    {
        let equations = &self.system.equations;
        let pressure = |drho: T| equations.pressure(drho);
        look(&StepView {
            step: self.steps,
            t: self.t,
            particles: &self.system.particles,
            h: self.system.h,
            kernel: &self.system.kernel,
            pressure: &pressure,
        })
    }

    /// Sets the most work one later run may do, in neighbour-list entries times steps
    /// (as [`SimulationBuilder::max_pair_steps`], for scenes that build the simulation
    /// for you). A NaN or non-positive limit is refused.
    pub fn set_max_pair_steps(&mut self, pair_steps: f64) -> Result<()> {
        check_max_pair_steps(pair_steps)?;
        self.max_pair_steps = pair_steps;
        Ok(())
    }

    /// Simulated time (s).
    pub fn t(&self) -> T {
        self.t
    }

    /// The requested time step (s).
    pub fn dt(&self) -> T {
        self.dt
    }

    /// Smoothing length (m).
    pub fn h(&self) -> T {
        self.system.h
    }

    /// The stability limit the simulation was built with (`None` for an integrator
    /// without a known amplification factor, or when the check was off).
    pub fn stability_limit(&self) -> Option<StabilityLimit> {
        self.limit
    }

    /// Angular frequency (rad/s) of the scene's fastest mode, when it was computed.
    pub fn max_frequency(&self) -> Option<f64> {
        self.limit.map(|l| l.omega_max)
    }

    /// Steps taken since the simulation was built.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// The kernel.
    pub fn kernel(&self) -> &K {
        &self.system.kernel
    }

    /// The equations.
    pub fn equations(&self) -> &E {
        &self.system.equations
    }

    /// The source.
    pub fn source(&self) -> &S {
        &self.system.source
    }

    /// The current neighbour list (radius `support + skin`).
    pub fn neighbors(&self) -> &NeighborList {
        &self.system.neighbors
    }

    /// The half pair list the rates are evaluated from (its gradients are those of the
    /// last rate evaluation). A distributed run with
    /// [`overlap`](crate::distributed::Distributed::overlap) keeps the pairs with a halo
    /// particle in a second list, [`halo_pairs`](Self::halo_pairs).
    pub fn pairs(&self) -> &PairList<T, D> {
        &self.system.pairs
    }

    /// The pairs with a halo particle, evaluated after the halo has arrived, in a
    /// distributed run with [`overlap`](crate::distributed::Distributed::overlap); `None`
    /// otherwise (they are in [`pairs`](Self::pairs)).
    pub fn halo_pairs(&self) -> Option<&PairList<T, D>> {
        self.system.overlap.then_some(&self.system.outer)
    }

    /// For each particle, its index in the particles the builder was given (the
    /// identity unless the scene was trimmed).
    pub fn original_indices(&self) -> &[usize] {
        &self.original_indices
    }

    /// The domain separations are measured in.
    pub fn domain(&self) -> &B {
        &self.system.domain
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::neighbor::{CellList, PeriodicBox};
    use crate::source::NoSource;
    use crate::Linearisation;

    /// A standing-wave perturbation on `cells` periods of `per_period` particles.
    fn ring_particles(per_period: usize, periods: usize, dx: f64) -> Particles<f64, 1> {
        let n = per_period * periods;
        let x: Vec<[f64; 1]> = (0..n).map(|i| [i as f64 * dx]).collect();
        let length = per_period as f64 * dx;
        let drho = x
            .iter()
            .map(|x| 1e-4 * (2.0 * core::f64::consts::PI * x[0] / length).sin())
            .collect();
        Particles::new(x, vec![[0.0]; n], drho, vec![dx; n], vec![Role::Fluid; n]).unwrap()
    }

    /// A periodic ring evolves like the middle period of three copies in open space
    /// (until the open ends' influence arrives), with either search.
    #[test]
    fn periodic_ring_equals_the_middle_of_an_open_row() {
        let (per_period, dx) = (200, 0.01);
        let h = 1.3 * dx;
        let equations = LinearAcoustics::new(1.0, 340.0)
            .unwrap()
            .with_linearisation(Linearisation::Strict);
        let dt = 0.1 * h / 340.0;
        let steps = 20.0;
        let ring = PeriodicBox::new([0.0], [per_period as f64 * dx], [true]).unwrap();
        let mut open = SimulationBuilder::new(
            ring_particles(per_period, 3, dx),
            equations,
            NoSource,
            h,
            dt,
        )
        .build()
        .unwrap();
        open.run(steps * dt).unwrap();
        let mut periodic_all = SimulationBuilder::new(
            ring_particles(per_period, 1, dx),
            equations,
            NoSource,
            h,
            dt,
        )
        .domain(ring)
        .build()
        .unwrap();
        periodic_all.run(steps * dt).unwrap();
        let mut periodic_cells = SimulationBuilder::new(
            ring_particles(per_period, 1, dx),
            equations,
            NoSource,
            h,
            dt,
        )
        .search(CellList::new())
        .domain(ring)
        .build()
        .unwrap();
        periodic_cells.run(steps * dt).unwrap();
        assert_eq!(periodic_all.neighbors(), periodic_cells.neighbors());
        let scale = open
            .particles()
            .drho()
            .iter()
            .fold(0.0_f64, |m, v| m.max(v.abs()));
        assert!(scale > 5e-5);
        for i in 0..per_period {
            let middle = open.particles().drho()[per_period + i];
            for drho in [
                periodic_all.particles().drho(),
                periodic_cells.particles().drho(),
            ] {
                let d = (drho[i] - middle).abs();
                assert!(d <= 1e-12 * scale, "particle {i}: {d:e}");
            }
        }
        // The wrapped neighbours are there: particle 0 sees the last particles.
        assert!(periodic_all
            .neighbors()
            .neighbors(0)
            .contains(&(per_period as u32 - 1)));
    }

    #[test]
    fn mirror_walls_refuse_a_periodic_box() {
        let dx = 0.01;
        let ring = PeriodicBox::new([0.0], [200.0 * dx], [true]).unwrap();
        // Images are placed in open space; the corrected equations run in the box.
        let corrected = crate::CorrectedAcoustics::new(1.0, 340.0).unwrap();
        let built = SimulationBuilder::new(
            ring_particles(200, 1, dx),
            corrected,
            NoSource,
            1.3 * dx,
            1e-6,
        )
        .domain(ring)
        .build();
        assert!(built.is_ok());
        let wall = crate::Wall::rigid([-0.5 * dx], [1.0]).unwrap();
        let equations =
            crate::MirrorWalls::new(LinearAcoustics::new(1.0, 340.0).unwrap(), vec![wall]);
        let built = SimulationBuilder::new(
            ring_particles(200, 1, dx),
            equations,
            NoSource,
            1.3 * dx,
            1e-6,
        )
        .domain(ring)
        .build();
        assert!(matches!(
            built,
            Err(Error::InvalidParameter { name: "domain", .. })
        ));
    }

    #[test]
    fn a_periodic_box_smaller_than_the_search_diameter_is_an_error() {
        let dx = 0.01;
        let equations = LinearAcoustics::new(1.0, 340.0).unwrap();
        let tiny = PeriodicBox::new([0.0], [5.0 * dx], [true]).unwrap();
        let built = SimulationBuilder::new(
            ring_particles(5, 1, dx),
            equations,
            NoSource,
            1.3 * dx,
            1e-6,
        )
        .domain(tiny)
        .build();
        assert!(matches!(
            built,
            Err(Error::InvalidParameter { name: "radius", .. })
        ));
    }

    /// Forwards to a system, but drives every driven particle whenever the integrator
    /// asks for the interacting ones, and drifts in two passes (the trait's default):
    /// the reference that lazy driving and the fused drift must reproduce.
    struct DriveAll<'a, S>(&'a mut S);

    impl<T: Real, const D: usize, S: AcousticSystem<T, D>> AcousticSystem<T, D> for DriveAll<'_, S> {
        fn particles(&self) -> &Particles<T, D> {
            self.0.particles()
        }
        fn particles_mut(&mut self) -> &mut Particles<T, D> {
            self.0.particles_mut()
        }
        fn drive(&mut self, t: T) {
            self.0.drive(t);
        }
        fn advects(&self) -> bool {
            self.0.advects()
        }
        fn positions_changed(&mut self) {
            self.0.positions_changed();
        }
        fn density_rate(&mut self, out: &mut [T]) -> u64 {
            self.0.density_rate(out)
        }
        fn velocity_rate(&mut self, out: &mut [[T; D]]) -> u64 {
            self.0.velocity_rate(out)
        }
    }

    /// Runs `sim` to each of `ends` in turn (without and with an observer) and a copy
    /// step by step through [`DriveAll`], the same steps `run_with` takes; every field
    /// of every particle, driven ones included, must agree bitwise after every run and
    /// at every step the observer sees. Returns the interacting driven particles after
    /// each run and the neighbour-list builds.
    fn lazy_driving_matches_driving_all<const D: usize, K, N, E, I, S, B>(
        sim: Simulation<f64, D, K, N, E, I, S, B>,
        ends: &[f64],
    ) -> (Vec<Vec<u32>>, u64)
    where
        K: Kernel<f64, D> + Clone,
        N: NeighborSearch<f64, D> + Clone,
        E: AcousticEquations<f64, D> + Clone,
        I: Integrator<f64, D> + Clone,
        S: Source<f64, D> + Clone,
        B: Domain<f64, D> + Clone,
    {
        let mut lazy = sim.clone();
        let mut observed = sim.clone();
        let mut reference = sim;
        assert!(
            !lazy.system.driven_quiet.is_empty(),
            "a quiet driven particle"
        );
        let mut interacting = Vec::new();
        let mut builds = 0;
        for &t_end in ends {
            builds += lazy.run(t_end).unwrap().neighbor_builds;
            let mut seen = Vec::new();
            observed
                .run_with(t_end, |view| {
                    seen.push(view.particles.clone());
                    ControlFlow::Continue(())
                })
                .unwrap();
            // The steps of `run_with`.
            let (t0, span) = (reference.t, t_end - reference.t);
            let n = ((span / reference.dt) * (1.0 - 1e-12)).ceil() as u64;
            let dt = span / n as f64;
            assert_eq!(seen.len() as u64, n);
            for k in 0..n {
                let t = t0 + k as f64 * dt;
                reference
                    .integrator
                    .step(&mut DriveAll(&mut reference.system), t, dt);
                assert_eq!(seen[k as usize], reference.system.particles, "step {k}");
            }
            reference.t = t_end;
            assert_eq!(lazy.particles(), reference.particles());
            assert_eq!(observed.particles(), reference.particles());
            interacting.push(lazy.system.driven_interacting.clone());
        }
        (interacting, builds)
    }

    /// The paper's pipe in miniature, with the support a hair below seven spacings so
    /// that the particles' motion moves driven particles in and out of the fluid's
    /// lists.
    fn small_pipe(
        linearisation: Linearisation,
    ) -> SimulationBuilder<
        f64,
        1,
        CubicSpline,
        AllPairs,
        LinearAcoustics<f64>,
        LeapFrog<f64, 1>,
        PlaneWave<f64, 1>,
    > {
        let dx = 0.1;
        let x: Vec<[f64; 1]> = (-40..100).map(|i| [i as f64 * dx]).collect();
        let role = x
            .iter()
            .map(|x| {
                if x[0] < 0.0 {
                    Role::Driven
                } else {
                    Role::Fluid
                }
            })
            .collect();
        let particles = Particles::at_rest(x, dx, role).unwrap();
        let h = 3.5 * dx - 5e-6;
        let equations = LinearAcoustics::new(1.0, 340.0)
            .unwrap()
            .with_linearisation(linearisation);
        // A period of 12.6 ms: the driven particles move to and fro during the run.
        let source = PlaneWave::new(50.0, 500.0, 340.0, 1.0, [1.0]).unwrap();
        SimulationBuilder::new(particles, equations, source, h, 0.2 * h / 340.0)
    }

    #[test]
    fn lazy_driving_matches_driving_all_with_rebuilds() {
        // Skin 0: a new list at every step, and the interacting set changes.
        let sim = small_pipe(Linearisation::Paper).skin(0.0).build().unwrap();
        let ends: Vec<f64> = (1..=16).map(|k| 0.00125 * k as f64).collect();
        let (interacting, builds) = lazy_driving_matches_driving_all(sim, &ends);
        // About one per step (97 steps).
        assert!(builds > 90, "{builds} builds");
        assert!(
            interacting.windows(2).any(|w| w[0] != w[1]),
            "{interacting:?}"
        );
        // With the default skin and the predictor-corrector.
        let sim = small_pipe(Linearisation::Paper)
            .integrator(crate::PredictorCorrector::new())
            .build()
            .unwrap();
        lazy_driving_matches_driving_all(sim, &ends);
    }

    #[test]
    fn lazy_driving_matches_driving_all_without_advection() {
        let sim = small_pipe(Linearisation::Strict).build().unwrap();
        lazy_driving_matches_driving_all(sim, &[0.005, 0.02]);
    }

    #[test]
    fn lazy_driving_matches_driving_all_in_a_periodic_2d_box() {
        let dx = 0.1;
        let (nx, ny) = (60, 8);
        let mut x = Vec::new();
        let mut role = Vec::new();
        for i in -20..nx - 20 {
            for j in 0..ny {
                x.push([i as f64 * dx, j as f64 * dx]);
                role.push(if i < 0 { Role::Driven } else { Role::Fluid });
            }
        }
        let particles = Particles::at_rest(x, dx * dx, role).unwrap();
        let channel =
            PeriodicBox::new([-2.05, 0.0], [4.05, ny as f64 * dx], [false, true]).unwrap();
        let h = 1.3 * dx;
        let source = PlaneWave::new(50.0, 50.0, 340.0, 1.0, [1.0, 0.3]).unwrap();
        let sim = SimulationBuilder::new(
            particles,
            LinearAcoustics::new(1.0, 340.0).unwrap(),
            source,
            h,
            0.2 * h / 340.0,
        )
        .search(CellList::new())
        .domain(channel)
        .skin(0.0)
        .build()
        .unwrap();
        lazy_driving_matches_driving_all(sim, &[0.001, 0.004]);
    }

    /// In the paper's pipe the fluid's lists (radius 2 h + 0.1 h = 0.273 m) name the six
    /// driven particles at x = -0.04 m ... -0.24 m; the other 244 are quiet.
    #[test]
    fn the_papers_pipe_drives_six_particles_for_its_rates() {
        let pipe = crate::Pipe1d {
            trim: false,
            ..crate::Pipe1d::table1()
        };
        let sim = pipe.build::<f64>().unwrap();
        let x = sim.particles().x();
        let named: Vec<f64> = sim
            .system
            .driven_interacting
            .iter()
            .map(|&i| x[i as usize][0])
            .collect();
        assert_eq!(named.len(), 6, "{named:?}");
        assert!(
            named.iter().all(|&x| (-0.25..0.0).contains(&x)),
            "{named:?}"
        );
        assert_eq!(sim.system.driven_quiet.len(), 244);
    }
}
