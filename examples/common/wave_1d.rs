//! A smooth travelling sine wave in 1D, measured away from the ends of the domain.
//!
//! The wave `p = A sin(k x)`, `u = p / (rho0 c0)` (a pure right-going wave) fills a
//! line of particles at rest otherwise; the free ends send disturbances inwards at
//! about `c0`, so after a time `T` the window `[margin, margin + window]` with
//! `margin = 1.05 c0 T + 3 support` is still untouched by them and holds exactly the
//! periodic wave's solution. Used by the `dispersion` and `convergence` examples.
//! Dimensionless units: `c0 = rho0 = 1`, wavelength 1.

use sph_acoustics::*;
use std::f64::consts::PI;

/// What to run: the scheme and the resolution.
#[derive(Debug, Clone, Copy)]
pub struct WaveCase {
    /// Particles per wavelength.
    pub ppw: f64,
    /// Smoothing length over spacing.
    pub h_ratio: f64,
    /// Courant number `c0 dt / h`.
    pub courant: f64,
    /// Simulated time in periods.
    pub periods: f64,
    /// Length of the measurement window, in wavelengths (a whole number).
    pub window: f64,
}

/// What a run measured.
#[derive(Debug, Clone, Copy)]
pub struct WaveOutcome {
    /// Numerical phase speed over `c0`, from the phase of the window's projection.
    pub phase_speed_ratio: f64,
    /// Amplitude of the numerical wave over the initial one.
    pub amplitude_ratio: f64,
    /// RMS error over the window against the exact wave, relative to the amplitude.
    pub rms: f64,
    /// Time steps.
    pub steps: u64,
    /// Wall time of the run (s).
    pub wall_s: f64,
}

/// Runs the wave with the given kernel, equations (strictly linear) and integrator.
pub fn run_wave<K, E, I>(
    case: WaveCase,
    kernel: K,
    equations: E,
    integrator: I,
) -> Result<WaveOutcome>
where
    K: Kernel<f64, 1> + Copy,
    E: AcousticEquations<f64, 1>,
    I: Integrator<f64, 1>,
{
    let (c0, rho0, wavelength) = (1.0, 1.0, 1.0);
    let k = 2.0 * PI / wavelength;
    let dx = wavelength / case.ppw;
    let h = case.h_ratio * dx;
    let t_end = case.periods * wavelength / c0;
    let support = kernel.support_radius(h);
    let margin = 1.05 * c0 * t_end + 3.0 * support;
    let n_margin = (margin / dx).ceil() as i64;
    // Counted in f64 before anything is allocated.
    sph_acoustics::lattice::check_count(
        (2.0 * margin + case.window * wavelength) / dx + 2.0,
        sph_acoustics::lattice::DEFAULT_MAX_PARTICLES,
    )?;
    let n_window = (case.window * case.ppw).round() as i64;
    let x: Vec<[f64; 1]> = (-n_margin..n_window + n_margin)
        .map(|i| [i as f64 * dx])
        .collect();
    let n = x.len();
    let amplitude = 1e-3;
    let drho: Vec<f64> = x
        .iter()
        .map(|x| amplitude * (k * x[0]).sin() / (c0 * c0))
        .collect();
    let u = drho.iter().map(|d| [c0 * d / rho0]).collect();
    let particles = Particles::new(x, u, drho, vec![rho0 * dx; n], vec![Role::Fluid; n])?;
    let start = std::time::Instant::now();
    // No growth check: the free ends of the kernel-corrected operator carry modes that
    // grow at any time step (a semi-discrete instability, see docs/stability.md); they
    // stay outside the measurement window over these runs.
    let mut sim = SimulationBuilder::new(particles, equations, NoSource, h, case.courant * h / c0)
        .kernel(kernel)
        .integrator(integrator)
        .growth_bound(None)
        .build()?;
    // The window's projection onto sin and cos: p = a sin(kx) + b cos(kx) = A' sin(kx - phi).
    // Particles do not move (strict linearisation), so the basis is computed once.
    let window_end = n_window as f64 * dx;
    let window: Vec<(usize, f64, f64)> = sim
        .particles()
        .x()
        .iter()
        .enumerate()
        .filter(|(_, x)| (0.0..window_end - 0.5 * dx).contains(&x[0]))
        .map(|(i, x)| (i, (k * x[0]).sin(), (k * x[0]).cos()))
        .collect();
    let scale = 2.0 / window.len() as f64;
    let project = |p: &Particles<f64, 1>| {
        let (mut a, mut b) = (0.0, 0.0);
        for &(i, sin, cos) in &window {
            a += p.drho()[i] * sin;
            b += p.drho()[i] * cos;
        }
        let (a, b) = (
            a * scale * c0 * c0 / amplitude,
            b * scale * c0 * c0 / amplitude,
        );
        ((-b).atan2(a), (a * a + b * b).sqrt())
    };
    // Follow the phase step by step, so that it unwraps however far it drifts.
    let (mut phase, mut amplitude_ratio) = (UnwrappedPhase::new(), 1.0);
    let stats = sim.run_with(t_end, |view| {
        let (wrapped, a) = project(view.particles);
        phase.push(wrapped);
        amplitude_ratio = a;
        std::ops::ControlFlow::Continue(())
    })?;
    let wall_s = start.elapsed().as_secs_f64();
    let exact_phase = k * c0 * t_end;
    let (mut sum_sq, mut count) = (0.0, 0usize);
    for &(i, _, _) in &window {
        let x = sim.particles().x()[i][0];
        let e = sim.pressure(i) / amplitude - (k * x - exact_phase).sin();
        sum_sq += e * e;
        count += 1;
    }
    let numerical_phase = phase.total();
    Ok(WaveOutcome {
        phase_speed_ratio: numerical_phase / exact_phase,
        amplitude_ratio,
        rms: (sum_sq / count as f64).sqrt(),
        steps: stats.steps,
        wall_s,
    })
}

/// The phase-speed ratio predicted by the lattice analysis
/// ([`lattice_phase_speed`](sph_acoustics::stability::lattice_phase_speed)): the
/// semi-discrete frequency `w = c0 K(k)` with `K(k) = -2 dx sum_{j>0} W'(j dx) sin(k j dx)`
/// (standard SPH) or `K / M`, `M = -2 dx sum_{j>0} j dx W'(j dx)`, (kernel gradient
/// correction), then the leap-frog's `sin(w~ dt / 2) = w dt / 2`. NaN above the
/// leap-frog's limit.
pub fn predicted_ratio<K: Kernel<f64, 1>>(
    kernel: &K,
    ppw: f64,
    h_ratio: f64,
    courant: f64,
    corrected: bool,
    leap_frog: bool,
) -> f64 {
    let dx = 1.0 / ppw;
    let k = 2.0 * PI; // wavelength 1
    sph_acoustics::stability::lattice_phase_speed::<f64, 1, K>(
        kernel,
        h_ratio * dx,
        dx,
        [k],
        corrected,
        leap_frog.then_some(courant),
    )
    .unwrap_or(f64::NAN)
}
