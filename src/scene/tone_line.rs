//! What the 1D Doppler scenes share: a line of fixed particles between two absorbing
//! layers, and the pressure of chosen particles recorded at every step.

use core::ops::ControlFlow;

use crate::boundary::SpongeLayer;
use crate::equations::AcousticEquations;
use crate::error::{positive, Error, Result};
use crate::kernel::{CubicSpline, Kernel};
use crate::lattice::{check_count, LatticeScene, Region, SceneParts, DEFAULT_MAX_PARTICLES};
use crate::neighbor::{CellList, Open};
use crate::scalar::Real;
use crate::source::NoSource;
use crate::stability::lattice_phase_speed;
use crate::tone_fit::{fit_tone, ToneFit};

/// The continuum round-trip amplitude factor of the layers at each end.
const ROUND_TRIP: f64 = 1e-4;

/// The line `[lo, hi]` (m) at spacing `dx` with an absorbing layer `sponge` (m) thick
/// inside each end.
pub(crate) struct ToneLine {
    pub lo: f64,
    pub hi: f64,
    pub dx: f64,
    pub sponge: f64,
    pub c0: f64,
    pub rho0: f64,
}

/// Pressures (Pa) of chosen particles at every step, and the times (s).
pub(crate) struct Recording {
    pub times: Vec<f64>,
    /// One series per probe particle.
    pub series: Vec<Vec<f64>>,
    pub particles: usize,
    pub steps: u64,
}

impl ToneLine {
    /// Checks the spacing and the particle count.
    pub fn check(&self) -> Result<()> {
        positive("dx", self.dx)?;
        check_count((self.hi - self.lo) / self.dx, DEFAULT_MAX_PARTICLES)
    }

    /// Runs `equations` (fixed particles, wrapped in the line's layers) from rest to
    /// `t_end` (s) with smoothing length `h` and step `dt`, recording the pressure at
    /// the particles nearest `probes` (m).
    pub fn record<T: Real, E: AcousticEquations<T, 1> + Clone>(
        &self,
        equations: E,
        h: f64,
        dt: f64,
        t_end: f64,
        probes: &[f64],
    ) -> Result<Recording> {
        self.check()?;
        let layer = |point: f64, normal: f64| {
            SpongeLayer::with_round_trip(
                [T::of(point)],
                [T::of(normal)],
                T::of(self.sponge),
                T::of(self.c0),
                T::of(ROUND_TRIP),
            )
        };
        // The faces on lattice cell faces, outward.
        let lo = (self.lo / self.dx).floor() * self.dx;
        let hi = (self.hi / self.dx).ceil() * self.dx;
        let parts = LatticeScene::new(
            Region::cuboid([T::of(lo)], [T::of(hi)])?,
            T::of(self.dx),
            T::of(self.rho0),
        )?
        .lattice_origin([T::zero()])
        .sponge(layer(lo + self.sponge, -1.0)?)
        .sponge(layer(hi - self.sponge, 1.0)?)
        .parts(equations)?;
        let points: Vec<[f64; 1]> = probes.iter().map(|&p| [p]).collect();
        record(parts, CubicSpline, h, dt, t_end, &points)
    }
}

/// Runs `parts` (fixed particles, no driven region) from rest to `t_end` (s) with
/// `kernel` at smoothing length `h` and step `dt`, recording the pressure at the
/// particles nearest `probes` (m).
pub(crate) fn record<T, const D: usize, K, E>(
    parts: SceneParts<T, D, E, Open>,
    kernel: K,
    h: f64,
    dt: f64,
    t_end: f64,
    probes: &[[f64; D]],
) -> Result<Recording>
where
    T: Real,
    K: Kernel<T, D>,
    E: AcousticEquations<T, D> + Clone,
{
    let equations = parts.equations.clone();
    let mut sim = parts
        .into_builder(NoSource, T::of(h), T::of(dt))?
        .kernel(kernel)
        .search(CellList::new())
        .build()?;
    // In the simulation's order (the search may have sorted the particles).
    let x = sim.particles().x();
    let particles = x.len();
    let nearest: Vec<usize> = probes
        .iter()
        .map(|p| {
            let distance = |i: usize| {
                (0..D)
                    .map(|k| (x[i][k].as_f64() - p[k]).powi(2))
                    .sum::<f64>()
            };
            (0..particles)
                .min_by(|&a, &b| distance(a).total_cmp(&distance(b)))
                .unwrap_or(0)
        })
        .collect();
    let mut times = Vec::new();
    let mut series = vec![Vec::new(); probes.len()];
    let stats = sim.run_with(T::of(t_end), |view| {
        times.push(view.t.as_f64());
        for (s, &i) in series.iter_mut().zip(&nearest) {
            s.push(equations.pressure(view.particles.drho()[i]).as_f64());
        }
        ControlFlow::Continue(())
    })?;
    Ok(Recording {
        times,
        series,
        particles,
        steps: stats.steps,
    })
}

impl Recording {
    /// The tone fitted to `probe`'s series over `[t0, t1]` (s), searched in `[f_min,
    /// f_max]` (Hz).
    pub fn fit(&self, probe: usize, t0: f64, t1: f64, f_min: f64, f_max: f64) -> Result<ToneFit> {
        let (times, values): (Vec<f64>, Vec<f64>) = self
            .times
            .iter()
            .zip(&self.series[probe])
            .filter(|(t, _)| **t >= t0 && **t <= t1)
            .map(|(t, v)| (*t, *v))
            .unzip();
        if values.iter().any(|v| !v.is_finite()) {
            return Err(Error::NonFinite {
                field: "pressure",
                particle: probe,
                step: 0,
                time: t1,
            });
        }
        fit_tone(&times, &values, f_min, f_max)
    }
}

/// The wavenumber `k` (rad/m, along the first axis) at which the lattice's own
/// frequency satisfies `omega(k) - speed k = target` (rad/s): the Doppler condition of a
/// source or wall moving at `speed` (m/s) on a lattice of spacing `dx` with `kernel` at
/// `h`, with or without the gradient correction, at Courant number `courant`
/// ([`lattice_phase_speed`]). Bisection on `[k_guess / 2, 2 k_guess]` (below the
/// lattice's quarter wave); NaN where that bracket holds no root.
#[allow(clippy::too_many_arguments)]
pub(crate) fn lattice_root<T: Real, const D: usize, K: Kernel<T, D>>(
    kernel: &K,
    (h, dx, corrected, courant, c0): (f64, f64, bool, f64, f64),
    target: f64,
    speed: f64,
    k_guess: f64,
) -> f64 {
    let omega = |k: f64| {
        let mut wave = [0.0; D];
        wave[0] = k;
        lattice_phase_speed::<T, D, K>(kernel, h, dx, wave, corrected, Some(courant))
            .map_or(f64::NAN, |ratio| ratio * c0 * k)
    };
    let residual = |k: f64| omega(k) - speed * k - target;
    let (mut lo, mut hi) = (
        0.5 * k_guess,
        (2.0 * k_guess).min(0.5 * core::f64::consts::PI / dx),
    );
    if !(residual(lo) < 0.0 && residual(hi) > 0.0) {
        return f64::NAN;
    }
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if residual(mid) < 0.0 {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// The frequency (Hz) the lattice radiates ahead (`sign = 1`) or behind (`sign = -1`)
/// of a source of frequency `f` (Hz) moving at `v` (m/s): `(omega0 + sign v k) / 2 pi`
/// at the root of `omega(k) - sign v k = omega0` ([`lattice_root`]).
pub(crate) fn doppler_on_lattice<T: Real, const D: usize, K: Kernel<T, D>>(
    kernel: &K,
    scheme: (f64, f64, bool, f64, f64),
    f: f64,
    v: f64,
    sign: f64,
) -> f64 {
    let two_pi = 2.0 * core::f64::consts::PI;
    let omega0 = two_pi * f;
    let c0 = scheme.4;
    let k = lattice_root::<T, D, K>(kernel, scheme, omega0, sign * v, omega0 / (c0 - sign * v));
    (omega0 + sign * v * k) / two_pi
}

/// Refuses a frequency (Hz) whose spacing `c0 / (frequency ppw)` (m) or angular
/// frequency is not finite and positive (1e-308 Hz, 1e308 Hz), naming `frequency`.
pub(crate) fn check_frequency(frequency: f64, c0: f64, ppw: f64) -> Result<()> {
    let dx = c0 / (frequency * ppw);
    let omega = 2.0 * core::f64::consts::PI * frequency;
    if !(dx.is_finite() && dx > 0.0 && omega.is_finite()) {
        return Err(Error::InvalidParameter {
            name: "frequency",
            value: frequency,
            reason: "the spacing c0 / (frequency ppw) and 2 pi frequency must be finite and > 0",
        });
    }
    Ok(())
}

/// Refuses a run whose scheme has no Doppler-shifted wave near the exact one (`predicted`
/// NaN: the emitted wavelength is too short for the lattice), before it runs.
pub(crate) fn check_predicted(predicted: f64, ppw: f64) -> Result<()> {
    if predicted.is_nan() {
        return Err(Error::InvalidParameter {
            name: "ppw",
            value: ppw,
            reason: "at this ppw and mach the scheme has no wave near the Doppler-shifted \
                     wavelength (its dispersion relation has no root there): use more \
                     particles per wavelength or a lower mach",
        });
    }
    Ok(())
}
