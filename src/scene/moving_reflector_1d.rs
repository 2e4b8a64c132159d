//! A tone reflected by a rigid wall moving at constant speed: the Doppler shift of the
//! reflection.

use super::tone_line::{check_frequency, check_predicted, lattice_root, ToneLine};
use crate::boundary::{MirrorWalls, Wall, WallMotion};
use crate::equations::{LinearAcoustics, Linearisation};
use crate::error::{positive, Error, Result};
use crate::kernel::CubicSpline;
use crate::scalar::Real;
use crate::source::{MovingMonopole, RampedTone, SourcePath};

/// A monopole at rest at `x = 0` radiates a tone of frequency `frequency`, switched on
/// over one period, towards a rigid wall ([`WallMotion::Translating`], a moving mirror
/// for sound) that approaches (`mach > 0`) or recedes (`mach < 0`) at `|mach| c0`.
/// Fixed particles, strictly linear acoustics, cubic spline, absorbing layers at both
/// ends of the line. A probe two wavelengths in front of the source records the
/// pressure, and the reflected wave is the difference from a run without the wall
/// (the same line, every particle fluid); its frequency is fitted over whole periods
/// after the reflected switch-on has passed and compared with
/// `f (1 + M) / (1 - M)`: `f (1 - |M|) / (1 + |M|)` for a receding wall and
/// `f (1 + M) / (1 - M)` for an approaching one.
///
/// The wall starts far enough away that `periods` reflected periods reach the probe
/// before an approaching wall comes within two wavelengths of it (and four wavelengths
/// away for a receding one). Particles the wall uncovers as it recedes join the fluid
/// at rest; those it covers leave it.
///
/// ```
/// use sph_acoustics::scene::MovingReflector1d;
///
/// let case = MovingReflector1d { mach: -0.2, ppw: 80.0, periods: 6.0, ..MovingReflector1d::default() };
/// let out = case.run::<f64>().unwrap();
/// assert!((out.f_reflected / out.f_reflected_exact - 1.0).abs() < 1e-2);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MovingReflector1d {
    /// Wall speed over `c0`, positive approaching the source, in `(-1, 1)`.
    pub mach: f64,
    /// Frequency of the tone (Hz).
    pub frequency: f64,
    /// Particles per wavelength of the tone, `c0 / (f dx)`.
    pub ppw: f64,
    /// `h / dx`.
    pub h_ratio: f64,
    /// Courant number `c0 dt / h`.
    pub courant: f64,
    /// Periods of the reflected tone the probe measures.
    pub periods: f64,
    /// Radius of the source's distribution in spacings.
    pub radius_dx: f64,
    /// Sound speed (m/s).
    pub c0: f64,
    /// Density (kg/m).
    pub rho0: f64,
}

impl Default for MovingReflector1d {
    /// Mach 0.5 approaching, 340 Hz in air (1 m wavelength), 200 particles per
    /// wavelength, h/dx 2, C 0.5, 20 reflected periods, a source radius of 16 dx.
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

/// What [`MovingReflector1d::run`] measured.
#[derive(Debug, Clone, PartialEq)]
pub struct MovingReflectorOutcome {
    /// Frequency fitted to the reflected wave at the probe (Hz).
    pub f_reflected: f64,
    /// `f (1 + M) / (1 - M)`.
    pub f_reflected_exact: f64,
    /// The reflected frequency the scheme's own dispersion relation gives (Hz): with
    /// the incident wavenumber `k_i` and the lattice's `omega(k)`, the root `k_r` of
    /// `omega(k_r) - M c0 k_r = omega + M c0 k_i` (phase continuity at the moving wall).
    pub f_reflected_predicted: f64,
    /// Reflected over incident amplitude at the probe.
    pub amplitude_ratio: f64,
    /// The fit's rms residual over its amplitude.
    pub residual: f64,
    /// Where the wall starts (m).
    pub wall_start: f64,
    /// The probe (m).
    pub probe: f64,
    /// The fitted window (s).
    pub window: (f64, f64),
    /// Times (s), every step.
    pub times: Vec<f64>,
    /// Pressure at the probe with the wall (Pa).
    pub with_wall: Vec<f64>,
    /// Pressure at the probe without it (Pa).
    pub free: Vec<f64>,
    /// Particles.
    pub particles: usize,
    /// Steps of each of the two runs.
    pub steps: u64,
}

impl MovingReflector1d {
    /// Runs the case and its free reference in scalar `T`.
    pub fn run<T: Real>(&self) -> Result<MovingReflectorOutcome> {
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
        if self.mach.is_nan() || self.mach.abs() >= 1.0 {
            return Err(Error::InvalidParameter {
                name: "mach",
                value: self.mach,
                reason: "must be in (-1, 1): a wall at or above the speed of sound drives \
                         shocks, which linear acoustics does not hold",
            });
        }
        if self.mach.abs() < 1e-3 {
            return Err(Error::InvalidParameter {
                name: "mach",
                value: self.mach,
                reason: "|mach| must be at least 1e-3 (a wall at rest needs no Doppler run)",
            });
        }
        check_frequency(self.frequency, self.c0, self.ppw)?;
        let ratio = (1.0 + self.mach) / (1.0 - self.mach);
        if self.ppw / ratio.max(1.0) < 10.0 {
            return Err(Error::InvalidParameter {
                name: "ppw",
                value: self.ppw,
                reason: "the reflected wavelength, lambda (1 - M) / (1 + M), needs at \
                         least 10 particles",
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
        let f_reflected_exact = f * ratio;
        let reflected_period = 1.0 / f_reflected_exact;
        let probe = 2.0 * wavelength;
        let margin = 2.0 * wavelength;
        let speed = m * c0;
        // The switch-on (one period) and one more, as the reflection stretches them.
        let settle = 2.0 * period / ratio;
        let measured = self.periods * reflected_period;
        // The incident front meets the wall at t1 = w0 / (c0 + speed); the reflection is
        // at the probe from 2 t1 - probe / c0 on.
        let wall_start = if m > 0.0 {
            // Until the wall is `margin` from the probe: (w0 - probe - margin) / speed.
            let slope = 1.0 / speed - 2.0 / (c0 + speed);
            ((measured + settle - probe / c0 + (probe + margin) / speed) / slope)
                .max(probe + 2.0 * margin)
        } else {
            probe + 2.0 * margin
        };
        let arrival = 2.0 * wall_start / (c0 + speed) - probe / c0;
        let t_end = arrival + settle + measured;
        let wall_end = wall_start - speed * t_end;
        let sponge = 2.0 * wavelength;
        let line = ToneLine {
            lo: -2.0 * wavelength - sponge,
            hi: wall_start.max(wall_end) + wavelength + sponge,
            dx,
            sponge,
            c0,
            rho0: self.rho0,
        };
        line.check()?;
        let omega = 2.0 * core::f64::consts::PI * f;
        let scheme = (h, dx, false, self.courant, c0);
        let k_incident = lattice_root::<f64, 1, _>(&CubicSpline, scheme, omega, 0.0, omega / c0);
        let k_reflected = lattice_root::<f64, 1, _>(
            &CubicSpline,
            scheme,
            omega + speed * k_incident,
            speed,
            2.0 * core::f64::consts::PI * f_reflected_exact / c0,
        );
        let f_reflected_predicted =
            (omega + speed * k_incident + speed * k_reflected) / (2.0 * core::f64::consts::PI);
        check_predicted(f_reflected_predicted, self.ppw)?;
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
            SourcePath::at_rest([T::zero()])?,
            T::of(self.radius_dx * dx),
            T::of(c0),
        )?;
        let wall = Wall::rigid([T::of(wall_start)], [-T::one()])?.with_motion(
            WallMotion::Translating {
                speed: T::of(speed),
            },
            T::of(dx),
        )?;
        let walled = MirrorWalls::new(source.clone(), vec![wall]);
        let with_wall = line.record::<T, _>(walled, h, dt, t_end, &[probe])?;
        let free = line.record::<T, _>(source, h, dt, t_end, &[probe])?;
        let difference = super::tone_line::Recording {
            times: with_wall.times.clone(),
            series: vec![with_wall.series[0]
                .iter()
                .zip(&free.series[0])
                .map(|(a, b)| a - b)
                .collect()],
            particles: with_wall.particles,
            steps: with_wall.steps,
        };
        let window = (arrival + settle, t_end);
        // Searched over a factor of 2 either way of the exact frequency; the incident
        // tone's (known) over 10% either way, for its amplitude, over the whole run after
        // its switch-on has passed the probe.
        let reflected = difference.fit(
            0,
            window.0,
            window.1,
            0.5 * f_reflected_exact,
            2.0 * f_reflected_exact,
        )?;
        let incident = free.fit(0, probe / c0 + 2.0 * period, t_end, 0.9 * f, 1.1 * f)?;

        Ok(MovingReflectorOutcome {
            f_reflected: reflected.frequency,
            f_reflected_exact,
            f_reflected_predicted,
            amplitude_ratio: reflected.amplitude / incident.amplitude,
            residual: reflected.residual,
            wall_start,
            probe,
            window,
            times: with_wall.times,
            with_wall: with_wall.series.into_iter().next().unwrap_or_default(),
            free: free.series.into_iter().next().unwrap_or_default(),
            particles: with_wall.particles,
            steps: with_wall.steps,
        })
    }
}
