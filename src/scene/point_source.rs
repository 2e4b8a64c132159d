//! A point-like source radiating into open 2D or 3D space.

use core::ops::ControlFlow;
use std::collections::HashMap;

use crate::distributed::{Communicator, Distributed, Reduce};
use crate::equations::{
    AcousticEquations, AdjointCorrectedAcoustics, LinearAcoustics, Linearisation, Operators,
};
use crate::error::{positive, Error, Result};
use crate::kernel::{CubicSpline, Kernel};
use crate::lattice::DEFAULT_MAX_PARTICLES;
use crate::neighbor::CellList;
use crate::neighbor::{Domain, Open};
use crate::particles::{Particles, Role};
use crate::scalar::Real;
use crate::simulation::{RunStats, Simulation, SimulationBuilder};
use crate::source::CylindricalWave;
use crate::source::RampedTone;
use crate::source::Source;
use crate::source::SphericalWave;
use crate::stability::{StabilityCheck, Warning};

/// A point-like source in open space: the particles of a lattice (spacing `dx`, one at
/// the centre's position, the centre at the origin) inside a ball (3D) or disc (2D) of
/// radius `R`; those with `r < a` (the source region) are [`Role::Driven`] with the exact
/// radiated field, [`SphericalWave`] in 3D, [`CylindricalWave`] in 2D, both switched on
/// smoothly at `t = 0` ([`RampedTone`]) and exact from `t = 0`, so the SPH field is
/// compared with the analytic one over the whole run, transient included. Only a shell
/// of the source region one search radius (plus a spacing) deep is kept: deeper driven
/// particles never meet a fluid particle. The fluid starts at rest (the exact field is
/// zero for `r > a` at `t = 0`); `R = a + c0 t_end + 6 h`, so neither the wave nor
/// SPH's precursor reaches the free outer edge by the end time (`edge_p` checks it).
///
/// Strictly linear acoustics (fixed particles), [`CellList`] search, leap-frog. With
/// `courant <= 1` the builder's stability estimate is skipped (the leap-frog's lattice
/// limit is C = 1.83 in 3D and 1.87 in 2D at h/dx 1.3 to 3.25, `docs/stability.md`; the
/// run's growth guard stays on); above it the scene is checked as usual.
///
/// Measured: `rel_err`, the relative L2 error of the pressure over all fluid particles at
/// the end time against the exact field; the peak `|p|` over the run (refined by a
/// parabola through the samples) at "microphone" particles on rays from the centre
/// (along x, the xy diagonal and in 3D the xyz diagonal), against the exact field sampled
/// at the same times, and the decay exponent fitted to `ln peak` over `ln r` where the
/// full amplitude has passed (from `a + h` to `a + c0 (t_end - T_r - T)` in 3D, where
/// the wave leaves the sphere `r = a` at `t = 0`, and to `c0 (t_end - T_r - T)` in 2D,
/// where it leaves the line source at the centre), for the SPH and the exact peaks;
/// theory: -1 in 3D, -1/2 in the 2D far field.
///
/// ```
/// use sph_acoustics::scene::PointSource;
///
/// // 2D, 20 particles per wavelength: coarse and quick.
/// let case = PointSource { dx: 0.05, ..PointSource::default() };
/// let out = case.run_2d::<f64>().unwrap();
/// assert!(out.rel_err < 0.3, "{}", out.rel_err);
/// assert!((out.decay_measured - out.decay_exact).abs() < 0.1);
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PointSource {
    /// Wavelength (m).
    pub wavelength: f64,
    /// Particle spacing (m).
    pub dx: f64,
    /// `h / dx`.
    pub h_ratio: f64,
    /// Courant number `c0 dt / h`.
    pub courant: f64,
    /// Pressure amplitude (Pa) at the source radius: exact in 3D, of the steady far
    /// field ([`CylindricalWave::far_field_amplitude`]) in 2D.
    pub amplitude: f64,
    /// Sound speed (m/s).
    pub c0: f64,
    /// Quiescent density (kg/m^D).
    pub rho0: f64,
    /// Source radius `a` (m): particles closer to the centre are driven.
    pub source_radius: f64,
    /// End time in periods.
    pub periods: f64,
    /// Ramp duration in periods (a whole number of half periods keeps the signal twice
    /// continuously differentiable).
    pub ramp_periods: f64,
    /// The SPH operator pair.
    pub operators: Operators,
    /// The most particles the domain may hold; a larger one is refused with
    /// [`Error::TooManyParticles`] before anything is allocated.
    pub max_particles: usize,
}

impl Default for PointSource {
    /// Wavelength 1 m, dx 1/16 m, h/dx 1.3 (the smallest smoothing error for the cubic
    /// spline at coarse resolution; its lattice error sets a floor, `docs/accuracy.md`),
    /// C 1.0 (the leap-frog's phase lead offsets part of the kernel's lag), 1 Pa,
    /// c0 340 m/s, rho0 1.2, source radius 0.35 m, 2.25 periods with a ramp of half a
    /// period: the cheapest case that still shows a full-amplitude region from
    /// `a + h` to `a + 3 lambda / 4`.
    fn default() -> Self {
        Self {
            wavelength: 1.0,
            dx: 0.0625,
            h_ratio: 1.3,
            courant: 1.0,
            amplitude: 1.0,
            c0: 340.0,
            rho0: 1.2,
            source_radius: 0.35,
            periods: 2.25,
            ramp_periods: 0.5,
            operators: Operators::Standard,
            max_particles: DEFAULT_MAX_PARTICLES,
        }
    }
}

/// What a [`PointSource`] run measured.
#[derive(Debug, Clone, PartialEq)]
pub struct PointSourceOutcome {
    /// Dimension (2 or 3).
    pub dim: usize,
    /// Relative L2 error of the pressure over the fluid particles at the end time.
    pub rel_err: f64,
    /// Fitted exponent of the SPH peak amplitude over r (microphones in the fit range).
    pub decay_measured: f64,
    /// The same fit on the exact field sampled at the same times.
    pub decay_exact: f64,
    /// Theory: -1 (3D), -1/2 (2D far field).
    pub decay_theory: f64,
    /// Largest relative error of the peak amplitude over the microphones in the fit range.
    pub amp_err: f64,
    /// Radii (m) over which peaks are compared and fitted.
    pub fit_range: (f64, f64),
    /// Largest |p| (Pa) in the outer `6 h` of the domain at the end time (should be ~0).
    pub edge_p: f64,
    /// Microphones: `(r, ray, peak SPH, peak exact)` (m, ray index, Pa, Pa).
    pub microphones: Vec<(f64, usize, f64, f64)>,
    /// Per fluid particle at the end time: `(r, p, p_exact)` (m, Pa, Pa).
    pub profile: Vec<(f64, f64, f64)>,
    /// The plane `z = 0` (3D) or all particles (2D) at the end time: `(x, y, p)`.
    pub slice: Vec<(f64, f64, f64)>,
    /// Domain radius `R` (m).
    pub domain_radius: f64,
    /// End time (s).
    pub t_end: f64,
    /// Run statistics.
    pub stats: RunStats,
    /// Wall time (s) of building the simulation from the lattice and running it (the
    /// slowest rank's), without the exact field's evaluation for the error measures:
    /// what the solution costs. Placing the lattice points, before the build, is not
    /// counted.
    pub solve_s: f64,
    /// The run's warnings ([`Simulation::warnings`](crate::Simulation::warnings)).
    pub warnings: Vec<Warning>,
}

/// A microphone's record: `(r, ray, peak SPH, peak exact)`.
type Microphone = (f64, usize, f64, f64);

/// Rays along which the microphones sit, as lattice steps.
const RAYS: [[i64; 3]; 3] = [[1, 0, 0], [1, 1, 0], [1, 1, 1]];

impl PointSource {
    fn validate(&self, support: f64) -> Result<()> {
        for (name, v) in [
            ("wavelength", self.wavelength),
            ("dx", self.dx),
            ("h_ratio", self.h_ratio),
            ("courant", self.courant),
            ("amplitude", self.amplitude),
            ("c0", self.c0),
            ("rho0", self.rho0),
            ("source_radius", self.source_radius),
            ("periods", self.periods),
        ] {
            positive(name, v)?;
        }
        if !(self.ramp_periods == 0.0
            || (self.ramp_periods >= RampedTone::<f64>::MIN_RAMP_PERIODS
                && self.ramp_periods.is_finite()))
        {
            return Err(Error::InvalidParameter {
                name: "ramp_periods",
                value: self.ramp_periods,
                reason: "must be 0 or finite and at least 0.05 (RampedTone::MIN_RAMP_PERIODS)",
            });
        }
        if self.wavelength < 4.0 * self.dx {
            return Err(Error::InvalidParameter {
                name: "dx",
                value: self.dx,
                reason: "must be at most wavelength / 4",
            });
        }
        if !(support.is_finite() && support > 0.0) {
            return Err(Error::InvalidParameter {
                name: "h_ratio",
                value: self.h_ratio,
                reason: "gives no finite kernel support",
            });
        }
        // The driven shell ends at `a`; the fluid must not reach the centre, where the
        // exact field is singular and no particle is placed.
        if self.source_radius <= support + self.dx {
            return Err(Error::InvalidParameter {
                name: "source_radius",
                value: self.source_radius,
                reason: "must exceed the kernel support plus one spacing (the driven shell \
                         leaves out the centre)",
            });
        }
        if self.source_radius > 100.0 * self.wavelength {
            return Err(Error::InvalidParameter {
                name: "source_radius",
                value: self.source_radius,
                reason: "must be at most 100 wavelengths (the domain grows with it)",
            });
        }
        if self.periods <= self.ramp_periods + 1.25 {
            return Err(Error::InvalidParameter {
                name: "periods",
                value: self.periods,
                reason: "must exceed ramp_periods + 1.25 for a full-amplitude region",
            });
        }
        Ok(())
    }

    fn period(&self) -> f64 {
        self.wavelength / self.c0
    }

    fn omega(&self) -> f64 {
        2.0 * core::f64::consts::PI / self.period()
    }

    fn tone<T: Real>(&self, amplitude: f64) -> Result<RampedTone<T>> {
        RampedTone::new(
            T::of(amplitude),
            T::of(self.omega()),
            T::of(self.ramp_periods * self.period()),
        )
    }

    /// The exact 3D wave.
    pub fn spherical_wave<T: Real>(&self) -> Result<SphericalWave<T>> {
        SphericalWave::new(
            self.tone(self.amplitude)?,
            T::of(self.source_radius),
            [T::zero(); 3],
            T::of(self.c0),
            T::of(self.rho0),
        )
    }

    /// The exact 2D wave, its strength set so that the steady far field has the
    /// amplitude `amplitude` at the source radius.
    pub fn cylindrical_wave<T: Real>(&self) -> Result<CylindricalWave<T>> {
        let q = CylindricalWave::strength_for(
            self.amplitude,
            self.source_radius,
            self.omega(),
            self.c0,
            self.rho0,
        );
        CylindricalWave::new(
            self.tone(q)?,
            [T::zero(); 2],
            T::of(self.c0),
            T::of(self.rho0),
        )
    }

    /// Runs the 3D case in scalar `T` with the cubic spline.
    pub fn run_3d<T: Real>(&self) -> Result<PointSourceOutcome> {
        self.run_3d_with::<T, _>(CubicSpline)
    }

    /// Runs the 2D case in scalar `T` with the cubic spline.
    pub fn run_2d<T: Real>(&self) -> Result<PointSourceOutcome> {
        self.run_2d_with::<T, _>(CubicSpline)
    }

    /// Runs the 3D case in scalar `T` with `kernel`.
    pub fn run_3d_with<T: Real, K: Kernel<T, 3>>(&self, kernel: K) -> Result<PointSourceOutcome> {
        self.run_3d_on(kernel, Open)
    }

    /// Runs the 2D case in scalar `T` with `kernel`.
    pub fn run_2d_with<T: Real, K: Kernel<T, 2>>(&self, kernel: K) -> Result<PointSourceOutcome> {
        self.run_2d_on(kernel, Open)
    }

    /// Runs the 3D case in scalar `T` with `kernel` over the ranks of `comm` (every rank
    /// calls it; [`distributed`](crate::distributed)). Every rank gets the same numbers;
    /// the profile and the slice, one entry per particle, are gathered on rank 0 only
    /// (empty on the others).
    pub fn run_3d_distributed<T: Real, K: Kernel<T, 3>, C: Communicator>(
        &self,
        kernel: K,
        comm: C,
    ) -> Result<PointSourceOutcome> {
        self.run_3d_on(kernel, Distributed::new(comm))
    }

    /// The 2D case over the ranks of `comm` (as
    /// [`run_3d_distributed`](Self::run_3d_distributed)).
    pub fn run_2d_distributed<T: Real, K: Kernel<T, 2>, C: Communicator>(
        &self,
        kernel: K,
        comm: C,
    ) -> Result<PointSourceOutcome> {
        self.run_2d_on(kernel, Distributed::new(comm))
    }

    fn run_3d_on<T: Real, K: Kernel<T, 3>, B: Domain<T, 3>>(
        &self,
        kernel: K,
        domain: B,
    ) -> Result<PointSourceOutcome> {
        self.validate(
            kernel
                .support_radius(T::of(self.h_ratio * self.dx))
                .as_f64(),
        )?;
        let exact = self.spherical_wave::<f64>()?;
        self.simulate(kernel, domain, self.spherical_wave::<T>()?, -1.0, |r, t| {
            exact.pressure(r, t)
        })
    }

    fn run_2d_on<T: Real, K: Kernel<T, 2>, B: Domain<T, 2>>(
        &self,
        kernel: K,
        domain: B,
    ) -> Result<PointSourceOutcome> {
        self.validate(
            kernel
                .support_radius(T::of(self.h_ratio * self.dx))
                .as_f64(),
        )?;
        let exact = self.cylindrical_wave::<f64>()?;
        self.simulate(
            kernel,
            domain,
            super::radial_cache::CylindricalDrive::new(self.cylindrical_wave::<T>()?),
            -0.5,
            |r, t| exact.pressure(r, t),
        )
    }

    fn simulate<T, const D: usize, K, B, S>(
        &self,
        kernel: K,
        domain: B,
        source: S,
        decay_theory: f64,
        exact: impl Fn(f64, f64) -> f64,
    ) -> Result<PointSourceOutcome>
    where
        T: Real,
        K: Kernel<T, D>,
        B: Domain<T, D>,
        S: Source<T, D>,
    {
        let (dx, c0) = (self.dx, self.c0);
        let h = self.h_ratio * dx;
        let a = self.source_radius;
        let period = self.period();
        let t_end = self.periods * period;
        let margin = 6.0 * h;
        let domain_radius = a + c0 * t_end + margin;
        // The driven shell: one support deep for standard SPH (what the fluid reads);
        // two for the corrected operators, whose divergence reads the correction matrix
        // of each driven partner, summed over that partner's own support. The centre,
        // where the exact field is singular, is always left out.
        let support = kernel.support_radius(T::of(h)).as_f64();
        let depth = match self.operators {
            Operators::Standard => support,
            Operators::AdjointCorrected => 2.0 * support,
        };
        let inner = (a - (depth + dx)).max(0.0);
        // Lattice points i dx, i in Z^D, with inner < r <= R.
        // The ball's lattice points (an estimate within a few per cent), and the cube the
        // loop below visits (at most 6 times the ball's in 3D): both bounded before the
        // loop.
        let cells = domain_radius / dx;
        let ball = match D {
            2 => core::f64::consts::PI * cells * cells,
            _ => 4.0 / 3.0 * core::f64::consts::PI * cells.powi(3),
        };
        crate::lattice::check_count(ball, self.max_particles)?;
        let n = cells.ceil() as i64;
        let mut x = Vec::new();
        let mut role = Vec::new();
        let mut key = Vec::new(); // |i|^2, exact on the lattice: radius lookups
        for index in crate::lattice::cube_indices::<D>(n) {
            let i2: i64 = index.iter().map(|i| i * i).sum();
            let r = (i2 as f64).sqrt() * dx;
            if r > inner && r <= domain_radius {
                x.push(index.map(|i| T::of(i as f64 * dx)));
                role.push(if r < a { Role::Driven } else { Role::Fluid });
                key.push(i2);
            }
        }
        let particles = Particles::at_rest(x, T::of(self.rho0 * dx.powi(D as i32)), role)?;
        let (rho0, c0_t) = (T::of(self.rho0), T::of(c0));
        match self.operators {
            Operators::Standard => self.run_scene(
                kernel,
                domain,
                source,
                LinearAcoustics::new(rho0, c0_t)?.with_linearisation(Linearisation::Strict),
                particles,
                &key,
                decay_theory,
                exact,
            ),
            Operators::AdjointCorrected => self.run_scene(
                kernel,
                domain,
                source,
                AdjointCorrectedAcoustics::new(rho0, c0_t)?
                    .with_linearisation(Linearisation::Strict),
                particles,
                &key,
                decay_theory,
                exact,
            ),
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn run_scene<T, const D: usize, K, B, S, E>(
        &self,
        kernel: K,
        domain: B,
        source: S,
        equations: E,
        particles: Particles<T, D>,
        key: &[i64],
        decay_theory: f64,
        exact: impl Fn(f64, f64) -> f64,
    ) -> Result<PointSourceOutcome>
    where
        T: Real,
        K: Kernel<T, D>,
        B: Domain<T, D>,
        S: Source<T, D>,
        E: AcousticEquations<T, D> + Clone,
    {
        let (dx, c0) = (self.dx, self.c0);
        let h = self.h_ratio * dx;
        let a = self.source_radius;
        let period = self.period();
        let t_end = self.periods * period;
        let margin = 6.0 * h;
        let domain_radius = a + c0 * t_end + margin;
        // The lattice limit measured for standard SPH; every other pair is estimated.
        let check = if self.courant <= 1.0 && self.operators == Operators::Standard {
            StabilityCheck::Off
        } else {
            StabilityCheck::Default
        };
        let eos = equations.clone();
        let solve = std::time::Instant::now();
        let mut sim = SimulationBuilder::new(
            particles,
            equations,
            source,
            T::of(h),
            T::of(self.courant * h / c0),
        )
        .kernel(kernel)
        .search(CellList::new())
        .skin(T::zero())
        .stability_check(check)
        .domain(domain)
        .build()?;
        // Microphones: fluid particles on the rays, by lattice index.
        let on_ray = |p: &[T; D]| -> Option<usize> {
            let idx: Vec<i64> = p.iter().map(|v| (v.as_f64() / dx).round() as i64).collect();
            (0..D.min(RAYS.len())).find(|&ray| {
                let step = RAYS[ray];
                let m = idx[0];
                m > 0 && (0..D).all(|k| idx[k] == step[k] * m)
            })
        };
        let mics: Vec<(usize, usize)> = (0..sim.particles().len())
            .filter(|&i| sim.particles().role()[i] == Role::Fluid && sim.owns(i))
            .filter_map(|i| on_ray(&sim.particles().x()[i]).map(|ray| (i, ray)))
            .collect();
        let mut times = Vec::new();
        let mut series: Vec<Vec<f64>> = vec![Vec::new(); mics.len()];
        let stats = sim.run_with(T::of(t_end), |view| {
            times.push(view.t.as_f64());
            for (s, &(i, _)) in series.iter_mut().zip(&mics) {
                let p = AcousticEquations::<T, D>::pressure(&eos, view.particles.drho()[i]);
                s.push(p.as_f64());
            }
            ControlFlow::Continue(())
        })?;
        let mut solve_s = [solve.elapsed().as_secs_f64()];
        sim.reduce(&mut solve_s, Reduce::Max);
        let t_end = sim.t().as_f64();
        // The 3D wave leaves the pulsating sphere r = a at t = 0; the 2D wave leaves the
        // line source at the centre, so at radius a it is a's travel time late.
        let start = if D == 3 { a } else { 0.0 };
        let fit_range = (
            a + h,
            start + c0 * (t_end - (self.ramp_periods + 1.0) * period),
        );
        let radius_of = |i: usize| {
            sim.particles().x()[i]
                .iter()
                .map(|v| v.as_f64().powi(2))
                .sum::<f64>()
                .sqrt()
        };
        // Every rank's microphones on every rank, in the scene's order.
        let mut mine = Vec::with_capacity(5 * mics.len());
        for (s, &(i, ray)) in series.iter().zip(&mics) {
            let r = radius_of(i);
            let exact_series: Vec<f64> = times.iter().map(|&t| exact(r, t)).collect();
            let original = sim.original_indices()[i] as f64;
            mine.extend([
                original,
                r,
                ray as f64,
                refined_peak(s),
                refined_peak(&exact_series),
            ]);
        }
        let gathered = sim.all_gather(&mine);
        let mut all: Vec<&[f64]> = gathered.chunks(5).collect();
        all.sort_by(|a, b| a[0].total_cmp(&b[0]));
        let microphones: Vec<Microphone> = all
            .iter()
            .map(|m| (m[1], m[2] as usize, m[3], m[4]))
            .collect();
        let in_range: Vec<&Microphone> = microphones
            .iter()
            .filter(|m| m.0 >= fit_range.0 && m.0 <= fit_range.1)
            .collect();
        if in_range.len() < 3 {
            return Err(Error::InvalidParameter {
                name: "dx",
                value: dx,
                reason: "fewer than 3 microphones where the full amplitude has passed: a finer \
                         dx, more periods or a smaller source_radius gives more",
            });
        }
        let fit = |pick: &dyn Fn(&Microphone) -> f64| {
            slope(in_range.iter().map(|m| (m.0.ln(), pick(m).ln())))
        };
        let decay_measured = fit(&|m| m.2);
        let decay_exact = fit(&|m| m.3);
        let amp_err = in_range
            .iter()
            .map(|m| (m.2 / m.3 - 1.0).abs())
            .fold(0.0, f64::max);
        // The exact field at the end time, once per lattice radius.
        let mut cache: HashMap<i64, f64> = HashMap::new();
        let mut profile = Vec::new();
        let mut slice = Vec::new();
        let (mut num, mut den, mut edge_p) = (0.0, 0.0, 0.0f64);
        let original = sim.original_indices().to_vec();
        for i in (0..sim.particles().len()).filter(|&i| sim.owns(i)) {
            let xi = sim.particles().x()[i];
            let p = sim.pressure(i).as_f64();
            if D < 3 || xi[2].as_f64().abs() < 0.25 * dx {
                slice.push((original[i], xi[0].as_f64(), xi[1].as_f64(), p));
            }
            if sim.particles().role()[i] != Role::Fluid {
                continue;
            }
            let r = radius_of(i);
            // At the lattice radius of the key, whichever particle asks first.
            let k = key[original[i]];
            let pe = *cache
                .entry(k)
                .or_insert_with(|| exact((k as f64).sqrt() * dx, t_end));
            num += (p - pe).powi(2);
            den += pe * pe;
            if r > domain_radius - margin {
                edge_p = edge_p.max(p.abs());
            }
            profile.push((original[i], r, p, pe));
        }
        let mut sums = [num, den];
        sim.reduce(&mut sums, Reduce::Sum);
        [num, den] = sums;
        let mut edge = [edge_p];
        sim.reduce(&mut edge, Reduce::Max);
        edge_p = edge[0];
        // The profile and the slice on rank 0, in the scene's order.
        let profile = gathered_rows(&sim, &profile, |&(i, r, p, pe)| [i as f64, r, p, pe])
            .into_iter()
            .map(|row| (row[1], row[2], row[3]))
            .collect();
        let slice = gathered_rows(&sim, &slice, |&(i, x, y, p)| [i as f64, x, y, p])
            .into_iter()
            .map(|row| (row[1], row[2], row[3]))
            .collect();
        if !(den > 0.0 && den.is_finite() && num.is_finite()) {
            return Err(Error::InvalidParameter {
                name: "periods",
                value: self.periods,
                reason: "too short for the source radius: no exact field reaches the fluid",
            });
        }
        Ok(PointSourceOutcome {
            dim: D,
            rel_err: (num / den).sqrt(),
            decay_measured,
            decay_exact,
            decay_theory,
            amp_err,
            fit_range,
            edge_p,
            microphones,
            profile,
            slice,
            domain_radius,
            t_end,
            stats,
            solve_s: solve_s[0],
            warnings: sim.warnings(),
        })
    }
}

/// Rows of four values from every rank, on rank 0, sorted by their first value (the
/// scene index); empty on the other ranks.
fn gathered_rows<T, const D: usize, K, N, E, I, S, B, R>(
    sim: &Simulation<T, D, K, N, E, I, S, B>,
    rows: &[R],
    flat: impl Fn(&R) -> [f64; 4],
) -> Vec<[f64; 4]>
where
    T: Real,
    K: Kernel<T, D>,
    N: crate::neighbor::NeighborSearch<T, D>,
    E: AcousticEquations<T, D>,
    I: crate::integrator::Integrator<T, D>,
    S: Source<T, D>,
    B: Domain<T, D>,
{
    let values: Vec<f64> = rows.iter().flat_map(&flat).collect();
    let Some(all) = sim.gather(&values) else {
        return Vec::new();
    };
    let mut rows: Vec<[f64; 4]> = all.chunks(4).map(|c| [c[0], c[1], c[2], c[3]]).collect();
    rows.sort_by(|a, b| a[0].total_cmp(&b[0]));
    rows
}

/// The largest `|value|` of a sampled series, refined by the parabola through the
/// sample at the extreme and its two neighbours.
fn refined_peak(series: &[f64]) -> f64 {
    let Some((k, _)) = series
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.abs().total_cmp(&b.1.abs()))
    else {
        return 0.0;
    };
    if k == 0 || k + 1 >= series.len() {
        return series[k].abs();
    }
    let (a, b, c) = (series[k - 1], series[k], series[k + 1]);
    let curvature = a - 2.0 * b + c;
    if curvature == 0.0 {
        return b.abs();
    }
    (b - (c - a).powi(2) / (8.0 * curvature)).abs()
}

/// Least-squares slope of `y` over `x`.
fn slope(points: impl Iterator<Item = (f64, f64)>) -> f64 {
    let pts: Vec<(f64, f64)> = points.collect();
    let n = pts.len() as f64;
    let (mx, my) = pts
        .iter()
        .fold((0.0, 0.0), |(a, b), p| (a + p.0 / n, b + p.1 / n));
    let (sxy, sxx) = pts.iter().fold((0.0, 0.0), |(a, b), p| {
        (a + (p.0 - mx) * (p.1 - my), b + (p.0 - mx).powi(2))
    });
    sxy / sxx
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn refined_peak_of_a_sampled_sine() {
        let s: Vec<f64> = (0..40)
            .map(|i| 2.0 * (0.5 * i as f64 + 0.3).sin())
            .collect();
        assert!((refined_peak(&s) - 2.0).abs() < 5e-3);
        assert!((slope([(0.0, 1.0), (1.0, -1.0), (2.0, -3.0)].into_iter()) + 2.0).abs() < 1e-12);
    }

    #[test]
    fn bad_input_is_refused() {
        let ok = PointSource::default();
        for bad in [
            PointSource { dx: 0.0, ..ok },
            PointSource { dx: -0.1, ..ok },
            PointSource { dx: 0.3, ..ok },
            PointSource {
                source_radius: 0.1,
                ..ok
            },
            PointSource { periods: 1.5, ..ok },
            PointSource {
                h_ratio: -1.0,
                ..ok
            },
            PointSource {
                courant: f64::NAN,
                ..ok
            },
        ] {
            assert!(bad.run_2d::<f64>().is_err(), "{bad:?}");
        }
    }
}
