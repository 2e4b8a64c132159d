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
//! The rates are evaluated from a half list ([`PairList`]): each interacting pair once,
//! with its kernel gradient computed once per change of positions, and per-particle
//! factors (`m/rho`, `p/rho^2`) precomputed into scratch the system owns, so no step
//! allocates. Pairs of two driven particles are left out.

use core::ops::ControlFlow;
use std::time::{Duration, Instant};

use crate::equations::PairContext;
use crate::equations::{AcousticEquations, LinearAcoustics};
use crate::error::{positive, Error, Result};
use crate::integrator::{AcousticSystem, Integrator, LeapFrog};
use crate::kernel::{CubicSpline, Kernel};
use crate::neighbor::{AllPairs, Domain, NeighborList, NeighborSearch, Open, PairList};
use crate::particles::{Particles, Role};
use crate::scalar::{norm_squared, sub, Real};
use crate::source::{PlaneWave, Source};
use crate::stability::guard::{check_pairs, choose_dt, GrowthGuard, Safety};
use crate::stability::{StabilityCheck, StabilityLimit};
use crate::trim::Trim;

/// What a run did and what it cost.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct RunStats {
    /// Time steps taken.
    pub steps: u64,
    /// Particles in the scene (all roles).
    pub particles: usize,
    /// Particles integrated in time ([`Role::Fluid`]).
    pub fluid_particles: usize,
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

/// What the observer sees after each step.
#[derive(Debug)]
pub struct StepView<'a, T, const D: usize> {
    /// Steps completed in this run.
    pub step: u64,
    /// Simulated time (s).
    pub t: T,
    /// The particles at time `t`.
    pub particles: &'a Particles<T, D>,
}

/// The physical part of a simulation: what the integrator sees through [`AcousticSystem`].
#[derive(Debug, Clone)]
struct SphSystem<T, const D: usize, K, N, E, S, B> {
    particles: Particles<T, D>,
    kernel: K,
    h: T,
    search: N,
    domain: B,
    neighbors: NeighborList,
    pairs: PairList<T, D>,
    gradients_valid: bool,
    scratch: Vec<T>,
    skin: T,
    x_at_build: Vec<[T; D]>,
    builds: u64,
    equations: E,
    source: S,
}

impl<T, const D: usize, K, N, E, S, B> SphSystem<T, D, K, N, E, S, B>
where
    T: Real,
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
        self.pairs.build(&self.neighbors, self.particles.role());
        self.gradients_valid = false;
        self.x_at_build.clear();
        self.x_at_build.extend_from_slice(self.particles.x());
        self.builds += 1;
    }

    /// Brings the pair gradients up to the current positions.
    fn update_gradients(&mut self) {
        if !self.gradients_valid {
            self.pairs
                .update_gradients(&self.kernel, self.h, &self.domain, self.particles.x());
            self.gradients_valid = true;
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
        let fields = self.particles.fields_mut();
        for i in 0..fields.role.len() {
            if fields.role[i] == Role::Driven {
                let (drho, u) = self.source.fields(&fields.x[i], t);
                fields.drho[i] = drho;
                fields.u[i] = u;
            }
        }
    }

    fn advects(&self) -> bool {
        self.equations.advects()
    }

    fn positions_changed(&mut self) {
        self.gradients_valid = false;
        let half_skin = self.skin * T::of(0.5);
        let limit = half_skin * half_skin;
        let moved_too_far = self
            .particles
            .x()
            .iter()
            .zip(&self.x_at_build)
            .any(|(x, x0)| norm_squared(&sub(x, x0)) > limit);
        if moved_too_far {
            self.rebuild_neighbors();
        }
    }

    fn density_rate(&mut self, out: &mut [T]) -> u64 {
        self.update_gradients();
        let context = PairContext {
            kernel: &self.kernel,
            h: self.h,
            neighbors: &self.neighbors,
            pairs: &self.pairs,
        };
        self.equations
            .density_rate_pairs(&context, &self.particles, &mut self.scratch, out)
    }

    fn velocity_rate(&mut self, out: &mut [[T; D]]) -> u64 {
        self.update_gradients();
        let context = PairContext {
            kernel: &self.kernel,
            h: self.h,
            neighbors: &self.neighbors,
            pairs: &self.pairs,
        };
        self.equations
            .velocity_rate_pairs(&context, &self.particles, &mut self.scratch, out)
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
> {
    system: SphSystem<T, D, K, N, E, S, B>,
    integrator: I,
    original_indices: Vec<usize>,
    t: T,
    dt: T,
    steps: u64,
    check_interval: u64,
    limit: Option<StabilityLimit>,
    growth: GrowthGuard,
}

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
    safety: Safety,
    trim: Trim<T>,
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
                safety: Safety::default(),
                trim: Trim::none(),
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
        SimulationBuilder {
            particles: self.particles,
            kernel: self.kernel,
            search: self.search,
            domain,
            equations: self.equations,
            integrator: self.integrator,
            source: self.source,
            settings: self.settings,
        }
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
    /// disables the check, for example for a resonance that grows physically).
    pub fn growth_bound(mut self, factor: Option<f64>) -> Self {
        self.settings.safety.growth_factor = factor;
        self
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
        let (particles, original_indices) = self.settings.trim.apply(
            self.particles,
            self.kernel.support_radius(self.settings.h) + skin,
            &self.domain,
        )?;
        let mut system = SphSystem {
            particles,
            kernel: self.kernel,
            h: self.settings.h,
            search: self.search,
            domain: self.domain,
            neighbors: NeighborList::new(),
            pairs: PairList::new(),
            gradients_valid: false,
            scratch: Vec::new(),
            skin,
            x_at_build: Vec::new(),
            builds: 0,
            equations: self.equations,
            source: self.source,
        };
        system.rebuild_neighbors();
        let support = system.kernel.support_radius(system.h);
        check_pairs(&system.particles, &system.neighbors, system.h, support)?;
        let (dt, limit) = choose_dt(
            &mut system,
            &self.integrator,
            self.settings.dt,
            &self.settings.safety,
        )?;
        let growth = GrowthGuard::new(self.settings.safety.growth_factor, &system.particles);
        system.drive(self.settings.t0);
        Ok(Simulation {
            system,
            integrator: self.integrator,
            original_indices,
            t: self.settings.t0,
            dt,
            steps: 0,
            check_interval: self.settings.check_interval,
            limit,
            growth,
        })
    }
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
    /// Advances to `t_end` (s) without an observer.
    pub fn run(&mut self, t_end: T) -> Result<RunStats> {
        self.run_with(t_end, |_| ControlFlow::Continue(()))
    }

    /// Advances to `t_end` (s) in whole steps of at most `dt`, calling `observer` after
    /// every step; the observer stops the run early by returning `ControlFlow::Break`.
    ///
    /// Fails with [`Error::NonFinite`] if a field becomes NaN or infinite, and with
    /// [`Error::Unbounded`] if it grows past the growth bound (both checked every
    /// `check_interval` steps and at the last step), naming the step, time and particle.
    pub fn run_with<F>(&mut self, t_end: T, mut observer: F) -> Result<RunStats>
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
        let start = Instant::now();
        let builds_before = self.system.builds;
        let t0 = self.t;
        let span = t_end - t0;
        let ratio = (span / self.dt).as_f64();
        let n = (ratio * (1.0 - 1e-12)).ceil().max(0.0) as u64;
        let dt = if n > 0 {
            span / T::of(n as f64)
        } else {
            self.dt
        };
        let mut stats = RunStats {
            particles: self.system.particles.len(),
            fluid_particles: self.system.particles.fluid_count(),
            dt: dt.as_f64(),
            ..RunStats::default()
        };
        for k in 0..n {
            let t = t0 + T::of(k as f64) * dt;
            stats.interactions += self.integrator.step(&mut self.system, t, dt);
            stats.steps += 1;
            self.steps += 1;
            self.t = if k + 1 == n { t_end } else { t + dt };
            if (k + 1) % self.check_interval == 0 || k + 1 == n {
                self.check_finite()?;
                let (step, time) = (self.steps, self.t.as_f64());
                self.growth.check(&self.system.particles, step, time)?;
            }
            let view = StepView {
                step: stats.steps,
                t: self.t,
                particles: &self.system.particles,
            };
            if observer(&view).is_break() {
                break;
            }
        }
        stats.neighbor_builds = self.system.builds - builds_before;
        stats.t_end = self.t.as_f64();
        stats.wall_time = start.elapsed();
        Ok(stats)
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
    /// uses [`BUILD_ITERATIONS`](crate::stability::BUILD_ITERATIONS)). Fields are left
    /// unchanged.
    pub fn estimate_max_frequency(&mut self, iterations: usize) -> f64 {
        crate::stability::operator_max_frequency(&mut self.system, iterations)
    }

    /// Acoustic pressure of particle `i` (Pa).
    pub fn pressure(&self, i: usize) -> T {
        self.system
            .equations
            .pressure(self.system.particles.drho()[i])
    }

    /// Mutable access to the particles; the integrator's cached rates are dropped, the
    /// neighbour list rebuilt and the growth check's reference raised to the new fields
    /// (the stability limit is not recomputed).
    pub fn with_particles_mut<R>(&mut self, edit: impl FnOnce(&mut Particles<T, D>) -> R) -> R {
        let result = edit(&mut self.system.particles);
        self.growth.absorb(&self.system.particles);
        self.integrator.reset();
        self.system.rebuild_neighbors();
        result
    }
}

impl<T: Real, const D: usize, K, N, E, I, S, B> Simulation<T, D, K, N, E, I, S, B> {
    /// The particles.
    pub fn particles(&self) -> &Particles<T, D> {
        &self.system.particles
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
    /// last rate evaluation).
    pub fn pairs(&self) -> &PairList<T, D> {
        &self.system.pairs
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
    fn equations_without_pair_rates_refuse_a_periodic_box() {
        let dx = 0.01;
        let ring = PeriodicBox::new([0.0], [200.0 * dx], [true]).unwrap();
        let equations = crate::CorrectedAcoustics::new(1.0, 340.0).unwrap();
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
}
