//! The predicted stability limits against runs.
//!
//! - On a periodic ring (a model [`AcousticSystem`] whose modes are exactly the lattice
//!   Fourier modes), a single mode's growth per step matches the integrator's
//!   amplification factor at `omega dt` from the lattice symbol, for both integrators,
//!   and the ring's Lanczos estimate matches the largest lattice frequency.
//! - On the pipe, the builder refuses `dt` above the limit, a run at 0.95 of it stays
//!   bounded over many periods and a run at 1.05 of it stops with a growth error.

use sph_acoustics::stability::{
    lattice_spectrum, lattice_symbol, leap_frog_amplification, max_stable_dt,
    operator_max_frequency, predictor_corrector_amplification, stable_omega_dt, GrowthBudget,
};
use sph_acoustics::*;

/// A periodic 1D lattice of `n` particles with the strictly linear SPH equations.
struct Ring {
    particles: Particles<f64, 1>,
    /// (offset, gradient of W at x_i - x_{i+offset}).
    stencil: Vec<(isize, f64)>,
    mass: f64,
    c0: f64,
    rho0: f64,
}

impl Ring {
    fn new(n: usize, dx: f64, h_ratio: f64, c0: f64, rho0: f64) -> Self {
        let h = h_ratio * dx;
        let x = (0..n).map(|i| [i as f64 * dx]).collect();
        let particles = Particles::at_rest(x, rho0 * dx, vec![Role::Fluid; n]).unwrap();
        let reach = (2.0 * h_ratio).ceil() as isize;
        assert!(2 * reach < n as isize);
        let stencil = (-reach..=reach)
            .filter(|&o| o != 0)
            .map(|o| {
                let xij = -(o as f64) * dx;
                (
                    o,
                    Kernel::<f64, 1>::gradient(&CubicSpline, [xij], xij.abs(), h)[0],
                )
            })
            .collect();
        Self {
            particles,
            stencil,
            mass: rho0 * dx,
            c0,
            rho0,
        }
    }

    fn j(&self, i: usize, o: isize) -> usize {
        let n = self.particles.len() as isize;
        (i as isize + o).rem_euclid(n) as usize
    }

    fn energy(&self) -> f64 {
        let p = &self.particles;
        (0..p.len())
            .map(|i| {
                self.mass
                    * (0.5 * p.u()[i][0].powi(2)
                        + 0.5 * (self.c0 / self.rho0).powi(2) * p.drho()[i].powi(2))
            })
            .sum()
    }

    /// The leap-frog's modified energy `E - dt^2/8 sum_i m_i |du_i/dt|^2`, which it
    /// conserves exactly for a linear system (per mode `p^2 + (1 - theta^2/4) q^2`).
    fn modified_energy(&mut self, dt: f64) -> f64 {
        let mut a = vec![[0.0]; self.particles.len()];
        self.velocity_rate(&mut a);
        self.energy() - dt * dt / 8.0 * a.iter().map(|a| self.mass * a[0] * a[0]).sum::<f64>()
    }

    /// A travelling lattice mode of wavenumber `k` (rad/m), amplitude `drho`.
    fn set_mode(&mut self, k: f64, drho: f64) {
        let (c0, rho0) = (self.c0, self.rho0);
        let fields = self.particles.fields_mut();
        for i in 0..fields.x.len() {
            let phase = k * fields.x[i][0];
            fields.drho[i] = drho * phase.cos();
            fields.u[i] = [c0 / rho0 * drho * phase.cos()];
        }
    }
}

impl AcousticSystem<f64, 1> for Ring {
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
        let u = self.particles.u();
        for (i, o) in out.iter_mut().enumerate() {
            *o = self
                .stencil
                .iter()
                .map(|&(off, g)| self.mass * (u[i][0] - u[self.j(i, off)][0]) * g)
                .sum();
        }
        0
    }
    fn velocity_rate(&mut self, out: &mut [[f64; 1]]) -> u64 {
        let drho = self.particles.drho();
        let factor = self.c0 * self.c0 / (self.rho0 * self.rho0);
        for (i, o) in out.iter_mut().enumerate() {
            o[0] = -self
                .stencil
                .iter()
                .map(|&(off, g)| self.mass * factor * (drho[i] + drho[self.j(i, off)]) * g)
                .sum::<f64>();
        }
        0
    }
}

const N: usize = 64;
const DX: f64 = 0.04;
const H_RATIO: f64 = 3.25;
const C0: f64 = 340.0;

/// The ring's wavenumber closest to the fastest lattice mode, and its frequency.
fn fastest_ring_mode() -> (f64, f64) {
    let k_star = lattice_spectrum::<f64, 1, _>(&CubicSpline, H_RATIO * DX, DX)
        .unwrap()
        .k_max[0];
    let dk = 2.0 * std::f64::consts::PI / (N as f64 * DX);
    let k = (k_star / dk).round() * dk;
    let omega = C0 * lattice_symbol::<f64, 1, _>(&CubicSpline, H_RATIO * DX, DX, [k])[0].abs();
    (k, omega)
}

/// Runs `steps` steps of `integrator` on a ring mode at `omega dt = theta`; returns the
/// energy after every step over the initial energy.
fn ring_energies<I: Integrator<f64, 1>>(mut integrator: I, theta: f64, steps: usize) -> Vec<f64> {
    let (k, omega) = fastest_ring_mode();
    let mut ring = Ring::new(N, DX, H_RATIO, C0, 1.0);
    ring.set_mode(k, 1e-6);
    let e0 = ring.energy();
    let dt = theta / omega;
    (0..steps)
        .map(|n| {
            integrator.step(&mut ring, n as f64 * dt, dt);
            ring.energy() / e0
        })
        .collect()
}

/// Growth of the amplitude per step between steps `a` and `b` (from the energy).
fn growth_per_step(e: &[f64], a: usize, b: usize) -> f64 {
    (e[b] / e[a]).powf(0.5 / (b - a) as f64)
}

#[test]
fn ring_lanczos_finds_the_largest_lattice_frequency() {
    let mut ring = Ring::new(N, DX, H_RATIO, C0, 1.0);
    let estimate = operator_max_frequency(&mut ring, 64);
    let dk = 2.0 * std::f64::consts::PI / (N as f64 * DX);
    let exact = (0..=N / 2)
        .map(|m| {
            C0 * lattice_symbol::<f64, 1, _>(&CubicSpline, H_RATIO * DX, DX, [m as f64 * dk])[0]
                .abs()
        })
        .fold(0.0, f64::max);
    assert!(
        (estimate / exact - 1.0).abs() < 1e-9,
        "{estimate} vs {exact}"
    );
    // The fields were restored.
    assert!(ring.particles().drho().iter().all(|&d| d == 0.0));
}

#[test]
fn leap_frog_ring_mode_is_neutral_below_and_grows_as_predicted_above_the_limit() {
    let theta = 0.95 * 2.0;
    let below = ring_energies(LeapFrog::new(), theta, 20_000);
    let worst = below.iter().cloned().fold(0.0_f64, f64::max);
    // The leap-frog conserves a modified energy, not the true one: the true energy of a
    // mode oscillates within a factor 1 / (1 - theta^2 / 4) (10 here), but does not drift.
    assert!(
        worst < 1.0 / (1.0 - theta * theta / 4.0),
        "energy ratio {worst}"
    );
    // Its modified energy is conserved to round-off over 1e5 steps.
    let (k, omega) = fastest_ring_mode();
    let dt = theta / omega;
    let mut ring = Ring::new(N, DX, H_RATIO, C0, 1.0);
    ring.set_mode(k, 1e-6);
    let mut lf = LeapFrog::new();
    let m0 = ring.modified_energy(dt);
    for n in 0..100_000 {
        lf.step(&mut ring, n as f64 * dt, dt);
    }
    let m1 = ring.modified_energy(dt);
    assert!((m1 / m0 - 1.0).abs() < 1e-9, "modified energy {m0} -> {m1}");

    let theta = 1.05 * 2.0;
    let above = ring_energies(LeapFrog::new(), theta, 60);
    let measured = growth_per_step(&above, 30, 59);
    let predicted = leap_frog_amplification(theta);
    assert!(
        (measured / predicted - 1.0).abs() < 1e-6,
        "{measured} vs {predicted}"
    );
}

#[test]
fn predictor_corrector_ring_mode_grows_as_predicted_at_every_courant_number() {
    for &(theta, steps) in &[(0.05, 40_000), (0.2, 4000), (0.5, 2000), (1.9, 100)] {
        let e = ring_energies(PredictorCorrector::new(), theta, steps);
        let measured = growth_per_step(&e, steps / 2, steps - 1);
        let predicted = predictor_corrector_amplification(theta);
        assert!(measured > 1.0, "theta {theta}: no growth ({measured})");
        let rel = ((measured - 1.0) / (predicted - 1.0) - 1.0).abs();
        assert!(
            rel < 1e-2,
            "theta {theta}: growth {measured} vs {predicted}"
        );
    }
}

fn pipe() -> Pipe1d {
    Pipe1d {
        dx: 0.1,
        t_end: 2.0,
        ..Pipe1d::table1()
    }
}

/// The pipe assembled by hand, with the check off and explicit parts.
fn pipe_unchecked<I: Integrator<f64, 1>>(
    pipe: &Pipe1d,
    integrator: I,
) -> Simulation<f64, 1, CubicSpline, AllPairs, LinearAcoustics<f64>, I> {
    SimulationBuilder::new(
        pipe.particles::<f64>().unwrap(),
        LinearAcoustics::new(pipe.rho0, pipe.c0).unwrap(),
        PlaneWave::new(pipe.amplitude, pipe.omega, pipe.c0, pipe.rho0, [1.0]).unwrap(),
        pipe.h(),
        pipe.dt(),
    )
    .integrator(integrator)
    .stability_check(StabilityCheck::Off)
    .build()
    .unwrap()
}

#[test]
fn builder_refuses_a_time_step_above_the_limit_and_names_both() {
    let base = pipe();
    let mut sim = base.build::<f64>().unwrap();
    let limit = sim.stability_limit().unwrap();
    // The converged limit (the builder's first estimate is a few per cent below it).
    let converged = limit.omega_dt_max / sim.estimate_max_frequency(100);
    assert!(limit.dt_max < converged && limit.dt_max > 0.95 * converged);
    let courant_max = converged * base.c0 / base.h();
    let lattice = max_stable_dt(
        &CubicSpline,
        &LeapFrog::<f64, 1>::new(),
        base.h(),
        base.dx,
        base.c0,
        GrowthBudget::default(),
    )
    .unwrap();
    // The scene's limit is at or just above the lattice one (the finite pipe has no mode
    // as fast as the infinite lattice's fastest).
    assert!(converged >= (1.0 - 5e-4) * lattice && converged < 1.001 * lattice);
    assert!(courant_max > 1.92 && courant_max < 1.93, "{courant_max}");
    let too_fast = Pipe1d {
        courant: 1.01 * courant_max,
        ..base
    };
    match too_fast.build::<f64>() {
        Err(Error::TimeStepAboveLimit { dt, limit: l }) => {
            assert!((dt / too_fast.dt() - 1.0).abs() < 1e-12);
            // The limit of the estimate that settled it, below the converged one.
            assert!(
                l <= converged * (1.0 + 1e-6) && l > 0.95 * converged,
                "{l} {converged}"
            );
        }
        other => panic!("expected TimeStepAboveLimit, got {other:?}"),
    }
    // An automatic step as a fraction of the limit.
    let auto = SimulationBuilder::new(
        base.particles::<f64>().unwrap(),
        LinearAcoustics::new(base.rho0, base.c0).unwrap(),
        PlaneWave::new(base.amplitude, base.omega, base.c0, base.rho0, [1.0]).unwrap(),
        base.h(),
        1.0,
    )
    .dt_fraction(0.5)
    .build()
    .unwrap();
    let auto_limit = auto.stability_limit().unwrap().dt_max;
    assert!((auto.dt() / (0.5 * auto_limit) - 1.0).abs() < 1e-12);
    assert!(auto_limit < converged && auto_limit > 0.95 * converged);
}

#[test]
fn pipe_leap_frog_bounded_at_095_and_blows_up_at_105_of_the_limit() {
    let base = pipe();
    let dt_max = base
        .build::<f64>()
        .unwrap()
        .stability_limit()
        .unwrap()
        .dt_max;
    let courant_max = dt_max * base.c0 / base.h();
    // 0.95: 16 source periods (t_end 2 s), over 1000 steps: finishes, bounded.
    let stable = Pipe1d {
        courant: 0.95 * courant_max,
        ..base
    };
    let mut sim = stable.build::<f64>().unwrap();
    let stats = sim.run(stable.t_end).unwrap();
    assert!(stats.steps > 1000);
    let p_max = (0..sim.particles().len())
        .map(|i| sim.pressure(i).abs())
        .fold(0.0, f64::max);
    assert!(p_max < 10.0 * base.amplitude, "p_max {p_max}");
    // 1.05: the builder refuses; forced, the run stops with a growth error early.
    let unstable = Pipe1d {
        courant: 1.05 * courant_max,
        ..base
    };
    assert!(matches!(
        unstable.build::<f64>(),
        Err(Error::TimeStepAboveLimit { .. })
    ));
    let mut sim = pipe_unchecked(&unstable, LeapFrog::new());
    match sim.run(unstable.t_end) {
        Err(e @ Error::Unbounded { step, .. }) | Err(e @ Error::NonFinite { step, .. }) => {
            assert!(e.is_blow_up());
            assert!(step < 400, "detected late: {e}");
        }
        other => panic!("expected a blow-up, got {other:?}"),
    }
}

#[test]
fn pipe_predictor_corrector_limit_is_a_growth_budget() {
    let base = pipe();
    let sim = base.build_with(CubicSpline, AllPairs, PredictorCorrector::<f64, 1>::new());
    // At the paper's C = 0.05 over 2 s the predictor-corrector is within its budget ...
    let limit = sim.unwrap().stability_limit().unwrap();
    let courant_max = limit.dt_max * base.c0 / base.h();
    let budget = GrowthBudget::over_steps(base.steps());
    let theta = stable_omega_dt(predictor_corrector_amplification, budget);
    assert_eq!(limit.omega_dt_max, theta);
    assert!(courant_max > 0.05 && courant_max < 0.5, "{courant_max}");
    // ... and the leap-frog's limit (1.9) is far beyond it: forced there, it blows up.
    let forced = Pipe1d {
        courant: 1.8,
        ..base
    };
    assert!(matches!(
        forced.build_with(CubicSpline, AllPairs, PredictorCorrector::<f64, 1>::new()),
        Err(Error::TimeStepAboveLimit { .. })
    ));
    let mut sim = pipe_unchecked(&forced, PredictorCorrector::new());
    assert!(sim.run(forced.t_end).unwrap_err().is_blow_up());
}

/// A 16 x 16 square patch of fluid particles with free edges, no source, a small
/// pseudo-random initial density.
fn patch(h_ratio: f64) -> (Particles<f64, 2>, f64) {
    let (n, dx) = (16usize, 0.1);
    let x: Vec<[f64; 2]> = (0..n * n)
        .map(|k| [(k % n) as f64 * dx, (k / n) as f64 * dx])
        .collect();
    let drho = (0..n * n)
        .map(|k| 1e-6 * (((k * 7919) % 101) as f64 / 101.0 - 0.5))
        .collect();
    let particles = Particles::new(
        x,
        vec![[0.0; 2]; n * n],
        drho,
        vec![dx * dx; n * n],
        vec![Role::Fluid; n * n],
    )
    .unwrap();
    (particles, h_ratio * dx)
}

#[test]
fn two_dimensional_patch_has_faster_edge_modes_than_the_lattice() {
    let c0 = 340.0;
    let eq = LinearAcoustics::new(1.0, c0)
        .unwrap()
        .with_linearisation(Linearisation::Strict);
    let (particles, h) = patch(1.3);
    let mut sim = SimulationBuilder::new(particles, eq, NoSource, h, 1e-6)
        .build()
        .unwrap();
    // The builder's upper estimate, and the converged lower one.
    assert!(sim.max_frequency().unwrap() >= sim.estimate_max_frequency(100));
    let omega = sim.estimate_max_frequency(100);
    let lattice = c0
        * lattice_spectrum::<f64, 2, _>(&CubicSpline, h, 0.1)
            .unwrap()
            .lambda_max;
    // Free edges carry modes faster than any infinite-lattice mode (unlike the 1D pipe,
    // whose free end is slower): the lattice limit is not safe here, the scene's is.
    assert!(omega > 1.05 * lattice, "{omega} vs {lattice}");
    let run = |dt: f64| {
        let (particles, h) = patch(1.3);
        let mut sim = SimulationBuilder::new(particles, eq, NoSource, h, dt)
            .stability_check(StabilityCheck::Off)
            .build()
            .unwrap();
        sim.run(3000.0 * dt)
    };
    // 0.99 of the lattice limit: above the scene's, it blows up ...
    assert!(run(0.99 * 2.0 / lattice).unwrap_err().is_blow_up());
    // ... and 0.99 of the scene's limit stays bounded.
    assert!(run(0.99 * 2.0 / omega).is_ok());
    // The builder refuses a step past the scene's limit.
    let (particles, h) = patch(1.3);
    let built = SimulationBuilder::new(particles, eq, NoSource, h, 2.01 / omega).build();
    assert!(matches!(built, Err(Error::TimeStepAboveLimit { .. })));
}

/// The kernel-corrected operator is not self-adjoint: the builder says so, estimates its
/// fastest mode by power iteration (close to the standard operator's), and its free ends
/// grow at any time step (a semi-discrete instability) until the growth check stops the run.
#[test]
fn corrected_operator_free_ends_grow_at_any_time_step() {
    let line = || {
        let (n, dx) = (120usize, 0.1);
        let k = 2.0 * std::f64::consts::PI;
        let x: Vec<[f64; 1]> = (0..n).map(|i| [i as f64 * dx]).collect();
        let drho: Vec<f64> = x.iter().map(|x| 1e-3 * (k * x[0]).sin()).collect();
        let u = drho.iter().map(|d| [*d]).collect();
        (
            Particles::new(x, u, drho, vec![dx; n], vec![Role::Fluid; n]).unwrap(),
            3.25 * dx,
        )
    };
    let strict = Linearisation::Strict;
    let (particles, h) = line();
    let standard = SimulationBuilder::new(
        particles,
        LinearAcoustics::new(1.0, 1.0)
            .unwrap()
            .with_linearisation(strict),
        NoSource,
        h,
        1e-3,
    )
    .kernel(WendlandC4)
    .build()
    .unwrap()
    .stability_limit()
    .unwrap();
    assert!(standard.self_adjoint);
    for courant in [0.1, 0.01] {
        let (particles, h) = line();
        let mut sim = SimulationBuilder::new(
            particles,
            CorrectedAcoustics::new(1.0, 1.0)
                .unwrap()
                .with_linearisation(strict),
            NoSource,
            h,
            courant * h,
        )
        .kernel(WendlandC4)
        .build()
        .unwrap();
        let limit = sim.stability_limit().unwrap();
        assert!(!limit.self_adjoint);
        assert!((limit.omega_max / standard.omega_max - 1.0).abs() < 0.05);
        match sim.run(6.0) {
            Err(Error::Unbounded { particle, time, .. }) => {
                // At a free end, after about 1.5 s whatever the step.
                assert!(!(3..=116).contains(&particle), "{particle}");
                assert!(time > 0.5 && time < 3.0, "{time}");
            }
            other => panic!("expected Unbounded, got {other:?}"),
        }
    }
}
