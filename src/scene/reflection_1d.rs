//! A Gaussian pulse reflecting from the end of a 1D pipe: rigid, soft or absorbing.

use core::ops::ControlFlow;

use crate::boundary::{MirrorWalls, Sponge, SpongeLayer, Wall};
use crate::equations::{AcousticEquations, LinearAcoustics, Linearisation};
use crate::error::{positive, Error, Result};
use crate::kernel::CubicSpline;
use crate::particles::{Particles, Role};
use crate::probe::Probes;
use crate::scalar::Real;
use crate::simulation::{RunStats, SimulationBuilder};
use crate::source::GaussianPulse;
use crate::source::{NoSource, Source};

/// The end of the pipe the pulse meets.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum PipeEnd {
    /// A rigid wall (mirror images, [`WallKind::Rigid`](crate::WallKind::Rigid)): exact
    /// reflection coefficient +1.
    Rigid,
    /// A pressure-release wall ([`WallKind::Soft`](crate::WallKind::Soft)): -1.
    Soft,
    /// A [`SpongeLayer`] of [`PulseReflection1d::sponge_thickness`] backed by a rigid
    /// wall: ideally 0.
    Absorbing,
}

impl PipeEnd {
    /// The exact pressure reflection coefficient.
    pub fn r_exact(self) -> f64 {
        match self {
            PipeEnd::Rigid => 1.0,
            PipeEnd::Soft => -1.0,
            PipeEnd::Absorbing => 0.0,
        }
    }
}

/// A right-going Gaussian pulse of standard deviation `sigma` in a pipe of strictly
/// linear acoustics (fixed particles, [`Linearisation::Strict`]), reflecting from the
/// right end.
///
/// Layout (all lengths in units of `sigma`): particles at `x = (i + 1/2) dx` from 0 to
/// the end at `x_end = 14 sigma` (the wall lies midway between the last particle and its
/// image); the pulse starts at `x0 = 5 sigma`; a probe at `x_p = 8 sigma` records the
/// incident pulse at `t = 3 sigma / c0` and the reflected one at `15 sigma / c0`. The
/// left end is free and is reached by nothing that returns to the probe before the
/// run ends at `t_end = 20 sigma / c0`. With [`PipeEnd::Absorbing`] the pipe continues
/// through a sponge of `sponge_thickness` beyond `x_end`, closed by a rigid wall.
///
/// The measured reflection coefficient is the signed extreme of the probe signal after
/// the incident pulse has passed over the incident peak (both located by a parabola
/// through the three samples around the extreme).
///
/// ```
/// use sph_acoustics::scene::{PipeEnd, PulseReflection1d};
///
/// // 10 particles per sigma: the end is exact, the bulk dispersion lowers the peak.
/// let case = PulseReflection1d { dx: 0.02, end: PipeEnd::Soft, ..PulseReflection1d::default() };
/// let outcome = case.run::<f64>().unwrap();
/// assert!((outcome.r_boundary + 1.0).abs() < 1e-10, "{}", outcome.r_boundary);
/// assert!((outcome.r_measured + 1.0).abs() < 0.1, "{}", outcome.r_measured);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PulseReflection1d {
    /// Particle spacing (m).
    pub dx: f64,
    /// `h / dx`.
    pub h_ratio: f64,
    /// Courant number `c0 dt / h`.
    pub courant: f64,
    /// Pulse standard deviation (m).
    pub sigma: f64,
    /// Peak pressure (Pa).
    pub amplitude: f64,
    /// Sound speed (m/s).
    pub c0: f64,
    /// Quiescent density (kg/m).
    pub rho0: f64,
    /// The end.
    pub end: PipeEnd,
    /// Thickness of the sponge (m), for [`PipeEnd::Absorbing`].
    pub sponge_thickness: f64,
    /// Continuum round-trip amplitude factor of the sponge (sets its `sigma_max`).
    pub sponge_round_trip: f64,
}

impl Default for PulseReflection1d {
    /// dx 0.01 m, h/dx 3.25, C 0.5, sigma 0.2 m (20 particles per sigma), 1 Pa,
    /// c0 340 m/s, rho0 1, rigid end; sponge 4 sigma / 1e-4 when absorbing.
    fn default() -> Self {
        Self {
            dx: 0.01,
            h_ratio: 3.25,
            courant: 0.5,
            sigma: 0.2,
            amplitude: 1.0,
            c0: 340.0,
            rho0: 1.0,
            end: PipeEnd::Rigid,
            sponge_thickness: 0.8,
            sponge_round_trip: 1e-4,
        }
    }
}

/// What a [`PulseReflection1d`] run measured.
#[derive(Debug, Clone, PartialEq)]
pub struct ReflectionOutcome {
    /// Measured reflection coefficient: reflected extreme over incident peak.
    pub r_measured: f64,
    /// The reflection coefficient of the end alone: the signed extreme of the probe
    /// signal minus that of the free reference run, over the extreme of the free
    /// reference at the mirror point of the probe (the same travel distance). The bulk
    /// dispersion of the scheme, which makes the pulse lower and broader as it travels,
    /// cancels from this ratio.
    pub r_boundary: f64,
    /// The exact coefficient (+1, -1, 0).
    pub r_exact: f64,
    /// Incident peak pressure at the probe (Pa).
    pub incident_peak: f64,
    /// Signed extreme of the reflected pulse at the probe (Pa).
    pub reflected_peak: f64,
    /// Largest deviation of the probe signal from the exact one, over the amplitude.
    pub shape_error: f64,
    /// Probe position (m).
    pub x_probe: f64,
    /// Sample times (s).
    pub t: Vec<f64>,
    /// Probe pressure (Pa).
    pub p_probe: Vec<f64>,
    /// Probe pressure in the free reference run (Pa).
    pub p_free: Vec<f64>,
    /// Exact pressure at the probe (Pa), with the exact coefficient.
    pub p_exact: Vec<f64>,
    /// Run statistics.
    pub stats: RunStats,
}

/// Signed extreme of `values[range]` refined by a parabola through its neighbours.
fn refined_extreme(values: &[f64], start: usize, end: usize) -> f64 {
    let k = (start..end)
        .max_by(|&a, &b| values[a].abs().total_cmp(&values[b].abs()))
        .unwrap_or(start);
    if k == 0 || k + 1 >= values.len() {
        return values[k];
    }
    let (a, b, c) = (values[k - 1], values[k], values[k + 1]);
    let curvature = a - 2.0 * b + c;
    if curvature == 0.0 {
        return b;
    }
    let offset = 0.5 * (a - c) / curvature;
    b - 0.25 * (a - c) * offset
}

impl PulseReflection1d {
    /// Runs `n` particles from `x = 0` with the pulse as the initial condition and the
    /// `equations`, recording the pressure at `probe_x` after every step.
    fn run_with_equations<T: Real, E: AcousticEquations<T, 1> + Clone>(
        &self,
        n: usize,
        equations: E,
        probe_x: Vec<f64>,
    ) -> Result<(RunStats, Probes<T, 1>)> {
        let x: Vec<[T; 1]> = (0..n)
            .map(|i| [T::of((i as f64 + 0.5) * self.dx)])
            .collect();
        let pulse = GaussianPulse::new(
            T::of(self.amplitude),
            T::of(5.0 * self.sigma),
            T::of(self.sigma),
            [T::one()],
            T::of(self.c0),
            T::of(self.rho0),
        )?;
        let mut particles =
            Particles::at_rest(x, T::of(self.rho0 * self.dx), vec![Role::Fluid; n])?;
        let fields = particles.fields_mut();
        for i in 0..n {
            let (drho, u) = pulse.fields(&fields.x[i], T::zero());
            fields.drho[i] = drho;
            fields.u[i] = u;
        }
        let h = T::of(self.h_ratio * self.dx);
        let dt = T::of(self.courant) * h / T::of(self.c0);
        let mut sim = SimulationBuilder::new(particles, equations.clone(), NoSource, h, dt)
            .kernel(CubicSpline)
            .build()?;
        let mut probes = Probes::new(probe_x.iter().map(|&x| [T::of(x)]).collect())?;
        let stats = sim.run_with(T::of(self.t_end()), |view| {
            probes.record(&CubicSpline, h, &equations, view.t, view.particles);
            ControlFlow::Continue(())
        })?;
        Ok((stats, probes))
    }

    /// Position of the reflecting end (m).
    pub fn x_end(&self) -> f64 {
        14.0 * self.sigma
    }

    /// Probe position (m).
    pub fn x_probe(&self) -> f64 {
        8.0 * self.sigma
    }

    /// End time (s): the pulse reflected at the far wall (the end, or the back of the
    /// sponge) has passed the probe by 5 sigma.
    pub fn t_end(&self) -> f64 {
        let back = match self.end {
            PipeEnd::Absorbing => self.sponge_thickness,
            PipeEnd::Rigid | PipeEnd::Soft => 0.0,
        };
        (2.0 * (self.x_end() + back) - 8.0 * self.sigma) / self.c0
    }

    fn validate(&self) -> Result<()> {
        positive("dx", self.dx)?;
        positive("h_ratio", self.h_ratio)?;
        positive("courant", self.courant)?;
        positive("sigma", self.sigma)?;
        positive("c0", self.c0)?;
        positive("rho0", self.rho0)?;
        crate::error::finite("amplitude", self.amplitude)?;
        if self.amplitude == 0.0 {
            return Err(Error::InvalidParameter {
                name: "amplitude",
                value: 0.0,
                reason: "must be non-zero",
            });
        }
        if self.sigma < 4.0 * self.dx {
            return Err(Error::InvalidParameter {
                name: "dx",
                value: self.dx,
                reason: "must be at most sigma / 4 to resolve the pulse",
            });
        }
        // Checked whatever the end: a NaN in an unused field is still a caller's bug.
        positive("sponge_thickness", self.sponge_thickness)?;
        positive("sponge_round_trip", self.sponge_round_trip)?;
        if self.sponge_round_trip >= 1.0 {
            return Err(Error::InvalidParameter {
                name: "sponge_round_trip",
                value: self.sponge_round_trip,
                reason: "must be below 1 (the sponge's round-trip amplitude factor)",
            });
        }
        Ok(())
    }

    /// Runs the case in scalar `T` and measures the reflection at the probe; runs the
    /// free reference (the pipe continued without an end) too.
    pub fn run<T: Real>(&self) -> Result<ReflectionOutcome> {
        self.validate()?;
        let x_end = self.x_end();
        let sponge = if self.end == PipeEnd::Absorbing {
            self.sponge_thickness
        } else {
            0.0
        };
        // The wall run and the free run (twice as long, plus the pulse's reach).
        crate::lattice::check_count(
            (3.0 * (x_end + sponge) + 6.0 * self.sigma) / self.dx,
            crate::lattice::DEFAULT_MAX_PARTICLES,
        )?;
        let n = ((x_end + sponge) / self.dx).round() as usize;
        let x_wall = n as f64 * self.dx;
        let x_mirror = if self.end == PipeEnd::Absorbing {
            2.0 * x_end - self.x_probe()
        } else {
            2.0 * x_wall - self.x_probe()
        };
        let (c0, rho0) = (T::of(self.c0), T::of(self.rho0));
        let linear = LinearAcoustics::new(rho0, c0)?.with_linearisation(Linearisation::Strict);
        let wall = match self.end {
            PipeEnd::Soft => Wall::soft([T::of(x_wall)], [-T::one()])?,
            PipeEnd::Rigid | PipeEnd::Absorbing => Wall::rigid([T::of(x_wall)], [-T::one()])?,
        };
        let layers = if self.end == PipeEnd::Absorbing {
            vec![SpongeLayer::with_round_trip(
                [T::of(x_end)],
                [T::one()],
                T::of(sponge),
                c0,
                T::of(self.sponge_round_trip),
            )?]
        } else {
            Vec::new()
        };
        let dt = self.courant * self.h_ratio * self.dx / self.c0;
        for layer in &layers {
            let limit = 1.0 / layer.sigma_max().as_f64();
            if dt > limit {
                return Err(Error::TimeStepAboveLimit { dt, limit });
            }
        }
        let x_probe = self.x_probe();
        let (stats, probes) = self.run_with_equations::<T, _>(
            n,
            Sponge::new(MirrorWalls::new(linear, vec![wall]), layers),
            vec![x_probe],
        )?;
        // The free reference: the same pipe continued far enough that its end is never
        // reached, no wall, no sponge.
        let n_free = ((2.0 * x_wall + 6.0 * self.sigma) / self.dx).round() as usize;
        let (_, free) = self.run_with_equations::<T, _>(n_free, linear, vec![x_probe, x_mirror])?;
        let t: Vec<f64> = probes.times().iter().map(|t| t.as_f64()).collect();
        let p_probe: Vec<f64> = probes.series(0).map(|p| p.as_f64()).collect();
        let r_exact = self.end.r_exact();
        let exact_pulse = GaussianPulse::new(
            self.amplitude,
            5.0 * self.sigma,
            self.sigma,
            [1.0],
            self.c0,
            self.rho0,
        )?;
        // The reflected pulse: the incident one mirrored about the end x_end (for the
        // walls x_end = x_wall).
        let p_exact: Vec<f64> = t
            .iter()
            .map(|&t| {
                exact_pulse.pressure(&[x_probe], t)
                    + r_exact * exact_pulse.pressure(&[2.0 * x_wall - x_probe], t)
            })
            .collect();
        let t_split = 9.0 * self.sigma / self.c0;
        let split = t.partition_point(|&ti| ti < t_split);
        let incident_peak = refined_extreme(&p_probe, 0, split);
        let reflected_peak = refined_extreme(&p_probe, split, p_probe.len());
        let free_probe: Vec<f64> = free.series(0).map(|p| p.as_f64()).collect();
        let free_mirror: Vec<f64> = free.series(1).map(|p| p.as_f64()).collect();
        let reflected_only: Vec<f64> = p_probe
            .iter()
            .zip(&free_probe)
            .map(|(a, b)| a - b)
            .collect();
        let r_boundary = refined_extreme(&reflected_only, 0, reflected_only.len())
            / refined_extreme(&free_mirror, 0, free_mirror.len());
        let shape_error = p_probe
            .iter()
            .zip(&p_exact)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max)
            / self.amplitude.abs();
        Ok(ReflectionOutcome {
            r_measured: reflected_peak / incident_peak,
            r_boundary,
            r_exact,
            incident_peak,
            reflected_peak,
            shape_error,
            x_probe,
            t,
            p_probe,
            p_free: free_probe,
            p_exact,
            stats,
        })
    }
}
