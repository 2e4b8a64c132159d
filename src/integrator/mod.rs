//! Time integrators and the system view they advance.
//!
//! An [`Integrator`] advances an [`AcousticSystem`] by one step. The system gives access
//! to the particles, prescribes its driven particles at a time, refreshes its neighbour
//! data when positions change, and evaluates the two rates separately. Integrators own
//! their scratch buffers and allocate them once, at the first step.
//!
//! - [`LeapFrog`]: the symplectic kick-drift-kick leap-frog (default);
//! - [`PredictorCorrector`]: the Liu & Liu predictor-corrector "leap-frog".

mod leap_frog;
mod predictor_corrector;

pub use leap_frog::LeapFrog;
pub use predictor_corrector::PredictorCorrector;

use crate::particles::Particles;
use crate::scalar::Real;

/// What an integrator sees of a simulation: state, driving and rates.
///
/// The simulation driver implements it for its scenes; tests implement it for model
/// problems such as a harmonic oscillator.
pub trait AcousticSystem<T: Real, const D: usize> {
    /// The particles.
    fn particles(&self) -> &Particles<T, D>;

    /// The particles, for the integrator to update.
    fn particles_mut(&mut self) -> &mut Particles<T, D>;

    /// Prescribes the fields of the driven particles at time `t` (s).
    fn drive(&mut self, t: T);

    /// Prescribes at time `t` (s) at least the driven particles that a rate can read
    /// (for the simulation driver: those some fluid particle's neighbour list names).
    /// The others may lag behind, and the system brings them up to `t` before anyone
    /// else can read them, so an integrator calls this instead of
    /// [`drive`](Self::drive) where only rates read the driven fields next. Where the
    /// driven particles move with their prescribed velocity it calls `drive`. The
    /// default calls `drive`.
    fn drive_interacting(&mut self, t: T) {
        self.drive(t);
    }

    /// Whether particles move with their velocity.
    fn advects(&self) -> bool;

    /// Tells the system that positions have changed (it may refresh its neighbour list).
    /// An integrator that changes positions through
    /// [`particles_mut`](Self::particles_mut) must call it before the next rate: the
    /// system's stored pair gradients belong to the positions they were formed at.
    fn positions_changed(&mut self);

    /// Moves every particle, driven ones too, by `dt` (s) times its velocity,
    /// `x += dt u`, then refreshes the neighbour data as
    /// [`positions_changed`](Self::positions_changed) does. Integrators call it when the
    /// system [`advects`](Self::advects). The default does exactly that in two passes;
    /// a system may fuse them, with the same result.
    fn drift(&mut self, dt: T) {
        let fields = self.particles_mut().fields_mut();
        for (x, u) in fields.x.iter_mut().zip(fields.u.iter()) {
            for k in 0..D {
                x[k] = x[k] + dt * u[k];
            }
        }
        self.positions_changed();
    }

    /// Writes `d(drho)/dt` of every particle into `out`; returns pair interactions.
    fn density_rate(&mut self, out: &mut [T]) -> u64;

    /// Writes `du/dt` of every particle into `out`; returns pair interactions.
    fn velocity_rate(&mut self, out: &mut [[T; D]]) -> u64;
}

/// Advances an [`AcousticSystem`] by one time step.
///
/// Only particles with [`Role::Fluid`](crate::Role::Fluid) are integrated; after a step
/// the driven particles hold their prescribed values at the new time (those no rate
/// reads may lag until the system brings them up to date, see
/// [`AcousticSystem::drive_interacting`]).
///
/// A step must move the particles when the system [`advects`](AcousticSystem::advects)
/// (the paper's linearisation does): call [`drift`](AcousticSystem::drift), or move
/// them through [`particles_mut`](AcousticSystem::particles_mut) and call
/// [`positions_changed`](AcousticSystem::positions_changed). A [`Simulation`](crate::Simulation)
/// whose integrator forgets stops with [`Error::IntegratorIgnoresAdvection`](crate::Error::IntegratorIgnoresAdvection).
///
/// # Example: forward Euler, as a user-defined integrator
///
/// ```
/// use sph_acoustics::*;
///
/// /// Forward Euler (first order, unstable for waves: an example only).
/// #[derive(Default)]
/// struct Euler { drho_rate: Vec<f64>, u_rate: Vec<[f64; 1]> }
///
/// impl Integrator<f64, 1> for Euler {
///     fn step<S: AcousticSystem<f64, 1>>(&mut self, system: &mut S, t: f64, dt: f64) -> u64 {
///         let n = system.particles().len();
///         self.drho_rate.resize(n, 0.0);
///         self.u_rate.resize(n, [0.0]);
///         system.drive(t);
///         let pairs = system.density_rate(&mut self.drho_rate) + system.velocity_rate(&mut self.u_rate);
///         // Positions first, with the velocity at t: x += dt u (driven particles too).
///         if system.advects() {
///             system.drift(dt);
///         }
///         let fields = system.particles_mut().fields_mut();
///         for i in 0..n {
///             if fields.role[i] == Role::Fluid {
///                 fields.drho[i] += dt * self.drho_rate[i];
///                 fields.u[i][0] += dt * self.u_rate[i][0];
///             }
///         }
///         system.drive(t + dt);
///         pairs
///     }
///     fn reset(&mut self) {}
/// }
///
/// let pipe = Pipe1d { dx: 0.5, t_end: 0.01, ..Pipe1d::table1() };
/// let mut sim = pipe.build_with(CubicSpline, AllPairs, Euler::default()).unwrap();
/// let stats = sim.run(pipe.t_end).unwrap();
/// assert!(stats.steps > 0);
/// ```
pub trait Integrator<T: Real, const D: usize> {
    /// Advances `system` from time `t` to `t + dt` (s); returns the pair interactions
    /// evaluated.
    fn step<S: AcousticSystem<T, D>>(&mut self, system: &mut S, t: T, dt: T) -> u64;

    /// Forgets rates cached from the previous step (call after the state was changed
    /// from outside the integrator).
    fn reset(&mut self);

    /// The amplification factor `|G(theta)|` of one step on an undamped oscillator of
    /// angular frequency `omega`, as a function of `theta = omega dt` (the largest
    /// modulus of the step matrix's eigenvalues, including any rates the integrator
    /// carries from step to step); `None` if unknown (the default).
    ///
    /// The builder uses it with the scene's fastest mode to refuse a time step above the
    /// limit (see [`stability`](crate::stability)); an integrator returning `None` is
    /// built without that check. It must not decrease with `theta`.
    fn amplification(&self, omega_dt: f64) -> Option<f64> {
        let _ = omega_dt;
        None
    }

    /// How many values a particle the integrator carries from one step to the next
    /// (the rates it reuses): what travels with a particle that a distributed run hands
    /// to another rank ([`carry`](Self::carry), [`adopt`](Self::adopt)). 0, the default,
    /// for an integrator that carries none or cannot hand them over: the simulation then
    /// [`reset`](Self::reset)s it after such a hand-over, and its next step recomputes
    /// the rates (at that step's time, whose last bit can differ from the end time of
    /// the step before).
    fn carried_per_particle(&self) -> usize {
        0
    }

    /// Appends the [`carried_per_particle`](Self::carried_per_particle) values of
    /// particle `i` to `out` (NaN where it holds none yet).
    fn carry(&self, i: usize, out: &mut Vec<f64>) {
        let _ = (i, out);
    }

    /// Takes up the carried values of a new set of particles with roles `role`, in
    /// order, [`carried_per_particle`](Self::carried_per_particle) each; `false` when it
    /// cannot (a value missing where a fluid particle needs one), and the caller then
    /// resets it.
    fn adopt(&mut self, role: &[crate::particles::Role], values: &[f64]) -> bool {
        let _ = (role, values);
        false
    }
}

/// Writes into `runs` the ranges of consecutive [`Role::Fluid`](crate::Role::Fluid)
/// particles in `role`, in order (allocates only when there are more runs than before).
pub(crate) fn fluid_runs(role: &[crate::particles::Role], runs: &mut Vec<core::ops::Range<usize>>) {
    runs.clear();
    let mut i = 0;
    while i < role.len() {
        if role[i] == crate::particles::Role::Fluid {
            let start = i;
            while i < role.len() && role[i] == crate::particles::Role::Fluid {
                i += 1;
            }
            runs.push(start..i);
        } else {
            i += 1;
        }
    }
}

/// Resizes a scratch buffer to `n` entries (allocates only when `n` grows).
pub(crate) fn ensure_len<V: Copy>(buffer: &mut Vec<V>, n: usize, fill: V) {
    if buffer.len() != n {
        buffer.resize(n, fill);
    }
}

/// The shortest slice the per-particle passes split across threads (`parallel`
/// feature), in chunks of a quarter of it: below it a pass runs serially, as spawning
/// tasks costs more than a few microseconds of streaming saves.
#[cfg(feature = "parallel")]
pub(crate) const PARALLEL_MIN_PARTICLES: usize = 1 << 15;

/// `f` over matching chunks of `a` and `b` (equal lengths): in parallel chunks of
/// [`PARALLEL_MIN_PARTICLES`] / 4 with the `parallel` feature when the slices are long,
/// serially otherwise. A map: the result is bitwise the same either way.
#[inline]
pub(crate) fn zip_chunks<A: Send, B: Sync>(
    a: &mut [A],
    b: &[B],
    f: impl Fn(&mut [A], &[B]) + Sync,
) {
    debug_assert_eq!(a.len(), b.len());
    #[cfg(feature = "parallel")]
    if a.len() >= PARALLEL_MIN_PARTICLES {
        use rayon::prelude::*;
        const CHUNK: usize = PARALLEL_MIN_PARTICLES / 4;
        a.par_chunks_mut(CHUNK)
            .zip(b.par_chunks(CHUNK))
            .for_each(|(a, b)| f(a, b));
        return;
    }
    f(a, b);
}
