//! Linear acoustics with the kernel gradient correction (first-order consistent SPH).

use super::linear_acoustics::dot_nonzero;
use super::{AcousticEquations, LinearAcoustics, Linearisation};
use crate::engine::{Continuity, Momentum, Pair, PairEquation, ParticleState};
use crate::error::Result;
use crate::scalar::{sub, Real};

/// Linearised acoustics with the kernel gradient correction (Bonet & Lok 1999; the
/// gradient part of CSPM, Chen et al. 1999): every kernel gradient of row `i` is
/// replaced by $\tilde\nabla_i W_{ij} = M_i^{-1} \nabla_i W_{ij}$ with the
/// renormalisation matrix
///
/// $$ M_i = \sum_j V_j\, (\mathbf x_j - \mathbf x_i) \otimes \nabla_i W_{ij}, \qquad V_j = m_j / \rho_j , $$
///
/// and the rates use the difference forms
///
/// $$ \frac{d\,\delta\rho_i}{dt} = \rho_i \sum_j V_j\, \mathbf u_{ij}\cdot\tilde\nabla_i W_{ij}, \qquad
///    \frac{d\mathbf u_i}{dt} = -\frac{1}{\rho_i} \sum_j V_j\, (p_j - p_i)\, \tilde\nabla_i W_{ij}, $$
///
/// which are exact for linear fields on any particle arrangement (first-order
/// consistency). The engine runs it in one pair loop per rate: each row sums its
/// uncorrected terms and `M_i` together (the corrected terms are linear in
/// $\nabla_i W_{ij}$, so $M_i^{-1}$ applies to the row's sum), and the finish inverts
/// `M_i`. On a uniform lattice this removes the lattice wave-speed error of
/// standard SPH at non-integer `h/dx` and makes the error of smooth waves fall like
/// `dx^2`; near truncated supports (free ends, the edge of a source region) it restores
/// the gradient that standard SPH underestimates. The price: `M_i` is summed for every
/// row at every evaluation (a `D x D` sum beside the rate's own),
/// and momentum is no longer conserved exactly (the difference form is not
/// antisymmetric in each pair). A row whose `M_i` is singular (fewer neighbours than
/// dimensions) falls back to the uncorrected gradient.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CorrectedAcoustics<T> {
    /// The medium, equation of state and density factors (shared with the standard form).
    base: LinearAcoustics<T>,
}

impl<T: Real> CorrectedAcoustics<T> {
    /// Corrected equations with `rho0` (kg/m^D) and `c0` (m/s), both finite and positive,
    /// in the paper's linearisation.
    pub fn new(rho0: T, c0: T) -> Result<Self> {
        Ok(Self {
            base: LinearAcoustics::new(rho0, c0)?,
        })
    }

    /// The same equations with another [`Linearisation`].
    pub fn with_linearisation(mut self, linearisation: Linearisation) -> Self {
        self.base = self.base.with_linearisation(linearisation);
        self
    }

    #[inline(always)]
    fn density(&self, drho: T) -> T {
        self.base.density(drho)
    }
}

pub(crate) fn identity<T: Real, const D: usize>() -> [[T; D]; D] {
    let mut out = [[T::zero(); D]; D];
    for (a, row) in out.iter_mut().enumerate() {
        row[a] = T::one();
    }
    out
}

/// Inverse of a small matrix (D = 1, 2, 3), `None` if singular relative to its scale.
pub(crate) fn invert<T: Real, const D: usize>(m: [[T; D]; D]) -> Option<[[T; D]; D]> {
    let scale = m.iter().flatten().fold(T::zero(), |s, v| s.max(v.abs()));
    if scale.is_nan() || scale <= T::zero() || !scale.is_finite() {
        return None;
    }
    let tiny = T::epsilon() * T::of(1e3);
    let mut out = [[T::zero(); D]; D];
    match D {
        1 => {
            if m[0][0].abs() <= tiny * scale {
                return None;
            }
            out[0][0] = T::one() / m[0][0];
        }
        2 => {
            let det = m[0][0] * m[1][1] - m[0][1] * m[1][0];
            if det.abs() <= tiny * scale * scale {
                return None;
            }
            out[0][0] = m[1][1] / det;
            out[0][1] = -m[0][1] / det;
            out[1][0] = -m[1][0] / det;
            out[1][1] = m[0][0] / det;
        }
        3 => {
            let c = |r: usize, s: usize| {
                let (r1, r2) = ((r + 1) % 3, (r + 2) % 3);
                let (s1, s2) = ((s + 1) % 3, (s + 2) % 3);
                m[r1][s1] * m[r2][s2] - m[r1][s2] * m[r2][s1]
            };
            let det = m[0][0] * c(0, 0) + m[0][1] * c(0, 1) + m[0][2] * c(0, 2);
            if det.abs() <= tiny * scale * scale * scale {
                return None;
            }
            for (a, row) in out.iter_mut().enumerate() {
                for (b, v) in row.iter_mut().enumerate() {
                    *v = c(b, a) / det;
                }
            }
        }
        _ => return None,
    }
    Some(out)
}

#[inline(always)]
pub(crate) fn apply<T: Real, const D: usize>(m: &[[T; D]; D], v: [T; D]) -> [T; D] {
    let mut out = [T::zero(); D];
    for a in 0..D {
        for b in 0..D {
            out[a] = out[a] + m[a][b] * v[b];
        }
    }
    out
}

/// `M_i` and another sum of the same row.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CorrectedSum<T, const D: usize, S> {
    /// $M_i = -\sum_j V_j\, \mathbf x_{ij} \otimes \nabla_i W_{ij}$ (upper triangle; the
    /// matrix is symmetric).
    pub m: [[T; D]; D],
    /// The rate's uncorrected sum.
    pub sum: S,
}

/// Adds $-V\, \mathbf x_{ij} \otimes \nabla_i W_{ij}$ to the upper triangle of `m` (the
/// same for both rows of a pair, each with its partner's volume). A radial kernel's
/// gradient is parallel to $\mathbf x_{ij}$, so `M_i` is symmetric: the lower triangle
/// is filled in by [`symmetric`] when the row is finished.
#[inline(always)]
fn add_correction<T: Real, const D: usize>(m: &mut [[T; D]; D], volume: T, pair: &Pair<T, D>) {
    for (a, row) in m.iter_mut().enumerate() {
        let vx = volume * pair.xij[a];
        for (m, &grad) in row.iter_mut().zip(&pair.grad).skip(a) {
            *m = *m - vx * grad;
        }
    }
}

/// `m` with its lower triangle copied from its upper one.
#[inline(always)]
#[allow(clippy::needless_range_loop)] // index notation: m[a][b] = m[b][a]
fn symmetric<T: Real, const D: usize>(mut m: [[T; D]; D]) -> [[T; D]; D] {
    for a in 1..D {
        for b in 0..a {
            m[a][b] = m[b][a];
        }
    }
    m
}

/// The continuity equation: row `i` sums $T_i = \sum_j V_j\, \mathbf u_{ij} \otimes
/// \nabla_i W_{ij}$ (the same term, with $V_i$, for row `j`), and the rate is
/// $\rho_i \sum_{ab} (M_i^{-1})_{ab} (T_i)_{ab}$.
impl<T: Real, const D: usize> PairEquation<T, D, Continuity> for CorrectedAcoustics<T> {
    /// Velocity (m/s) and volume `m / rho` (m^D).
    type Values = ([T; D], T);
    type Sum = CorrectedSum<T, D, [[T; D]; D]>;
    type Rate = T;

    #[inline(always)]
    fn initialize(&self, particle: &ParticleState<T, D>) -> ([T; D], T) {
        (particle.u, particle.mass / self.density(particle.drho))
    }

    #[inline(always)]
    fn empty_sum(&self) -> Self::Sum {
        CorrectedSum {
            m: [[T::zero(); D]; D],
            sum: [[T::zero(); D]; D],
        }
    }

    #[inline(always)]
    fn pair(
        &self,
        pair: &Pair<T, D>,
        a: &([T; D], T),
        b: &([T; D], T),
        sum_i: &mut Self::Sum,
        sum_j: &mut Self::Sum,
    ) {
        add_correction(&mut sum_i.m, b.1, pair);
        add_correction(&mut sum_j.m, a.1, pair);
        let uij = sub(&a.0, &b.0);
        for ((row_i, row_j), &u) in sum_i.sum.iter_mut().zip(sum_j.sum.iter_mut()).zip(&uij) {
            let (ui, uj) = (b.1 * u, a.1 * u);
            for ((ti, tj), &grad) in row_i.iter_mut().zip(row_j.iter_mut()).zip(&pair.grad) {
                *ti = *ti + ui * grad;
                *tj = *tj + uj * grad;
            }
        }
    }

    #[inline(always)]
    fn finish(&self, particle: &ParticleState<T, D>, sum: Self::Sum) -> T {
        let m_inv = invert(symmetric(sum.m)).unwrap_or_else(identity);
        let mut trace = T::zero();
        for (m_row, t_row) in m_inv.iter().zip(&sum.sum) {
            trace = trace + dot_nonzero(m_row, t_row);
        }
        self.density(particle.drho) * trace
    }
}

/// The momentum equation: row `i` sums $\sum_j V_j (p_j - p_i) \nabla_i W_{ij}$ (row `j`
/// the same term with $V_i$), and the rate is $-M_i^{-1}$ times it over $\rho_i$.
impl<T: Real, const D: usize> PairEquation<T, D, Momentum> for CorrectedAcoustics<T> {
    /// Pressure (Pa) and volume `m / rho` (m^D).
    type Values = (T, T);
    type Sum = CorrectedSum<T, D, [T; D]>;
    type Rate = [T; D];

    #[inline(always)]
    fn initialize(&self, particle: &ParticleState<T, D>) -> (T, T) {
        (
            AcousticEquations::<T, D>::pressure(self, particle.drho),
            particle.mass / self.density(particle.drho),
        )
    }

    #[inline(always)]
    fn empty_sum(&self) -> Self::Sum {
        CorrectedSum {
            m: [[T::zero(); D]; D],
            sum: [T::zero(); D],
        }
    }

    #[inline(always)]
    fn pair(
        &self,
        pair: &Pair<T, D>,
        a: &(T, T),
        b: &(T, T),
        sum_i: &mut Self::Sum,
        sum_j: &mut Self::Sum,
    ) {
        add_correction(&mut sum_i.m, b.1, pair);
        add_correction(&mut sum_j.m, a.1, pair);
        let dp = b.0 - a.0;
        let (fi, fj) = (b.1 * dp, a.1 * dp);
        for k in 0..D {
            sum_i.sum[k] = sum_i.sum[k] + fi * pair.grad[k];
            sum_j.sum[k] = sum_j.sum[k] + fj * pair.grad[k];
        }
    }

    #[inline(always)]
    fn finish(&self, particle: &ParticleState<T, D>, sum: Self::Sum) -> [T; D] {
        let m_inv = invert(symmetric(sum.m)).unwrap_or_else(identity);
        let corrected = apply(&m_inv, sum.sum);
        let inv_rho = T::one() / self.density(particle.drho);
        corrected.map(|v| -v * inv_rho)
    }
}

impl<T: Real, const D: usize> AcousticEquations<T, D> for CorrectedAcoustics<T> {
    #[inline(always)]
    fn pressure(&self, drho: T) -> T {
        AcousticEquations::<T, D>::pressure(&self.base, drho)
    }

    fn advects(&self) -> bool {
        AcousticEquations::<T, D>::advects(&self.base)
    }

    fn density_rate_reads(&self) -> super::HaloFields {
        AcousticEquations::<T, D>::density_rate_reads(&self.base)
    }

    fn velocity_rate_reads(&self) -> super::HaloFields {
        AcousticEquations::<T, D>::velocity_rate_reads(&self.base)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    #[allow(clippy::needless_range_loop)] // index notation is clearer for M M^-1 = I
    fn inverse_of_small_matrices() {
        let m2: [[f64; 2]; 2] = [[2.0, 1.0], [1.0, 3.0]];
        let i2 = invert(m2).unwrap();
        for (a, row) in m2.iter().enumerate() {
            for b in 0..2 {
                let v: f64 = (0..2).map(|k| row[k] * i2[k][b]).sum();
                assert!((v - if a == b { 1.0 } else { 0.0 }).abs() < 1e-15);
            }
        }
        let m3: [[f64; 3]; 3] = [[4.0, 1.0, 0.5], [1.0, 3.0, 0.2], [0.5, 0.2, 2.0]];
        let i3 = invert(m3).unwrap();
        for (a, row) in m3.iter().enumerate() {
            for b in 0..3 {
                let v: f64 = (0..3).map(|k| row[k] * i3[k][b]).sum();
                assert!((v - if a == b { 1.0 } else { 0.0 }).abs() < 1e-14);
            }
        }
        assert!(invert([[0.0f64]]).is_none());
        assert!(invert([[1.0f64, 2.0], [2.0, 4.0]]).is_none());
    }
}
