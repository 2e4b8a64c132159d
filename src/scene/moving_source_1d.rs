//! A tone radiated by a source moving along a 1D line: the Doppler shift ahead and
//! behind.

use super::tone_line::{doppler_on_lattice, Recording, ToneLine};
use crate::equations::{LinearAcoustics, Linearisation};
use crate::error::{positive, Error, Result};
use crate::kernel::CubicSpline;
use crate::scalar::Real;
use crate::source::{MovingMonopole, RampedTone, SourcePath};

/// A [`MovingMonopole`] of frequency `frequency` starts at `x = 0` and moves along `+x`
/// at Mach `mach` through fluid at rest (fixed particles, strictly linear acoustics,
/// cubic spline), switched on over one period. A probe ahead of it, which the source
/// never comes nearer than two wavelengths, and one two wavelengths behind its start
/// record the pressure; absorbing layers end the line on both sides. Each probe's
/// frequency is fitted over whole periods after the switch-on has passed
/// ([`fit_tone`](crate::fit_tone)), `periods` periods of the tone ahead, and compared
/// with `f / (1 - M)` ahead and `f / (1 + M)` behind; the amplitude ratio ahead over
/// behind with `(1 + M) / (1 - M)` (times the source distribution's form factors).
///
/// The measured frequencies do not depend on the amplitude and only weakly on the
/// scheme: a phase-speed error `e` at the emitted wavelength moves the frequency ahead
/// by about `M e / (1 - M)`. Hence the default resolution: 200 particles per
/// wavelength of the tone at rest, 100 at the wavelength ahead at Mach 0.5.
///
/// ```
/// use sph_acoustics::scene::MovingSource1d;
///
/// let case = MovingSource1d { mach: 0.3, ppw: 80.0, periods: 8.0, ..MovingSource1d::default() };
/// let out = case.run::<f64>().unwrap();
/// assert!((out.f_ahead / out.f_ahead_exact - 1.0).abs() < 1e-2);
/// assert!((out.f_behind / out.f_behind_exact - 1.0).abs() < 1e-2);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MovingSource1d {
    /// Source speed over `c0`, in `[0, 1)`.
    pub mach: f64,
    /// Frequency of the tone (Hz).
    pub frequency: f64,
    /// Particles per wavelength of the tone at rest, `c0 / (f dx)`.
    pub ppw: f64,
    /// `h / dx`.
    pub h_ratio: f64,
    /// Courant number `c0 dt / h`.
    pub courant: f64,
    /// Periods of the Doppler-shifted tone the probe ahead measures.
    pub periods: f64,
    /// Radius of the source's distribution in spacings. A narrow source also excites
    /// the lattice's slow short-wave branch (standard SPH has a second wavenumber near
    /// `pi / dx` for each frequency, travelling at about 0.1 c0): at 200 particles per
    /// wavelength, a radius of 4 dx leaves 18% of the tone's amplitude in it, 8 dx 2.5%
    /// and 16 dx 0.2%.
    pub radius_dx: f64,
    /// Sound speed (m/s).
    pub c0: f64,
    /// Density (kg/m).
    pub rho0: f64,
}

impl Default for MovingSource1d {
    /// Mach 0.5, 340 Hz in air (1 m wavelength), 200 particles per wavelength, h/dx 2,
    /// C 0.5, 20 periods ahead, a source radius of 16 dx.
    fn default() -> Self {
        Self {
            mach: 0.5,
            frequency: 340.0,
            ppw: 200.0,
            h_ratio: 2.0,
            courant: 0.5,
            periods: 20.0,
            radius_dx: 16.0,
            c0: 340.0,
            rho0: 1.2,
        }
    }
}

/// What [`MovingSource1d::run`] measured.
#[derive(Debug, Clone, PartialEq)]
pub struct MovingSourceOutcome {
    /// Frequency fitted at the probe ahead (Hz).
    pub f_ahead: f64,
    /// `f / (1 - M)`.
    pub f_ahead_exact: f64,
    /// The frequency ahead the scheme's own dispersion relation gives (Hz): the root
    /// of `omega(k) - k v = omega_0` with the lattice's `omega(k)` at this `h/dx` and
    /// Courant number ([`lattice_phase_speed`](crate::stability::lattice_phase_speed)); what is left of `f_ahead - f_ahead_exact`
    /// once the bulk dispersion is accounted for measures the source model.
    pub f_ahead_predicted: f64,
    /// Frequency fitted at the probe behind (Hz).
    pub f_behind: f64,
    /// The same for the wave behind (`omega(k) + k v = omega_0`), Hz.
    pub f_behind_predicted: f64,
    /// `f / (1 + M)`.
    pub f_behind_exact: f64,
    /// Amplitude ahead over amplitude behind.
    pub amplitude_ratio: f64,
    /// `(1 + M) / (1 - M)` times the ratio of the source distribution's transforms at
    /// the wavenumbers ahead and behind, `W^(k / (1 - M)) / W^(k / (1 + M))`, with
    /// `W^(k) = (sin(k h_s / 2) / (k h_s / 2))^4` for the cubic spline of smoothing
    /// length `h_s` = half the radius. NaN in 2D ([`MovingSource2d`](super::MovingSource2d)),
    /// where the ratio has no closed form.
    pub amplitude_ratio_exact: f64,
    /// The fits' rms residuals over their amplitudes (ahead, behind).
    pub residuals: (f64, f64),
    /// Probe positions (m): ahead, behind.
    pub probes: (f64, f64),
    /// The fitted windows (s): ahead, behind.
    pub windows: ((f64, f64), (f64, f64)),
    /// Times (s) and pressures (Pa) at the probes ahead and behind, every step.
    pub times: Vec<f64>,
    /// Pressure ahead (Pa).
    pub ahead: Vec<f64>,
    /// Pressure behind (Pa).
    pub behind: Vec<f64>,
    /// Particles.
    pub particles: usize,
    /// Steps.
    pub steps: u64,
}

impl MovingSource1d {
    /// Runs the case in scalar `T`.
    pub fn run<T: Real>(&self) -> Result<MovingSourceOutcome> {
        for (name, v) in [
            ("frequency", self.frequency),
            ("ppw", self.ppw),
            ("h_ratio", self.h_ratio),
            ("courant", self.courant),
            ("periods", self.periods),
            ("radius_dx", self.radius_dx),
            ("c0", self.c0),
            ("rho0", self.rho0),
        ] {
            positive(name, v)?;
        }
        if !(0.0..1.0).contains(&self.mach) {
            return Err(Error::InvalidParameter {
                name: "mach",
                value: self.mach,
                reason: "must be in [0, 1): linear acoustics does not hold for a source at \
                         or above the speed of sound",
            });
        }
        let ppw_ahead = self.ppw * (1.0 - self.mach);
        if ppw_ahead < 10.0 {
            return Err(Error::InvalidParameter {
                name: "ppw",
                value: self.ppw,
                reason: "the wavelength ahead, lambda (1 - M), needs at least 10 particles",
            });
        }
        if self.periods < 6.0 || self.periods > 1e4 {
            return Err(Error::InvalidParameter {
                name: "periods",
                value: self.periods,
                reason: "must be in [6, 1e4]",
            });
        }
        let (c0, f, m) = (self.c0, self.frequency, self.mach);
        let wavelength = c0 / f;
        let period = 1.0 / f;
        let dx = wavelength / self.ppw;
        let h = self.h_ratio * dx;
        let dt = self.courant * h / c0;
        // Switched on over one period, settled one period later.
        let settle = 2.0 * period;
        let margin = 2.0 * wavelength;
        let f_ahead_exact = f / (1.0 - m);
        let f_behind_exact = f / (1.0 + m);
        // The run ends when `periods` periods ahead have been seen after the switch-on
        // reached the probe, with the source still `margin` short of it.
        let t_end = self.periods / f_ahead_exact / (1.0 - m) + (margin / c0 + settle) / (1.0 - m);
        let x_ahead = m * c0 * t_end + margin;
        let x_behind = -2.0 * wavelength;
        let sponge = 2.0 * wavelength;
        let line = ToneLine {
            lo: x_behind - wavelength - sponge,
            hi: x_ahead + wavelength + sponge,
            dx,
            sponge,
            c0,
            rho0: self.rho0,
        };
        line.check()?;
        let linear = LinearAcoustics::new(T::of(self.rho0), T::of(c0))?
            .with_linearisation(Linearisation::Strict);
        let signal = RampedTone::new(
            T::one(),
            T::of(2.0 * core::f64::consts::PI * f),
            T::of(period),
        )?;
        let source = MovingMonopole::new(
            linear,
            signal,
            SourcePath::new([T::zero()], [T::of(m * c0)], T::of(t_end))?,
            T::of(self.radius_dx * dx),
            T::of(c0),
        )?;
        let recording: Recording =
            line.record::<T, _>(source, h, dt, t_end, &[x_ahead, x_behind])?;
        let window_ahead = (x_ahead / c0 + settle, t_end);
        let window_behind = (-x_behind / c0 + settle, t_end);
        // Each probe's frequency searched over a factor of 2 either way of its exact one.
        let ahead = recording.fit(
            0,
            window_ahead.0,
            window_ahead.1,
            0.5 * f_ahead_exact,
            2.0 * f_ahead_exact,
        )?;
        let behind = recording.fit(
            1,
            window_behind.0,
            window_behind.1,
            0.5 * f_behind_exact,
            2.0 * f_behind_exact,
        )?;
        let mut series = recording.series.into_iter();
        let scheme = (h, dx, false, self.courant, c0);
        // The cubic spline's transform at the wavenumber of frequency `f`.
        let h_s = 0.5 * self.radius_dx * dx;
        let form = |f: f64| {
            let a = 0.5 * (2.0 * core::f64::consts::PI * f / c0) * h_s;
            (a.sin() / a).powi(4)
        };
        Ok(MovingSourceOutcome {
            f_ahead: ahead.frequency,
            f_ahead_exact,
            f_ahead_predicted: doppler_on_lattice::<f64, 1, _>(
                &CubicSpline,
                scheme,
                f,
                m * c0,
                1.0,
            ),
            f_behind: behind.frequency,
            f_behind_predicted: doppler_on_lattice::<f64, 1, _>(
                &CubicSpline,
                scheme,
                f,
                m * c0,
                -1.0,
            ),
            f_behind_exact,
            amplitude_ratio: ahead.amplitude / behind.amplitude,
            amplitude_ratio_exact: (1.0 + m) / (1.0 - m) * form(f_ahead_exact)
                / form(f_behind_exact),
            residuals: (ahead.residual, behind.residual),
            probes: (x_ahead, x_behind),
            windows: (window_ahead, window_behind),
            times: recording.times,
            ahead: series.next().unwrap_or_default(),
            behind: series.next().unwrap_or_default(),
            particles: recording.particles,
            steps: recording.steps,
        })
    }
}
