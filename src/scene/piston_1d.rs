//! A vibrating piston at the end of a 1D pipe: the radiated pressure against
//! `rho0 c0 u_max`.

use core::ops::ControlFlow;

use crate::boundary::{SpongeLayer, Wall, WallMotion};
use crate::equations::{LinearAcoustics, Linearisation};
use crate::error::{positive, Error, Result};
use crate::lattice::{check_count, LatticeScene, Region, DEFAULT_MAX_PARTICLES};
use crate::neighbor::CellList;
use crate::probe::Probes;
use crate::scalar::Real;
use crate::source::{NoSource, RampedTone};
use crate::tone_fit::fit_tone;

/// A rigid piston at `x = 0` ([`WallMotion::Piston`]) whose velocity is a tone of
/// frequency `frequency` switched on over one period, of displacement amplitude
/// `amplitude_m` (velocity amplitude `u_max = 2 pi f amplitude_m`), drives the fluid in
/// `x > 0`; an absorbing layer ends the pipe. By default the particles move with the
/// fluid (the paper's [`Linearisation::Paper`]: `rho_i` in the continuity and `dx/dt =
/// u`), so that the fluid next to the piston follows it at any amplitude; with
/// `moving: false` they stay fixed (strictly linear), which holds while the displacement
/// is a small part of the spacing. A probe two wavelengths out records the pressure
/// (Shepard interpolation at the fixed point), and a tone fitted over `periods` whole
/// periods after the switch-on gives the amplitude and the second harmonic.
///
/// In linear acoustics the piston radiates `p = rho0 c0 u(t - x / c0)`, amplitude
/// `rho0 c0 u_max`. As the displacement grows, the fluid near the piston is compressed
/// by a visible fraction of the spacing and the moving particles' density
/// `rho0 + drho` enters the rates: the measured amplitude and the harmonics depart from
/// the linear result (`docs/validation.md` measures where).
///
/// ```
/// use sph_acoustics::scene::Piston1d;
///
/// let out = Piston1d { dx: 0.02, periods: 6.0, ..Piston1d::default() }.run::<f64>().unwrap();
/// assert!((out.p_measured / out.p_exact - 1.0).abs() < 1e-2, "{}", out.p_measured / out.p_exact);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Piston1d {
    /// Displacement amplitude of the piston (m).
    pub amplitude_m: f64,
    /// Frequency (Hz).
    pub frequency: f64,
    /// Particle spacing (m), at most a tenth of the wavelength.
    pub dx: f64,
    /// `h / dx`.
    pub h_ratio: f64,
    /// Courant number `c0 dt / h`.
    pub courant: f64,
    /// Periods fitted at the probe.
    pub periods: f64,
    /// Whether the particles move with the fluid.
    pub moving: bool,
    /// Sound speed (m/s).
    pub c0: f64,
    /// Density (kg/m).
    pub rho0: f64,
}

impl Default for Piston1d {
    /// 10 micrometres at 340 Hz in air (1 m wavelength; `u_max` 21 mm/s, 8.7 Pa), 100
    /// particles per wavelength (1 cm: the displacement is 1e-3 of the spacing), h/dx
    /// 2, C 0.5, 10 periods, moving particles.
    fn default() -> Self {
        Self {
            amplitude_m: 1e-5,
            frequency: 340.0,
            dx: 0.01,
            h_ratio: 2.0,
            courant: 0.5,
            periods: 10.0,
            moving: true,
            c0: 340.0,
            rho0: 1.2,
        }
    }
}

/// What [`Piston1d::run`] measured.
#[derive(Debug, Clone, PartialEq)]
pub struct PistonOutcome {
    /// Fitted pressure amplitude at the probe (Pa).
    pub p_measured: f64,
    /// `rho0 c0 u_max` (Pa).
    pub p_exact: f64,
    /// Fitted frequency (Hz).
    pub f_measured: f64,
    /// The second harmonic's amplitude over the fundamental's.
    pub second_harmonic: f64,
    /// The fit's rms residual over its amplitude (harmonics and noise).
    pub residual: f64,
    /// Displacement amplitude over the spacing.
    pub displacement_ratio: f64,
    /// The probe (m).
    pub probe: f64,
    /// The fitted window (s).
    pub window: (f64, f64),
    /// Times (s) and probe pressures (Pa), every step.
    pub times: Vec<f64>,
    /// Probe pressure (Pa).
    pub pressure: Vec<f64>,
    /// The moving particles' disorder at the end, the largest relative change of a
    /// nearest-neighbour distance ([`Simulation::disorder`](crate::Simulation::disorder);
    /// 0 for fixed particles).
    pub disorder: f64,
    /// The simulation's warnings at the end
    /// ([`Warning::Displaced`](crate::stability::Warning::Displaced) when the moving
    /// particles have paired up).
    pub warnings: Vec<crate::stability::Warning>,
    /// Particles.
    pub particles: usize,
    /// Steps.
    pub steps: u64,
}

impl Piston1d {
    /// Runs the case in scalar `T`.
    pub fn run<T: Real>(&self) -> Result<PistonOutcome> {
        for (name, v) in [
            ("amplitude_m", self.amplitude_m),
            ("frequency", self.frequency),
            ("dx", self.dx),
            ("h_ratio", self.h_ratio),
            ("courant", self.courant),
            ("periods", self.periods),
            ("c0", self.c0),
            ("rho0", self.rho0),
        ] {
            positive(name, v)?;
        }
        if !(2.0 * core::f64::consts::PI * self.frequency).is_finite() {
            return Err(Error::InvalidParameter {
                name: "frequency",
                value: self.frequency,
                reason: "2 pi frequency must be finite",
            });
        }
        if self.dx > 0.1 * self.c0 / self.frequency {
            return Err(Error::InvalidParameter {
                name: "dx",
                value: self.dx,
                reason: "must be at most a tenth of the wavelength c0 / freq",
            });
        }
        if self.periods < 6.0 || self.periods > 1e4 {
            return Err(Error::InvalidParameter {
                name: "periods",
                value: self.periods,
                reason: "must be in [6, 1e4]",
            });
        }
        let (c0, f) = (self.c0, self.frequency);
        let wavelength = c0 / f;
        let dx = self.dx;
        let displacement_ratio = self.amplitude_m / dx;
        let omega = 2.0 * core::f64::consts::PI * f;
        let u_max = omega * self.amplitude_m;
        if u_max >= c0 {
            return Err(Error::InvalidParameter {
                name: "amplitude_m",
                value: self.amplitude_m,
                reason: "the piston's speed 2 pi freq amplitude_m must be below c0: at Mach 1 \
                         or more it drives shocks, which linear acoustics does not hold",
            });
        }
        // Below, the pressures are subnormal in f32 (as in `Pipe1d`).
        if u_max / c0 < 1e-30 {
            return Err(Error::InvalidParameter {
                name: "amplitude_m",
                value: self.amplitude_m,
                reason: "the piston's Mach number 2 pi freq amplitude_m / c0 must be at least \
                         1e-30",
            });
        }
        // Fixed particles: the piston (displaced by up to twice the amplitude after its
        // switch-on) must not reach the first particle, dx / 2 out.
        if !self.moving && displacement_ratio > 0.25 {
            return Err(Error::InvalidParameter {
                name: "amplitude_m",
                value: self.amplitude_m,
                reason: "with fixed particles the displacement must be at most dx / 4: \
                         beyond, the piston would pass the first particle",
            });
        }
        let h = self.h_ratio * dx;
        let dt = self.courant * h / c0;
        let period = 1.0 / f;
        let probe = 2.0 * wavelength;
        let settle = 2.0 * period;
        let window = (
            probe / c0 + settle,
            probe / c0 + settle + self.periods * period,
        );
        let t_end = window.1;
        let sponge = 2.0 * wavelength;
        // The pipe reaches past where the wave is at the end, into the layer.
        let length = ((probe + wavelength + sponge) / dx).ceil() * dx;
        check_count(length / dx, DEFAULT_MAX_PARTICLES)?;
        let piston = Wall::rigid([T::zero()], [T::one()])?.with_motion(
            WallMotion::Piston {
                velocity: RampedTone::new(T::of(u_max), T::of(omega), T::of(period))?,
            },
            T::of(dx),
        )?;
        let layer = SpongeLayer::with_round_trip(
            [T::of(length - sponge)],
            [T::one()],
            T::of(sponge),
            T::of(c0),
            T::of(1e-4),
        )?;
        let linearisation = if self.moving {
            Linearisation::Paper
        } else {
            Linearisation::Strict
        };
        let linear =
            LinearAcoustics::new(T::of(self.rho0), T::of(c0))?.with_linearisation(linearisation);
        let parts = LatticeScene::new(
            Region::cuboid([T::zero()], [T::of(length)])?,
            T::of(dx),
            T::of(self.rho0),
        )?
        .wall(piston)
        .sponge(layer)
        .parts(linear)?;
        let particles = parts.particles.len();
        let mut sim = parts
            .into_builder(NoSource, T::of(h), T::of(dt))?
            .search(CellList::new())
            .build()?;
        let mut probes = Probes::new(vec![[T::of(probe)]])?;
        let stats = sim.run_with(T::of(t_end), |view| {
            probes.record_view(view);
            ControlFlow::Continue(())
        })?;
        let times: Vec<f64> = probes.times().iter().map(|t| t.as_f64()).collect();
        let pressure: Vec<f64> = probes.series(0).map(|p| p.as_f64()).collect();
        let (fit_t, fit_p): (Vec<f64>, Vec<f64>) = times
            .iter()
            .zip(&pressure)
            .filter(|(t, _)| **t >= window.0 && **t <= window.1)
            .map(|(t, p)| (*t, *p))
            .unzip();
        if fit_p.iter().any(|p| !p.is_finite()) {
            return Err(Error::NonFinite {
                field: "pressure",
                particle: 0,
                step: stats.steps,
                time: t_end,
            });
        }
        let tone = fit_tone(&fit_t, &fit_p, 0.5 * f, 1.5 * f)?;
        // The second harmonic: the fundamental removed, then a fit near 2f.
        let fundamental: Vec<f64> = fit_t
            .iter()
            .zip(&fit_p)
            .map(|(t, p)| {
                p - tone.offset
                    - tone.amplitude
                        * (2.0 * core::f64::consts::PI * tone.frequency * t + tone.phase).sin()
            })
            .collect();
        let harmonic = fit_tone(&fit_t, &fundamental, 1.8 * f, 2.2 * f)?;
        Ok(PistonOutcome {
            p_measured: tone.amplitude,
            p_exact: self.rho0 * c0 * u_max,
            f_measured: tone.frequency,
            second_harmonic: harmonic.amplitude / tone.amplitude,
            residual: tone.residual,
            displacement_ratio,
            probe,
            window,
            times,
            pressure,
            disorder: sim.disorder(),
            warnings: sim.warnings(),
            particles,
            steps: stats.steps,
        })
    }
}
