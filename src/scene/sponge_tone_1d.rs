//! A continuous tone into a sponge layer: the reflected amplitude of a carrier wave.

use core::ops::ControlFlow;

use super::interference_1d::RampedWave;
use crate::boundary::{SpongeLayer, Wall};
use crate::equations::{AcousticEquations, LinearAcoustics, Linearisation};
use crate::error::{positive, Error, Result};
use crate::kernel::{CubicSpline, Kernel};
use crate::lattice::Region;
use crate::lattice::{LatticeScene, SceneParts};
use crate::neighbor::Open;
use crate::scalar::Real;

/// A tone of wavelength `wavelength`, switched on over one period by a driven region
/// at `x < 0`, runs through `4` wavelengths of pipe into a [`SpongeLayer`]
/// `sponge_wavelengths` thick, closed by a rigid wall. The reflected wave is the
/// difference between this run and a free reference run (the pipe continued, no
/// sponge), sampled over the last period in the part of the pipe the fully switched-on
/// reflection has reached (`1.5 lambda <= x <= 4 lambda`); the run stops before the
/// reflection reaches the driven region. Strictly linear acoustics, fixed particles.
///
/// ```
/// use sph_acoustics::scene::SpongeTone1d;
///
/// let case = SpongeTone1d { dx: 0.25 / 50.0, sponge_wavelengths: 2.0, ..SpongeTone1d::default() };
/// let reflected = case.run::<f64>().unwrap();
/// assert!(reflected < 1e-2, "{reflected}");
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SpongeTone1d {
    /// Wavelength (m).
    pub wavelength: f64,
    /// Particle spacing (m).
    pub dx: f64,
    /// `h / dx`.
    pub h_ratio: f64,
    /// Courant number `c0 dt / h`.
    pub courant: f64,
    /// Sponge thickness in wavelengths.
    pub sponge_wavelengths: f64,
    /// Continuum round-trip amplitude factor of the sponge.
    pub round_trip: f64,
    /// Sound speed (m/s).
    pub c0: f64,
    /// Quiescent density (kg/m).
    pub rho0: f64,
}

impl Default for SpongeTone1d {
    /// lambda 0.25 m, 100 particles per wavelength, h/dx 3.25, C 0.5, sponge 2 lambda
    /// with round trip 1e-4, c0 340 m/s, rho0 1.
    fn default() -> Self {
        Self {
            wavelength: 0.25,
            dx: 0.0025,
            h_ratio: 3.25,
            courant: 0.5,
            sponge_wavelengths: 2.0,
            round_trip: 1e-4,
            c0: 340.0,
            rho0: 1.0,
        }
    }
}

impl SpongeTone1d {
    /// Cells of the driven region at `x < 0`: a kernel support and one spacing.
    fn driven_depth(&self) -> i64 {
        let support = Kernel::<f64, 1>::support_radius(&CubicSpline, self.h_ratio * self.dx);
        (support / self.dx).ceil() as i64 + 1
    }

    /// The lattice of `n` fluid particles at `x = (i + 1/2) dx` behind the driven
    /// region at `x < 0`.
    fn lattice<T: Real>(&self, n: usize) -> Result<LatticeScene<T, 1>> {
        let lo = T::of(-(self.driven_depth() as f64) * self.dx);
        let hi = T::of(n as f64 * self.dx);
        Ok(LatticeScene::new(
            Region::cuboid([lo], [hi])?,
            T::of(self.dx),
            T::of(self.rho0),
        )?
        .lattice_origin([T::zero()])
        .driven(Region::half_space([T::zero()], [-T::one()])?))
    }

    /// Runs the scene's parts from the driven region at `x < 0`; returns the pressure
    /// of the first `keep` fluid particles at every step of the last period.
    fn pressures<T: Real, E: AcousticEquations<T, 1> + Clone>(
        &self,
        parts: SceneParts<T, 1, E, Open>,
        keep: usize,
        t_end: f64,
    ) -> Result<Vec<Vec<f64>>> {
        let h = self.h_ratio * self.dx;
        let depth = self.driven_depth();
        let period = self.wavelength / self.c0;
        let source = RampedWave {
            amplitude: T::one(),
            omega: T::of(2.0 * core::f64::consts::PI / period),
            c0: T::of(self.c0),
            rho0: T::of(self.rho0),
            ramp: T::of(period),
            origin: T::zero(),
            direction: T::one(),
        };
        let equations = parts.equations.clone();
        let mut sim = parts
            .into_builder(source, T::of(h), T::of(self.courant * h / self.c0))?
            .build()?;
        let first = depth as usize;
        let mut out = Vec::new();
        sim.run_with(T::of(t_end), |view| {
            if view.t.as_f64() >= t_end - period {
                out.push(
                    view.particles.drho()[first..first + keep]
                        .iter()
                        .map(|d| equations.pressure(*d).as_f64())
                        .collect(),
                );
            }
            ControlFlow::Continue(())
        })?;
        Ok(out)
    }

    /// Runs the case and its reference in scalar `T`; returns the reflected amplitude
    /// over the incident one.
    pub fn run<T: Real>(&self) -> Result<f64> {
        for (name, v) in [
            ("wavelength", self.wavelength),
            ("dx", self.dx),
            ("h_ratio", self.h_ratio),
            ("courant", self.courant),
            ("sponge_wavelengths", self.sponge_wavelengths),
            ("c0", self.c0),
            ("rho0", self.rho0),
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
        let x_sponge = 4.0 * self.wavelength;
        let thickness = self.sponge_wavelengths * self.wavelength;
        crate::lattice::check_count(
            (2.0 * x_sponge + 2.0 * thickness) / self.dx,
            crate::lattice::DEFAULT_MAX_PARTICLES,
        )?;
        let n = ((x_sponge + thickness) / self.dx).round() as usize;
        let x_wall = n as f64 * self.dx;
        let t_end = (2.0 * x_wall - 0.5 * self.wavelength) / self.c0;
        let linear = LinearAcoustics::new(T::of(self.rho0), T::of(self.c0))?
            .with_linearisation(Linearisation::Strict);
        let layer = SpongeLayer::with_round_trip(
            [T::of(x_sponge)],
            [T::one()],
            T::of(thickness),
            T::of(self.c0),
            T::of(self.round_trip),
        )?;
        let dt = self.courant * self.h_ratio * self.dx / self.c0;
        let limit = 1.0 / layer.sigma_max().as_f64();
        if dt > limit {
            return Err(Error::TimeStepAboveLimit { dt, limit });
        }
        let keep = (x_sponge / self.dx).floor() as usize;
        let with_sponge = self
            .lattice::<T>(n)?
            .wall(Wall::rigid([T::of(x_wall)], [-T::one()])?)
            .sponge(layer)
            .parts(linear)?;
        let with_sponge = self.pressures(with_sponge, keep, t_end)?;
        let n_free = ((x_wall + x_sponge) / self.dx).round() as usize;
        let free = self.pressures(self.lattice::<T>(n_free)?.parts(linear)?, keep, t_end)?;
        let lo = (1.5 * self.wavelength / self.dx).ceil() as usize;
        let mut reflected = 0.0f64;
        for (a, b) in with_sponge.iter().zip(&free) {
            for i in lo..keep {
                reflected = reflected.max((a[i] - b[i]).abs());
            }
        }
        Ok(reflected)
    }
}
