//! The first mode of a closed pipe (rigid walls at both ends).

use core::ops::ControlFlow;

use crate::boundary::Wall;
use crate::equations::{LinearAcoustics, Linearisation};
use crate::error::{positive, Error, Result};
use crate::kernel::{CubicSpline, Kernel};
use crate::lattice::LatticeScene;
use crate::lattice::Region;
use crate::scalar::Real;
use crate::simulation::{RunStats, StepView};
use crate::source::NoSource;

/// A pipe of length `length` closed by rigid walls at `x = 0` and `x = length`, started
/// in its first mode `p = pA cos(pi x / L)`, `u = 0`, strictly linear acoustics (fixed
/// particles at `x = (i + 1/2) dx`, walls midway between the end particles and their
/// images). The exact frequency is `c0 / (2 L)`.
///
/// The frequency is measured from the zero crossings of the modal amplitude
/// `a(t) = sum_i p_i cos(pi x_i / L)` over `periods` periods.
///
/// On a uniform lattice with mirror walls the mode is an exact eigenvector of the
/// discrete operator, with angular frequency `c0 D(k)`, `k = pi / L`,
/// `D(k) = -dx sum_m W'(m dx) sin(k m dx)` (the lattice sum of the kernel gradient:
/// `k` times the kernel's lattice Fourier transform), and the leap-frog turns it into
/// `(2 / dt) asin(c0 D(k) dt / 2)`: [`StandingWaveOutcome::f_scheme`].
///
/// ```
/// use sph_acoustics::scene::StandingWave1d;
///
/// let case = StandingWave1d { dx: 0.02, ..StandingWave1d::default() };
/// let outcome = case.run::<f64>().unwrap();
/// assert!((outcome.f_measured / outcome.f_scheme - 1.0).abs() < 1e-6);
/// assert!((outcome.f_measured / outcome.f_exact - 1.0).abs() < 1e-2);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StandingWave1d {
    /// Pipe length (m); rounded to a whole number of spacings.
    pub length: f64,
    /// Particle spacing (m).
    pub dx: f64,
    /// `h / dx`.
    pub h_ratio: f64,
    /// Courant number `c0 dt / h`.
    pub courant: f64,
    /// Pressure amplitude (Pa).
    pub amplitude: f64,
    /// Sound speed (m/s).
    pub c0: f64,
    /// Quiescent density (kg/m).
    pub rho0: f64,
    /// Periods to run.
    pub periods: f64,
}

impl Default for StandingWave1d {
    /// L 1 m, dx 0.01 m, h/dx 3.25, C 0.2, 1 Pa, c0 340 m/s, rho0 1, 5 periods.
    fn default() -> Self {
        Self {
            length: 1.0,
            dx: 0.01,
            h_ratio: 3.25,
            courant: 0.2,
            amplitude: 1.0,
            c0: 340.0,
            rho0: 1.0,
            periods: 5.0,
        }
    }
}

/// What a [`StandingWave1d`] run measured.
#[derive(Debug, Clone, PartialEq)]
pub struct StandingWaveOutcome {
    /// Measured frequency (Hz).
    pub f_measured: f64,
    /// `c0 / (2 L)` (Hz).
    pub f_exact: f64,
    /// The scheme's own frequency: lattice dispersion and leap-frog (Hz).
    pub f_scheme: f64,
    /// The lattice frequency without the time-integration correction, `c0 D(k) / 2 pi`.
    pub f_lattice: f64,
    /// Length actually used (m).
    pub length: f64,
    /// Sample times (s).
    pub t: Vec<f64>,
    /// Modal amplitude over its initial value.
    pub mode: Vec<f64>,
    /// Zero crossings used.
    pub crossings: usize,
    /// Run statistics.
    pub stats: RunStats,
}

impl StandingWave1d {
    /// Runs the case in scalar `T`.
    pub fn run<T: Real>(&self) -> Result<StandingWaveOutcome> {
        self.run_observed::<T>(|_| {})
    }

    /// Runs the case in scalar `T`, calling `observe` with the initial state (step 0)
    /// and after every step (for snapshots; the pressure is `c0^2 drho`).
    pub fn run_observed<T: Real>(
        &self,
        mut observe: impl FnMut(&StepView<'_, T, 1>),
    ) -> Result<StandingWaveOutcome> {
        positive("length", self.length)?;
        positive("dx", self.dx)?;
        positive("h_ratio", self.h_ratio)?;
        positive("courant", self.courant)?;
        positive("amplitude", self.amplitude)?;
        positive("c0", self.c0)?;
        positive("rho0", self.rho0)?;
        positive("periods", self.periods)?;
        if self.h_ratio <= 0.5 {
            return Err(Error::InvalidParameter {
                name: "h_ratio",
                value: self.h_ratio,
                reason: "h <= dx/2: the kernel support 2h holds no neighbour",
            });
        }
        let n = (self.length / self.dx).round() as usize;
        let length = n as f64 * self.dx;
        let h = self.h_ratio * self.dx;
        let support = Kernel::<f64, 1>::support_radius(&CubicSpline, h);
        if length < 2.0 * support {
            return Err(Error::InvalidParameter {
                name: "length",
                value: length,
                reason: "must be at least two kernel supports (4 h, h = h_ratio dx) for single mirror images",
            });
        }
        let k = core::f64::consts::PI / length;
        let linear = LinearAcoustics::new(T::of(self.rho0), T::of(self.c0))?
            .with_linearisation(Linearisation::Strict);
        // Particles at x = (i + 1/2) dx, walls midway between the end particles and
        // their images.
        let mut parts = LatticeScene::new(
            Region::cuboid([T::zero()], [T::of(length)])?,
            T::of(self.dx),
            T::of(self.rho0),
        )?
        .wall(Wall::rigid([T::zero()], [T::one()])?)
        .wall(Wall::rigid([T::of(length)], [-T::one()])?)
        .parts(linear)?;
        let weights: Vec<f64> = (0..n)
            .map(|i| (k * (i as f64 + 0.5) * self.dx).cos())
            .collect();
        for (drho, w) in parts.particles.fields_mut().drho.iter_mut().zip(&weights) {
            *drho = T::of(self.amplitude * w / (self.c0 * self.c0));
        }
        let dt = self.courant * h / self.c0;
        let f_exact = self.c0 / (2.0 * length);
        let mut sim = parts.into_builder(NoSource, T::of(h), T::of(dt))?.build()?;
        let modal = |drho: &[T]| -> f64 {
            drho.iter()
                .zip(&weights)
                .map(|(d, w)| d.as_f64() * w)
                .sum::<f64>()
        };
        let a0 = modal(sim.particles().drho());
        sim.view(|view| observe(view));
        let (mut t, mut mode) = (vec![0.0], vec![1.0]);
        let stats = sim.run_with(T::of(self.periods / f_exact), |view| {
            t.push(view.t.as_f64());
            mode.push(modal(view.particles.drho()) / a0);
            observe(view);
            ControlFlow::Continue(())
        })?;
        let zeros: Vec<f64> = (1..mode.len())
            .filter(|&i| (mode[i - 1] > 0.0) != (mode[i] > 0.0))
            .map(|i| t[i - 1] + (t[i] - t[i - 1]) * mode[i - 1] / (mode[i - 1] - mode[i]))
            .collect();
        if zeros.len() < 2 {
            return Err(Error::InvalidParameter {
                name: "periods",
                value: self.periods,
                reason: "too short to see two zero crossings",
            });
        }
        let period = 2.0 * (zeros[zeros.len() - 1] - zeros[0]) / (zeros.len() - 1) as f64;
        // The lattice sum of the kernel gradient, D(k).
        let reach = (support / self.dx).ceil() as i64;
        let d_of_k: f64 = (1..=reach)
            .map(|m| {
                let s = m as f64 * self.dx;
                -2.0 * self.dx * Kernel::<f64, 1>::dw_dr(&CubicSpline, s, h) * (k * s).sin()
            })
            .sum();
        let omega_lattice = self.c0 * d_of_k;
        let dt_run = stats.dt;
        let omega_scheme = 2.0 / dt_run * (0.5 * omega_lattice * dt_run).asin();
        let two_pi = 2.0 * core::f64::consts::PI;
        Ok(StandingWaveOutcome {
            f_measured: 1.0 / period,
            f_exact,
            f_scheme: omega_scheme / two_pi,
            f_lattice: omega_lattice / two_pi,
            length,
            t,
            mode,
            crossings: zeros.len(),
            stats,
        })
    }
}
