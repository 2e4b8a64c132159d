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

/// The pipe with the default parts (cubic spline, all-pair search, leap-frog).
pub type PipeSimulation<
    T,
    K = CubicSpline,
    N = AllPairs,
    I = LeapFrog<T, 1>,
    E = LinearAcoustics<T>,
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
/// ```
/// use sph_acoustics::Pipe1d;
/// let pipe = Pipe1d { dx: 0.2, ..Pipe1d::table1() };
/// let mut sim = pipe.build::<f64>().unwrap();
/// let stats = sim.run(pipe.t_end).unwrap();
/// let errors = pipe.errors(&sim);
/// assert!(errors.eps_wave < 2e-3, "{errors:?}");
/// assert_eq!(stats.fluid_particles, 351);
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
}

impl Default for Pipe1d {
    fn default() -> Self {
        Self::table1()
    }
}

impl Pipe1d {
    /// Table 1 of the paper: dx 0.04 m, h 0.13 m, C 0.05, pA 50 Pa, w 50 rad/s,
    /// c0 340 m/s, rho0 1, t 0.1 s, particles from -10 m to 70 m, source `x < 0`.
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
        }
    }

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
    pub fn validate(&self) -> Result<()> {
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

    /// The pipe with the default kernel, search and integrator.
    pub fn build<T: Real>(&self) -> Result<PipeSimulation<T>> {
        self.build_with(CubicSpline, AllPairs, LeapFrog::new())
    }

    /// The pipe with the given kernel, search and integrator.
    pub fn build_with<T, K, N, I>(
        &self,
        kernel: K,
        search: N,
        integrator: I,
    ) -> Result<PipeSimulation<T, K, N, I>>
    where
        T: Real,
        K: Kernel<T, 1>,
        N: NeighborSearch<T, 1>,
        I: Integrator<T, 1>,
    {
        let equations = LinearAcoustics::new(T::of(self.rho0), T::of(self.c0))?
            .with_linearisation(self.linearisation);
        self.build_with_equations(kernel, search, equations, integrator)
    }

    /// The pipe with the given kernel, search, equations and integrator (the equations
    /// should use this pipe's `rho0`, `c0` and linearisation).
    pub fn build_with_equations<T, K, N, E, I>(
        &self,
        kernel: K,
        search: N,
        equations: E,
        integrator: I,
    ) -> Result<PipeSimulation<T, K, N, I, E>>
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
        .build()
    }

    /// Errors of a pipe simulation against [`solution`](Self::solution) at its current
    /// time, over the fluid particles: the reached region is `x <= x_source_end + c0 t`.
    pub fn errors<T, K, N, I, E>(&self, sim: &PipeSimulation<T, K, N, I, E>) -> ErrorNorms
    where
        T: Real,
        K: Kernel<T, 1>,
        N: NeighborSearch<T, 1>,
        I: Integrator<T, 1>,
        E: AcousticEquations<T, 1>,
    {
        let exact = self.solution::<f64>();
        let t = sim.t().as_f64();
        let front = exact.front(t);
        let particles = sim.particles();
        let samples = (0..particles.len())
            .filter(|&i| particles.role()[i] == Role::Fluid)
            .map(|i| {
                let x = particles.x()[i][0].as_f64();
                (x <= front, sim.pressure(i).as_f64(), exact.pressure(x, t))
            });
        ErrorNorms::from_samples(samples, self.amplitude)
    }
}
