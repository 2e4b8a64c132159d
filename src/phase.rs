//! Following the phase of a wave through its wrapped samples, for phase-speed
//! measurements.

use core::f64::consts::TAU;

/// A phase (rad) followed through wrapped samples: each sample's change from the last,
/// taken in `[-pi, pi]`, is added to the total, so the total unwraps however far the
/// phase drifts, provided it moves by less than `pi` between samples. It starts at 0.
///
/// ```
/// use sph_acoustics::UnwrappedPhase;
/// let mut phase = UnwrappedPhase::new();
/// for step in 1..=100 {
///     let exact: f64 = 0.5 * step as f64; // rad, 0.5 rad per sample
///     phase.push(exact.sin().atan2(exact.cos())); // wrapped to [-pi, pi]
/// }
/// assert!((phase.total() - 50.0).abs() < 1e-12);
/// ```
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct UnwrappedPhase {
    total: f64,
    last: f64,
}

impl UnwrappedPhase {
    /// A phase at 0.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds the sample `wrapped` (rad, any branch) and returns the unwrapped total.
    pub fn push(&mut self, wrapped: f64) -> f64 {
        let mut delta = wrapped - self.last;
        delta -= (delta / TAU).round() * TAU;
        self.total += delta;
        self.last = wrapped;
        self.total
    }

    /// The unwrapped phase so far (rad).
    pub fn total(&self) -> f64 {
        self.total
    }
}

#[cfg(test)]
mod tests {
    use super::UnwrappedPhase;

    #[test]
    fn unwraps_backwards_and_across_many_turns() {
        let mut phase = UnwrappedPhase::new();
        for step in 1..=1000 {
            let exact = -2.9 * step as f64;
            phase.push(exact.sin().atan2(exact.cos()));
        }
        assert!((phase.total() + 2900.0).abs() < 1e-9, "{}", phase.total());
    }
}
