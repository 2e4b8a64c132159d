//! The frequency, amplitude and phase of a tone in a sampled signal, by least squares:
//! how the Doppler examples measure frequencies to better than 0.1%.

use crate::error::{Error, Result};

/// The most frequencies [`fit_tone`]'s scan tries (each costs a pass over the samples).
pub const MAX_SCAN_STEPS: f64 = 1e5;

/// The best fit `s(t) ~ A sin(2 pi f t + phi) + c` of a signal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ToneFit {
    /// Frequency `f` (Hz).
    pub frequency: f64,
    /// Amplitude `A` (the signal's unit), at least 0.
    pub amplitude: f64,
    /// Phase `phi` (rad) at `t = 0`.
    pub phase: f64,
    /// Constant offset `c`.
    pub offset: f64,
    /// Root-mean-square residual over the amplitude: 0 for a pure tone.
    pub residual: f64,
}

/// For a fixed angular frequency, the least-squares `(a, b, c)` of `a sin + b cos + c`
/// and the residual sum of squares.
fn linear_fit(times: &[f64], values: &[f64], omega: f64) -> ([f64; 3], f64) {
    let mut m = [[0.0f64; 3]; 3];
    let mut r = [0.0f64; 3];
    for (&t, &v) in times.iter().zip(values) {
        let (s, c) = (omega * t).sin_cos();
        let basis = [s, c, 1.0];
        for i in 0..3 {
            r[i] += basis[i] * v;
            for j in 0..3 {
                m[i][j] += basis[i] * basis[j];
            }
        }
    }
    let coefficients = solve3(m, r).unwrap_or([0.0; 3]);
    let mut rss = 0.0;
    for (&t, &v) in times.iter().zip(values) {
        let (s, c) = (omega * t).sin_cos();
        let e = v - coefficients[0] * s - coefficients[1] * c - coefficients[2];
        rss += e * e;
    }
    (coefficients, rss)
}

/// Solves `m x = r` for a symmetric 3x3 `m` by Cramer's rule (`None` if singular).
fn solve3(m: [[f64; 3]; 3], r: [f64; 3]) -> Option<[f64; 3]> {
    let det = |a: [[f64; 3]; 3]| {
        a[0][0] * (a[1][1] * a[2][2] - a[1][2] * a[2][1])
            - a[0][1] * (a[1][0] * a[2][2] - a[1][2] * a[2][0])
            + a[0][2] * (a[1][0] * a[2][1] - a[1][1] * a[2][0])
    };
    let d = det(m);
    let scale = m[0][0].abs() * m[1][1].abs() * m[2][2].abs();
    if d.is_nan() || d.abs() <= 1e-14 * scale {
        return None;
    }
    let mut x = [0.0; 3];
    for (k, xk) in x.iter_mut().enumerate() {
        let mut a = m;
        for i in 0..3 {
            a[i][k] = r[i];
        }
        *xk = det(a) / d;
    }
    Some(x)
}

/// Fits one tone to the samples `values` at `times` (s) with its frequency searched in
/// `[f_min, f_max]` (Hz): a scan of the residual at steps of an eighth of the window's
/// resolution `1 / (t_last - t_first)`, then a golden-section refinement around the best
/// step. The window must hold at least two periods of `f_min` and four samples per
/// period of `f_max`, and the scan at most [`MAX_SCAN_STEPS`] frequencies (its cost is
/// that times the samples). The times may come in any order.
///
/// For a clean tone over `N` periods the frequency error is far below `1 / N` of the
/// resolution: a pure sine is recovered to round-off, and noise of relative rms `e` moves
/// the frequency by about `e / (N sqrt(samples))`.
///
/// ```
/// use sph_acoustics::fit_tone;
/// let times: Vec<f64> = (0..2000).map(|i| i as f64 * 1e-4).collect();
/// let values: Vec<f64> = times.iter().map(|t| 0.3 + 2.0 * (2.0 * std::f64::consts::PI * 123.4 * t + 0.5).sin()).collect();
/// let fit = fit_tone(&times, &values, 50.0, 400.0).unwrap();
/// assert!((fit.frequency - 123.4).abs() < 1e-6 * 123.4);
/// assert!((fit.amplitude - 2.0).abs() < 1e-6 && (fit.offset - 0.3).abs() < 1e-6);
/// assert!((fit.phase - 0.5).abs() < 1e-6);
/// ```
pub fn fit_tone(times: &[f64], values: &[f64], f_min: f64, f_max: f64) -> Result<ToneFit> {
    if times.len() != values.len() {
        return Err(Error::InvalidParameter {
            name: "values",
            value: values.len() as f64,
            reason: "must have one value per time",
        });
    }
    if times.iter().chain(values).any(|v| !v.is_finite()) {
        return Err(Error::InvalidParameter {
            name: "values",
            value: f64::NAN,
            reason: "times and values must be finite",
        });
    }
    if !(f_min > 0.0 && f_max > f_min && f_max.is_finite()) {
        return Err(Error::InvalidParameter {
            name: "f_max",
            value: f_max,
            reason: "the search range must be 0 < f_min < f_max, finite",
        });
    }
    // The times in any order.
    let first = times.iter().copied().fold(f64::INFINITY, f64::min);
    let last = times.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let window = last - first;
    if window * f_min < 2.0 {
        return Err(Error::InvalidParameter {
            name: "window",
            value: window,
            reason: "the samples must span at least two periods of the lowest frequency",
        });
    }
    if !window.is_finite() || (times.len() as f64) < 4.0 * f_max * window {
        return Err(Error::InvalidParameter {
            name: "samples",
            value: times.len() as f64,
            reason: "need at least four samples per period of the highest frequency",
        });
    }
    // Centre the times, so that the phase reference is well conditioned.
    let centre = 0.5 * (first + last);
    let tau: Vec<f64> = times.iter().map(|t| t - centre).collect();
    let two_pi = 2.0 * core::f64::consts::PI;
    let rss = |f: f64| linear_fit(&tau, values, two_pi * f).1;
    let step = 1.0 / (8.0 * window);
    let steps = ((f_max - f_min) / step).ceil();
    if steps > MAX_SCAN_STEPS {
        return Err(Error::InvalidParameter {
            name: "f_max",
            value: f_max,
            reason: "the search range spans more than MAX_SCAN_STEPS = 1e5 steps of an \
                     eighth of the window's resolution: narrow it",
        });
    }
    let steps = steps as usize;
    let (mut best_f, mut best_rss) = (f_min, f64::INFINITY);
    for k in 0..=steps {
        let f = (f_min + k as f64 * step).min(f_max);
        let r = rss(f);
        if r < best_rss {
            (best_f, best_rss) = (f, r);
        }
    }
    let (mut a, mut b) = ((best_f - step).max(f_min), (best_f + step).min(f_max));
    let golden = 0.5 * (5f64.sqrt() - 1.0);
    let (mut c, mut d) = (b - golden * (b - a), a + golden * (b - a));
    let (mut rc, mut rd) = (rss(c), rss(d));
    for _ in 0..80 {
        if rc < rd {
            (b, d, rd) = (d, c, rc);
            c = b - golden * (b - a);
            rc = rss(c);
        } else {
            (a, c, rc) = (c, d, rd);
            d = a + golden * (b - a);
            rd = rss(d);
        }
        if b - a < 1e-13 * b {
            break;
        }
    }
    let frequency = 0.5 * (a + b);
    let omega = two_pi * frequency;
    let ([sin, cos, offset], rss) = linear_fit(&tau, values, omega);
    let amplitude = sin.hypot(cos);
    // a sin(w tau) + b cos(w tau) = A sin(w tau + psi), psi = atan2(b, a); tau = t - centre.
    let phase = (cos.atan2(sin) - omega * centre).rem_euclid(two_pi);
    let phase = if phase > core::f64::consts::PI {
        phase - two_pi
    } else {
        phase
    };
    let residual = (rss / times.len() as f64).sqrt() / amplitude.max(f64::MIN_POSITIVE);
    Ok(ToneFit {
        frequency,
        amplitude,
        phase,
        offset,
        residual,
    })
}
