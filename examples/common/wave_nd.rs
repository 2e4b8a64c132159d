//! A plane wave travelling in a periodic box in 1, 2 or 3 dimensions, at any direction:
//! the simulated phase speed against the lattice analysis.
//!
//! The box holds a whole number `m_a` of wavelengths of the wave's projection along each
//! axis (the wave vector's components are `2 pi m_a / (n_a dx)`, `n_a` cells along axis
//! `a`, as few periods as make the box wider than the search), so the wave is exactly
//! periodic; the direction is the requested one rounded to that constraint and is
//! reported. The wave `p = A sin(k . x)`, `u = p / (rho0 c0) k / |k|` starts as a pure
//! travelling wave; its phase is followed step by step by projecting `drho` on
//! `sin(k . x)` and `cos(k . x)` over every particle. Dimensionless units: `c0 = rho0 = 1`,
//! wavelength 1.

use sph_acoustics::stability::lattice_phase_speed;
use sph_acoustics::*;
use std::f64::consts::PI;
use std::ops::ControlFlow;

/// The largest box the examples build (particles).
pub const MAX_PARTICLES: usize = 4_000_000;

/// What to run.
#[derive(Debug, Clone, Copy)]
pub struct PlaneWaveCase<const D: usize> {
    /// Particles per wavelength, `lambda / dx`.
    pub ppw: f64,
    /// Unit vector of the requested direction.
    pub direction: [f64; D],
    /// Smoothing length over spacing.
    pub h_ratio: f64,
    /// Courant number `c0 dt / h`.
    pub courant: f64,
    /// Simulated time in periods.
    pub periods: f64,
    /// Whether the equations are the kernel-gradient-corrected ones (for the prediction).
    pub corrected: bool,
    /// Whether the integrator is the leap-frog (for the prediction).
    pub leap_frog: bool,
}

/// What a run measured.
#[derive(Debug, Clone, Copy)]
pub struct PlaneWaveOutcome<const D: usize> {
    /// The wave vector simulated (rad per wavelength).
    pub k: [f64; D],
    /// Simulated phase speed over `c0`.
    pub phase_speed_ratio: f64,
    /// The lattice analysis of the same wave vector and time step
    /// ([`lattice_phase_speed`]); NaN for an integrator it does not cover.
    pub predicted_ratio: f64,
    /// Amplitude at the end over the initial one.
    pub amplitude_ratio: f64,
    /// Particles.
    pub particles: usize,
    /// Time steps.
    pub steps: u64,
    /// Wall time of the run (s).
    pub wall_s: f64,
}

/// Cells along each axis and the wave vector of the box for `case`.
pub fn box_for<const D: usize>(
    case: &PlaneWaveCase<D>,
    min_cells: usize,
) -> Result<([usize; D], [f64; D])> {
    let dx = 1.0 / case.ppw;
    let mut cells = [0usize; D];
    let mut k = [0.0; D];
    let mut total = 1.0_f64;
    for a in 0..D {
        let cosine = case.direction[a];
        // Whole periods of the wave's projection on the axis, as few as give the box
        // at least `min_cells` cells.
        let (n, periods) = if cosine.abs() < 1e-9 {
            (min_cells as f64, 0.0)
        } else {
            let per_period = 1.0 / (cosine.abs() * dx);
            let periods = (min_cells as f64 / per_period).ceil().max(1.0);
            ((periods * per_period).round().max(1.0), periods)
        };
        total *= n;
        if total.is_nan() || total > MAX_PARTICLES as f64 {
            return Err(Error::TooManyParticles {
                count: total,
                limit: MAX_PARTICLES,
            });
        }
        cells[a] = n as usize;
        k[a] = cosine.signum() * 2.0 * PI * periods / (n * dx);
    }
    Ok((cells, k))
}

/// Runs the wave with the given kernel, (strictly linear) equations and integrator.
pub fn run_plane_wave<const D: usize, K, E, I>(
    case: PlaneWaveCase<D>,
    kernel: K,
    equations: E,
    integrator: I,
) -> Result<PlaneWaveOutcome<D>>
where
    K: Kernel<f64, D> + Copy,
    E: AcousticEquations<f64, D>,
    I: Integrator<f64, D>,
{
    let (c0, rho0, amplitude) = (1.0, 1.0, 1e-3);
    let dx = 1.0 / case.ppw;
    let h = case.h_ratio * dx;
    // The box must be wider than twice the search radius (support + skin).
    let min_cells = ((2.2 * kernel.support_radius(h)) / dx).ceil() as usize + 2;
    let (cells, k) = box_for(&case, min_cells)?;
    let k_norm = k.iter().map(|v| v * v).sum::<f64>().sqrt();
    let unit = k.map(|v| v / k_norm);
    let n: usize = cells.iter().product();
    let mut x = Vec::with_capacity(n);
    for index in 0..n {
        let mut rest = index;
        x.push(core::array::from_fn(|a| {
            let i = rest % cells[a];
            rest /= cells[a];
            (i as f64 + 0.5) * dx
        }));
    }
    let phase0: Vec<f64> = x
        .iter()
        .map(|x: &[f64; D]| (0..D).map(|a| k[a] * x[a]).sum())
        .collect();
    let drho: Vec<f64> = phase0
        .iter()
        .map(|ph| amplitude * ph.sin() / (c0 * c0))
        .collect();
    let u = phase0
        .iter()
        .map(|ph| unit.map(|e| e * amplitude * ph.sin() / (rho0 * c0)))
        .collect();
    let particles = Particles::new(
        x,
        u,
        drho,
        vec![rho0 * dx.powi(D as i32); n],
        vec![Role::Fluid; n],
    )?;
    let length = cells.map(|c| c as f64 * dx);
    let start = std::time::Instant::now();
    let mut sim = SimulationBuilder::new(particles, equations, NoSource, h, case.courant * h / c0)
        .kernel(kernel)
        .integrator(integrator)
        .search(CellList::new())
        .domain(PeriodicBox::new([0.0; D], length, [true; D])?)
        .build()?;
    let basis: Vec<(f64, f64)> = phase0.iter().map(|ph| (ph.sin(), ph.cos())).collect();
    let scale = 2.0 / n as f64 * c0 * c0 / amplitude;
    let project = |p: &Particles<f64, D>| {
        let (mut a, mut b) = (0.0, 0.0);
        for (d, (s, c)) in p.drho().iter().zip(&basis) {
            a += d * s;
            b += d * c;
        }
        ((-b).atan2(a), (a * a + b * b).sqrt() * scale)
    };
    let omega = c0 * k_norm;
    let t_end = case.periods * 2.0 * PI / omega;
    let (mut phase, mut amplitude_ratio) = (UnwrappedPhase::new(), 1.0);
    let stats = sim.run_with(t_end, |view| {
        let (wrapped, a) = project(view.particles);
        phase.push(wrapped);
        amplitude_ratio = a;
        ControlFlow::Continue(())
    })?;
    let wall_s = start.elapsed().as_secs_f64();
    let t = sim.t();
    // The analysis covers the leap-frog; NaN for another integrator.
    let predicted_ratio = if case.leap_frog {
        lattice_phase_speed::<f64, D, K>(&kernel, h, dx, k, case.corrected, Some(c0 * stats.dt / h))
            .unwrap_or(f64::NAN)
    } else {
        f64::NAN
    };
    Ok(PlaneWaveOutcome {
        k,
        phase_speed_ratio: phase.total() / (omega * t),
        predicted_ratio,
        amplitude_ratio,
        particles: n,
        steps: stats.steps,
        wall_s,
    })
}

/// The unit vector at azimuth `angle_deg` from the x axis in the x-y plane and
/// `elevation_deg` above it (only the components that exist in `D` dimensions: in 1D the
/// x axis, in 2D the azimuth).
pub fn direction<const D: usize>(angle_deg: f64, elevation_deg: f64) -> [f64; D] {
    // The angles that do not exist in `D` dimensions are zero.
    let a = if D > 1 { angle_deg.to_radians() } else { 0.0 };
    let e = if D > 2 {
        elevation_deg.to_radians()
    } else {
        0.0
    };
    let full = [a.cos() * e.cos(), a.sin() * e.cos(), e.sin()];
    core::array::from_fn(|i| full[i])
}

/// Azimuth and elevation (degrees) of `k`.
pub fn angles<const D: usize>(k: &[f64; D]) -> (f64, f64) {
    let x = k[0];
    let y = if D > 1 { k[1] } else { 0.0 };
    let z = if D > 2 { k[2] } else { 0.0 };
    (
        y.atan2(x).to_degrees(),
        z.atan2((x * x + y * y).sqrt()).to_degrees(),
    )
}
