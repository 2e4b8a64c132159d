//! Scene trimming: leaving out particles that cannot affect a run's result.
//!
//! Two kinds of particle cost time without changing the answer:
//!
//! - driven particles farther than the search radius from every fluid particle: they
//!   never enter a fluid particle's rates, yet the source is evaluated for them every
//!   step (in the paper's pipe, 237 of the 250 driven particles);
//! - particles the wave cannot reach by the end time: in a scene that starts at rest and
//!   is excited only by its driven particles, a particle much farther than `c0 t_end`
//!   from every driven particle stays at rest up to the tiny precursor that SPH's
//!   numerical dispersion sends ahead of the front.
//!
//! [`Trim`] says what to leave out; [`SimulationBuilder::trim`](crate::SimulationBuilder::trim)
//! applies it when the simulation is built, and
//! [`Simulation::original_indices`](crate::Simulation::original_indices) maps the kept
//! particles back to the input.

use crate::error::{Error, Result};
use crate::neighbor::{CellList, Domain, NeighborList, NeighborSearch};
use crate::particles::{Particles, Role};
use crate::scalar::{norm_squared, Real};

/// What a scene leaves out. Both rules are off in [`Trim::none`].
///
/// ```
/// use sph_acoustics::Trim;
/// // The paper's pipe: c0 = 340 m/s, t_end = 0.1 s, h = 0.13 m.
/// let trim = Trim::wave(340.0_f64, 0.1, 0.13);
/// assert_eq!(trim.driven_margin, Some(0.26));
/// assert!((trim.reach.unwrap() - (1.25 * 34.0 + 20.0 * 0.13)).abs() < 1e-12);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Trim<T> {
    /// Leave out driven particles farther than `search radius + driven_margin` (m) from
    /// every kept fluid particle. The margin must cover how far a driven particle can
    /// move relative to the fluid during the run.
    pub driven_margin: Option<T>,
    /// Leave out particles (of either role) farther than `reach` (m) from every driven
    /// particle. Valid for scenes whose fluid starts at rest and is excited only by the
    /// driven particles: `reach` must exceed the distance the wave travels by the end
    /// time by a margin that covers the numerical precursor. Ignored when the scene has
    /// no driven particle.
    pub reach: Option<T>,
    /// The latest end time (s) the trimmed scene is valid for: the time the `reach`
    /// rule was sized for. [`Simulation::run`](crate::Simulation::run) refuses to run a
    /// scene trimmed by `reach` past it, since the wave would then meet the cut.
    /// `None`: no limit (only sound with `reach: None`).
    pub valid_until: Option<T>,
}

impl<T: Real> Trim<T> {
    /// Keep everything.
    pub fn none() -> Self {
        Self {
            driven_margin: None,
            reach: None,
            valid_until: None,
        }
    }

    /// The rules for a wave of speed `c0` (m/s) run to `t_end` (s) with smoothing length
    /// `h` (m): driven particles within `2 h` beyond the search radius of the fluid are
    /// kept, and particles within `1.25 c0 t_end + 20 h` of a driven particle.
    ///
    /// The reach margin (a quarter of the distance travelled plus twenty smoothing
    /// lengths) is empirical: in the paper's base case the precursor has fallen to
    /// `1e-10` of the amplitude 6 m (0.18 `c0 t_end`) ahead of the front and to `1e-23`
    /// at this margin; the crate's tests check that trimmed and full pipes agree to
    /// `1e-10` of the amplitude.
    pub fn wave(c0: T, t_end: T, h: T) -> Self {
        Self {
            driven_margin: Some(T::of(2.0) * h),
            reach: Some(T::of(1.25) * c0 * t_end + T::of(20.0) * h),
            valid_until: Some(t_end),
        }
    }

    /// Applies the rules to `particles` with interaction radius `radius` (m, support
    /// plus skin) and separations from `domain`. Returns the kept particles and, for
    /// each, its index in the input.
    ///
    /// Costs `O(N N_driven)` for the reach rule and one cell-list search for the driven
    /// rule.
    pub fn apply<const D: usize, B: Domain<T, D>>(
        &self,
        particles: Particles<T, D>,
        radius: T,
        domain: &B,
    ) -> Result<(Particles<T, D>, Vec<usize>)> {
        for (name, value) in [
            ("driven_margin", self.driven_margin),
            ("reach", self.reach),
            ("valid_until", self.valid_until),
        ] {
            if let Some(v) = value {
                if !(v.is_finite() && v >= T::zero()) {
                    return Err(Error::InvalidParameter {
                        name,
                        value: v.as_f64(),
                        reason: "must be finite and >= 0",
                    });
                }
            }
        }
        let n = particles.len();
        let role = particles.role();
        let x = particles.x();
        let mut keep = vec![true; n];
        let driven: Vec<usize> = (0..n).filter(|&i| role[i] == Role::Driven).collect();
        if let (Some(reach), false) = (self.reach, driven.is_empty()) {
            let reach_squared = reach * reach;
            for (i, keep_i) in keep.iter_mut().enumerate() {
                if role[i] == Role::Driven {
                    continue;
                }
                *keep_i = driven
                    .iter()
                    .any(|&d| norm_squared(&domain.xij(&x[i], &x[d])) <= reach_squared);
            }
        }
        if let Some(margin) = self.driven_margin {
            let mut list = NeighborList::new();
            CellList::new().find_in(domain, x, radius + margin, &mut list);
            for &d in &driven {
                keep[d] = list
                    .neighbors(d)
                    .iter()
                    .any(|&j| keep[j as usize] && role[j as usize] == Role::Fluid);
            }
        }
        let kept: Vec<usize> = (0..n).filter(|&i| keep[i]).collect();
        if kept.len() == n {
            return Ok((particles, kept));
        }
        let trimmed = particles.select(&kept)?;
        if trimmed.fluid_count() == 0 {
            return Err(Error::EmptyDomain {
                what: "trimming left no fluid particle",
            });
        }
        Ok((trimmed, kept))
    }
}
