//! Error norms of a numerical pressure field against an exact one.

/// Errors of a pressure field against an exact solution, all dimensionless (relative to
/// the amplitude `pA`):
///
/// - `eps_wave`: the paper's eq (15), $\varepsilon = \sqrt{\sum_j (p_j - p(x_j))^2} / (N p_A)$,
///   with the sum and `N` over the particles the wave has reached (`n_wave`). This is the
///   reading that reproduces the paper's numbers.
/// - `eps_domain`: eq (15) with the sum and `N` over the whole propagation region
///   (`n_domain`), about 0.55 times `eps_wave` in the paper's base case.
/// - `rms`: $\sqrt{\sum_j (p_j - p(x_j))^2 / N} / p_A$ over the reached region: unlike
///   eq (15) it does not shrink when particles are added.
/// - `max`: $\max_j |p_j - p(x_j)| / p_A$ over the whole propagation region.
///
/// Note that eq (15) is not an RMS: it falls like $1/\sqrt N$ from adding particles alone.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ErrorNorms {
    /// Eq (15) over the region the wave has reached.
    pub eps_wave: f64,
    /// Eq (15) over the whole propagation region.
    pub eps_domain: f64,
    /// RMS error over the region the wave has reached.
    pub rms: f64,
    /// Largest error over the whole propagation region.
    pub max: f64,
    /// Particles in the reached region.
    pub n_wave: usize,
    /// Particles in the whole propagation region.
    pub n_domain: usize,
}

impl ErrorNorms {
    /// Computes the norms from samples `(in_wave, p_numerical, p_exact)` (Pa), one per
    /// particle of the propagation region, and the amplitude `pA` (Pa). `in_wave` marks
    /// the samples the wave has reached.
    ///
    /// ```
    /// use sph_acoustics::ErrorNorms;
    /// let samples = [(true, 1.0, 1.1), (true, -1.0, -1.0), (false, 0.05, 0.0)];
    /// let e = ErrorNorms::from_samples(samples, 1.0);
    /// assert_eq!((e.n_wave, e.n_domain), (2, 3));
    /// assert!((e.eps_wave - 0.1_f64 / 2.0).abs() < 1e-12);
    /// assert!((e.max - 0.1).abs() < 1e-12);
    /// ```
    pub fn from_samples<I: IntoIterator<Item = (bool, f64, f64)>>(
        samples: I,
        amplitude: f64,
    ) -> Self {
        let (mut sum_wave, mut sum_domain, mut max) = (0.0_f64, 0.0_f64, 0.0_f64);
        let (mut n_wave, mut n_domain) = (0usize, 0usize);
        for (in_wave, numerical, exact) in samples {
            let e = numerical - exact;
            sum_domain += e * e;
            n_domain += 1;
            max = max.max(e.abs());
            if in_wave {
                sum_wave += e * e;
                n_wave += 1;
            }
        }
        let a = amplitude.abs();
        let eq15 = |sum: f64, n: usize| {
            if n == 0 {
                f64::NAN
            } else {
                sum.sqrt() / (n as f64 * a)
            }
        };
        Self {
            eps_wave: eq15(sum_wave, n_wave),
            eps_domain: eq15(sum_domain, n_domain),
            rms: if n_wave == 0 {
                f64::NAN
            } else {
                (sum_wave / n_wave as f64).sqrt() / a
            },
            max: max / a,
            n_wave,
            n_domain,
        }
    }
}
