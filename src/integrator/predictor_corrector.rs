//! The predictor-corrector "leap-frog" of the Liu & Liu SPH code.

use core::ops::Range;

use super::{ensure_len, fluid_runs, AcousticSystem, Integrator};
use crate::scalar::Real;

/// The predictor-corrector variant of the leap-frog used in Liu & Liu's SPH book code:
/// the rates are evaluated once per step, at a half step predicted with the rates of the
/// previous step, and the corrector takes the full step from the saved state:
///
/// $$ y^{*} = y^n + \tfrac{\Delta t}{2} F^{n-1/2}, \qquad F^{n+1/2} = F(y^{*}), \qquad
///    y^{n+1} = y^n + \Delta t\, F^{n+1/2}, \qquad \mathbf x^{n+1} = \mathbf x^n + \Delta t\, \mathbf u^{*}, $$
///
/// for $y = (\delta\rho, \mathbf u)$. The first step predicts with rates evaluated at the
/// initial state. Second order and one rate evaluation per step, like [`LeapFrog`](super::LeapFrog),
/// but not symplectic: on an undamped wave it amplifies slightly every step, which is
/// harmless at the paper's Courant number 0.05 and visible near 0.5 (see
/// `docs/theory.md` and `docs/stability.md`).
#[derive(Debug, Clone, Default)]
pub struct PredictorCorrector<T, const D: usize> {
    du_dt: Vec<[T; D]>,
    ddrho_dt: Vec<T>,
    u_start: Vec<[T; D]>,
    drho_start: Vec<T>,
    rates_valid: bool,
    /// The runs of consecutive fluid particles, read from the roles at the first step
    /// and after every [`reset`](Integrator::reset).
    fluid: Vec<Range<usize>>,
}

impl<T: Real, const D: usize> PredictorCorrector<T, D> {
    /// A new integrator (buffers are allocated at the first step).
    pub fn new() -> Self {
        Self {
            du_dt: Vec::new(),
            ddrho_dt: Vec::new(),
            u_start: Vec::new(),
            drho_start: Vec::new(),
            rates_valid: false,
            fluid: Vec::new(),
        }
    }
}

impl<T: Real, const D: usize> Integrator<T, D> for PredictorCorrector<T, D> {
    fn step<S: AcousticSystem<T, D>>(&mut self, system: &mut S, t: T, dt: T) -> u64 {
        let n = system.particles().len();
        let half_dt = dt * T::of(0.5);
        let mut pairs = 0;
        if !self.rates_valid || self.du_dt.len() != n {
            ensure_len(&mut self.du_dt, n, [T::zero(); D]);
            ensure_len(&mut self.ddrho_dt, n, T::zero());
            ensure_len(&mut self.u_start, n, [T::zero(); D]);
            ensure_len(&mut self.drho_start, n, T::zero());
            fluid_runs(system.particles().role(), &mut self.fluid);
            system.drive_interacting(t);
            pairs += system.density_rate(&mut self.ddrho_dt);
            pairs += system.velocity_rate(&mut self.du_dt);
            self.rates_valid = true;
        }
        // Predictor: half step with the previous rates, saving the start of the step.
        {
            let fields = system.particles_mut().fields_mut();
            self.u_start.copy_from_slice(fields.u);
            self.drho_start.copy_from_slice(fields.drho);
            for i in self.fluid.iter().flat_map(|run| run.clone()) {
                fields.drho[i] = fields.drho[i] + half_dt * self.ddrho_dt[i];
                for k in 0..D {
                    fields.u[i][k] = fields.u[i][k] + half_dt * self.du_dt[i][k];
                }
            }
        }
        // Every driven particle moves with its velocity at the half step; without
        // advection only the rates read it.
        if system.advects() {
            system.drive(t + half_dt);
        } else {
            system.drive_interacting(t + half_dt);
        }
        pairs += system.density_rate(&mut self.ddrho_dt);
        pairs += system.velocity_rate(&mut self.du_dt);
        // Corrector: full step from the saved state with the half-step rates. Positions
        // move first, with the half-step velocities (driven particles with their
        // prescribed half-step velocity).
        if system.advects() {
            system.drift(dt);
        }
        {
            let fields = system.particles_mut().fields_mut();
            for i in self.fluid.iter().flat_map(|run| run.clone()) {
                fields.drho[i] = self.drho_start[i] + dt * self.ddrho_dt[i];
                for k in 0..D {
                    fields.u[i][k] = self.u_start[i][k] + dt * self.du_dt[i][k];
                }
            }
        }
        system.drive_interacting(t + dt);
        pairs
    }

    fn reset(&mut self) {
        self.rates_valid = false;
    }

    /// The half-step rates of the last step: `du/dt` and `d drho/dt`.
    fn carried_per_particle(&self) -> usize {
        D + 1
    }

    fn carry(&self, i: usize, out: &mut Vec<f64>) {
        match (self.du_dt.get(i), self.ddrho_dt.get(i)) {
            (Some(du), Some(ddrho)) if self.rates_valid => {
                out.extend(du.iter().map(|v| v.as_f64()));
                out.push(ddrho.as_f64());
            }
            _ => out.extend(core::iter::repeat(f64::NAN).take(D + 1)),
        }
    }

    fn adopt(&mut self, role: &[crate::particles::Role], values: &[f64]) -> bool {
        let n = role.len();
        let per = D + 1;
        if !self.rates_valid || values.len() != n * per {
            return false;
        }
        let fluid = |i: usize| role[i] == crate::particles::Role::Fluid;
        if (0..n).any(|i| fluid(i) && values[i * per..(i + 1) * per].iter().any(|v| v.is_nan())) {
            return false;
        }
        let of = |v: f64| if v.is_nan() { T::zero() } else { T::of(v) };
        self.du_dt.clear();
        self.ddrho_dt.clear();
        for v in values.chunks(per) {
            self.du_dt.push(core::array::from_fn(|k| of(v[k])));
            self.ddrho_dt.push(of(v[D]));
        }
        ensure_len(&mut self.u_start, n, [T::zero(); D]);
        ensure_len(&mut self.drho_start, n, T::zero());
        fluid_runs(role, &mut self.fluid);
        true
    }

    /// Above one for every `omega dt > 0` (`1 + (omega dt)^4 / 4` for small steps):
    /// [`predictor_corrector_amplification`](crate::stability::predictor_corrector_amplification).
    fn amplification(&self, omega_dt: f64) -> Option<f64> {
        Some(crate::stability::predictor_corrector_amplification(
            omega_dt,
        ))
    }
}
