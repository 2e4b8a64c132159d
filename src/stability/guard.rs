//! The checks the builder and the driver run: overlapping particles, the time step
//! against the limit, and unbounded growth during a run.

use crate::error::{Error, Result};
use crate::integrator::{AcousticSystem, Integrator};
use crate::neighbor::NeighborList;
use crate::particles::{Particles, Role};
use crate::scalar::{norm_squared, Real};

use super::lattice::integrator_omega_dt;
use super::{operator_spectrum, StabilityCheck, StabilityLimit, LIMIT_MARGIN, REFINEMENT};

/// Default growth factor of the run-time growth check: a run stops with [`Error::Unbounded`] when a
/// fluid particle's `|drho|` or `|u|` exceeds 100 times the largest value seen on the
/// driven particles and in the initial state.
pub const DEFAULT_GROWTH_FACTOR: f64 = 100.0;

/// Two particles closer than this fraction of `h` are overlapping.
pub const OVERLAP_FRACTION: f64 = 1e-6;

/// The builder's safety settings.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Safety {
    pub(crate) check: StabilityCheck,
    pub(crate) dt_fraction: Option<f64>,
    pub(crate) growth_factor: Option<f64>,
}

impl Default for Safety {
    fn default() -> Self {
        Self {
            check: StabilityCheck::Default,
            dt_fraction: None,
            growth_factor: Some(DEFAULT_GROWTH_FACTOR),
        }
    }
}

/// The most neighbour-list entries a build may hold: 2^30, 4 GiB of `u32` indices.
pub const MAX_NEIGHBOR_ENTRIES: f64 = 1_073_741_824.0;

/// Particles whose neighbours are counted to estimate the list's size.
const NEIGHBOR_SAMPLES: usize = 32;

/// Refuses a smoothing length that is absurd for the particles, before the neighbour
/// list is built: a kernel support `radius` more than ten times as wide as the whole
/// particle set in every direction (open domains). Returns the neighbour-list entries
/// a particle has on average, estimated from the neighbours of 32 particles spread over
/// the set (for [`check_entries`]). Costs `O(32 N)`.
pub(crate) fn check_support<T: Real, const D: usize, B: crate::neighbor::Domain<T, D>>(
    particles: &Particles<T, D>,
    domain: &B,
    h: T,
    radius: T,
) -> Result<f64> {
    let x = particles.x();
    let n = x.len();
    if n < 2 {
        return Ok(n as f64);
    }
    let radius = radius.as_f64();
    if domain.periodic_box().is_none() {
        let mut widest = 0.0f64;
        for k in 0..D {
            let (lo, hi) = x.iter().fold((f64::MAX, f64::MIN), |(lo, hi), p| {
                (lo.min(p[k].as_f64()), hi.max(p[k].as_f64()))
            });
            widest = widest.max(hi - lo);
        }
        if radius > 10.0 * widest {
            return Err(Error::InvalidParameter {
                name: "h",
                value: h.as_f64(),
                reason: "the kernel support is more than ten times as wide as the whole particle \
                         set: h (h/dx) too large for the spacing",
            });
        }
    }
    let samples = NEIGHBOR_SAMPLES.min(n);
    let mut count = 0usize;
    for s in 0..samples {
        let i = s * (n - 1) / (samples - 1).max(1);
        count += x
            .iter()
            .filter(|xj| norm_squared(&domain.xij(&x[i], xj)).as_f64().sqrt() < radius)
            .count();
    }
    Ok(count as f64 / samples as f64)
}

/// Fails with [`Error::TooManyNeighbors`] for more than [`MAX_NEIGHBOR_ENTRIES`]
/// estimated neighbour-list entries.
pub(crate) fn check_entries(entries: f64) -> Result<()> {
    if entries > MAX_NEIGHBOR_ENTRIES {
        return Err(Error::TooManyNeighbors {
            entries,
            limit: MAX_NEIGHBOR_ENTRIES,
        });
    }
    Ok(())
}

/// Fails with [`Error::OverlappingParticles`] if two particles are closer than
/// `OVERLAP_FRACTION * h` (among the pairs of `neighbors`), and with
/// [`Error::InvalidParameter`] (`h`) if no two particles are within the kernel support
/// `support` of each other (`h` too small for the spacing: nothing can propagate).
pub(crate) fn check_pairs<T: Real, const D: usize, B: crate::neighbor::Domain<T, D>>(
    particles: &Particles<T, D>,
    neighbors: &NeighborList,
    domain: &B,
    h: T,
    support: T,
) -> Result<()> {
    let x = particles.x();
    let limit = (h * T::of(OVERLAP_FRACTION)).as_f64();
    let support = support.as_f64();
    let mut interacting = false;
    for i in 0..neighbors.len() {
        for &j in neighbors.neighbors(i) {
            let j = j as usize;
            if j <= i {
                continue;
            }
            // The domain's distance: particles that coincide modulo a periodic box
            // overlap too.
            let r = norm_squared(&domain.xij(&x[i], &x[j])).sqrt().as_f64();
            if r < limit {
                return Err(Error::OverlappingParticles { i, j, distance: r });
            }
            // A pair at the support's edge (to rounding) has W = 0: no interaction.
            interacting |= r < support * (1.0 - 1e-9);
        }
    }
    if !interacting && particles.len() > 1 {
        return Err(Error::InvalidParameter {
            name: "h",
            value: h.as_f64(),
            reason:
                "no two particles within the kernel support: h (h/dx) too small for the spacing",
        });
    }
    Ok(())
}

/// The time step to use and the limit found, or [`Error::TimeStepAboveLimit`].
pub(crate) fn choose_dt<T, const D: usize, S, I>(
    system: &mut S,
    integrator: &I,
    dt: T,
    safety: &Safety,
) -> Result<(T, Option<StabilityLimit>)>
where
    T: Real,
    S: AcousticSystem<T, D>,
    I: Integrator<T, D>,
{
    if let Some(fraction) = safety.dt_fraction {
        if !(fraction.is_finite() && fraction > 0.0) {
            return Err(Error::InvalidParameter {
                name: "dt_fraction",
                value: fraction,
                reason: "must be finite and > 0",
            });
        }
    }
    let budget = match (safety.check.budget(), safety.dt_fraction) {
        (Some(b), _) => b,
        (None, Some(_)) => super::GrowthBudget::default(),
        (None, None) => return Ok((dt, None)),
    };
    budget.validate()?;
    if integrator.amplification(0.0).is_none() {
        if safety.dt_fraction.is_some() {
            // Surfaces the "integrator has no known amplification factor" error.
            integrator_omega_dt(integrator, budget)?;
        }
        return Ok((dt, None));
    }
    let omega_dt_max = integrator_omega_dt(integrator, budget)?;
    // The cheap estimate first; a requested step between its limit and the lower bound's
    // (within a few per cent of the true limit) is settled by the longer estimates.
    let checking = safety.check.budget().is_some();
    let mut level = 0;
    loop {
        let iterations = REFINEMENT[level];
        let spectrum = operator_spectrum(system, iterations);
        let last = level + 1 == REFINEMENT.len() || !spectrum.self_adjoint;
        let omega_max = if last && spectrum.self_adjoint {
            // Converged from below: the margin covers what is left.
            spectrum.omega_max / (1.0 - LIMIT_MARGIN)
        } else {
            spectrum.omega_upper
        };
        let dt_max = if omega_max > 0.0 {
            omega_dt_max / omega_max
        } else {
            f64::INFINITY
        };
        let limit = StabilityLimit {
            omega_max,
            omega_lower: spectrum.omega_max,
            omega_dt_max,
            dt_max,
            budget,
            self_adjoint: spectrum.self_adjoint,
            iterations,
        };
        let dt = match safety.dt_fraction {
            Some(fraction) if dt_max.is_finite() => T::of(fraction * dt_max),
            Some(_) => {
                return Err(Error::InvalidParameter {
                    name: "dt_fraction",
                    value: f64::INFINITY,
                    reason: "the scene has no fastest mode (no interacting fluid particles)",
                })
            }
            None => dt,
        };
        if !checking || dt.as_f64() <= dt_max {
            return Ok((dt, Some(limit)));
        }
        // Above the lower bound's limit the step is unstable whatever a longer estimate
        // finds; a step from `dt_fraction` follows the estimate and is not refined.
        let surely_above =
            spectrum.omega_max > 0.0 && dt.as_f64() > omega_dt_max / spectrum.omega_max;
        if last || surely_above || safety.dt_fraction.is_some() {
            return Err(Error::TimeStepAboveLimit {
                dt: dt.as_f64(),
                limit: dt_max,
            });
        }
        level += 1;
    }
}

/// Detects unbounded growth: the largest `|drho|` and `|u|` of the fluid particles against
/// `factor` times the largest values seen on driven particles and in the initial state.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct GrowthGuard {
    factor: Option<f64>,
    reference_drho: f64,
    reference_u: f64,
}

impl GrowthGuard {
    /// A guard whose reference is the largest initial value over all particles.
    pub(crate) fn new<T: Real, const D: usize>(
        factor: Option<f64>,
        particles: &Particles<T, D>,
    ) -> Self {
        let mut guard = Self {
            factor,
            reference_drho: 0.0,
            reference_u: 0.0,
        };
        for i in 0..particles.len() {
            guard.reference_drho = guard.reference_drho.max(particles.drho()[i].abs().as_f64());
            guard.reference_u = guard
                .reference_u
                .max(norm_squared(&particles.u()[i]).sqrt().as_f64());
        }
        guard
    }

    /// Raises the reference to the largest values of `particles` (after the caller edited
    /// the fields, so that an injected pulse is not taken for growth). A wave carries
    /// `drho` and `u` in proportion, so both references are raised by the larger of the two
    /// relative increases (an injected density pulse will set the fluid moving).
    pub(crate) fn absorb<T: Real, const D: usize>(&mut self, particles: &Particles<T, D>) {
        let fresh = Self::new(self.factor, particles);
        let ratio = |new: f64, old: f64| if old > 0.0 { new / old } else { 1.0 };
        let raise = ratio(fresh.reference_drho, self.reference_drho)
            .max(ratio(fresh.reference_u, self.reference_u))
            .max(1.0);
        self.reference_drho = (raise * self.reference_drho).max(fresh.reference_drho);
        self.reference_u = (raise * self.reference_u).max(fresh.reference_u);
    }

    /// Reduces the references over the ranks of a distributed run with `share` (a
    /// largest-value reduction of `[drho, u]`).
    pub(crate) fn share(&mut self, share: impl FnOnce(&mut [f64])) {
        let mut references = [self.reference_drho, self.reference_u];
        share(&mut references);
        [self.reference_drho, self.reference_u] = references;
    }

    /// Updates the reference from the driven particles, then checks the fluid ones.
    /// A reference of zero (nothing has moved yet) checks nothing.
    ///
    /// `share` reduces the references `[drho, u]` to their largest values over the ranks
    /// of a distributed run (nothing for one process), before the fluid is checked.
    pub(crate) fn check<T: Real, const D: usize>(
        &mut self,
        particles: &Particles<T, D>,
        step: u64,
        time: f64,
        share: impl FnOnce(&mut [f64]),
    ) -> Result<()> {
        let Some(factor) = self.factor else {
            return Ok(());
        };
        let (drho, u, role) = (particles.drho(), particles.u(), particles.role());
        let mut max_drho = (0.0_f64, 0usize);
        let mut max_u = (0.0_f64, 0usize);
        for i in 0..particles.len() {
            let d = drho[i].abs().as_f64();
            let v = norm_squared(&u[i]).sqrt().as_f64();
            if role[i] == Role::Fluid {
                if d > max_drho.0 {
                    max_drho = (d, i);
                }
                if v > max_u.0 {
                    max_u = (v, i);
                }
            } else if role[i] == Role::Driven {
                self.reference_drho = self.reference_drho.max(d);
                self.reference_u = self.reference_u.max(v);
            }
        }
        self.share(share);
        for (field, (value, particle), reference) in [
            ("drho", max_drho, self.reference_drho),
            ("u", max_u, self.reference_u),
        ] {
            let bound = factor * reference;
            if reference > 0.0 && value > bound {
                return Err(Error::Unbounded {
                    field,
                    particle,
                    step,
                    time,
                    value,
                    bound,
                });
            }
        }
        Ok(())
    }
}
