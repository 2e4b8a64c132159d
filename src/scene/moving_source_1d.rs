//! A tone radiated by a source moving along a 1D line: the Doppler shift ahead and
//! behind.

use super::tone_line::{check_frequency, check_predicted, doppler_on_lattice, Recording, ToneLine};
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

/// The checks the moving-source scenes share: `positives` finite and > 0, `mach` in
/// `[0, 1)`, at least `min_ahead` particles in the wavelength ahead, and `periods` in
/// `[6, max_periods]`.
pub(super) fn check_source(
    positives: &[(&'static str, f64)],
    mach: f64,
    ppw: f64,
    min_ahead: f64,
    periods: f64,
    max_periods: f64,
) -> Result<()> {
    for &(name, v) in positives {
        positive(name, v)?;
    }
    if !(0.0..1.0).contains(&mach) {
        return Err(Error::InvalidParameter {
            name: "mach",
            value: mach,
            reason: "must be in [0, 1): linear acoustics does not hold for a source at or \
                     above the speed of sound",
        });
    }
    if ppw * (1.0 - mach) < min_ahead {
        return Err(Error::InvalidParameter {
            name: "ppw",
            value: ppw,
            reason: "too few particles in the wavelength ahead, lambda (1 - M): 10 in 1D, \
                     8 in 2D",
        });
    }
    if !(6.0..=max_periods).contains(&periods) {
        return Err(Error::InvalidParameter {
            name: "periods",
            value: periods,
            reason: "must be at least 6 (and at most 1e4 in 1D, 1e3 in 2D)",
        });
    }
    Ok(())
}

impl MovingSourceOutcome {
    /// The fits of a recording at the probes `(ahead, behind)` (m), each from when the
    /// switch-on has passed it (`settle` s after the front) to `t_end` (s), for a tone
    /// `f` (Hz) from a source at Mach `m` in sound speed `c0`, with the scheme's
    /// `predicted` frequencies and the exact amplitude ratio.
    pub(super) fn measure(
        recording: Recording,
        (x_ahead, x_behind): (f64, f64),
        (settle, t_end): (f64, f64),
        (f, m, c0): (f64, f64, f64),
        (f_ahead_predicted, f_behind_predicted): (f64, f64),
        amplitude_ratio_exact: f64,
    ) -> Result<Self> {
        let f_ahead_exact = f / (1.0 - m);
        let f_behind_exact = f / (1.0 + m);
        let window_ahead = (x_ahead.abs() / c0 + settle, t_end);
        let window_behind = (x_behind.abs() / c0 + settle, t_end);
        // Each probe's frequency searched over a factor of 2 either way of its exact one.
        let (a, b) = window_ahead;
        let ahead = recording.fit(0, a, b, 0.5 * f_ahead_exact, 2.0 * f_ahead_exact)?;
        let (a, b) = window_behind;
        let behind = recording.fit(1, a, b, 0.5 * f_behind_exact, 2.0 * f_behind_exact)?;
        let mut series = recording.series.into_iter();
        Ok(Self {
            f_ahead: ahead.frequency,
            f_ahead_exact,
            f_ahead_predicted,
            f_behind: behind.frequency,
            f_behind_exact,
            f_behind_predicted,
            amplitude_ratio: ahead.amplitude / behind.amplitude,
            amplitude_ratio_exact,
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

impl MovingSource1d {
    /// Runs the case in scalar `T`.
    pub fn run<T: Real>(&self) -> Result<MovingSourceOutcome> {
        check_source(
            &[
                ("frequency", self.frequency),
                ("ppw", self.ppw),
                ("h_ratio", self.h_ratio),
                ("courant", self.courant),
                ("periods", self.periods),
                ("radius_dx", self.radius_dx),
                ("c0", self.c0),
                ("rho0", self.rho0),
            ],
            self.mach,
            self.ppw,
            10.0,
            self.periods,
            1e4,
        )?;
        check_frequency(self.frequency, self.c0, self.ppw)?;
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
        let scheme = (h, dx, false, self.courant, c0);
        let predicted =
            |sign: f64| doppler_on_lattice::<f64, 1, _>(&CubicSpline, scheme, f, m * c0, sign);
        let (f_ahead_predicted, f_behind_predicted) = (predicted(1.0), predicted(-1.0));
        check_predicted(f_ahead_predicted + f_behind_predicted, self.ppw)?;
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
        // The cubic spline's transform at the wavenumber of frequency `f`.
        let h_s = 0.5 * self.radius_dx * dx;
        let form = |f: f64| {
            let a = 0.5 * (2.0 * core::f64::consts::PI * f / c0) * h_s;
            (a.sin() / a).powi(4)
        };
        let ratio_exact = (1.0 + m) / (1.0 - m) * form(f / (1.0 - m)) / form(f / (1.0 + m));
        MovingSourceOutcome::measure(
            recording,
            (x_ahead, x_behind),
            (settle, t_end),
            (f, m, c0),
            (f_ahead_predicted, f_behind_predicted),
            ratio_exact,
        )
    }
}
