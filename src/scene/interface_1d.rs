//! A Gaussian pulse crossing a flat interface between two fluids in 1D: the reflected
//! and transmitted pressure against the exact coefficients.

use core::ops::ControlFlow;

use crate::equations::{AcousticEquations, MediaAcoustics, Medium};
use crate::error::{positive, within, Error, Result};
use crate::kernel::CubicSpline;
use crate::lattice::Region;
use crate::particles::{Particles, Role};
use crate::scalar::Real;
use crate::simulation::{RunStats, SimulationBuilder};
use crate::source::NoSource;

/// A right-going Gaussian pulse of standard deviation `sigma` in medium 1 (`x < 0`)
/// meeting medium 2 (`x > 0`), strictly linear ([`MediaAcoustics`]).
///
/// Layout (lengths in `sigma`, `sigma2 = sigma c2 / c1` the transmitted width):
/// particles at `x = (i + 1/2) dx`, so that the interface lies midway between two;
/// the pulse starts at `-6 sigma`; the run ends at `t_end = 16 sigma / c1`, when the
/// reflected pulse is centred at `-10 sigma` and the transmitted one at `10 sigma2`.
/// The pipe's free ends are beyond what any wave reaches by then.
///
/// **Measurement.** Each coefficient is the least-squares amplitude of the pulse against
/// a template run of the same lattice in one medium, so that the bulk dispersion of
/// each medium cancels: the reflection against the free pulse of medium 1, mirrored
/// about the interface, over `x < -4 sigma`; the transmission against a pulse of width
/// `sigma2` run in medium 2, over `x > 4 sigma2`. `shape_err` is the relative L2
/// residual of both fits together. The transmitted pulse's speed is measured from its
/// centroid (of `p^2`) against `c2 (t_end - 6 sigma / c1)`.
///
/// At a large impedance contrast (air into water) the interface leaves a short-wave
/// residue on the stiff side, up to several times the transmitted amplitude within
/// about `2 sigma2` of the interface; it carries little energy (`p^2 / 2K` with `K` the
/// water's bulk modulus) and moves slowly, and the fit ranges stay clear of it.
///
/// ```
/// use sph_acoustics::scene::Interface1d;
///
/// // A density ratio of 4 at the same speed: R = 0.6, T = 1.6.
/// let case = Interface1d { rho_ratio: 4.0, ..Interface1d::default() };
/// let o = case.run::<f64>().unwrap();
/// assert!((o.r_measured - 0.6).abs() < 0.012, "{}", o.r_measured);
/// assert!((o.t_measured - 1.6).abs() < 0.032, "{}", o.t_measured);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Interface1d {
    /// Medium 1: density (kg/m) and speed of sound (m/s).
    pub medium1: Medium<f64>,
    /// `rho2 / rho1`.
    pub rho_ratio: f64,
    /// `c2 / c1`.
    pub c_ratio: f64,
    /// Standard deviation of the incident pulse (m).
    pub sigma: f64,
    /// Particles per standard deviation of the narrower pulse (`sigma` or `sigma2`).
    pub particles_per_sigma: f64,
    /// `h / dx`.
    pub h_ratio: f64,
    /// `c_max dt / h` over `sqrt(rho_min / rho_max)`: the Courant number scaled by the
    /// density contrast's stability limit (see [`MediaAcoustics`]).
    pub courant: f64,
    /// Peak pressure of the incident pulse (Pa).
    pub amplitude: f64,
    /// Most particles of the longest of the three runs.
    pub max_particles: usize,
    /// Most work of each run ([`SimulationBuilder::max_pair_steps`]).
    pub max_pair_steps: f64,
}

impl Default for Interface1d {
    /// Air-like medium 1 (1.2 kg/m, 340 m/s), no contrast, sigma 0.2 m at 20 particles
    /// per sigma, h/dx 3.25, Courant 0.5, 1 Pa.
    fn default() -> Self {
        Self {
            medium1: Medium {
                rho0: 1.2,
                c0: 340.0,
            },
            rho_ratio: 1.0,
            c_ratio: 1.0,
            sigma: 0.2,
            particles_per_sigma: 20.0,
            h_ratio: 3.25,
            courant: 0.5,
            amplitude: 1.0,
            max_particles: 4_000_000,
            max_pair_steps: crate::simulation::DEFAULT_MAX_PAIR_STEPS,
        }
    }
}

/// What an [`Interface1d`] run measured.
#[derive(Debug, Clone, PartialEq)]
pub struct InterfaceOutcome {
    /// Measured pressure reflection coefficient.
    pub r_measured: f64,
    /// `(Z2 - Z1) / (Z2 + Z1)`.
    pub r_exact: f64,
    /// Measured pressure transmission coefficient.
    pub t_measured: f64,
    /// `2 Z2 / (Z1 + Z2)`.
    pub t_exact: f64,
    /// Relative L2 residual of the two template fits.
    pub shape_err: f64,
    /// Transmitted pulse's centroid travel over the exact `c2 (t_end - t_hit)`.
    pub speed_ratio: f64,
    /// Largest `|p - fit|` on each side of the interface (the fitted templates, zero
    /// in the gaps next to the interface where the exact field has died out), over the
    /// exact amplitude of the pulse on that side: the short-wave residue the interface
    /// leaves, `(medium 1 side, medium 2 side)`.
    pub residue: (f64, f64),
    /// Particle spacing (m).
    pub dx: f64,
    /// Time step (s).
    pub dt: f64,
    /// End time (s).
    pub t_end: f64,
    /// Positions (m) and pressures (Pa) at the end of the interface run.
    pub profile: Vec<(f64, f64)>,
    /// The fitted reflected and transmitted templates at the same positions (Pa; 0
    /// outside the fit ranges).
    pub fitted: Vec<f64>,
    /// Statistics of the interface run.
    pub stats: RunStats,
}

impl Interface1d {
    /// Medium 2.
    pub fn medium2(&self) -> Result<Medium<f64>> {
        Medium::new(
            self.medium1.rho0() * self.rho_ratio,
            self.medium1.c0() * self.c_ratio,
        )
    }

    /// The exact `(R, T)` of pressure.
    pub fn exact(&self) -> Result<(f64, f64)> {
        let (z1, z2) = (self.medium1.impedance(), self.medium2()?.impedance());
        Ok(((z2 - z1) / (z2 + z1), 2.0 * z2 / (z1 + z2)))
    }

    /// Particle spacing (m): the narrower pulse's sigma over `particles_per_sigma`.
    pub fn dx(&self) -> f64 {
        self.sigma * self.c_ratio.min(1.0) / self.particles_per_sigma
    }

    /// The time step (s): `courant sqrt(rho_min / rho_max) h / c_max`.
    pub fn dt(&self) -> f64 {
        let contrast = self.rho_ratio.min(1.0 / self.rho_ratio).sqrt();
        let c_max = self.medium1.c0() * self.c_ratio.max(1.0);
        self.courant * contrast * self.h_ratio * self.dx() / c_max
    }

    fn validate(&self) -> Result<()> {
        for (name, v) in [
            ("rho_ratio", self.rho_ratio),
            ("c_ratio", self.c_ratio),
            ("sigma", self.sigma),
            ("particles_per_sigma", self.particles_per_sigma),
            ("h_ratio", self.h_ratio),
            ("courant", self.courant),
            ("amplitude", self.amplitude),
        ] {
            positive(name, v)?;
        }
        within(
            "rho_ratio",
            self.rho_ratio,
            1e-4..=1e4,
            "must be within [1e-4, 1e4]",
        )?;
        within(
            "c_ratio",
            self.c_ratio,
            1e-4..=1e4,
            "must be within [1e-4, 1e4]",
        )?;
        self.medium2()?;
        within(
            "particles_per_sigma",
            self.particles_per_sigma,
            4.0..=1e4,
            "must be within [4, 1e4]",
        )?;
        within(
            "h_ratio",
            self.h_ratio,
            0.5..=8.0,
            "must be within [0.5, 8]",
        )
    }

    /// Runs the interface and its two template runs in scalar `T`.
    pub fn run<T: Real>(&self) -> Result<InterfaceOutcome> {
        self.validate()?;
        let medium2 = self.medium2()?;
        let (c1, c2) = (self.medium1.c0(), medium2.c0());
        let sigma2 = self.sigma * self.c_ratio;
        let dx = self.dx();
        let h = self.h_ratio * dx;
        let margin = 2.0 * h + 4.0 * dx;
        let reach = START + TRAVEL;
        let t_end = reach * self.sigma / c1;
        // The interface run: medium 1 on [-16 sigma, 0), medium 2 on (0, 16 sigma2].
        let left = reach * self.sigma + margin;
        let right = reach * sigma2 + margin;
        let template1 = 2.0 * left;
        let template2 = 2.0 * (reach * sigma2 + margin);
        let longest = (left + right).max(template1).max(template2) / dx;
        crate::lattice::check_count(longest, self.max_particles)?;

        let interface = MediaAcoustics::new(self.medium1.cast::<T>()).with_region(
            Region::half_space([T::zero()], [T::one()])?,
            medium2.cast::<T>(),
        )?;
        let (x, stats, p) = self.simulate(
            interface,
            (left, right),
            -START * self.sigma,
            self.sigma,
            c1,
            t_end,
        )?;
        let one = MediaAcoustics::new(self.medium1.cast::<T>());
        let (x1, _, p1) = self.simulate(
            one,
            (left, left),
            -START * self.sigma,
            self.sigma,
            c1,
            t_end,
        )?;
        let two = MediaAcoustics::new(medium2.cast::<T>());
        let half2 = reach * sigma2 + margin;
        let (x2, _, p2) = self.simulate(two, (half2, half2), -START * sigma2, sigma2, c2, t_end)?;

        // Templates at the interface run's positions (the lattices share x = (i + 1/2) dx).
        let index = |xs: &[f64], v: f64| -> Option<usize> {
            let k = ((v - xs[0]) / dx).round();
            (k >= 0.0 && (k as usize) < xs.len()).then_some(k as usize)
        };
        let (mut rf, mut ff, mut tf, mut gg) = (0.0, 0.0, 0.0, 0.0);
        let mut reflected = vec![0.0; x.len()];
        let mut transmitted = vec![0.0; x.len()];
        for (k, &xk) in x.iter().enumerate() {
            if xk < -GAP * self.sigma {
                if let Some(m) = index(&x1, -xk) {
                    reflected[k] = p1[m];
                    rf += p[k] * p1[m];
                    ff += p1[m] * p1[m];
                }
            } else if xk > GAP * sigma2 {
                if let Some(m) = index(&x2, xk) {
                    transmitted[k] = p2[m];
                    tf += p[k] * p2[m];
                    gg += p2[m] * p2[m];
                }
            }
        }
        if !(ff > 0.0 && gg > 0.0) {
            return Err(Error::InvalidParameter {
                name: "particles_per_sigma",
                value: self.particles_per_sigma,
                reason: "no template pulse where the coefficients are measured",
            });
        }
        let (r_measured, t_measured) = (rf / ff, tf / gg);
        let fitted: Vec<f64> = reflected
            .iter()
            .zip(&transmitted)
            .map(|(r, t)| r_measured * r + t_measured * t)
            .collect();
        let (mut residual, mut norm) = (0.0, 0.0);
        for (k, &xk) in x.iter().enumerate() {
            if xk < -GAP * self.sigma || xk > GAP * sigma2 {
                residual += (p[k] - fitted[k]).powi(2);
                norm += fitted[k].powi(2);
            }
        }
        // The transmitted pulse's centroid against the exact travel.
        let (mut moment, mut weight) = (0.0, 0.0);
        for (k, &xk) in x.iter().enumerate() {
            if xk > GAP * sigma2 {
                moment += xk * p[k] * p[k];
                weight += p[k] * p[k];
            }
        }
        let travel = c2 * (t_end - START * self.sigma / c1);
        let (r_exact, t_exact) = self.exact()?;
        let mut residue = (0.0f64, 0.0f64);
        for (k, &xk) in x.iter().enumerate() {
            let off = (p[k] - fitted[k]).abs();
            if xk < 0.0 {
                residue.0 = residue.0.max(off);
            } else {
                residue.1 = residue.1.max(off);
            }
        }
        let peak = |v: f64| (v * self.amplitude).abs().max(f64::MIN_POSITIVE);
        let residue = (
            residue.0 / peak(r_exact.max(1e-3)),
            residue.1 / peak(t_exact),
        );
        Ok(InterfaceOutcome {
            r_measured,
            r_exact,
            t_measured,
            t_exact,
            shape_err: (residual / norm).sqrt(),
            speed_ratio: moment / weight / travel,
            residue,
            dx,
            dt: self.dt(),
            t_end,
            profile: x.iter().copied().zip(p.iter().copied()).collect(),
            fitted,
            stats,
        })
    }

    /// One run on `x in [-extent.0, extent.1]`: a right-going pulse centred at `x0` of
    /// width `sigma` in the medium (speed `c`) it starts in, to `t_end`. Returns the
    /// positions (m), the run's statistics and the pressures (Pa) at the end.
    fn simulate<T: Real>(
        &self,
        equations: MediaAcoustics<T, 1>,
        extent: (f64, f64),
        x0: f64,
        sigma: f64,
        c: f64,
        t_end: f64,
    ) -> Result<(Vec<f64>, RunStats, Vec<f64>)> {
        let dx = self.dx();
        let (n_left, n_right) = ((extent.0 / dx).ceil() as i64, (extent.1 / dx).ceil() as i64);
        let x: Vec<[T; 1]> = (-n_left..n_right)
            .map(|i| [T::of((i as f64 + 0.5) * dx)])
            .collect();
        let n = x.len();
        let mut drho = Vec::with_capacity(n);
        let mut u = Vec::with_capacity(n);
        let mut mass = Vec::with_capacity(n);
        for xi in &x {
            let medium = equations.media()[equations.medium_at(xi)];
            let s = (xi[0].as_f64() - x0) / sigma;
            let p = self.amplitude * (-0.5 * s * s).exp();
            drho.push(equations.state_of_pressure(T::of(p)));
            u.push([T::of(p / (medium.rho0().as_f64() * c))]);
            mass.push(equations.mass_of_volume(T::of(dx)));
        }
        let particles = Particles::new(x, u, drho, mass, vec![Role::Fluid; n])?;
        let h = T::of(self.h_ratio * dx);
        let eos = equations.clone();
        let mut sim = SimulationBuilder::new(particles, equations, NoSource, h, T::of(self.dt()))
            .kernel(CubicSpline)
            .search(crate::neighbor::CellList::new())
            .max_pair_steps(self.max_pair_steps)
            .build()?;
        let stats = sim.run_with(T::of(t_end), |_| ControlFlow::Continue(()))?;
        let xs = sim.particles().x().iter().map(|v| v[0].as_f64()).collect();
        let p = sim
            .particles()
            .drho()
            .iter()
            .map(|&q| AcousticEquations::<T, 1>::pressure(&eos, q).as_f64())
            .collect();
        Ok((xs, stats, p))
    }
}

/// Start of the incident pulse's centre, in `sigma` left of the interface.
const START: f64 = 6.0;
/// Travel of the reflected and transmitted pulses from the interface by the end, in
/// their own widths.
const TRAVEL: f64 = 10.0;
/// The coefficients are fitted this many widths and more from the interface (the
/// short-wave residue the interface leaves in a much stiffer medium stays closer).
const GAP: f64 = 4.0;
