//! An oblique plane wave packet refracting at a flat interface between two fluids in
//! 2D: the transmitted direction against Snell's law and the oblique reflection
//! coefficient.

use core::ops::ControlFlow;

use crate::equations::{AcousticEquations, MediaAcoustics, Medium};
use crate::error::{positive, within, Error, Result};
use crate::kernel::CubicSpline;
use crate::lattice::Region;
use crate::neighbor::{CellList, PeriodicBox};
use crate::particles::{Particles, Role};
use crate::scalar::Real;
use crate::simulation::{RunStats, SimulationBuilder};
use crate::source::NoSource;

/// A plane wave of wavelength `wavelength` in medium 1 (`y < 0`), travelling at
/// `angle_deg` from the interface's normal into medium 2 (`y > 0`), in a slab under a
/// Gaussian envelope across the interface (standard deviation `sigma` along `y`).
///
/// Layout: periodic along `x` with one period of the wave along the interface,
/// `2 pi / k_x` with `k_x = k1 sin(angle)` (or four kernel supports at normal
/// incidence), so that the problem is a plane wave exactly; open along `y`, far enough
/// that nothing reaches the ends. Particles at `((i + 1/2) dx, (j + 1/2) dy)` with `dx`
/// fitted to the period and `dy` the requested spacing, so that the interface lies
/// midway between two rows. The envelope starts `5 sigma` below the interface and the
/// run ends when it would be `5 sigma` back (`t_end = 10 sigma / (c1 cos a1)`).
///
/// **Measurement.** Each row's field is projected onto `exp(i k_x x)`, which gives its
/// complex amplitude `A(y)`. The transmitted direction comes from the slope `k_y2` of
/// the unwrapped phase of `A` over the transmitted packet (`|A|^2`-weighted least
/// squares, `y > 3 sigma2`): `angle_measured = atan(k_x / k_y2)`. The reflection
/// coefficient is the complex least-squares factor between `A(y)` for `y < -3 sigma`
/// and the mirrored amplitude of a template run in medium 1 alone, so that the bulk
/// dispersion cancels. Beyond the critical angle the transmitted wave is evanescent,
/// no angle is measured, and `|R|` (exact 1) is the square root of the reflected
/// packet's energy over the template's.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Refraction2d {
    /// Medium 1: density (kg/m^2) and speed of sound (m/s).
    pub medium1: Medium<f64>,
    /// `rho2 / rho1`.
    pub rho_ratio: f64,
    /// `c2 / c1`.
    pub c_ratio: f64,
    /// Angle of incidence from the interface's normal (degrees, 0 to 80).
    pub angle_deg: f64,
    /// Wavelength in medium 1 (m).
    pub wavelength: f64,
    /// Points per wavelength in the slower medium.
    pub points_per_wavelength: f64,
    /// Standard deviation of the envelope along `y`, in wavelengths of medium 1.
    pub sigma_wavelengths: f64,
    /// `h / dy`.
    pub h_ratio: f64,
    /// `c_max dt / h` over `sqrt(rho_min / rho_max)`.
    pub courant: f64,
    /// Peak pressure (Pa).
    pub amplitude: f64,
    /// Most particles of one run.
    pub max_particles: usize,
}

impl Default for Refraction2d {
    /// Air-like medium 1 (1.2, 340 m/s), 30 degrees, `c2/c1` 1.5, equal densities,
    /// wavelength 1 m at 30 points in the slower medium, envelope 1.5 wavelengths, h/dx
    /// 1.3, Courant 0.5, 1 Pa.
    fn default() -> Self {
        Self {
            medium1: Medium {
                rho0: 1.2,
                c0: 340.0,
            },
            rho_ratio: 1.0,
            c_ratio: 1.5,
            angle_deg: 30.0,
            wavelength: 1.0,
            points_per_wavelength: 30.0,
            sigma_wavelengths: 1.5,
            h_ratio: 1.3,
            courant: 0.5,
            amplitude: 1.0,
            max_particles: 500_000,
        }
    }
}

/// What a [`Refraction2d`] run measured.
#[derive(Debug, Clone, PartialEq)]
pub struct RefractionOutcome {
    /// Transmitted direction from the normal (degrees); NaN beyond the critical angle.
    pub angle_measured_deg: f64,
    /// Snell's law, `asin(c2 / c1 sin a1)` (degrees); NaN beyond the critical angle.
    pub angle_exact_deg: f64,
    /// The critical angle `asin(c1 / c2)` (degrees; NaN if `c2 <= c1`).
    pub critical_deg: f64,
    /// Measured reflection coefficient: the real part of the complex least-squares
    /// factor below the critical angle; beyond it `|R|`, from the reflected packet's
    /// energy over the template's.
    pub r_measured: f64,
    /// `(Z2 cos a1 - Z1 cos a2) / (Z2 cos a1 + Z1 cos a2)`; 1 (the modulus) beyond the
    /// critical angle.
    pub r_exact: f64,
    /// Phase of the measured complex reflection factor (degrees).
    pub r_phase_deg: f64,
    /// Whether the incidence is beyond the critical angle.
    pub total: bool,
    /// Whether part of the packet's spectrum (normal wavenumbers `k_y1 +- 2 / sigma`) is
    /// on the other side of the critical angle from its centre: the measured angle and
    /// R then mix transmitted and evanescent components and do not test Snell's law.
    pub near_critical: bool,
    /// Row positions `y` (m) and `|A(y)|` (Pa) at the end, for plotting.
    pub envelope: Vec<(f64, f64)>,
    /// Pressure at the end, `(x, y, p)` (m, m, Pa).
    pub field: Vec<(f64, f64, f64)>,
    /// Spacings `(dx, dy)` (m).
    pub spacing: (f64, f64),
    /// Particles of the interface run.
    pub particles: usize,
    /// Statistics of the interface run.
    pub stats: RunStats,
}

/// `(re, im)` arithmetic for the projections.
type Complex = (f64, f64);

/// One run's rows `y` (m), their complex amplitudes (Pa), the field `(x, y, p)` and the
/// statistics.
type RunResult = (Vec<f64>, Vec<Complex>, Vec<(f64, f64, f64)>, RunStats);

impl Refraction2d {
    /// Medium 2.
    pub fn medium2(&self) -> Result<Medium<f64>> {
        Medium::new(
            self.medium1.rho0() * self.rho_ratio,
            self.medium1.c0() * self.c_ratio,
        )
    }

    fn validate(&self) -> Result<()> {
        for (name, v) in [
            ("rho_ratio", self.rho_ratio),
            ("c_ratio", self.c_ratio),
            ("wavelength", self.wavelength),
            ("points_per_wavelength", self.points_per_wavelength),
            ("sigma_wavelengths", self.sigma_wavelengths),
            ("h_ratio", self.h_ratio),
            ("courant", self.courant),
            ("amplitude", self.amplitude),
        ] {
            positive(name, v)?;
        }
        within(
            "rho_ratio",
            self.rho_ratio,
            0.01..=100.0,
            "must be within [0.01, 100]",
        )?;
        within(
            "c_ratio",
            self.c_ratio,
            0.01..=100.0,
            "must be within [0.01, 100]",
        )?;
        within(
            "angle_deg",
            self.angle_deg,
            0.0..=80.0,
            "must be within [0, 80] degrees from the normal",
        )?;
        within(
            "points_per_wavelength",
            self.points_per_wavelength,
            6.0..=200.0,
            "must be within [6, 200]",
        )?;
        within(
            "sigma_wavelengths",
            self.sigma_wavelengths,
            0.5..=10.0,
            "must be within [0.5, 10]",
        )?;
        within("h_ratio", self.h_ratio, 1.0..=4.0, "must be within [1, 4]")?;
        self.medium2()?;
        Ok(())
    }

    /// Snell's angle (degrees), NaN beyond the critical angle.
    pub fn angle_exact_deg(&self) -> f64 {
        let s = self.c_ratio * self.angle_deg.to_radians().sin();
        if s < 1.0 {
            s.asin().to_degrees()
        } else {
            f64::NAN
        }
    }

    /// The exact reflection coefficient: real below the critical angle, modulus 1
    /// beyond.
    pub fn r_exact(&self) -> Result<f64> {
        let a1 = self.angle_deg.to_radians();
        let a2 = self.angle_exact_deg().to_radians();
        if a2.is_nan() {
            return Ok(1.0);
        }
        let (z1, z2) = (self.medium1.impedance(), self.medium2()?.impedance());
        Ok((z2 * a1.cos() - z1 * a2.cos()) / (z2 * a1.cos() + z1 * a2.cos()))
    }

    /// Runs the interface case and the template in scalar `T`.
    pub fn run<T: Real>(&self) -> Result<RefractionOutcome> {
        self.validate()?;
        let medium2 = self.medium2()?;
        let (c1, c2) = (self.medium1.c0(), medium2.c0());
        let lambda = self.wavelength;
        let dy = lambda * self.c_ratio.min(1.0) / self.points_per_wavelength;
        let h = self.h_ratio * dy;
        let support = 2.0 * h;
        let a1 = self.angle_deg.to_radians();
        let k1 = 2.0 * core::f64::consts::PI / lambda;
        let kx = k1 * a1.sin();
        // One period along x (several when it is shorter than four supports).
        let min_width = 4.0 * (support + 0.1 * h);
        let period = if kx > 0.0 {
            2.0 * core::f64::consts::PI / kx
        } else {
            min_width
        };
        let periods = (min_width / period).ceil().max(1.0);
        let width = periods * period;
        let nx = (width / dy).round().max(8.0);
        let dx = width / nx;
        let sigma = self.sigma_wavelengths * lambda;
        let vy1 = c1 * a1.cos();
        let t_hit = 5.0 * sigma / vy1;
        let t_end = 2.0 * t_hit;
        let a2 = self.angle_exact_deg().to_radians();
        let total = a2.is_nan();
        let margin = 2.0 * support + 2.0 * dy;
        let below = 10.0 * sigma + margin;
        // The transmitted envelope's centre and width along y at the end.
        let (reach2, sigma2) = if total {
            (0.0, sigma)
        } else {
            let vy2 = c2 * a2.cos();
            (vy2 * (t_end - t_hit), sigma * vy2 / vy1)
        };
        let above = reach2 + 5.0 * sigma2 + margin;
        let rows = (below + above.max(below)) / dy;
        crate::lattice::check_count(nx * rows, self.max_particles)?;
        let nx = nx as usize;

        let interface = MediaAcoustics::new(self.medium1.cast::<T>()).with_region(
            Region::half_space([T::zero(), T::zero()], [T::zero(), T::one()])?,
            medium2.cast::<T>(),
        )?;
        let run = Geometry {
            nx,
            dx,
            dy,
            width,
            kx,
            sigma,
            y0: -5.0 * sigma,
        };
        let (rows_y, amplitude, field, stats) =
            self.simulate(interface, &run, (below, above), t_end)?;
        let template = MediaAcoustics::new(self.medium1.cast::<T>());
        let (rows_free, amplitude_free, _, _) =
            self.simulate(template, &run, (below, below), t_end)?;

        // Reflection: A(y) against the mirrored template, y < -3 sigma.
        let row_of = |ys: &[f64], y: f64| -> Option<usize> {
            let k = ((y - ys[0]) / dy).round();
            (k >= 0.0 && (k as usize) < ys.len()).then_some(k as usize)
        };
        let (mut num, mut den, mut energy) = ((0.0, 0.0), 0.0, 0.0);
        for (j, &y) in rows_y.iter().enumerate() {
            if y < -3.0 * sigma {
                if let Some(m) = row_of(&rows_free, -y) {
                    // The mirror of a wave e^{i(kx x + ky y)} is e^{i(kx x - ky y)}: the
                    // template's amplitude at -y, as it is.
                    let f = amplitude_free[m];
                    let a = amplitude[j];
                    num.0 += a.0 * f.0 + a.1 * f.1;
                    num.1 += a.1 * f.0 - a.0 * f.1;
                    den += f.0 * f.0 + f.1 * f.1;
                    energy += a.0 * a.0 + a.1 * a.1;
                }
            }
        }
        if den.is_nan() || den <= 0.0 {
            return Err(Error::InvalidParameter {
                name: "sigma_wavelengths",
                value: self.sigma_wavelengths,
                reason: "no reflected packet where R is measured",
            });
        }
        let factor = (num.0 / den, num.1 / den);
        // Beyond the critical angle the phase of R varies across the packet's spectrum,
        // which shifts the reflected envelope against the template: |R| from the
        // energies, which no shift changes.
        let r_measured = if total {
            (energy / den).sqrt()
        } else {
            factor.0
        };

        // Transmission: the phase slope of A(y) over the transmitted packet.
        let angle_measured_deg = if total {
            f64::NAN
        } else if kx == 0.0 {
            // Normal incidence: the transmitted wave is normal by symmetry.
            0.0
        } else {
            let mut phase = crate::phase::UnwrappedPhase::new();
            let (mut sw, mut sy, mut sp, mut syy, mut syp) = (0.0, 0.0, 0.0, 0.0, 0.0);
            let peak = amplitude
                .iter()
                .zip(&rows_y)
                .filter(|(_, &y)| y > 3.0 * sigma2)
                .map(|(a, _)| a.0.hypot(a.1))
                .fold(0.0, f64::max);
            for (a, &y) in amplitude.iter().zip(&rows_y) {
                let w = a.0 * a.0 + a.1 * a.1;
                if y > 3.0 * sigma2 && w.sqrt() > 0.05 * peak {
                    let p = phase.push(a.1.atan2(a.0));
                    sw += w;
                    sy += w * y;
                    sp += w * p;
                    syy += w * y * y;
                    syp += w * y * p;
                }
            }
            let ky2 = (sw * syp - sy * sp) / (sw * syy - sy * sy);
            if !(ky2.is_finite() && ky2 != 0.0) {
                return Err(Error::InvalidParameter {
                    name: "points_per_wavelength",
                    value: self.points_per_wavelength,
                    reason: "no transmitted packet to measure the angle on",
                });
            }
            kx.atan2(ky2).to_degrees()
        };
        let envelope = rows_y
            .iter()
            .zip(&amplitude)
            .map(|(&y, a)| (y, a.0.hypot(a.1)))
            .collect();
        // The normal wavenumber below which a component (same k_x, lower frequency) is
        // evanescent in medium 2, against the packet's spread of normal wavenumbers.
        let ky1 = k1 * a1.cos();
        let near_critical = self.c_ratio > 1.0 && {
            let ky_critical = kx * (self.c_ratio * self.c_ratio - 1.0).sqrt();
            (ky1 - ky_critical).abs() < 2.0 / sigma
        };
        let particles = field.len();
        Ok(RefractionOutcome {
            angle_measured_deg,
            angle_exact_deg: self.angle_exact_deg(),
            critical_deg: if self.c_ratio > 1.0 {
                (1.0 / self.c_ratio).asin().to_degrees()
            } else {
                f64::NAN
            },
            r_measured,
            r_exact: self.r_exact()?,
            r_phase_deg: factor.1.atan2(factor.0).to_degrees(),
            total,
            near_critical,
            envelope,
            field,
            spacing: (dx, dy),
            particles,
            stats,
        })
    }

    /// One run on `y in [-extent.0, extent.1]`: the incident packet, to `t_end`.
    /// Returns the rows' `y` (m), their complex amplitudes `A(y)` (Pa), the field and the
    /// statistics.
    fn simulate<T: Real>(
        &self,
        equations: MediaAcoustics<T, 2>,
        run: &Geometry,
        extent: (f64, f64),
        t_end: f64,
    ) -> Result<RunResult> {
        let (c1, rho1) = (self.medium1.c0(), self.medium1.rho0());
        let a1 = self.angle_deg.to_radians();
        let k1 = 2.0 * core::f64::consts::PI / self.wavelength;
        let ky = k1 * a1.cos();
        let (j_lo, j_hi) = (
            -(extent.0 / run.dy).ceil() as i64,
            (extent.1 / run.dy).ceil() as i64,
        );
        let mut x = Vec::new();
        for j in j_lo..j_hi {
            for i in 0..run.nx {
                x.push([
                    T::of((i as f64 + 0.5) * run.dx),
                    T::of((j as f64 + 0.5) * run.dy),
                ]);
            }
        }
        let n = x.len();
        let (mut drho, mut u, mut mass) = (
            Vec::with_capacity(n),
            Vec::with_capacity(n),
            Vec::with_capacity(n),
        );
        let unit = [a1.sin(), a1.cos()];
        for xi in &x {
            let (px, py) = (xi[0].as_f64(), xi[1].as_f64());
            let s = (py - run.y0) / run.sigma;
            let p =
                self.amplitude * (-0.5 * s * s).exp() * (run.kx * px + ky * (py - run.y0)).cos();
            drho.push(equations.state_of_pressure(T::of(p)));
            let speed = p / (rho1 * c1);
            u.push([T::of(unit[0] * speed), T::of(unit[1] * speed)]);
            mass.push(equations.mass_of_volume(T::of(run.dx * run.dy)));
        }
        let particles = Particles::new(x, u, drho, mass, vec![Role::Fluid; n])?;
        let h = self.h_ratio * run.dy;
        let contrast = self.rho_ratio.min(1.0 / self.rho_ratio).sqrt();
        let c_max = c1 * self.c_ratio.max(1.0);
        let dt = self.courant * contrast * h / c_max;
        let eos = equations.clone();
        let y_lo = j_lo as f64 * run.dy;
        let y_hi = j_hi as f64 * run.dy;
        let mut sim = SimulationBuilder::new(particles, equations, NoSource, T::of(h), T::of(dt))
            .kernel(CubicSpline)
            .search(CellList::new())
            .domain(PeriodicBox::new(
                [T::zero(), T::of(y_lo)],
                [T::of(run.width), T::of(y_hi)],
                [true, false],
            )?)
            .build()?;
        let stats = sim.run_with(T::of(t_end), |_| ControlFlow::Continue(()))?;
        let rows = (j_hi - j_lo) as usize;
        let mut amplitude = vec![(0.0, 0.0); rows];
        let mut field = Vec::with_capacity(n);
        let scale = 2.0 / run.nx as f64;
        for (xi, &q) in sim.particles().x().iter().zip(sim.particles().drho()) {
            let (px, py) = (xi[0].as_f64(), xi[1].as_f64());
            let p = AcousticEquations::<T, 2>::pressure(&eos, q).as_f64();
            let row = ((py / run.dy - 0.5).round() as i64 - j_lo) as usize;
            let (s, c) = (run.kx * px).sin_cos();
            // p = Re(A e^{i kx x}) = a cos(kx x) - b sin(kx x) for A = a + i b.
            amplitude[row].0 += scale * p * c;
            amplitude[row].1 -= scale * p * s;
            field.push((px, py, p));
        }
        let ys = (0..rows)
            .map(|r| (r as f64 + j_lo as f64 + 0.5) * run.dy)
            .collect();
        Ok((ys, amplitude, field, stats))
    }
}

/// The lattice and the wave shared by the two runs.
struct Geometry {
    nx: usize,
    dx: f64,
    dy: f64,
    width: f64,
    kx: f64,
    sigma: f64,
    y0: f64,
}
