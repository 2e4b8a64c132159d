//! A tone radiated by a source moving through a 2D fluid: the Doppler shift ahead and
//! behind, on the path.

use super::moving_source_1d::{check_source, MovingSourceOutcome};
use super::tone_line::{check_frequency, check_predicted, doppler_on_lattice, record};
use crate::boundary::{SpongeLayer, Wall};
use crate::equations::{AdjointCorrectedAcoustics, LinearAcoustics, Linearisation, Operators};
use crate::error::Result;
use crate::kernel::Kernel;
use crate::lattice::{check_count, LatticeScene, Region, DEFAULT_MAX_PARTICLES};
use crate::scalar::Real;
use crate::source::{MovingMonopole, RampedTone, SourcePath};

/// A [`MovingMonopole`] moving along the `x` axis of a 2D fluid at Mach `mach`, as
/// [`MovingSource1d`](super::MovingSource1d) in 1D: probes on the path ahead (never
/// nearer the source than 1.5 wavelengths) and 1.5 wavelengths behind its start; the
/// frequencies fitted over whole periods against `f / (1 -+ M)`. The field is
/// symmetric about the path, so the fluid is the half-plane `y > 0` above a rigid
/// mirror wall through the path; absorbing layers close the other three sides. Fixed
/// particles, strictly linear acoustics, with the scheme given (`operators` and the
/// kernel of [`run_with`](Self::run_with)).
///
/// On the path the radiated frequency is `f / (1 -+ M)` exactly (the retarded time of a
/// point on the line of motion), whatever the cylindrical spreading; the amplitude
/// ratio has no closed form in 2D and is not checked.
///
/// ```no_run
/// use sph_acoustics::scene::MovingSource2d;
/// use sph_acoustics::{CubicSpline, LatticeTuned};
///
/// // The fourth-order scheme: the tuned cubic spline at h/dx 1.3 (30 s here).
/// let case = MovingSource2d::default();
/// let kernel = LatticeTuned::new(CubicSpline, case.h_ratio).unwrap();
/// let out = case.run_with::<f64, _>(kernel).unwrap();
/// assert!((out.f_ahead / out.f_ahead_exact - 1.0).abs() < 1e-2);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct MovingSource2d {
    /// Source speed over `c0`, in `[0, 1)`.
    pub mach: f64,
    /// Frequency of the tone (Hz).
    pub frequency: f64,
    /// Particles per wavelength of the tone at rest.
    pub ppw: f64,
    /// `h / dx`.
    pub h_ratio: f64,
    /// Courant number `c0 dt / h`.
    pub courant: f64,
    /// Periods of the Doppler-shifted tone the probe ahead measures.
    pub periods: f64,
    /// Radius of the source's distribution in spacings.
    pub radius_dx: f64,
    /// The operator pair.
    pub operators: Operators,
    /// Sound speed (m/s).
    pub c0: f64,
    /// Density (kg/m^2).
    pub rho0: f64,
}

impl Default for MovingSource2d {
    /// Mach 0.5, 340 Hz in air (1 m wavelength), 40 particles per wavelength (20 at the
    /// wavelength ahead), h/dx 1.3, `c0 dt / dx` 0.5, 10 periods ahead, a source radius
    /// of 6 dx, the corrected gradient with its adjoint divergence.
    fn default() -> Self {
        Self {
            mach: 0.5,
            frequency: 340.0,
            ppw: 40.0,
            h_ratio: 1.3,
            courant: 0.5 / 1.3,
            periods: 10.0,
            radius_dx: 6.0,
            operators: Operators::AdjointCorrected,
            c0: 340.0,
            rho0: 1.2,
        }
    }
}

impl MovingSource2d {
    /// Runs the case in scalar `T` with `kernel`.
    pub fn run_with<T: Real, K: Kernel<T, 2> + Copy>(
        &self,
        kernel: K,
    ) -> Result<MovingSourceOutcome> {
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
            8.0,
            self.periods,
            1e3,
        )?;
        check_frequency(self.frequency, self.c0, self.ppw)?;
        let (c0, f, m) = (self.c0, self.frequency, self.mach);
        let wavelength = c0 / f;
        let period = 1.0 / f;
        let dx = wavelength / self.ppw;
        let h = self.h_ratio * dx;
        let dt = self.courant * h / c0;
        let settle = 2.0 * period;
        let margin = 1.5 * wavelength;
        let f_ahead_exact = f / (1.0 - m);
        let t_end = (self.periods / f_ahead_exact + margin / c0 + settle) / (1.0 - m);
        let x_ahead = m * c0 * t_end + margin;
        let x_behind = -1.5 * wavelength;
        let sponge = 1.5 * wavelength;
        let snap = |v: f64, up: bool| {
            let cells = v / dx;
            (if up { cells.ceil() } else { cells.floor() }) * dx
        };
        let lo = [snap(x_behind - 0.5 * wavelength - sponge, false), 0.0];
        let hi = [
            snap(x_ahead + 0.5 * wavelength + sponge, true),
            snap(2.5 * wavelength + sponge, true),
        ];
        check_count(
            (hi[0] - lo[0]) * (hi[1] - lo[1]) / (dx * dx),
            DEFAULT_MAX_PARTICLES,
        )?;
        // The scheme's own frequencies on the path.
        let scheme = (
            h,
            dx,
            self.operators == Operators::AdjointCorrected,
            self.courant,
            c0,
        );
        let predicted = |sign: f64| doppler_on_lattice::<T, 2, K>(&kernel, scheme, f, m * c0, sign);
        let (f_ahead_predicted, f_behind_predicted) = (predicted(1.0), predicted(-1.0));
        check_predicted(f_ahead_predicted + f_behind_predicted, self.ppw)?;
        let layer = |point: [f64; 2], normal: [f64; 2]| {
            SpongeLayer::with_round_trip(
                point.map(T::of),
                normal.map(T::of),
                T::of(sponge),
                T::of(c0),
                T::of(1e-3),
            )
        };
        let scene = LatticeScene::new(
            Region::cuboid(lo.map(T::of), hi.map(T::of))?,
            T::of(dx),
            T::of(self.rho0),
        )?
        .lattice_origin([T::zero(), T::zero()])
        .wall(Wall::rigid([T::zero(), T::zero()], [T::zero(), T::one()])?)
        .sponge(layer([lo[0] + sponge, 0.0], [-1.0, 0.0])?)
        .sponge(layer([hi[0] - sponge, 0.0], [1.0, 0.0])?)
        .sponge(layer([0.0, hi[1] - sponge], [0.0, 1.0])?);
        let signal = RampedTone::new(
            T::one(),
            T::of(2.0 * core::f64::consts::PI * f),
            T::of(period),
        )?;
        let path = SourcePath::new(
            [T::zero(), T::zero()],
            [T::of(m * c0), T::zero()],
            T::of(t_end),
        )?;
        let radius = T::of(self.radius_dx * dx);
        let (rho0, c0_t) = (T::of(self.rho0), T::of(c0));
        let probes = [[x_ahead, 0.5 * dx], [x_behind, 0.5 * dx]];
        let recording = match self.operators {
            Operators::Standard => {
                let linear =
                    LinearAcoustics::new(rho0, c0_t)?.with_linearisation(Linearisation::Strict);
                record(
                    scene.parts(MovingMonopole::new(
                        linear,
                        signal,
                        path,
                        radius,
                        T::of(c0),
                    )?)?,
                    kernel,
                    h,
                    dt,
                    t_end,
                    &probes,
                )?
            }
            Operators::AdjointCorrected => {
                let adjoint = AdjointCorrectedAcoustics::new(rho0, c0_t)?
                    .with_linearisation(Linearisation::Strict);
                record(
                    scene.parts(MovingMonopole::new(
                        adjoint,
                        signal,
                        path,
                        radius,
                        T::of(c0),
                    )?)?,
                    kernel,
                    h,
                    dt,
                    t_end,
                    &probes,
                )?
            }
        };
        MovingSourceOutcome::measure(
            recording,
            (x_ahead, x_behind),
            (settle, t_end),
            (f, m, c0),
            (f_ahead_predicted, f_behind_predicted),
            f64::NAN,
        )
    }
}
