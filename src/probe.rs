//! Probes (microphones): the pressure at arbitrary points by SPH interpolation, recorded
//! as time series.
//!
//! The value at a point $\mathbf x$ is the Shepard-normalised kernel sum over the
//! particles within the support,
//!
//! $$ \langle f \rangle(\mathbf x) = \frac{\sum_j m_j f_j W(|\mathbf x - \mathbf x_j|, h)}{\sum_j m_j W(|\mathbf x - \mathbf x_j|, h)}, $$
//!
//! which reproduces a constant field exactly, also next to a wall or the end of the
//! particles, and a linear field to the accuracy of the kernel's first moment on the
//! particle set (exactly at the centre of a symmetric lattice). Masses stand for volumes
//! `m_j / rho0`: the density perturbation's effect on the weights is second order in the
//! acoustic amplitude. A probe scans all particles (`O(N)` per probe and sample), which
//! is cheap against a time step when sampled every few steps.

use crate::equations::AcousticEquations;
use crate::error::{finite, Error, Result};
use crate::kernel::Kernel;
use crate::particles::Particles;
use crate::scalar::{norm_squared, sub, Real};
use crate::simulation::StepView;

/// Shepard interpolation of the per-particle values `field(j)` at `point` (m) with
/// kernel `kernel` and smoothing length `h` (m); `None` when no particle lies within
/// the kernel support of `point`.
///
/// ```
/// use sph_acoustics::*;
///
/// let x: Vec<[f64; 1]> = (0..50).map(|i| [0.1 * i as f64]).collect();
/// let particles = Particles::at_rest(x, 0.1, vec![Role::Fluid; 50]).unwrap();
/// let linear = |j: usize| 2.0 + 3.0 * particles.x()[j][0];
/// let value = probe::shepard(&CubicSpline, 0.325, &particles, &[2.05], linear).unwrap();
/// assert!((value - (2.0 + 3.0 * 2.05)).abs() < 1e-9);
/// assert!(probe::shepard(&CubicSpline, 0.325, &particles, &[-5.0], linear).is_none());
/// ```
pub fn shepard<T, const D: usize, K>(
    kernel: &K,
    h: T,
    particles: &Particles<T, D>,
    point: &[T; D],
    field: impl Fn(usize) -> T,
) -> Option<T>
where
    T: Real,
    K: Kernel<T, D> + ?Sized,
{
    let support = kernel.support_radius(h);
    let support_squared = support * support;
    let (mut weighted, mut weights) = (T::zero(), T::zero());
    for (j, (xj, mj)) in particles.x().iter().zip(particles.mass()).enumerate() {
        let r_squared = norm_squared(&sub(point, xj));
        if r_squared < support_squared {
            let w = *mj * kernel.value(r_squared.sqrt(), h);
            weighted = weighted + w * field(j);
            weights = weights + w;
        }
    }
    if weights > T::zero() {
        Some(weighted / weights)
    } else {
        None
    }
}

/// A set of pressure probes and their recorded time series.
///
/// Call [`Probes::record`] from a simulation's observer; read the series back with
/// [`Probes::times`] and [`Probes::series`]. A probe with no particle within its kernel
/// support records NaN.
///
/// ```
/// use core::ops::ControlFlow;
/// use sph_acoustics::*;
///
/// let dx = 0.01_f64;
/// let x: Vec<[f64; 1]> = (0..200).map(|i| [(i as f64 + 0.5) * dx]).collect();
/// let mut particles = Particles::at_rest(x, dx, vec![Role::Fluid; 200]).unwrap();
/// let pulse = GaussianPulse::new(1.0, 0.6, 0.2, [1.0], 340.0, 1.0).unwrap();
/// let fields = particles.fields_mut();
/// for i in 0..200 {
///     let (drho, u) = pulse.fields(&fields.x[i], 0.0);
///     fields.drho[i] = drho;
///     fields.u[i] = u;
/// }
/// let eq = LinearAcoustics::new(1.0, 340.0).unwrap().with_linearisation(Linearisation::Strict);
/// let h = 3.0 * dx;
/// let mut sim = SimulationBuilder::new(particles, eq, NoSource, h, 0.5 * h / 340.0).build().unwrap();
/// let mut probes = Probes::new(vec![[1.0]]).unwrap();
/// sim.run_with(1e-3, |view| {
///     probes.record(&CubicSpline, h, &eq, view.t, view.particles);
///     ControlFlow::Continue(())
/// })
/// .unwrap();
/// let last = probes.series(0).last().unwrap();
/// let exact = pulse.pressure(&[1.0], 1e-3);
/// assert!((last - exact).abs() < 1e-2 * exact);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct Probes<T, const D: usize> {
    points: Vec<[T; D]>,
    times: Vec<T>,
    samples: Vec<T>,
}

impl<T: Real, const D: usize> Probes<T, D> {
    /// Probes at `points` (m): at least one, all finite.
    pub fn new(points: Vec<[T; D]>) -> Result<Self> {
        if points.is_empty() {
            return Err(Error::EmptyDomain {
                what: "no probe points",
            });
        }
        for c in points.iter().flatten() {
            finite("probe point", c.as_f64())?;
        }
        Ok(Self {
            points,
            times: Vec::new(),
            samples: Vec::new(),
        })
    }

    /// The probe positions (m).
    pub fn points(&self) -> &[[T; D]] {
        &self.points
    }

    /// Samples the pressure (Pa, from `equations`' equation of state) at every probe at
    /// time `t` (s).
    pub fn record<K, E>(
        &mut self,
        kernel: &K,
        h: T,
        equations: &E,
        t: T,
        particles: &Particles<T, D>,
    ) where
        K: Kernel<T, D>,
        E: AcousticEquations<T, D>,
    {
        self.times.push(t);
        let drho = particles.drho();
        for point in &self.points {
            let p = shepard(kernel, h, particles, point, |j| equations.pressure(drho[j]));
            self.samples.push(p.unwrap_or_else(T::nan));
        }
    }

    /// Samples the pressure at every probe from what an observer sees after a step
    /// ([`StepView`]: the particles, the kernel, `h` and the equation of state).
    ///
    /// ```
    /// use core::ops::ControlFlow;
    /// use sph_acoustics::*;
    ///
    /// let pipe = Pipe1d { dx: 0.1, t_end: 0.02, ..Pipe1d::table1() };
    /// let mut sim = pipe.build::<f64>()?;
    /// let mut probes = Probes::new(vec![[1.0], [5.0]])?;
    /// sim.run_with(pipe.t_end, |view| {
    ///     probes.record_view(view);
    ///     ControlFlow::Continue(())
    /// })?;
    /// assert_eq!(probes.len() as u64, sim.steps());
    /// // The wave (340 m/s) has passed 1 m within 0.02 s, but not 5 m... nearly: 6.8 m.
    /// assert!(probes.series(0).any(|p| p.abs() > 0.1 * pipe.amplitude));
    /// # Ok::<(), sph_acoustics::Error>(())
    /// ```
    pub fn record_view(&mut self, view: &StepView<'_, T, D>) {
        self.times.push(view.t);
        let drho = view.particles.drho();
        for point in &self.points {
            let p = shepard(view.kernel, view.h, view.particles, point, |j| {
                (view.pressure)(drho[j])
            });
            self.samples.push(p.unwrap_or_else(T::nan));
        }
    }

    /// In a distributed run, where every rank records every probe from its own part
    /// of the particles: on rank 0, the probes with each series from the rank that owns
    /// its point ([`Simulation::point_owner`](crate::Simulation::point_owner)), the
    /// series a one-process run records; `None` on the other ranks. For one process, a
    /// copy. Every rank calls it, with the same probes and samples.
    ///
    /// A rank's part holds every particle within the kernel support of the points it
    /// owns, and the observer sees the owners' current fields
    /// ([`Simulation::run_with`](crate::Simulation::run_with)), so the owner's samples
    /// are the serial ones.
    pub fn gathered<K, N, E, I, S, B>(
        &self,
        sim: &crate::Simulation<T, D, K, N, E, I, S, B>,
    ) -> Option<Self>
    where
        K: Kernel<T, D>,
        N: crate::NeighborSearch<T, D>,
        E: AcousticEquations<T, D>,
        I: crate::Integrator<T, D>,
        S: crate::Source<T, D>,
        B: crate::Domain<T, D>,
    {
        let (rank, ranks) = sim.rank();
        if ranks == 1 {
            return Some(self.clone());
        }
        let n = self.points.len();
        // [probe, its samples...] for every probe this rank owns.
        let mut mine = Vec::new();
        for (k, point) in self.points.iter().enumerate() {
            if sim.point_owner(point) == rank {
                mine.push(k as f64);
                mine.extend(self.series(k).map(|v| v.as_f64()));
            }
        }
        let all = sim.gather(&mine)?;
        let samples_per_probe = self.times.len();
        let mut samples = vec![T::nan(); self.samples.len()];
        for chunk in all.chunks(samples_per_probe + 1) {
            let k = chunk[0] as usize;
            for (step, &v) in chunk[1..].iter().enumerate() {
                samples[step * n + k] = T::of(v);
            }
        }
        Some(Self {
            points: self.points.clone(),
            times: self.times.clone(),
            samples,
        })
    }

    /// Sample times (s).
    pub fn times(&self) -> &[T] {
        &self.times
    }

    /// Number of samples recorded per probe.
    pub fn len(&self) -> usize {
        self.times.len()
    }

    /// `true` before the first sample.
    pub fn is_empty(&self) -> bool {
        self.times.is_empty()
    }

    /// The pressure series (Pa) of probe `probe`, one value per sample time.
    ///
    /// # Panics
    ///
    /// If `probe >= self.points().len()`.
    pub fn series(&self, probe: usize) -> impl Iterator<Item = T> + '_ {
        assert!(probe < self.points.len(), "probe index out of range");
        self.samples
            .iter()
            .skip(probe)
            .step_by(self.points.len())
            .copied()
    }
}
