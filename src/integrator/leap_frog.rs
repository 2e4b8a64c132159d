//! The symplectic kick-drift-kick leap-frog.

use core::ops::Range;

use super::{ensure_len, fluid_runs, zip_chunks, AcousticSystem, Integrator};
use crate::scalar::Real;

/// Kick-drift-kick leap-frog (Störmer-Verlet) with the density perturbation as the
/// "position" and the velocity as the "momentum" of the wave:
///
/// $$ \mathbf u^{n+1/2} = \mathbf u^n + \tfrac{\Delta t}{2} \dot{\mathbf u}(\mathbf x^n, \delta\rho^n), \qquad
///    \delta\rho^{n+1} = \delta\rho^n + \Delta t\, \dot{\delta\rho}(\mathbf x^n, \mathbf u^{n+1/2}), $$
/// $$ \mathbf x^{n+1} = \mathbf x^n + \Delta t\, \mathbf u^{n+1/2}, \qquad
///    \mathbf u^{n+1} = \mathbf u^{n+1/2} + \tfrac{\Delta t}{2} \dot{\mathbf u}(\mathbf x^{n+1}, \delta\rho^{n+1}). $$
///
/// Second order, time reversible and symplectic: for the linear wave it neither damps
/// nor amplifies below its stability limit. Each step costs one density-rate and one
/// velocity-rate evaluation (the velocity rate at the end of a step is reused at the
/// start of the next). Driven particles are prescribed at `t + dt/2` for the density
/// rate and at `t + dt` for the velocity rate.
#[derive(Debug, Clone, Default)]
pub struct LeapFrog<T, const D: usize> {
    du_dt: Vec<[T; D]>,
    ddrho_dt: Vec<T>,
    acceleration_valid: bool,
    /// The runs of consecutive fluid particles, read from the roles at the first step
    /// and after every [`reset`](Integrator::reset): the kicks loop over them without a
    /// test per particle.
    fluid: Vec<Range<usize>>,
}

impl<T: Real, const D: usize> LeapFrog<T, D> {
    /// A new integrator (buffers are allocated at the first step).
    pub fn new() -> Self {
        Self {
            du_dt: Vec::new(),
            ddrho_dt: Vec::new(),
            acceleration_valid: false,
            fluid: Vec::new(),
        }
    }
}

impl<T: Real, const D: usize> Integrator<T, D> for LeapFrog<T, D> {
    fn step<S: AcousticSystem<T, D>>(&mut self, system: &mut S, t: T, dt: T) -> u64 {
        let n = system.particles().len();
        let half_dt = dt * T::of(0.5);
        let mut pairs = 0;
        if !self.acceleration_valid || self.du_dt.len() != n {
            ensure_len(&mut self.du_dt, n, [T::zero(); D]);
            ensure_len(&mut self.ddrho_dt, n, T::zero());
            fluid_runs(system.particles().role(), &mut self.fluid);
            system.drive_interacting(t);
            pairs += system.velocity_rate(&mut self.du_dt);
            self.acceleration_valid = true;
        }
        kick(system, &self.du_dt, &self.fluid, half_dt);
        // Every driven particle moves with its velocity at the half step; without
        // advection only the rates read it.
        if system.advects() {
            system.drive(t + half_dt);
        } else {
            system.drive_interacting(t + half_dt);
        }
        pairs += system.density_rate(&mut self.ddrho_dt);
        {
            let drho = system.particles_mut().fields_mut().drho;
            for run in &self.fluid {
                zip_chunks(
                    &mut drho[run.clone()],
                    &self.ddrho_dt[run.clone()],
                    |drho, rates| {
                        for (drho, rate) in drho.iter_mut().zip(rates) {
                            *drho = *drho + dt * *rate;
                        }
                    },
                );
            }
        }
        if system.advects() {
            // Driven particles move too, with their prescribed velocity.
            system.drift(dt);
        }
        system.drive_interacting(t + dt);
        pairs += system.velocity_rate(&mut self.du_dt);
        kick(system, &self.du_dt, &self.fluid, half_dt);
        pairs
    }

    fn reset(&mut self) {
        self.acceleration_valid = false;
    }

    /// The velocity rate of the end of the last step.
    fn carried_per_particle(&self) -> usize {
        D
    }

    fn carry(&self, i: usize, out: &mut Vec<f64>) {
        match self.du_dt.get(i) {
            Some(rate) if self.acceleration_valid => out.extend(rate.iter().map(|v| v.as_f64())),
            _ => out.extend([f64::NAN; D]),
        }
    }

    fn adopt(&mut self, role: &[crate::particles::Role], values: &[f64]) -> bool {
        let n = role.len();
        if !self.acceleration_valid || values.len() != n * D {
            return false;
        }
        let fluid = |i: usize| role[i] == crate::particles::Role::Fluid;
        if (0..n).any(|i| fluid(i) && values[i * D..(i + 1) * D].iter().any(|v| v.is_nan())) {
            return false;
        }
        self.du_dt.clear();
        self.du_dt.extend(values.chunks(D).map(|v| {
            core::array::from_fn(|k| {
                if v[k].is_nan() {
                    T::zero()
                } else {
                    T::of(v[k])
                }
            })
        }));
        ensure_len(&mut self.ddrho_dt, n, T::zero());
        fluid_runs(role, &mut self.fluid);
        true
    }

    /// Neutral (`|G| = 1`) for `omega dt <= 2`, unstable beyond:
    /// [`leap_frog_amplification`](crate::stability::leap_frog_amplification).
    fn amplification(&self, omega_dt: f64) -> Option<f64> {
        Some(crate::stability::leap_frog_amplification(omega_dt))
    }
}

/// `u += dt * du_dt` on the fluid particles, run by run.
fn kick<T: Real, const D: usize, S: AcousticSystem<T, D>>(
    system: &mut S,
    du_dt: &[[T; D]],
    fluid: &[Range<usize>],
    dt: T,
) {
    let fields = system.particles_mut().fields_mut();
    for run in fluid {
        zip_chunks(
            &mut fields.u[run.clone()],
            &du_dt[run.clone()],
            |u, du_dt| {
                for (u, a) in u.iter_mut().zip(du_dt) {
                    for k in 0..D {
                        u[k] = u[k] + dt * a[k];
                    }
                }
            },
        );
    }
}
