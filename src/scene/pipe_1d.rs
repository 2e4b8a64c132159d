//! The paper's 1D pipe: a plane wave driven from a source region into a quiet pipe.

use crate::analytic::PipeSolution;
use crate::equations::{AcousticEquations, LinearAcoustics, Linearisation};
use crate::error::{finite, positive, Error, Result};
use crate::integrator::{Integrator, LeapFrog};
use crate::kernel::{CubicSpline, Kernel};
use crate::metrics::ErrorNorms;
use crate::neighbor::{AllPairs, NeighborSearch};
use crate::particles::{Particles, Role};
use crate::scalar::Real;
use crate::simulation::{Simulation, SimulationBuilder};
use crate::source::PlaneWave;
use crate::stability::{GrowthBudget, Resolution, StabilityCheck, Warning};
use crate::trim::Trim;

/// The pipe's simulation: [`Simulation`] in 1D with the pipe's [`PlaneWave`] source,
/// its parameters in [`Simulation`]'s order (kernel, search, equations, integrator),
/// each defaulting to the paper's part.
pub type PipeSimulation<
    T,
    K = CubicSpline,
    N = AllPairs,
    E = LinearAcoustics<T>,
    I = LeapFrog<T, 1>,
> = Simulation<T, 1, K, N, E, I, PlaneWave<T, 1>>;

/// The paper's pipe problem (section 3 and Table 1).
///
/// Particles sit at `x = i dx` for every integer `i` with `x_min <= x <= x_max`. Those
/// with `x < x_source_end` are driven by the plane wave
/// $p = p_A \sin(\omega t - k x)$ (eq (14)); the others start at rest and are
/// integrated. The particle mass is `rho0 dx`, the smoothing length `h = h_ratio dx`
/// and the time step `dt = courant h / c0`.
///
/// All fields are in SI units; [`Pipe1d::table1`] gives the paper's values.
///
/// By default the simulation leaves out what cannot change the answer of a run to
/// `t_end` ([`trim`](Self::trim), [`Trim::wave`]): the driven particles far from every
/// fluid particle, and the particles (of the far field) that the wave cannot reach by
/// `t_end`. [`errors`](Self::errors) and [`pressure_profile`](Self::pressure_profile)
/// count the trimmed fluid particles at rest, which is their state in the full pipe to
/// within `1e-10 pA` (`tests/trimming.rs`). Set `trim: false` to simulate the whole
/// domain, as the paper does, or to run past `t_end`.
///
/// ```
/// use sph_acoustics::Pipe1d;
/// let pipe = Pipe1d { dx: 0.2, ..Pipe1d::table1() };
/// let mut sim = pipe.build::<f64>().unwrap();
/// let stats = sim.run(pipe.t_end).unwrap();
/// let errors = pipe.errors(&sim);
/// assert!(errors.eps_wave < 2e-3, "{errors:?}");
/// // The fluid farther than 1.25 c0 t_end + 20 h = 55.5 m from the driven particles
/// // (beyond x = 55.3 m) is left out, ...
/// assert_eq!(stats.fluid_particles, 277);
/// // ... and counted at rest by the error norms.
/// assert_eq!(errors.n_domain, 351);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Pipe1d {
    /// Particle spacing `dx` (m).
    pub dx: f64,
    /// Smoothing length over spacing, `h / dx` (3.25 in the paper).
    pub h_ratio: f64,
    /// Courant number `C = c0 dt / h`.
    pub courant: f64,
    /// Pressure amplitude `pA` (Pa).
    pub amplitude: f64,
    /// Angular frequency `w` (rad/s).
    pub omega: f64,
    /// Sound speed `c0` (m/s).
    pub c0: f64,
    /// Quiescent density `rho0` (kg/m, per unit cross-section).
    pub rho0: f64,
    /// End time (s).
    pub t_end: f64,
    /// Left end of the particle domain (m).
    pub x_min: f64,
    /// Particles left of this (m) are driven.
    pub x_source_end: f64,
    /// Right end of the particle domain (m).
    pub x_max: f64,
    /// Density factors of the equations.
    pub linearisation: Linearisation,
    /// Leave out what cannot affect the answer of a run to `t_end`
    /// ([`trim_rule`](Self::trim_rule)); `true` in [`table1`](Self::table1). A trimmed
    /// pipe is built for a run to `t_end`: to run it further, set `false`.
    pub trim: bool,
}

impl Default for Pipe1d {
    fn default() -> Self {
        Self::table1()
    }
}

impl Pipe1d {
    /// Table 1 of the paper: dx 0.04 m, h 0.13 m, C 0.05, pA 50 Pa, w 50 rad/s,
    /// c0 340 m/s, rho0 1, t 0.1 s, particles from -10 m to 70 m, source `x < 0`; the
    /// simulation trims what cannot affect its answer ([`trim`](Self::trim)).
    pub fn table1() -> Self {
        Self {
            dx: 0.04,
            h_ratio: 3.25,
            courant: 0.05,
            amplitude: 50.0,
            omega: 50.0,
            c0: 340.0,
            rho0: 1.0,
            t_end: 0.1,
            x_min: -10.0,
            x_source_end: 0.0,
            x_max: 70.0,
            linearisation: Linearisation::Paper,
            trim: true,
        }
    }

    /// What [`build`](Self::build) leaves out: [`Trim::wave`] for `c0`, `t_end` and `h`
    /// when [`trim`](Self::trim) is set (driven particles farther than `2 h` beyond the
    /// search radius from every fluid particle, and particles farther than
    /// `1.25 c0 t_end + 20 h` from every driven one), else [`Trim::none`].
    pub fn trim_rule<T: Real>(&self) -> Trim<T> {
        if self.trim {
            Trim::wave(T::of(self.c0), T::of(self.t_end), T::of(self.h()))
        } else {
            Trim::none()
        }
    }

    /// The most particles [`validate`](Self::validate) accepts (1e8: about 4 GB of fields).
    pub const MAX_PARTICLES: f64 = 1e8;

    /// Smoothing length `h = h_ratio dx` (m).
    pub fn h(&self) -> f64 {
        self.h_ratio * self.dx
    }

    /// Time step `dt = C h / c0` (s).
    pub fn dt(&self) -> f64 {
        self.courant * self.h() / self.c0
    }

    /// The exact solution.
    pub fn solution<T: Real>(&self) -> PipeSolution<T> {
        PipeSolution {
            amplitude: T::of(self.amplitude),
            omega: T::of(self.omega),
            c0: T::of(self.c0),
            x_front: T::of(self.x_source_end),
        }
    }

    /// Checks every parameter; called by [`build`](Self::build).
    ///
    /// Besides ranges and finiteness it refuses finite but absurd inputs with
    /// [`Error::InvalidParameter`]: `h_ratio < 0.5` (`h < dx/2`: the support `2h` holds no
    /// neighbour, nothing propagates), `dx` larger than the domain `[x_min, x_max]` (a
    /// source or propagation region without particles is [`Error::EmptyDomain`]), an
    /// amplitude `pA >= rho0 c0^2` (the density `rho0 + drho` would reach zero) or zero
    /// (the error norms are relative to it), and more
    /// than [`MAX_PARTICLES`](Self::MAX_PARTICLES) particles. Large
    /// but possible amplitudes are a [`Warning`] ([`warnings`](Self::warnings)).
    pub fn validate(&self) -> Result<()> {
        self.validate_core()?;
        if self.h_ratio < 0.5 {
            return Err(Error::InvalidParameter {
                name: "h_ratio",
                value: self.h_ratio,
                reason: "h < dx/2: the kernel support holds no neighbour",
            });
        }
        if self.dx > self.x_max - self.x_min {
            return Err(Error::InvalidParameter {
                name: "dx",
                value: self.dx,
                reason: "larger than the domain [x_min, x_max]",
            });
        }
        let count = (self.x_max - self.x_min) / self.dx;
        if count > Self::MAX_PARTICLES {
            return Err(Error::InvalidParameter {
                name: "dx",
                value: self.dx,
                reason: "more than 1e8 particles in [x_min, x_max]",
            });
        }
        if self.amplitude == 0.0 {
            return Err(Error::InvalidParameter {
                name: "amplitude",
                value: self.amplitude,
                reason: "zero: the error norms are relative to the amplitude",
            });
        }
        if self.omega <= 0.0 {
            return Err(Error::InvalidParameter {
                name: "omega",
                value: self.omega,
                reason: "must be positive (rad/s): zero drives no wave",
            });
        }
        if self.amplitude.abs() < 1e-30 * self.rho0 * self.c0 * self.c0 {
            return Err(Error::InvalidParameter {
                name: "amplitude",
                value: self.amplitude,
                reason:
                    "|pA| / (rho0 c0^2) below 1e-30: drho would lose its digits (subnormal in f32)",
            });
        }
        if self.amplitude.abs() >= self.rho0 * self.c0 * self.c0 {
            return Err(Error::InvalidParameter {
                name: "amplitude",
                value: self.amplitude,
                reason: "|pA| >= rho0 c0^2: the density rho0 + drho would reach zero",
            });
        }
        if 2.0 * self.h() > self.x_max - self.x_min {
            return Err(Error::InvalidParameter {
                name: "h_ratio",
                value: self.h_ratio,
                reason:
                    "the kernel support 2h = 2 h_ratio dx is wider than the pipe [x_min, x_max]",
            });
        }
        // The builder refuses it too, but only after the stability check, whose budget
        // is this count.
        let steps = self.steps();
        if steps.is_nan() || steps > crate::simulation::DEFAULT_MAX_STEPS as f64 {
            return Err(Error::TooManySteps {
                steps,
                limit: crate::simulation::DEFAULT_MAX_STEPS,
            });
        }
        Ok(())
    }

    /// Points per wavelength, neighbours per support, `h/dx` and the acoustic Mach number
    /// `pA / (rho0 c0^2)` of this pipe.
    pub fn resolution(&self) -> Resolution {
        let h = self.h();
        let support = 2.0 * h;
        let neighbours =
            2 * ((support / self.dx * (1.0 - 1e-12)).ceil() as usize).saturating_sub(1);
        Resolution {
            points_per_wavelength: 2.0 * core::f64::consts::PI * self.c0
                / (self.omega.abs() * self.dx),
            neighbours_per_support: neighbours,
            h_over_dx: self.h_ratio,
            mach: self.amplitude.abs() / (self.rho0 * self.c0 * self.c0),
        }
    }

    /// What makes this pipe's answer unreliable (under-resolution, too few neighbours,
    /// amplitude past the linear regime), as values; empty for Table 1.
    pub fn warnings(&self) -> Vec<Warning> {
        self.resolution().warnings(1)
    }

    /// Steps of a run to `t_end` at this pipe's `dt`.
    pub fn steps(&self) -> f64 {
        (self.t_end / self.dt()).ceil().max(1.0)
    }

    /// The checks of [`validate`](Self::validate) that existed before the stability
    /// checks.
    fn validate_core(&self) -> Result<()> {
        positive("dx", self.dx)?;
        positive("h_ratio", self.h_ratio)?;
        positive("courant", self.courant)?;
        finite("amplitude", self.amplitude)?;
        finite("omega", self.omega)?;
        positive("c0", self.c0)?;
        positive("rho0", self.rho0)?;
        positive("t_end", self.t_end)?;
        finite("x_min", self.x_min)?;
        finite("x_source_end", self.x_source_end)?;
        finite("x_max", self.x_max)?;
        if self.x_min >= self.x_source_end {
            return Err(Error::InvalidParameter {
                name: "x_min",
                value: self.x_min,
                reason: "must be left of x_source_end",
            });
        }
        if self.x_source_end >= self.x_max {
            return Err(Error::InvalidParameter {
                name: "x_max",
                value: self.x_max,
                reason: "must be right of x_source_end",
            });
        }
        let (i_min, i_source, i_max) = self.index_range();
        if i_source <= i_min {
            return Err(Error::EmptyDomain {
                what: "source region [x_min, x_source_end) holds no particle at this dx",
            });
        }
        if i_max < i_source {
            return Err(Error::EmptyDomain {
                what: "propagation region [x_source_end, x_max] holds no particle at this dx",
            });
        }
        Ok(())
    }

    /// Integer lattice indices: first particle, first fluid particle, last particle.
    fn index_range(&self) -> (i64, i64, i64) {
        let tol = 1e-9;
        let i_min = (self.x_min / self.dx - tol).ceil() as i64;
        let i_source = (self.x_source_end / self.dx - tol).ceil() as i64;
        let i_max = (self.x_max / self.dx + tol).floor() as i64;
        (i_min, i_source, i_max)
    }

    /// The particles at `t = 0`: driven at `x < x_source_end`, fluid at rest elsewhere.
    pub fn particles<T: Real>(&self) -> Result<Particles<T, 1>> {
        self.validate()?;
        let (i_min, i_source, i_max) = self.index_range();
        let n = (i_max - i_min + 1) as usize;
        let mut x = Vec::with_capacity(n);
        let mut role = Vec::with_capacity(n);
        for i in i_min..=i_max {
            x.push([T::of(i as f64 * self.dx)]);
            role.push(if i < i_source {
                Role::Driven
            } else {
                Role::Fluid
            });
        }
        Particles::at_rest(x, T::of(self.rho0 * self.dx), role)
    }

    /// The pipe with the default kernel, search and integrator, leaving out what
    /// [`trim_rule`](Self::trim_rule) names (as every `build` method does).
    pub fn build<T: Real>(&self) -> Result<PipeSimulation<T>> {
        self.build_with(CubicSpline, AllPairs, LeapFrog::new())
    }

    /// The pipe with the given kernel, search and integrator.
    ///
    /// The time step is checked against the stability limit with a growth budget of a
    /// factor 2 over the run's [`steps`](Self::steps) (see
    /// [`stability`](crate::stability)): [`Error::TimeStepAboveLimit`] above it. Use
    /// [`build_checked`](Self::build_checked) for another check or none.
    pub fn build_with<T, K, N, I>(
        &self,
        kernel: K,
        search: N,
        integrator: I,
    ) -> Result<PipeSimulation<T, K, N, LinearAcoustics<T>, I>>
    where
        T: Real,
        K: Kernel<T, 1>,
        N: NeighborSearch<T, 1>,
        I: Integrator<T, 1>,
    {
        self.build_checked(kernel, search, integrator, self.stability_check())
    }

    /// The check [`build_with`](Self::build_with) uses: a growth factor 2 over the run's
    /// [`steps`](Self::steps).
    pub fn stability_check(&self) -> StabilityCheck {
        StabilityCheck::Budget(GrowthBudget::over_steps(self.steps()))
    }

    /// The pipe with the given parts and time-step check
    /// ([`StabilityCheck::Off`] to run past the limit on purpose).
    pub fn build_checked<T, K, N, I>(
        &self,
        kernel: K,
        search: N,
        integrator: I,
        check: StabilityCheck,
    ) -> Result<PipeSimulation<T, K, N, LinearAcoustics<T>, I>>
    where
        T: Real,
        K: Kernel<T, 1>,
        N: NeighborSearch<T, 1>,
        I: Integrator<T, 1>,
    {
        let equations = LinearAcoustics::new(T::of(self.rho0), T::of(self.c0))?
            .with_linearisation(self.linearisation);
        self.build_with_equations_checked(kernel, search, equations, integrator, check)
    }

    /// The pipe with the given kernel, search, equations and integrator (the equations
    /// should use this pipe's `rho0`, `c0` and linearisation), with the time-step check of
    /// [`build_with`](Self::build_with).
    pub fn build_with_equations<T, K, N, E, I>(
        &self,
        kernel: K,
        search: N,
        equations: E,
        integrator: I,
    ) -> Result<PipeSimulation<T, K, N, E, I>>
    where
        T: Real,
        K: Kernel<T, 1>,
        N: NeighborSearch<T, 1>,
        E: AcousticEquations<T, 1>,
        I: Integrator<T, 1>,
    {
        let check = self.stability_check();
        self.build_with_equations_checked(kernel, search, equations, integrator, check)
    }

    /// [`build_with_equations`](Self::build_with_equations) with the given time-step check.
    pub fn build_with_equations_checked<T, K, N, E, I>(
        &self,
        kernel: K,
        search: N,
        equations: E,
        integrator: I,
        check: StabilityCheck,
    ) -> Result<PipeSimulation<T, K, N, E, I>>
    where
        T: Real,
        K: Kernel<T, 1>,
        N: NeighborSearch<T, 1>,
        E: AcousticEquations<T, 1>,
        I: Integrator<T, 1>,
    {
        let particles = self.particles::<T>()?;
        let source = PlaneWave::new(
            T::of(self.amplitude),
            T::of(self.omega),
            T::of(self.c0),
            T::of(self.rho0),
            [T::one()],
        )?;
        SimulationBuilder::new(
            particles,
            equations,
            source,
            T::of(self.h()),
            T::of(self.dt()),
        )
        .kernel(kernel)
        .search(search)
        .integrator(integrator)
        .stability_check(check)
        .trim(self.trim_rule())
        .build()
    }

    /// Errors of a pipe simulation against [`solution`](Self::solution) at its current
    /// time, over the fluid particles of the whole pipe, as listed by
    /// [`pressure_profile`](Self::pressure_profile) (trimmed ones at rest): the reached
    /// region is `x <= x_source_end + c0 t`.
    pub fn errors<T, K, N, I, E>(&self, sim: &PipeSimulation<T, K, N, E, I>) -> ErrorNorms
    where
        T: Real,
        K: Kernel<T, 1>,
        N: NeighborSearch<T, 1>,
        I: Integrator<T, 1>,
        E: AcousticEquations<T, 1>,
    {
        let front = self.solution::<f64>().front(sim.t().as_f64());
        let samples = self
            .pressure_profile(sim)
            .into_iter()
            .map(|[x, p, exact]| (x <= front, p, exact));
        ErrorNorms::from_samples(samples, self.amplitude)
    }

    /// Position (m), SPH pressure and exact pressure (Pa) at the simulation's time of
    /// every fluid particle of the pipe, in lattice order.
    ///
    /// The fluid particles that trimming left out ([`Simulation::original_indices`]
    /// says which were kept) are listed at rest, at their initial position with zero
    /// pressure: the state they have in the full pipe to within the trimming margin.
    /// A simulation whose indices do not fit this pipe's lattice is listed as it is.
    pub fn pressure_profile<T, K, N, I, E>(
        &self,
        sim: &PipeSimulation<T, K, N, E, I>,
    ) -> Vec<[f64; 3]>
    where
        T: Real,
        K: Kernel<T, 1>,
        N: NeighborSearch<T, 1>,
        I: Integrator<T, 1>,
        E: AcousticEquations<T, 1>,
    {
        let exact = self.solution::<f64>();
        let t = sim.t().as_f64();
        let particles = sim.particles();
        let simulated = |i: usize| {
            let x = particles.x()[i][0].as_f64();
            [x, sim.pressure(i).as_f64(), exact.pressure(x, t)]
        };
        let (i_min, i_source, i_max) = self.index_range();
        let lattice = usize::try_from(i_max - i_min + 1).unwrap_or(0);
        let kept = sim.original_indices();
        let fits = kept.len() <= lattice && kept.iter().all(|&k| k < lattice);
        if !fits || kept.len() == lattice {
            return (0..particles.len())
                .filter(|&i| particles.role()[i] == Role::Fluid)
                .map(simulated)
                .collect();
        }
        let mut at = vec![usize::MAX; lattice];
        for (i, &k) in kept.iter().enumerate() {
            at[k] = i;
        }
        let mut profile = Vec::with_capacity(lattice);
        for (k, &i) in at.iter().enumerate() {
            if i != usize::MAX {
                if particles.role()[i] == Role::Fluid {
                    profile.push(simulated(i));
                }
            } else if i_min + k as i64 >= i_source {
                let x = T::of((i_min + k as i64) as f64 * self.dx).as_f64();
                profile.push([x, 0.0, exact.pressure(x, t)]);
            }
        }
        profile
    }
}
