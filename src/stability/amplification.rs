//! Amplification factors of the time integrators on the undamped oscillator.
//!
//! Every mode of the linear acoustic scheme on a lattice (or any closed particle set, see
//! [`operator`](super::operator)) is an undamped oscillator of some angular frequency
//! `omega` (rad/s). A one-step integrator maps the oscillator's state over one step by a
//! matrix whose eigenvalues depend on `theta = omega dt` only; the largest modulus is the
//! amplification factor `|G(theta)|`. A mode is neutrally stable where `|G| = 1` and grows
//! like `|G|^n` over `n` steps where `|G| > 1`.
//!
//! - Kick-drift-kick leap-frog ([`LeapFrog`](crate::LeapFrog)): the step matrix has
//!   trace `2 - theta^2` and determinant 1, so `|G| = 1` for `theta <= 2` and
//!   `|G| = a + sqrt(a^2 - 1)`, `a = theta^2/2 - 1`, beyond.
//! - Predictor-corrector ([`PredictorCorrector`](crate::PredictorCorrector)): on
//!   `y' = i omega y` the state `(y^n, dt F^{n-1/2})` maps by `[[1+z, z/2], [z, z/2]]`,
//!   `z = i theta`, with characteristic polynomial `mu^2 - (1 + 3z/2) mu + z/2`. Its
//!   boundary locus `z(phi) = 2 e^{i phi}(e^{i phi} - 1)/(3 e^{i phi} - 1)` has
//!   `Re z = -4 (1 - cos phi)^2 / (10 - 6 cos phi) <= 0`, touching the imaginary axis only
//!   at `z = 0`: the scheme amplifies every oscillation, `|G| = 1 + theta^4/4 + theta^6/2 + O(theta^8)`.
//!   See `docs/stability.md`.

/// `|G(theta)|` of the kick-drift-kick leap-frog for `theta = omega dt >= 0`.
///
/// ```
/// use sph_acoustics::stability::leap_frog_amplification;
/// assert_eq!(leap_frog_amplification(1.9), 1.0);
/// assert!(leap_frog_amplification(2.1) > 1.8);
/// ```
pub fn leap_frog_amplification(theta: f64) -> f64 {
    let theta = theta.abs();
    if theta <= 2.0 {
        1.0
    } else {
        let a = 0.5 * theta * theta - 1.0;
        a + (a * a - 1.0).sqrt()
    }
}

/// `|G(theta)|` of the Liu & Liu predictor-corrector for `theta = omega dt`: the larger
/// root modulus of `mu^2 - (1 + 3 i theta / 2) mu + i theta / 2 = 0`.
///
/// ```
/// use sph_acoustics::stability::predictor_corrector_amplification;
/// // |G| = 1 + theta^4/4 + theta^6/2 + O(theta^8)
/// let theta = 0.1_f64;
/// let g = predictor_corrector_amplification(theta);
/// let series = 1.0 + theta.powi(4) / 4.0 + theta.powi(6) / 2.0;
/// assert!(g > 1.0 && (g - series).abs() < 1e-3 * (g - 1.0));
/// ```
pub fn predictor_corrector_amplification(theta: f64) -> f64 {
    // mu = (b +- sqrt(b^2 - 4c)) / 2, b = 1 + 1.5 i theta, c = i theta / 2,
    // b^2 - 4c = (1 - 2.25 theta^2) + i theta.
    let (sr, si) = complex_sqrt(1.0 - 2.25 * theta * theta, theta);
    let (br, bi) = (1.0, 1.5 * theta);
    let plus = 0.5 * ((br + sr).hypot(bi + si));
    let minus = 0.5 * ((br - sr).hypot(bi - si));
    plus.max(minus)
}

/// Principal square root of `re + i im`.
fn complex_sqrt(re: f64, im: f64) -> (f64, f64) {
    let modulus = re.hypot(im);
    let r = (0.5 * (modulus + re)).max(0.0).sqrt();
    let i = (0.5 * (modulus - re)).max(0.0).sqrt();
    (r, if im < 0.0 { -i } else { i })
}

/// How much growth of the fastest mode a run may accept: a factor `factor` over `steps`
/// steps, i.e. `ln |G| <= ln(factor) / steps` per step.
///
/// An integrator that is neutrally stable below a threshold (the leap-frog) has a limit
/// that barely depends on the budget; one that amplifies every oscillation (the
/// predictor-corrector) has no hard limit, and its "stable" time step is the one that
/// keeps the growth of the fastest mode within the budget over the run.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GrowthBudget {
    /// Largest acceptable growth of the fastest mode's amplitude over the run (> 1).
    pub factor: f64,
    /// Steps of the run (> 0).
    pub steps: f64,
}

impl Default for GrowthBudget {
    /// A factor 2 over 1000 steps: what the builder assumes when it does not know the
    /// length of the run.
    fn default() -> Self {
        Self {
            factor: 2.0,
            steps: 1000.0,
        }
    }
}

impl GrowthBudget {
    /// A factor 2 over `steps` steps.
    pub fn over_steps(steps: f64) -> Self {
        Self {
            factor: 2.0,
            steps: steps.max(1.0),
        }
    }

    /// Largest acceptable `ln |G|` per step.
    pub fn per_step(&self) -> f64 {
        self.factor.ln() / self.steps
    }

    /// Checks `factor > 1` and `steps > 0`, both finite.
    pub fn validate(&self) -> crate::Result<()> {
        if !(self.factor.is_finite() && self.factor > 1.0) {
            return Err(crate::Error::InvalidParameter {
                name: "growth_budget.factor",
                value: self.factor,
                reason: "must be finite and > 1",
            });
        }
        crate::error::positive("growth_budget.steps", self.steps)
    }
}

/// The largest `theta = omega dt` in `(0, 16]` at which `amplification` stays within the
/// budget, assuming `amplification` does not decrease with `theta` (true of both shipped
/// integrators). Found by bisection to 1e-12.
///
/// ```
/// use sph_acoustics::stability::{stable_omega_dt, leap_frog_amplification, GrowthBudget};
/// let theta = stable_omega_dt(leap_frog_amplification, GrowthBudget::default());
/// assert!((theta - 2.0).abs() < 1e-6);
/// ```
pub fn stable_omega_dt(amplification: impl Fn(f64) -> f64, budget: GrowthBudget) -> f64 {
    let per_step = budget.per_step();
    let ok = |theta: f64| amplification(theta).ln() <= per_step;
    let (mut lo, mut hi) = (0.0_f64, 16.0_f64);
    if ok(hi) {
        return hi;
    }
    while hi - lo > 1e-12 * hi {
        let mid = 0.5 * (lo + hi);
        if ok(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Brute-force spectral radius of the predictor-corrector step matrix.
    fn pc_matrix_radius(theta: f64) -> f64 {
        // Apply the 2x2 complex matrix many times to a vector and measure growth.
        let (mut y, mut g) = ((1.0, 0.0), (0.3, 0.1));
        let z = (0.0, theta);
        let mul = |a: (f64, f64), b: (f64, f64)| (a.0 * b.0 - a.1 * b.1, a.0 * b.1 + a.1 * b.0);
        let n = 4000;
        let mut log_growth = 0.0;
        for _ in 0..n {
            let zy = mul(z, y);
            let zg2 = mul((0.0, theta / 2.0), g);
            let y_new = (y.0 + zy.0 + zg2.0, y.1 + zy.1 + zg2.1);
            let g_new = (zy.0 + zg2.0, zy.1 + zg2.1);
            let norm = (y_new.0.hypot(y_new.1)).hypot(g_new.0.hypot(g_new.1));
            log_growth += norm.ln();
            y = (y_new.0 / norm, y_new.1 / norm);
            g = (g_new.0 / norm, g_new.1 / norm);
        }
        (log_growth / n as f64).exp()
    }

    #[test]
    fn predictor_corrector_amplifies_every_oscillation() {
        for &theta in &[0.05, 0.1, 0.3, 0.5, 1.0, 1.5, 2.0, 3.0] {
            let g = predictor_corrector_amplification(theta);
            assert!(g > 1.0, "theta {theta}: |G| = {g}");
            let brute = pc_matrix_radius(theta);
            assert!(
                (g - brute).abs() < 1e-3 * g,
                "theta {theta}: {g} vs {brute}"
            );
        }
        // Small-theta series 1 + theta^4 / 4.
        let theta = 0.02_f64;
        let excess = predictor_corrector_amplification(theta) - 1.0;
        assert!(
            (excess / (theta.powi(4) / 4.0) - 1.0).abs() < 1e-2,
            "{excess}"
        );
    }

    #[test]
    fn boundary_locus_stays_in_the_left_half_plane() {
        for k in 1..1000 {
            let phi = k as f64 * core::f64::consts::PI / 1000.0;
            let c = phi.cos();
            let re = -4.0 * (1.0 - c).powi(2) / (10.0 - 6.0 * c);
            assert!(re < 0.0);
        }
    }

    #[test]
    fn leap_frog_is_neutral_to_two() {
        assert_eq!(leap_frog_amplification(2.0), 1.0);
        assert!(leap_frog_amplification(2.0 + 1e-6) > 1.0);
        // Budget limits: the leap-frog barely moves, the predictor-corrector depends on it.
        let lf = stable_omega_dt(leap_frog_amplification, GrowthBudget::over_steps(10.0));
        assert!(lf > 2.0 && lf < 2.01, "{lf}");
        let pc = stable_omega_dt(
            predictor_corrector_amplification,
            GrowthBudget::over_steps(1e6),
        );
        // Leading order theta^4 / 4 = ln 2 / steps; the next term is O(theta^2) relative.
        let expected = (4.0 * 2f64.ln() / 1e6).powf(0.25);
        assert!((pc / expected - 1.0).abs() < 5e-3, "{pc} vs {expected}");
    }
}
