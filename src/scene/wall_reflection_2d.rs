//! A directional wave packet reflecting from a flat rigid wall in 2D at an oblique angle.

use core::ops::ControlFlow;

use crate::boundary::{MirrorWalls, Wall};
use crate::equations::{
    AcousticEquations, AdjointCorrectedAcoustics, LinearAcoustics, Linearisation, Operators,
};
use crate::error::{finite, positive, Error, Result};
use crate::kernel::{CubicSpline, Kernel};
use crate::neighbor::CellList;
use crate::particles::{Particles, Role};
use crate::scalar::Real;
use crate::simulation::{RunStats, SimulationBuilder};
use crate::source::NoSource;
use crate::stability::{lattice_phase_speed, Warning};

/// Largest number of particles (both runs together) the scene builds before it refuses:
/// grazing angles need long domains (their length grows like `1 / cos(theta)`).
pub const WALL_REFLECTION_MAX_PARTICLES: usize = 3_000_000;

/// The largest angle (degrees) between the carrier's lattice group velocity and its
/// direction of travel that [`WallReflection2d::run`] accepts: beyond it the packet
/// does not go where the measurement follows it.
pub const MAX_GROUP_TURN_DEG: f64 = 5.0;

/// A Gaussian wave packet with a carrier, aimed at a flat rigid wall at the angle
/// `angle_deg` from the wall's normal; strictly linear acoustics (fixed particles,
/// [`Linearisation::Strict`]), cubic spline, [`CellList`] search, leap-frog.
///
/// The wall is the line `y = 0` with the fluid above it, a rigid [`Wall`] applied by
/// [`MirrorWalls`], midway between the first particle row (`y = dx/2`) and its image.
/// The packet is
///
/// $$ p_0(\mathbf x) = p_A \exp\left(-\frac{|\mathbf x - \mathbf x_0|^2}{2\sigma^2}\right)\cos\big(k\,\mathbf n\cdot(\mathbf x - \mathbf x_0)\big), \qquad
///    \delta\rho = p_0 / c_0^2, \qquad \mathbf u = \frac{p_0}{\rho_0 c_0}\mathbf n, $$
///
/// `k = 2 pi / wavelength`, `n = (sin theta, -cos theta)`: a packet of plane waves
/// travelling along `n` (directional for `k sigma >> 1`: the default `k sigma = 2 pi`
/// gives an angular spread of 6.4 degrees in the energy spectrum).
///
/// Layout (lengths in `sigma`): the packet is "clear" of the wall while its centre is
/// farther than 3 from it (its pressure energy beyond the wall is then below 1e-5 of
/// the total); it starts 3 of path before it would reach that clearance, meets the wall
/// after a path `L = 3 / cos(theta) + 3`, and the run ends after `2 L` of path at the
/// lattice group speed, when the reflected packet has travelled 3 beyond the clearance.
/// The domain leaves 6 sigma between the packet's path and its open edges (free SPH
/// edges, which reflect a little); only the weak diffracted wings of the packet and a
/// weak wave its initial condition sends backwards (the part of its direction spectrum
/// far from `n`) reach them, and neither measurement below sees them.
///
/// What is measured, from the wall run and a free run (the wall removed, the fluid
/// continued below `y = 0` as far as above) with the same steps:
/// - the centroid of the pressure energy `sum p_i^2 x_i / sum p_i^2` within `3 sigma`
///   of the packet (a window that follows it, so that what trails far behind is left
///   out), fitted by a straight line in time while it is clear of the wall on its way
///   in, gives the incident direction (`angle_incident_deg`, from the normal);
/// - the reflected wave is the difference of the two runs above the wall,
///   `R = p_wall - p_free`; the windowed centroid of `R^2`, fitted while it is clear of
///   the wall on its way out, gives the reflected direction (`angle_measured_deg`) and
///   the group speed. The specular law gives `angle_exact_deg = angle_deg`; the
///   lattice's group velocity at the carrier (`angle_lattice_deg`, from
///   [`lattice_symbol`](crate::stability::lattice_symbol) and the leap-frog's `sin(omega dt / 2)`) is slightly off the
///   carrier's direction;
/// - by the method of images `R` is the free field mirrored across the wall,
///   `M(x, y) = p_free(x, -y)`, times the reflection coefficient:
///   `r_measured = sum R M / sum M^2` over the particles above the wall at the end.
///   The bulk dispersion and the diffraction of the packet, which lower its peak along
///   the way (`travel_decay`), cancel from this ratio, and only the wall is measured.
///   On the aligned lattice, symmetric about the wall, the images are exactly the
///   method of images, so `r_measured` is 1 up to the initial packet's Gaussian tail
///   beyond the wall's line, which only the free run has (1e-7 at 60 degrees, 4e-11 at
///   30); `scattered` says how much of `R` is not the mirrored free field. With
///   [`lattice_angle_deg`](Self::lattice_angle_deg) > 0 the wall cuts the lattice in a
///   staircase, `M` is interpolated (Catmull-Rom) between the free run's particles, and
///   the staircase scatters: see `docs/validation.md`;
/// - `r_free`: the same projection for the free run's own field above `y = 0`, what
///   reflects with the wall removed (ideally 0).
///
/// `tests/wall_reflection_2d.rs` runs it at 12 particles per wavelength; the example
/// `wall_reflection_2d` writes the fields and the path.
///
/// ```
/// use sph_acoustics::scene::WallReflection2d;
///
/// let case = WallReflection2d { angle_deg: 30.0, ..WallReflection2d::default() };
/// assert!(case.validate().is_ok());
/// assert!(WallReflection2d { angle_deg: 90.0, ..case }.validate().is_err());
/// // At 20 particles per wavelength the packet's group velocity is 14% slow and 0.014
/// // degrees off its carrier's direction.
/// let v = case.lattice_group_velocity(case.direction());
/// let speed = v[0].hypot(v[1]) / case.c0;
/// let angle = v[0].atan2(-v[1]).to_degrees();
/// assert!((speed - 0.858).abs() < 1e-3 && (angle - 30.014).abs() < 1e-3);
/// // let outcome = case.run::<f64>()?; // about 10 s: see the example
/// # Ok::<(), sph_acoustics::Error>(())
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallReflection2d {
    /// Particle spacing (m).
    pub dx: f64,
    /// Angle of incidence from the wall's normal (degrees, strictly between 0 and 90).
    pub angle_deg: f64,
    /// Carrier wavelength (m).
    pub wavelength: f64,
    /// Standard deviation of the Gaussian envelope (m), at least one wavelength.
    pub sigma: f64,
    /// `h / dx`.
    pub h_ratio: f64,
    /// Courant number `c0 dt / h`.
    pub courant: f64,
    /// Peak pressure (Pa).
    pub amplitude: f64,
    /// Sound speed (m/s).
    pub c0: f64,
    /// Quiescent density (kg/m^2).
    pub rho0: f64,
    /// Rotation of the particle lattice against the wall (degrees, in `[0, 90)`). At 0
    /// the wall lies midway between two lattice rows and the images sit on the lattice;
    /// otherwise the wall cuts the lattice in a staircase and the images fall between
    /// lattice points.
    pub lattice_angle_deg: f64,
    /// The SPH operator pair.
    pub operators: Operators,
}

impl Default for WallReflection2d {
    /// dx 1/20 m (20 particles per wavelength), 30 degrees, wavelength 1 m, sigma 1 m,
    /// h/dx 2, C 1, 1 Pa, c0 340 m/s, rho0 1.2, lattice aligned with the wall.
    fn default() -> Self {
        Self {
            dx: 0.05,
            angle_deg: 30.0,
            wavelength: 1.0,
            sigma: 1.0,
            h_ratio: 2.0,
            courant: 1.0,
            amplitude: 1.0,
            c0: 340.0,
            rho0: 1.2,
            lattice_angle_deg: 0.0,
            operators: Operators::Standard,
        }
    }
}

/// One sample of the pressure-energy centroid.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct WallReflectionCentroid {
    /// Time (s).
    pub t: f64,
    /// Centroid (m).
    pub x: [f64; 2],
    /// `sum p_i^2` over the particles (Pa^2).
    pub energy: f64,
}

/// The pressure at every particle of the wall run at one time.
#[derive(Debug, Clone, PartialEq)]
pub struct WallReflectionSnapshot {
    /// Time (s).
    pub t: f64,
    /// Pressure per particle (Pa), in the order of [`WallReflectionOutcome::x`].
    pub p: Vec<f64>,
}

/// What a [`WallReflection2d`] run measured.
#[derive(Debug, Clone, PartialEq)]
pub struct WallReflectionOutcome {
    /// Direction of the reflected packet (degrees from the normal), fitted to the
    /// centroid of the reflected wave `R = p_wall - p_free`.
    pub angle_measured_deg: f64,
    /// Direction of the incident packet (degrees from the normal), fitted to the
    /// centroid of the free run.
    pub angle_incident_deg: f64,
    /// The specular angle: the angle of incidence.
    pub angle_exact_deg: f64,
    /// Direction of the lattice group velocity at the carrier (degrees from the normal).
    pub angle_lattice_deg: f64,
    /// Reflection coefficient of the wall: `sum R M / sum M^2` at the end.
    pub r_measured: f64,
    /// What of `R` the mirrored free field does not explain, `|R - r M| / |r M|` at the
    /// end: round-off when the images are exact (lattice aligned with the wall), the
    /// waves a staircase wall scatters otherwise (plus the interpolation's error, about
    /// 1e-3 at 20 particles per wavelength).
    pub scattered: f64,
    /// The exact pressure reflection coefficient of a rigid wall, +1.
    pub r_exact: f64,
    /// The same projection for the free run's own field above `y = 0` (what reflects
    /// with the wall removed): ideally 0.
    pub r_free: f64,
    /// Square root of the free run's pressure energy above `y = 0` at the end over its
    /// initial energy: the slow, dispersed part of the packet that has not yet reached
    /// the wall's line (it cuts the reflected wave short near the wall).
    pub trailing_free: f64,
    /// Largest `|p|` of the free run at the end over the initial amplitude: how much
    /// the packet's peak falls along its path (diffraction and dispersion).
    pub travel_decay: f64,
    /// Measured speed of the reflected centroid over `c0`.
    pub group_speed_ratio: f64,
    /// The lattice group speed at the carrier over `c0`.
    pub group_speed_lattice: f64,
    /// Time the packet's centre meets the wall at the lattice group speed (s).
    pub t_hit: f64,
    /// End of the run (s): `2 t_hit`.
    pub t_end: f64,
    /// Centroid of the incident packet in the wall run, after every step while it is
    /// clear of the wall (the samples of the fit).
    pub incident: Vec<WallReflectionCentroid>,
    /// Centroid of the reflected wave `R`, while it is clear of the wall (the samples of
    /// the fit).
    pub reflected: Vec<WallReflectionCentroid>,
    /// Positions of the wall run's particles (m).
    pub x: Vec<[f64; 2]>,
    /// Spacing (m), for plotting.
    pub dx: f64,
    /// Pressure snapshots of the wall run: at the start, at `t_hit` and at the end.
    pub snapshots: Vec<WallReflectionSnapshot>,
    /// Pressure of the free run at the end, `(x, y, p)` (m, m, Pa).
    pub free_end: Vec<(f64, f64, f64)>,
    /// Particles in both runs together.
    pub particles: usize,
    /// Statistics of the wall run.
    pub stats: RunStats,
    /// The wall run's warnings ([`Simulation::warnings`](crate::Simulation::warnings)).
    pub warnings: Vec<Warning>,
}

/// Rotates `v` by `angle` (radians).
fn rotate(v: [f64; 2], angle: f64) -> [f64; 2] {
    let (s, c) = angle.sin_cos();
    [c * v[0] - s * v[1], s * v[0] + c * v[1]]
}

/// The points `R(alpha) ((i + 1/2) dx, (j + 1/2) dx)` of the lattice rotated by `alpha`
/// (radians) with `0 <= x < lx` and `y` strictly inside `(y0, y1)` (or on `y1` as well,
/// with `upper_closed`), row by row, with their indices `(i, j)`. At `alpha = 0` the
/// rows `j` are those between `y0` and `y1`.
fn lattice(
    alpha: f64,
    dx: f64,
    lx: f64,
    (y0, y1): (f64, f64),
    upper_closed: bool,
) -> (Vec<[f64; 2]>, Vec<(i64, i64)>) {
    let corners = [[0.0, y0], [lx, y0], [0.0, y1], [lx, y1]];
    let (mut lo, mut hi) = ([i64::MAX; 2], [i64::MIN; 2]);
    for c in corners {
        let q = rotate(c, -alpha);
        for a in 0..2 {
            lo[a] = lo[a].min((q[a] / dx).floor() as i64 - 1);
            hi[a] = hi[a].max((q[a] / dx).ceil() as i64 + 1);
        }
    }
    let (mut x, mut index) = (Vec::new(), Vec::new());
    let tiny = 1e-9 * dx;
    for j in lo[1]..=hi[1] {
        for i in lo[0]..=hi[0] {
            let p = rotate([(i as f64 + 0.5) * dx, (j as f64 + 0.5) * dx], alpha);
            let below_top = if upper_closed {
                p[1] <= y1 + tiny
            } else {
                p[1] < y1 - tiny
            };
            if p[0] >= 0.0 && p[0] < lx && p[1] > y0 + tiny && below_top {
                x.push(p);
                index.push((i, j));
            }
        }
    }
    (x, index)
}

/// Catmull-Rom weights of the four lattice values around a point at fraction `t` of a
/// cell (exact for cubics; at `t = 0` the value at the point).
fn catmull_rom(t: f64) -> [f64; 4] {
    let (t2, t3) = (t * t, t * t * t);
    [
        0.5 * (-t3 + 2.0 * t2 - t),
        0.5 * (3.0 * t3 - 5.0 * t2 + 2.0),
        0.5 * (-3.0 * t3 + 4.0 * t2 + t),
        0.5 * (t3 - t2),
    ]
}

/// Least-squares slopes of `x(t)` and `y(t)`.
fn fit_velocity(samples: &[WallReflectionCentroid]) -> [f64; 2] {
    let n = samples.len() as f64;
    let mean_t = samples.iter().map(|s| s.t).sum::<f64>() / n;
    let mut v = [0.0; 2];
    let var_t: f64 = samples.iter().map(|s| (s.t - mean_t).powi(2)).sum();
    for (a, value) in v.iter_mut().enumerate() {
        let mean = samples.iter().map(|s| s.x[a]).sum::<f64>() / n;
        let cov: f64 = samples
            .iter()
            .map(|s| (s.t - mean_t) * (s.x[a] - mean))
            .sum();
        *value = cov / var_t;
    }
    v
}

impl WallReflection2d {
    fn theta(&self) -> f64 {
        self.angle_deg.to_radians()
    }

    /// Path (m) from the start to the wall: `L = 3 sigma / cos(theta) + 3 sigma`.
    pub fn path_to_wall(&self) -> f64 {
        3.0 * self.sigma / self.theta().cos() + 3.0 * self.sigma
    }

    /// Distance (m) from the wall within which the packet is not "clear": 3 sigma.
    pub fn clearance(&self) -> f64 {
        3.0 * self.sigma
    }

    /// Margin (m) between the packet's path and the domain's open edges: 6 sigma.
    pub fn margin(&self) -> f64 {
        6.0 * self.sigma
    }

    /// Lattice columns and rows above the wall.
    fn cells(&self) -> (usize, usize) {
        let (path, margin) = (self.path_to_wall(), self.margin());
        let theta = self.theta();
        let lx = 2.0 * margin + 2.0 * path * theta.sin();
        let ly = path * theta.cos() + margin;
        (
            (lx / self.dx).ceil() as usize,
            (ly / self.dx).ceil() as usize,
        )
    }

    /// Start of the packet's centre (m).
    pub fn start(&self) -> [f64; 2] {
        [self.margin(), self.path_to_wall() * self.theta().cos()]
    }

    /// Unit direction of travel of the incident packet.
    pub fn direction(&self) -> [f64; 2] {
        [self.theta().sin(), -self.theta().cos()]
    }

    /// Checks the parameters, including the size of the domain.
    pub fn validate(&self) -> Result<()> {
        positive("dx", self.dx)?;
        positive("wavelength", self.wavelength)?;
        positive("sigma", self.sigma)?;
        positive("h_ratio", self.h_ratio)?;
        positive("courant", self.courant)?;
        positive("c0", self.c0)?;
        positive("rho0", self.rho0)?;
        finite("amplitude", self.amplitude)?;
        finite("angle_deg", self.angle_deg)?;
        if self.amplitude == 0.0 {
            return Err(Error::InvalidParameter {
                name: "amplitude",
                value: 0.0,
                reason: "must be non-zero",
            });
        }
        if !(self.lattice_angle_deg >= 0.0 && self.lattice_angle_deg < 90.0) {
            return Err(Error::InvalidParameter {
                name: "lattice_angle_deg",
                value: self.lattice_angle_deg,
                reason: "must be in [0, 90) degrees",
            });
        }
        if !(self.angle_deg > 0.0 && self.angle_deg < 90.0) {
            return Err(Error::InvalidParameter {
                name: "angle_deg",
                value: self.angle_deg,
                reason: "must be strictly between 0 and 90 degrees from the normal",
            });
        }
        if self.dx > self.wavelength / 6.0 {
            return Err(Error::InvalidParameter {
                name: "dx",
                value: self.dx,
                reason: "must be at most wavelength / 6 to resolve the carrier",
            });
        }
        if self.sigma < self.wavelength {
            return Err(Error::InvalidParameter {
                name: "sigma",
                value: self.sigma,
                reason: "must be at least one wavelength for a directional packet",
            });
        }
        let (nx, ny) = self.cells();
        let total = (nx as f64) * (ny as f64) * 3.0;
        // The domain grows with the packet (sigma), the angle and 1 / dx.
        crate::lattice::check_count(total, WALL_REFLECTION_MAX_PARTICLES)?;
        Ok(())
    }

    /// The lattice group velocity (m/s) of the leap-frog with the cubic spline at the
    /// carrier `k = 2 pi / wavelength` along `direction`
    /// ([`lattice_group_velocity_with`](Self::lattice_group_velocity_with)).
    pub fn lattice_group_velocity(&self, direction: [f64; 2]) -> [f64; 2] {
        self.lattice_group_velocity_with(&CubicSpline, direction)
    }

    /// The lattice group velocity (m/s) of the leap-frog with `kernel` and the scene's
    /// operators at the carrier `k = 2 pi / wavelength` along `direction`, by central
    /// differences of `omega(k) = c0 |k| lattice_phase_speed(k)` (the leap-frog's
    /// `(2/dt) asin(c0 |g(k)| dt / 2)`).
    pub fn lattice_group_velocity_with<K: Kernel<f64, 2>>(
        &self,
        kernel: &K,
        direction: [f64; 2],
    ) -> [f64; 2] {
        let h = self.h_ratio * self.dx;
        let k = 2.0 * core::f64::consts::PI / self.wavelength;
        let alpha = self.lattice_angle_deg.to_radians();
        let corrected = self.operators == Operators::AdjointCorrected;
        let omega = |kv: [f64; 2]| {
            let ratio = lattice_phase_speed::<f64, 2, _>(
                kernel,
                h,
                self.dx,
                rotate(kv, -alpha),
                corrected,
                Some(self.courant),
            )
            .unwrap_or(f64::NAN);
            self.c0 * kv[0].hypot(kv[1]) * ratio
        };
        let step = 1e-4 * k;
        let mut v = [0.0; 2];
        for (a, va) in v.iter_mut().enumerate() {
            let mut plus = [k * direction[0], k * direction[1]];
            let mut minus = plus;
            plus[a] += step;
            minus[a] -= step;
            *va = (omega(plus) - omega(minus)) / (2.0 * step);
        }
        v
    }

    /// Builds the packet on the lattice of `nx` columns and `rows`, runs it to `t_end`
    /// with `equations`, calls `observe(step, t, particles)` at the start (step 0) and
    /// after every step, and returns the statistics and the pressure (Pa) at the end.
    fn run_lattice<T, K, E>(
        &self,
        x: &[[f64; 2]],
        kernel: K,
        equations: E,
        t_end: f64,
        mut observe: impl FnMut(u64, f64, &Particles<T, 2>),
    ) -> Result<(RunStats, Vec<f64>, Vec<Warning>)>
    where
        T: Real,
        K: Kernel<T, 2>,
        E: AcousticEquations<T, 2>,
    {
        let x: Vec<[T; 2]> = x.iter().map(|p| [T::of(p[0]), T::of(p[1])]).collect();
        let n = x.len();
        let (x0, dir) = (self.start(), self.direction());
        let k = 2.0 * core::f64::consts::PI / self.wavelength;
        let mut drho = Vec::with_capacity(n);
        let mut u = Vec::with_capacity(n);
        for xi in &x {
            let (a, b) = (xi[0].as_f64() - x0[0], xi[1].as_f64() - x0[1]);
            let p = self.amplitude
                * (-(a * a + b * b) / (2.0 * self.sigma * self.sigma)).exp()
                * (k * (dir[0] * a + dir[1] * b)).cos();
            drho.push(T::of(p / (self.c0 * self.c0)));
            let speed = p / (self.rho0 * self.c0);
            u.push([T::of(dir[0] * speed), T::of(dir[1] * speed)]);
        }
        let particles = Particles::new(
            x,
            u,
            drho,
            vec![T::of(self.rho0 * self.dx * self.dx); n],
            vec![Role::Fluid; n],
        )?;
        let h = T::of(self.h_ratio * self.dx);
        let dt = T::of(self.courant) * h / T::of(self.c0);
        let mut sim = SimulationBuilder::new(particles, equations, NoSource, h, dt)
            .kernel(kernel)
            .search(CellList::new())
            .build()?;
        observe(0, 0.0, sim.particles());
        let stats = sim.run_with(T::of(t_end), |view| {
            observe(view.step, view.t.as_f64(), view.particles);
            ControlFlow::Continue(())
        })?;
        let c0_squared = self.c0 * self.c0;
        let p = sim
            .particles()
            .drho()
            .iter()
            .map(|d| d.as_f64() * c0_squared)
            .collect();
        Ok((stats, p, sim.warnings()))
    }

    /// Runs the wall case and the free reference in scalar `T` with the cubic spline and
    /// measures the angle and the amplitude of the reflection.
    pub fn run<T: Real>(&self) -> Result<WallReflectionOutcome> {
        self.run_with::<T, _>(CubicSpline)
    }

    /// Runs the wall case and the free reference in scalar `T` with `kernel`.
    pub fn run_with<T, K>(&self, kernel: K) -> Result<WallReflectionOutcome>
    where
        T: Real,
        K: Kernel<T, 2> + Kernel<f64, 2> + Clone,
    {
        let (rho0, c0) = (T::of(self.rho0), T::of(self.c0));
        match self.operators {
            Operators::Standard => self.measure(
                kernel,
                LinearAcoustics::new(rho0, c0)?.with_linearisation(Linearisation::Strict),
            ),
            Operators::AdjointCorrected => self.measure(
                kernel,
                AdjointCorrectedAcoustics::new(rho0, c0)?.with_linearisation(Linearisation::Strict),
            ),
        }
    }

    fn measure<T, K, E>(&self, kernel: K, linear: E) -> Result<WallReflectionOutcome>
    where
        T: Real,
        K: Kernel<T, 2> + Kernel<f64, 2> + Clone,
        E: AcousticEquations<T, 2> + Clone,
    {
        self.validate()?;
        let (nx, ny) = self.cells();
        let (lx, ly) = (nx as f64 * self.dx, ny as f64 * self.dx);
        let alpha = self.lattice_angle_deg.to_radians();
        // The free run has the lattice points on the wall's line too (the wall run cannot:
        // a particle on the wall would coincide with its image).
        let (below, below_index) = lattice(alpha, self.dx, lx, (-ly, 0.0), true);
        let (above, above_index) = lattice(alpha, self.dx, lx, (0.0, ly), false);
        let n_below = below.len();
        let free_x: Vec<[f64; 2]> = below.iter().chain(&above).copied().collect();
        let c0_squared = self.c0 * self.c0;
        let pressure = |d: T| d.as_f64() * c0_squared;
        let wall = Wall::rigid([T::zero(), T::zero()], [T::zero(), T::one()])?;
        let v_lattice = self.lattice_group_velocity_with(&kernel, self.direction());
        let group_speed = v_lattice[0].hypot(v_lattice[1]);
        if !group_speed.is_finite() {
            return Err(Error::InvalidParameter {
                name: "courant",
                value: self.courant,
                reason: "above the leap-frog's stability limit on this lattice: the carrier \
                         has no real frequency",
            });
        }
        // The scheme must carry the packet roughly where it is sent: at too few points
        // per wavelength the lattice group velocity turns away (standard SPH at dx
        // 0.15 sends it back, at -151 degrees) and the measured angle means nothing.
        let dir = self.direction();
        let turn = (v_lattice[0] * dir[1] - v_lattice[1] * dir[0])
            .atan2(v_lattice[0] * dir[0] + v_lattice[1] * dir[1])
            .to_degrees()
            .abs();
        if !(turn <= MAX_GROUP_TURN_DEG && group_speed >= 0.5 * self.c0) {
            return Err(Error::InvalidParameter {
                name: "dx",
                value: self.dx,
                reason: "too coarse for this scheme: the carrier's lattice group velocity \
                         turns more than 5 degrees from the direction of travel or falls \
                         below c0 / 2 (use a finer dx or the fourth-order scheme)",
            });
        }
        let t_hit = self.path_to_wall() / group_speed;
        let t_end = 2.0 * t_hit;
        // Both runs take the same steps: sample the reflected wave every `stride` steps.
        let dt = self.courant * self.h_ratio * self.dx / self.c0;
        let stride = ((t_end / dt) as u64 / 96).max(1);
        let sampled = |step: u64, t: f64| t >= t_hit && step % stride == 0;

        // The free run: the fluid continued below the wall, no wall.
        let mut free_above: Vec<(u64, Vec<f64>)> = Vec::new();
        let mut free_start = 0.0;
        let (_, free_end, _) = self.run_lattice::<T, _, _>(
            &free_x,
            kernel.clone(),
            linear.clone(),
            t_end,
            |step, t, particles| {
                if step == 0 {
                    free_start = particles.drho().iter().map(|&d| pressure(d).powi(2)).sum();
                }
                if sampled(step, t) {
                    let p: Vec<f64> = particles.drho()[n_below..]
                        .iter()
                        .map(|&d| pressure(d))
                        .collect();
                    free_above.push((step, p));
                }
            },
        )?;

        // The wall run: the incident packet on its way in, and the reflected wave
        // R = p_wall - p_free above the wall on its way out, each followed by a window
        // of radius `clearance` around the packet's predicted centre.
        let clear = self.clearance();
        let x0 = self.start();
        let predicted = |t: f64| [x0[0] + v_lattice[0] * t, x0[1] + v_lattice[1] * t];
        let snap_times = [0.0, t_hit, t_end];
        let mut snapshots: Vec<WallReflectionSnapshot> = Vec::new();
        let (mut incident, mut reflected) = (Vec::new(), Vec::new());
        let mut next_free = 0;
        let n_wall = above.len();
        let (stats, p_wall_end, warnings) = self.run_lattice::<T, _, _>(
            &above,
            kernel,
            MirrorWalls::new(linear, vec![wall]),
            t_end,
            |step, t, particles| {
                let p: Vec<f64> = particles.drho().iter().map(|&d| pressure(d)).collect();
                if t < t_hit {
                    let s = windowed_centroid(t, particles.x(), &p, predicted(t), clear);
                    if s.x[1] >= clear {
                        incident.push(s);
                    }
                }
                if next_free < free_above.len() && free_above[next_free].0 == step {
                    let difference: Vec<f64> = p
                        .iter()
                        .zip(&free_above[next_free].1)
                        .map(|(a, b)| a - b)
                        .collect();
                    let guess = predicted(t);
                    let s = windowed_centroid(
                        t,
                        particles.x(),
                        &difference,
                        [guess[0], guess[1].abs()],
                        clear,
                    );
                    if s.x[1] >= clear {
                        reflected.push(s);
                    }
                    next_free += 1;
                }
                if snapshots.len() < snap_times.len() && snap_times[snapshots.len()] <= t {
                    snapshots.push(WallReflectionSnapshot { t, p });
                }
            },
        )?;
        if snapshots.len() < snap_times.len() {
            snapshots.push(WallReflectionSnapshot {
                t: stats.t_end,
                p: p_wall_end.clone(),
            });
        }

        if incident.len() < 3 || reflected.len() < 3 {
            return Err(Error::EmptyDomain {
                what: "too few samples of the packet clear of the wall to fit a direction",
            });
        }
        let vi = fit_velocity(&incident);
        let vr = fit_velocity(&reflected);
        let angle_incident_deg = vi[0].atan2(-vi[1]).to_degrees();
        let angle_measured_deg = vr[0].atan2(vr[1]).to_degrees();
        let angle_lattice_deg = v_lattice[0].atan2(-v_lattice[1]).to_degrees();

        // Amplitude at the end: R against the mirrored free field M, interpolated from
        // the free run's lattice at the mirror point (Catmull-Rom in lattice
        // coordinates: the lattice value itself when the lattice is aligned with the wall).
        let free_at: std::collections::HashMap<(i64, i64), usize> = below_index
            .iter()
            .chain(&above_index)
            .enumerate()
            .map(|(n, &ij)| (ij, n))
            .collect();
        let mirror = |x: &[f64; 2]| -> Option<f64> {
            let q = rotate([x[0], -x[1]], -alpha);
            let (xi, eta) = (q[0] / self.dx - 0.5, q[1] / self.dx - 0.5);
            let (ri, rj) = (xi.round(), eta.round());
            if (xi - ri).abs() < 1e-9 && (eta - rj).abs() < 1e-9 {
                // On a lattice point (always, when the lattice is aligned with the wall).
                return free_at.get(&(ri as i64, rj as i64)).map(|&n| free_end[n]);
            }
            let (i0, j0) = (xi.floor() as i64, eta.floor() as i64);
            let (wx, wy) = (catmull_rom(xi - i0 as f64), catmull_rom(eta - j0 as f64));
            let mut value = 0.0;
            for (b, wb) in wy.iter().enumerate() {
                for (a, wa) in wx.iter().enumerate() {
                    let key = (i0 - 1 + a as i64, j0 - 1 + b as i64);
                    value += wa * wb * free_end[*free_at.get(&key)?];
                }
            }
            Some(value)
        };
        let mut pairs = Vec::with_capacity(above.len());
        let (mut rm, mut mm, mut fm, mut above_energy) = (0.0, 0.0, 0.0, 0.0);
        for (w, xw) in above.iter().enumerate() {
            let f_here = free_end[n_below + w];
            above_energy += f_here * f_here;
            if let Some(f_mirror) = mirror(xw) {
                let reflected = p_wall_end[w] - f_here;
                rm += reflected * f_mirror;
                mm += f_mirror * f_mirror;
                fm += f_here * f_mirror;
                pairs.push((reflected, f_mirror));
            }
        }
        let r_measured = rm / mm;
        let scattered = (pairs
            .iter()
            .map(|(r, m)| (r - r_measured * m).powi(2))
            .sum::<f64>()
            / (r_measured * r_measured * mm))
            .sqrt();
        let travel_peak = free_end.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
        let free_field = free_x
            .iter()
            .zip(&free_end)
            .map(|(x, &p)| (x[0], x[1], p))
            .collect();
        Ok(WallReflectionOutcome {
            angle_measured_deg,
            angle_incident_deg,
            angle_exact_deg: self.angle_deg,
            angle_lattice_deg,
            r_measured,
            scattered,
            r_exact: 1.0,
            r_free: fm / mm,
            trailing_free: (above_energy / free_start).sqrt(),
            travel_decay: travel_peak / self.amplitude.abs(),
            group_speed_ratio: vr[0].hypot(vr[1]) / self.c0,
            group_speed_lattice: group_speed / self.c0,
            t_hit,
            t_end,
            incident,
            reflected,
            x: above,
            dx: self.dx,
            snapshots,
            free_end: free_field,
            particles: free_x.len() + n_wall,
            stats,
            warnings,
        })
    }
}

/// The centroid of `p^2` (weights) over the particles at `x` within `radius` of a centre
/// that starts at `guess` and is moved to the centroid found, five times (a mean shift,
/// which follows the packet and leaves out what lies far from it).
fn windowed_centroid<T: Real>(
    t: f64,
    x: &[[T; 2]],
    p: &[f64],
    guess: [f64; 2],
    radius: f64,
) -> WallReflectionCentroid {
    let mut centre = guess;
    let mut energy = 0.0;
    for _ in 0..5 {
        let (mut e, mut cx, mut cy) = (0.0, 0.0, 0.0);
        for (xi, &pi) in x.iter().zip(p) {
            let (a, b) = (xi[0].as_f64(), xi[1].as_f64());
            if (a - centre[0]).powi(2) + (b - centre[1]).powi(2) > radius * radius {
                continue;
            }
            let w = pi * pi;
            e += w;
            cx += w * a;
            cy += w * b;
        }
        if e <= 0.0 {
            break;
        }
        centre = [cx / e, cy / e];
        energy = e;
    }
    WallReflectionCentroid {
        t,
        x: centre,
        energy,
    }
}
