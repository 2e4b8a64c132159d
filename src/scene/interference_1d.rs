//! Two coherent sources at the two ends of a pipe, sending waves towards each other.

use core::ops::ControlFlow;

use crate::equations::{AcousticEquations, LinearAcoustics, Linearisation};
use crate::error::{positive, Error, Result};
use crate::kernel::{CubicSpline, Kernel};
use crate::particles::{Particles, Role};
use crate::scalar::Real;
use crate::simulation::{RunStats, SimulationBuilder};
use crate::source::Source;
use crate::source::SplitSource;

/// A plane wave switched on smoothly at its source plane: at the distance `s` from the
/// plane (along the travel direction) `p = pA r(t - s / c0) sin(w (t - s / c0))` with
/// the ramp `r(tau) = (1 - cos(pi tau / T_r)) / 2` for `0 < tau < T_r`, 0 before and 1
/// after; `u = p / (rho0 c0)` along the direction. An exact travelling solution, without
/// the kink of a wave started abruptly.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct RampedWave<T> {
    pub(crate) amplitude: T,
    pub(crate) omega: T,
    pub(crate) c0: T,
    pub(crate) rho0: T,
    pub(crate) ramp: T,
    pub(crate) origin: T,
    pub(crate) direction: T,
}

impl<T: Real> RampedWave<T> {
    pub(crate) fn pressure(&self, x: T, t: T) -> T {
        let tau = t - (x - self.origin) * self.direction / self.c0;
        if tau <= T::zero() {
            return T::zero();
        }
        let r = if tau < self.ramp {
            T::of(0.5) * (T::one() - (T::PI() * tau / self.ramp).cos())
        } else {
            T::one()
        };
        self.amplitude * r * (self.omega * tau).sin()
    }
}

impl<T: Real> Source<T, 1> for RampedWave<T> {
    fn fields(&self, x: &[T; 1], t: T) -> (T, [T; 1]) {
        let p = self.pressure(x[0], t);
        (
            p / (self.c0 * self.c0),
            [p / (self.rho0 * self.c0) * self.direction],
        )
    }
}

/// Two coherent sources: driven regions beyond both ends of a pipe `[0, L]` send
/// smoothly ramped waves of the same frequency and amplitude towards each other, the left
/// one `pA r sin(w t - k x)`, the right one `pA r sin(w t - k (L - x))`. Where both have
/// arrived they form the standing pattern `2 pA cos(k (x - L/2)) sin(w t - k L / 2)`,
/// nodes at `x = L/2 + (n + 1/2) lambda / 2`.
///
/// Strictly linear acoustics, fixed particles at `x = (i + 1/2) dx`; each driven region
/// is a kernel support (plus a spacing) deep and prescribes its own wave, which is the
/// exact total field there as long as the other wave has not crossed the pipe: the run
/// ends at `t_end = 0.95 L / c0`. The error is the relative L2 error of the pressure over
/// the pipe at `t_end` against the superposed analytic field; the nodes are located
/// from the envelope (largest |p| over the last period) where both waves are fully on.
///
/// ```
/// use sph_acoustics::scene::Interference1d;
///
/// // 100 particles per wavelength: the phase error over 8 wavelengths of travel shows,
/// // the nodes stay in place (both waves lag alike).
/// let case = Interference1d { dx: 0.0025, ..Interference1d::default() };
/// let outcome = case.run::<f64>().unwrap();
/// assert!(outcome.rel_err < 0.3, "{}", outcome.rel_err);
/// assert!(outcome.nodes >= 5 && outcome.node_err < 0.01 * case.wavelength);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interference1d {
    /// Pipe length (m).
    pub length: f64,
    /// Wavelength (m).
    pub wavelength: f64,
    /// Particle spacing (m).
    pub dx: f64,
    /// `h / dx`.
    pub h_ratio: f64,
    /// Courant number `c0 dt / h`.
    pub courant: f64,
    /// Pressure amplitude of each source (Pa).
    pub amplitude: f64,
    /// Sound speed (m/s).
    pub c0: f64,
    /// Quiescent density (kg/m).
    pub rho0: f64,
    /// Ramp duration in periods.
    pub ramp_periods: f64,
}

impl Default for Interference1d {
    /// L 2 m, lambda 0.25 m, dx 1.25 mm (200 particles per wavelength), h/dx 3 (a
    /// whole number: no lattice dispersion, so the error converges), C 0.5, 1 Pa,
    /// c0 340 m/s, rho0 1, ramp of one period.
    fn default() -> Self {
        Self {
            length: 2.0,
            wavelength: 0.25,
            dx: 0.00125,
            h_ratio: 3.0,
            courant: 0.5,
            amplitude: 1.0,
            c0: 340.0,
            rho0: 1.0,
            ramp_periods: 1.0,
        }
    }
}

/// What an [`Interference1d`] run measured.
#[derive(Debug, Clone, PartialEq)]
pub struct InterferenceOutcome {
    /// Relative L2 error of the pressure over the pipe at the end time.
    pub rel_err: f64,
    /// Largest distance (m) between a measured node and the nearest exact node.
    pub node_err: f64,
    /// Nodes found in the fully-on region.
    pub nodes: usize,
    /// Fully-on region `(x_lo, x_hi)` (m) where the envelope is compared.
    pub overlap: (f64, f64),
    /// Fluid particle positions (m).
    pub x: Vec<f64>,
    /// SPH pressure at the end time (Pa).
    pub p: Vec<f64>,
    /// Exact pressure at the end time (Pa).
    pub p_exact: Vec<f64>,
    /// SPH envelope: largest |p| over the last period (Pa).
    pub envelope: Vec<f64>,
    /// Exact envelope `2 pA |cos(k (x - L/2))|` (Pa), valid in the fully-on region.
    pub envelope_exact: Vec<f64>,
    /// End time (s).
    pub t_end: f64,
    /// Run statistics.
    pub stats: RunStats,
}

impl Interference1d {
    /// Runs the case in scalar `T`.
    pub fn run<T: Real>(&self) -> Result<InterferenceOutcome> {
        for (name, v) in [
            ("length", self.length),
            ("wavelength", self.wavelength),
            ("dx", self.dx),
            ("h_ratio", self.h_ratio),
            ("courant", self.courant),
            ("amplitude", self.amplitude),
            ("c0", self.c0),
            ("rho0", self.rho0),
            ("ramp_periods", self.ramp_periods),
        ] {
            positive(name, v)?;
        }
        if self.wavelength < 8.0 * self.dx {
            return Err(Error::InvalidParameter {
                name: "dx",
                value: self.dx,
                reason: "must be at most wavelength / 8",
            });
        }
        let period = self.wavelength / self.c0;
        let t_end = 0.95 * self.length / self.c0;
        let full_on = self.c0 * (t_end - period * (1.0 + self.ramp_periods));
        let overlap = (self.length - full_on, full_on);
        if overlap.1 - overlap.0 < self.wavelength {
            return Err(Error::InvalidParameter {
                name: "length",
                value: self.length,
                reason: "too short for a wavelength of fully developed pattern",
            });
        }
        let h = self.h_ratio * self.dx;
        let support = Kernel::<f64, 1>::support_radius(&CubicSpline, h);
        if support > 0.25 * self.length {
            return Err(Error::InvalidParameter {
                name: "h_ratio",
                value: self.h_ratio,
                reason: "the kernel support 2 h_ratio dx exceeds a quarter of the pipe's length",
            });
        }
        // The pipe and its two driven ends, counted in f64 before anything is allocated.
        crate::lattice::check_count(
            (self.length + 2.0 * support) / self.dx + 4.0,
            crate::lattice::DEFAULT_MAX_PARTICLES,
        )?;
        let n = (self.length / self.dx).round() as i64;
        let length = n as f64 * self.dx;
        let depth = (support / self.dx).ceil() as i64 + 1;
        let x: Vec<[T; 1]> = (-depth..n + depth)
            .map(|i| [T::of((i as f64 + 0.5) * self.dx)])
            .collect();
        let role: Vec<Role> = (-depth..n + depth)
            .map(|i| {
                if (0..n).contains(&i) {
                    Role::Fluid
                } else {
                    Role::Driven
                }
            })
            .collect();
        let particles = Particles::at_rest(x, T::of(self.rho0 * self.dx), role)?;
        let omega = 2.0 * core::f64::consts::PI / period;
        let wave = |origin: f64, direction: f64| RampedWave {
            amplitude: T::of(self.amplitude),
            omega: T::of(omega),
            c0: T::of(self.c0),
            rho0: T::of(self.rho0),
            ramp: T::of(self.ramp_periods * period),
            origin: T::of(origin),
            direction: T::of(direction),
        };
        let (left, right) = (wave(0.0, 1.0), wave(length, -1.0));
        let source = SplitSource::new([T::of(0.5 * length)], [T::one()], right, left)?;
        let equations = LinearAcoustics::new(T::of(self.rho0), T::of(self.c0))?
            .with_linearisation(Linearisation::Strict);
        let mut sim = SimulationBuilder::new(
            particles,
            equations,
            source,
            T::of(h),
            T::of(self.courant * h / self.c0),
        )
        .build()?;
        let fluid: Vec<usize> = (0..sim.particles().len())
            .filter(|&i| sim.particles().role()[i] == Role::Fluid)
            .collect();
        let mut envelope = vec![0.0f64; fluid.len()];
        let t_last = t_end - period;
        let stats = sim.run_with(T::of(t_end), |view| {
            if view.t.as_f64() >= t_last {
                for (e, &i) in envelope.iter_mut().zip(&fluid) {
                    let p =
                        AcousticEquations::<T, 1>::pressure(&equations, view.particles.drho()[i])
                            .as_f64();
                    *e = e.max(p.abs());
                }
            }
            ControlFlow::Continue(())
        })?;
        let xs: Vec<f64> = fluid
            .iter()
            .map(|&i| sim.particles().x()[i][0].as_f64())
            .collect();
        let p: Vec<f64> = fluid.iter().map(|&i| sim.pressure(i).as_f64()).collect();
        let t_end_t = sim.t();
        let p_exact: Vec<f64> = xs
            .iter()
            .map(|&x| {
                (left.pressure(T::of(x), t_end_t) + right.pressure(T::of(x), t_end_t)).as_f64()
            })
            .collect();
        let (num, den) = p.iter().zip(&p_exact).fold((0.0, 0.0), |(n, d), (a, b)| {
            (n + (a - b).powi(2), d + b * b)
        });
        let k = 2.0 * core::f64::consts::PI / self.wavelength;
        let envelope_exact: Vec<f64> = xs
            .iter()
            .map(|&x| 2.0 * self.amplitude * (k * (x - 0.5 * length)).cos().abs())
            .collect();
        // Nodes: local minima of the envelope inside the fully-on region, refined by a
        // parabola, against the nearest exact node L/2 + (m + 1/2) lambda / 2.
        let half = 0.5 * self.wavelength;
        let mut node_err = 0.0f64;
        let mut nodes = 0;
        for j in 1..xs.len().saturating_sub(1) {
            let (a, b, c) = (envelope[j - 1], envelope[j], envelope[j + 1]);
            if xs[j] < overlap.0 || xs[j] > overlap.1 || !(b < a && b <= c) {
                continue;
            }
            let curvature = a - 2.0 * b + c;
            let offset = if curvature > 0.0 {
                0.5 * (a - c) / curvature
            } else {
                0.0
            };
            let x_node = xs[j] + offset * self.dx;
            let m = ((x_node - 0.5 * length) / half - 0.5).round();
            let exact = 0.5 * length + (m + 0.5) * half;
            node_err = node_err.max((x_node - exact).abs());
            nodes += 1;
        }
        Ok(InterferenceOutcome {
            rel_err: (num / den).sqrt(),
            node_err,
            nodes,
            overlap,
            x: xs,
            p,
            p_exact,
            envelope,
            envelope_exact,
            t_end: t_end_t.as_f64(),
            stats,
        })
    }
}
