//! Least-squares power-law fits `y = a x^s` (straight lines on log-log axes).

/// A fitted power law `y = a x^slope`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PowerLaw {
    /// Exponent: the slope on log-log axes.
    pub slope: f64,
    /// Prefactor `a`.
    pub prefactor: f64,
    /// Coefficient of determination of the fit in log space.
    pub r2: f64,
    /// Points used.
    pub n: usize,
}

impl PowerLaw {
    /// Fits `ln y = ln a + s ln x` by least squares over the points with positive,
    /// finite coordinates; `None` with fewer than two such points or one distinct x.
    pub fn fit(points: &[(f64, f64)]) -> Option<Self> {
        let logs: Vec<(f64, f64)> = points
            .iter()
            .filter(|(x, y)| x.is_finite() && y.is_finite() && *x > 0.0 && *y > 0.0)
            .map(|(x, y)| (x.ln(), y.ln()))
            .collect();
        let n = logs.len();
        if n < 2 {
            return None;
        }
        let mx = logs.iter().map(|p| p.0).sum::<f64>() / n as f64;
        let my = logs.iter().map(|p| p.1).sum::<f64>() / n as f64;
        let sxx: f64 = logs.iter().map(|p| (p.0 - mx).powi(2)).sum();
        let sxy: f64 = logs.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum();
        let syy: f64 = logs.iter().map(|p| (p.1 - my).powi(2)).sum();
        if sxx <= 0.0 {
            return None;
        }
        let slope = sxy / sxx;
        let r2 = if syy > 0.0 {
            sxy * sxy / (sxx * syy)
        } else {
            1.0
        };
        Some(Self {
            slope,
            prefactor: (my - slope * mx).exp(),
            r2,
            n,
        })
    }

    /// The fitted value at `x`.
    pub fn at(&self, x: f64) -> f64 {
        self.prefactor * x.powf(self.slope)
    }

    /// The fitted line sampled at the ends of `[x0, x1]` (a straight line on log axes).
    pub fn line(&self, x0: f64, x1: f64) -> Vec<(f64, f64)> {
        vec![(x0, self.at(x0)), (x1, self.at(x1))]
    }
}
