//! The integrators on a harmonic oscillator written as an `AcousticSystem`:
//! `d(drho)/dt = u`, `du/dt = -w^2 drho`, exact `drho = cos(w t)`, `u = -w sin(w t)`.

use sph_acoustics::{AcousticSystem, Integrator, LeapFrog, Particles, PredictorCorrector, Role};

struct Oscillator {
    particles: Particles<f64, 1>,
    omega: f64,
}

impl Oscillator {
    fn new(omega: f64) -> Self {
        let particles = Particles::new(
            vec![[0.0]],
            vec![[0.0]],
            vec![1.0],
            vec![1.0],
            vec![Role::Fluid],
        )
        .unwrap();
        Self { particles, omega }
    }

    fn energy(&self) -> f64 {
        let (d, u) = (self.particles.drho()[0], self.particles.u()[0][0]);
        self.omega * self.omega * d * d + u * u
    }
}

impl AcousticSystem<f64, 1> for Oscillator {
    fn particles(&self) -> &Particles<f64, 1> {
        &self.particles
    }
    fn particles_mut(&mut self) -> &mut Particles<f64, 1> {
        &mut self.particles
    }
    fn drive(&mut self, _t: f64) {}
    fn advects(&self) -> bool {
        false
    }
    fn positions_changed(&mut self) {}
    fn density_rate(&mut self, out: &mut [f64]) -> u64 {
        out[0] = self.particles.u()[0][0];
        0
    }
    fn velocity_rate(&mut self, out: &mut [[f64; 1]]) -> u64 {
        out[0][0] = -self.omega * self.omega * self.particles.drho()[0];
        0
    }
}

/// Error in (drho, u/w) at t_end after integrating with `steps` steps.
fn error_after<I: Integrator<f64, 1>>(mut integrator: I, steps: u64, t_end: f64) -> f64 {
    let omega = 2.0 * std::f64::consts::PI;
    let mut system = Oscillator::new(omega);
    let dt = t_end / steps as f64;
    for k in 0..steps {
        integrator.step(&mut system, k as f64 * dt, dt);
    }
    let d = system.particles().drho()[0] - (omega * t_end).cos();
    let u = system.particles().u()[0][0] / omega + (omega * t_end).sin();
    (d * d + u * u).sqrt()
}

fn assert_second_order<I: Integrator<f64, 1>>(make: impl Fn() -> I) {
    // Three periods, 100..800 steps per period: asymptotic regime, far from round-off.
    let errors: Vec<f64> = [300u64, 600, 1200, 2400]
        .iter()
        .map(|&n| error_after(make(), n, 3.0))
        .collect();
    for pair in errors.windows(2) {
        let ratio = pair[0] / pair[1];
        // Second order: halving dt divides the error by 4 (3.9..4.1 leaves room for the
        // O(dt^3) term at 100 steps per period, and excludes orders 1 and 3).
        assert!(
            (3.9..4.1).contains(&ratio),
            "ratio {ratio} from errors {errors:?}"
        );
    }
}

#[test]
fn leap_frog_is_second_order() {
    assert_second_order(LeapFrog::new);
}

#[test]
fn predictor_corrector_is_second_order() {
    assert_second_order(PredictorCorrector::new);
}

/// Over 1e5 steps the symplectic leap-frog keeps the energy within O((w dt)^2) of its
/// start, without drift; the predictor-corrector amplifies it.
#[test]
fn leap_frog_energy_is_bounded_and_predictor_corrector_grows() {
    let omega = 2.0 * std::f64::consts::PI;
    let dt = 0.05 / omega; // w dt = 0.05
    let steps = 100_000;
    let mut lf = LeapFrog::new();
    let mut pc = PredictorCorrector::new();
    let (mut a, mut b) = (Oscillator::new(omega), Oscillator::new(omega));
    let e0 = a.energy();
    let mut worst = 0.0f64;
    for k in 0..steps {
        lf.step(&mut a, k as f64 * dt, dt);
        pc.step(&mut b, k as f64 * dt, dt);
        worst = worst.max((a.energy() / e0 - 1.0).abs());
    }
    // Störmer-Verlet conserves a modified energy; the true one oscillates by (w dt)^2/4.
    assert!(worst < 0.05 * 0.05, "leap-frog energy deviation {worst}");
    // Its amplification factor per step is |g| = 1 + (w dt)^4 / 4 + O((w dt)^6) (root of
    // 2 g^2 - (3z + 2) g + z = 0, z = i w dt; see docs/theory.md), so the energy grows
    // like exp(2 n (w dt)^4 / 4) = 1.369 here; 1% covers the O((w dt)^6) term.
    let growth = b.energy() / e0;
    let predicted = (2.0 * steps as f64 * 0.05f64.powi(4) / 4.0).exp();
    assert!(
        (growth / predicted - 1.0).abs() < 0.01,
        "predictor-corrector energy ratio {growth}, predicted {predicted}"
    );
}
