//! A plane wave at an oblique angle through a periodic 2D box.

use core::f64::consts::PI;
use core::ops::ControlFlow;

use crate::equations::{
    AcousticEquations, AdjointCorrectedAcoustics, LinearAcoustics, Linearisation, Operators,
};
use crate::error::{positive, Error, Result};
use crate::kernel::{CubicSpline, Kernel};
use crate::lattice::DEFAULT_MAX_PARTICLES;
use crate::neighbor::{CellList, PeriodicBox};
use crate::particles::{Particles, Role};
use crate::phase::UnwrappedPhase;
use crate::scalar::Real;
use crate::simulation::{RunStats, SimulationBuilder};
use crate::source::NoSource;
use crate::stability::{lattice_phase_speed, Warning};

/// A plane wave `p = pA sin(k . x - omega t)` travelling at `angle_deg` from the x axis
/// through a box periodic along both axes; strictly linear acoustics (fixed particles,
/// [`Linearisation::Strict`]), cubic spline, [`CellList`] search, [`PeriodicBox`],
/// leap-frog.
///
/// The box is `Lx x Ly` with `Lx = lambda / cos(theta)`, `Ly = lambda / sin(theta)`,
/// rounded to whole numbers of particles (which fixes the actual angle and wavelength,
/// both reported), so exactly one wavelength fits along each axis and the wave never
/// meets a boundary; an axis the wave does not vary along gets the fewest particles a
/// periodic box allows. The phase is followed step by step from the field's projection
/// on `sin(k.x)` and `cos(k.x)` and compared with the lattice analysis
/// ([`lattice_phase_speed`]: the lattice symbol and the leap-frog's `sin(omega dt/2)`).
///
/// ```
/// use sph_acoustics::scene::PlaneWave2d;
///
/// let wave = PlaneWave2d { dx: 0.1, periods: 1.0, ..PlaneWave2d::default() };
/// let outcome = wave.run::<f64>()?;
/// // The simulated phase speed is the lattice analysis's.
/// assert!((outcome.phase_speed_ratio - outcome.predicted_ratio).abs() < 1e-2);
/// assert!(PlaneWave2d { angle_deg: 95.0, ..wave }.run::<f64>().is_err());
/// # Ok::<(), sph_acoustics::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PlaneWave2d {
    /// Particle spacing (m), at most `wavelength / 4`.
    pub dx: f64,
    /// Direction of travel, degrees from the x axis (0 to 90).
    pub angle_deg: f64,
    /// `h / dx`.
    pub h_ratio: f64,
    /// Courant number `c0 dt / h`.
    pub courant: f64,
    /// Simulated time in wave periods.
    pub periods: f64,
    /// Nominal wavelength (m), before the rounding to whole particles.
    pub wavelength: f64,
    /// Pressure amplitude (Pa).
    pub amplitude: f64,
    /// Sound speed (m/s).
    pub c0: f64,
    /// Quiescent density (kg/m^2).
    pub rho0: f64,
    /// The SPH operator pair.
    pub operators: Operators,
    /// Random displacement of every particle from its lattice point, as a fraction of
    /// `dx` (each component uniform in `[-jitter, jitter] dx`, from a fixed seed; 0 to
    /// 0.25): the scheme off the lattice.
    pub jitter: f64,
    /// The most particles the box may hold; a larger box (a fine `dx`, or an angle
    /// close to 0 or 90 degrees, which needs a long period along one axis) is refused
    /// with [`Error::TooManyParticles`] before anything is allocated.
    pub max_particles: usize,
}

impl Default for PlaneWave2d {
    /// dx 0.025 m, 30 degrees, h/dx 2, C 1, 3 periods, wavelength 1 m, 1 Pa, c0 340 m/s,
    /// rho0 1.2, standard operators.
    fn default() -> Self {
        Self {
            dx: 0.025,
            angle_deg: 30.0,
            h_ratio: 2.0,
            courant: 1.0,
            periods: 3.0,
            wavelength: 1.0,
            amplitude: 1.0,
            c0: 340.0,
            rho0: 1.2,
            operators: Operators::Standard,
            jitter: 0.0,
            max_particles: DEFAULT_MAX_PARTICLES,
        }
    }
}

/// What a [`PlaneWave2d`] run measured.
#[derive(Debug, Clone, PartialEq)]
pub struct PlaneWave2dOutcome {
    /// RMS error of the pressure at the end against the exact wave, over `pA`.
    pub rel_err: f64,
    /// Simulated phase speed over `c0`: the unwrapped phase of the projection over
    /// `omega t`.
    pub phase_speed_ratio: f64,
    /// The lattice analysis's phase speed over `c0` (leap-frog included).
    pub predicted_ratio: f64,
    /// Amplitude of the projection at the end over `pA`.
    pub amplitude_ratio: f64,
    /// The actual direction of travel (degrees from the x axis).
    pub angle_deg: f64,
    /// The actual wavenumber (rad/m).
    pub k: [f64; 2],
    /// Simulated time (s).
    pub t_end: f64,
    /// `(x, y, p)` at the end (m, m, Pa).
    pub field: Vec<(f64, f64, f64)>,
    /// Run statistics.
    pub stats: RunStats,
    /// The equations' warnings after the build ([`Simulation::warnings`](crate::Simulation::warnings)).
    pub warnings: Vec<Warning>,
}

/// [`cells_along`]'s count, in `f64` so that any input is counted without overflow.
fn cells_count(cosine: f64, dx: f64, lambda: f64, min_cells: f64) -> f64 {
    if cosine.abs() < 1e-9 {
        min_cells
    } else {
        (lambda / (cosine.abs() * dx)).round().max(min_cells)
    }
}

/// Particles along an axis whose wavenumber component is `cosine * 2 pi / lambda`.
fn cells_along(cosine: f64, dx: f64, lambda: f64, min_cells: usize) -> (usize, f64) {
    if cosine.abs() < 1e-9 {
        (min_cells, 0.0)
    } else {
        let n = ((lambda / (cosine.abs() * dx)).round() as usize).max(min_cells);
        (n, cosine.signum() * 2.0 * PI / (n as f64 * dx))
    }
}

impl PlaneWave2d {
    fn validate(&self) -> Result<()> {
        positive("dx", self.dx)?;
        positive("h_ratio", self.h_ratio)?;
        positive("courant", self.courant)?;
        positive("periods", self.periods)?;
        positive("wavelength", self.wavelength)?;
        positive("amplitude", self.amplitude)?;
        positive("c0", self.c0)?;
        positive("rho0", self.rho0)?;
        if self.periods < 0.25 {
            return Err(Error::InvalidParameter {
                name: "periods",
                value: self.periods,
                reason: "must be at least 0.25: a shorter run's phase is round-off, not a speed",
            });
        }
        if !(self.periods * 2.0 * core::f64::consts::PI * self.wavelength / self.c0).is_finite() {
            return Err(Error::InvalidParameter {
                name: "periods",
                value: self.periods,
                reason: "the run's duration periods * wavelength / c0 overflows",
            });
        }
        if !(0.0..=90.0).contains(&self.angle_deg) {
            return Err(Error::InvalidParameter {
                name: "angle_deg",
                value: self.angle_deg,
                reason: "must be between 0 and 90 degrees",
            });
        }
        if !(0.0..=0.25).contains(&self.jitter) {
            return Err(Error::InvalidParameter {
                name: "jitter",
                value: self.jitter,
                reason: "must be between 0 and 0.25 (a fraction of dx)",
            });
        }
        if self.dx > self.wavelength / 4.0 {
            return Err(Error::InvalidParameter {
                name: "dx",
                value: self.dx,
                reason: "must be at most wavelength / 4",
            });
        }
        Ok(())
    }

    /// Runs the wave in scalar `T` with the cubic spline and measures its phase,
    /// amplitude and error.
    pub fn run<T: Real>(&self) -> Result<PlaneWave2dOutcome> {
        self.run_with::<T, _>(CubicSpline)
    }

    /// Runs the wave in scalar `T` with `kernel`.
    pub fn run_with<T: Real, K: Kernel<T, 2> + Kernel<f64, 2> + Clone>(
        &self,
        kernel: K,
    ) -> Result<PlaneWave2dOutcome> {
        let (rho0, c0) = (T::of(self.rho0), T::of(self.c0));
        match self.operators {
            Operators::Standard => self.simulate(
                kernel,
                LinearAcoustics::new(rho0, c0)?.with_linearisation(Linearisation::Strict),
            ),
            Operators::AdjointCorrected => self.simulate(
                kernel,
                AdjointCorrectedAcoustics::new(rho0, c0)?.with_linearisation(Linearisation::Strict),
            ),
        }
    }

    fn simulate<T, K, E>(&self, kernel: K, equations: E) -> Result<PlaneWave2dOutcome>
    where
        T: Real,
        K: Kernel<T, 2> + Kernel<f64, 2> + Clone,
        E: AcousticEquations<T, 2>,
    {
        self.validate()?;
        let (c0, rho0, amplitude, dx) = (self.c0, self.rho0, self.amplitude, self.dx);
        let h = self.h_ratio * dx;
        let theta = self.angle_deg.to_radians();
        // The box must be wider than twice the search radius (support + skin 0.1h).
        let support = Kernel::<f64, 2>::support_radius(&kernel, h);
        let min_cells = (2.0 * (support + 0.1 * h) / dx).ceil() + 2.0;
        let count = cells_count(theta.cos(), dx, self.wavelength, min_cells)
            * cells_count(theta.sin(), dx, self.wavelength, min_cells);
        crate::lattice::check_count(count, self.max_particles)?;
        let min_cells = min_cells as usize;
        let (nx, kx) = cells_along(theta.cos(), dx, self.wavelength, min_cells);
        let (ny, ky) = cells_along(theta.sin(), dx, self.wavelength, min_cells);
        let k = [kx, ky];
        let k_norm = (kx * kx + ky * ky).sqrt();
        let unit = [kx / k_norm, ky / k_norm];
        let omega = c0 * k_norm;
        let mut x = Vec::with_capacity(nx * ny);
        let mut state = 0x9E37_79B9_7F4A_7C15_u64;
        let mut offset = || {
            state = state
                .wrapping_mul(6_364_136_223_846_793_005)
                .wrapping_add(1_442_695_040_888_963_407);
            self.jitter * (2.0 * ((state >> 11) as f64 / (1u64 << 53) as f64) - 1.0)
        };
        for j in 0..ny {
            for i in 0..nx {
                let (a, b) = (offset(), offset());
                x.push([(i as f64 + 0.5 + a) * dx, (j as f64 + 0.5 + b) * dx]);
            }
        }
        let n = x.len();
        let phase0: Vec<f64> = x.iter().map(|x| k[0] * x[0] + k[1] * x[1]).collect();
        let drho: Vec<T> = phase0
            .iter()
            .map(|ph| T::of(amplitude * ph.sin() / (c0 * c0)))
            .collect();
        let u = phase0
            .iter()
            .map(|ph| {
                let speed = amplitude * ph.sin() / (rho0 * c0);
                [T::of(unit[0] * speed), T::of(unit[1] * speed)]
            })
            .collect();
        let x_t = x.iter().map(|p| [T::of(p[0]), T::of(p[1])]).collect();
        let particles = Particles::new(
            x_t,
            u,
            drho,
            vec![T::of(rho0 * dx * dx); n],
            vec![Role::Fluid; n],
        )?;
        let dt = self.courant * h / c0;
        let mut sim = SimulationBuilder::new(particles, equations, NoSource, T::of(h), T::of(dt))
            .kernel(kernel.clone())
            .search(CellList::new())
            .domain(PeriodicBox::new(
                [T::zero(), T::zero()],
                [T::of(nx as f64 * dx), T::of(ny as f64 * dx)],
                [true, true],
            )?)
            .build()?;
        let basis: Vec<(f64, f64)> = phase0.iter().map(|ph| (ph.sin(), ph.cos())).collect();
        let scale = 2.0 / n as f64 * c0 * c0 / amplitude;
        let project = |p: &Particles<T, 2>| {
            let (mut a, mut b) = (0.0, 0.0);
            for (d, (s, c)) in p.drho().iter().zip(&basis) {
                a += d.as_f64() * s;
                b += d.as_f64() * c;
            }
            (
                (-b * scale).atan2(a * scale),
                ((a * a + b * b).sqrt()) * scale,
            )
        };
        let t_end = self.periods * 2.0 * PI / omega;
        let (mut phase, mut amplitude_ratio) = (UnwrappedPhase::new(), 1.0);
        let stats = sim.run_with(T::of(t_end), |view| {
            let (wrapped, a) = project(view.particles);
            phase.push(wrapped);
            amplitude_ratio = a;
            ControlFlow::Continue(())
        })?;
        let t = sim.t().as_f64();
        let mut sum_sq = 0.0;
        let mut field = Vec::with_capacity(n);
        for (i, x) in x.iter().enumerate() {
            let p = sim.pressure(i).as_f64();
            let exact = amplitude * (phase0[i] - omega * t).sin();
            sum_sq += (p - exact).powi(2);
            field.push((x[0], x[1], p));
        }
        let courant = c0 * stats.dt / h;
        let corrected = self.operators == Operators::AdjointCorrected;
        let predicted_ratio =
            lattice_phase_speed::<f64, 2, _>(&kernel, h, dx, k, corrected, Some(courant))
                .unwrap_or(f64::NAN);
        Ok(PlaneWave2dOutcome {
            rel_err: (sum_sq / n as f64).sqrt() / amplitude,
            phase_speed_ratio: phase.total() / (omega * t),
            predicted_ratio,
            amplitude_ratio,
            angle_deg: ky.atan2(kx).to_degrees(),
            k,
            t_end: t,
            field,
            stats,
            warnings: sim.warnings(),
        })
    }
}
