//! Half neighbour lists with the kernel gradient of every pair: what the rate loops read.

use super::{Domain, NeighborList};
use crate::kernel::Kernel;
use crate::particles::Role;
use crate::scalar::{dot, Real};

/// Every interacting pair once (`j > i`, compressed rows), with the kernel gradient
/// $\nabla_i W_{ij}$ at the positions it was last updated for.
///
/// Built from a full [`NeighborList`]; a pair is kept when at least one of its particles
/// is [`Role::Fluid`] (two driven particles never need each other's rates). Because the
/// gradient is antisymmetric, $\nabla_j W_{ji} = -\nabla_i W_{ij}$, a symmetric
/// formulation evaluates each pair once and adds its contribution to both rows. The
/// gradients are updated once per change of positions and then serve every rate
/// evaluation at those positions (for the leap-frog: the velocity rate at the end of a
/// step and the density rate at the start of the next).
///
/// Memory: 4 bytes of index and `D` scalars of gradient per pair.
///
/// ```
/// use sph_acoustics::*;
///
/// let x = [[0.0_f64], [0.1], [0.2]];
/// let role = [Role::Driven, Role::Fluid, Role::Driven];
/// let mut full = NeighborList::new();
/// AllPairs.find(&x, 0.25, &mut full);
/// let mut pairs = PairList::<f64, 1>::new();
/// pairs.build(&full, &role);
/// // (0, 2) joins two driven particles and is left out.
/// assert_eq!(pairs.row(0).0, &[1]);
/// assert_eq!(pairs.row(1).0, &[2]);
/// assert_eq!(pairs.pair_count(), 2);
/// pairs.update_gradients(&CubicSpline, 0.1, &Open, &x);
/// let g = pairs.row(0).1[0];
/// // W falls with distance, so grad_0 W_01 = (x_0 - x_1)/r dW/dr points towards particle 1.
/// assert!(g[0] > 0.0);
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct PairList<T, const D: usize> {
    offsets: Vec<usize>,
    indices: Vec<u32>,
    gradients: Vec<[T; D]>,
    fluid_entries: u64,
}

impl<T: Real, const D: usize> Default for PairList<T, D> {
    fn default() -> Self {
        Self::new()
    }
}

impl<T: Real, const D: usize> PairList<T, D> {
    /// An empty list.
    pub fn new() -> Self {
        Self {
            offsets: vec![0],
            indices: Vec::new(),
            gradients: Vec::new(),
            fluid_entries: 0,
        }
    }

    /// Rebuilds the half rows from a full list and the particle roles, keeping memory.
    /// The gradients are zero until [`update_gradients`](Self::update_gradients).
    ///
    /// # Panics
    /// If `role` is shorter than the list.
    pub fn build(&mut self, full: &NeighborList, role: &[Role]) {
        let n = full.len();
        self.offsets.clear();
        self.offsets.push(0);
        self.indices.clear();
        self.fluid_entries = 0;
        for i in 0..n {
            let row = full.neighbors(i);
            let fluid_i = role[i] == Role::Fluid;
            if fluid_i {
                self.fluid_entries += row.len() as u64;
            }
            // Rows are ascending: the half row is a suffix.
            let start = row.partition_point(|&j| (j as usize) <= i);
            for &j in &row[start..] {
                if fluid_i || role[j as usize] == Role::Fluid {
                    self.indices.push(j);
                }
            }
            self.offsets.push(self.indices.len());
        }
        self.gradients.clear();
        self.gradients.resize(self.indices.len(), [T::zero(); D]);
    }

    /// Evaluates $\nabla_i W_{ij}$ of every pair at positions `x` (m), with separations
    /// from `domain`. In 1D the gradient is `sign(xij) dW/dr`, the same value as
    /// [`Kernel::gradient`] without its division by `rij`.
    pub fn update_gradients<K, B>(&mut self, kernel: &K, h: T, domain: &B, x: &[[T; D]])
    where
        K: Kernel<T, D>,
        B: Domain<T, D>,
    {
        for i in 0..self.len() {
            let (start, end) = (self.offsets[i], self.offsets[i + 1]);
            let xi = x[i];
            for (&j, grad) in self.indices[start..end]
                .iter()
                .zip(&mut self.gradients[start..end])
            {
                let xij = domain.xij(&xi, &x[j as usize]);
                *grad = gradient(kernel, xij, h);
            }
        }
    }

    /// Number of rows (particles).
    pub fn len(&self) -> usize {
        self.offsets.len() - 1
    }

    /// `true` when the list has no rows.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The half row of particle `i`: neighbours `j > i` and the gradients
    /// $\nabla_i W_{ij}$.
    ///
    /// # Panics
    /// If `i >= self.len()`.
    #[inline(always)]
    pub fn row(&self, i: usize) -> (&[u32], &[[T; D]]) {
        let (start, end) = (self.offsets[i], self.offsets[i + 1]);
        (&self.indices[start..end], &self.gradients[start..end])
    }

    /// Number of pairs (each once).
    pub fn pair_count(&self) -> usize {
        self.indices.len()
    }

    /// Entries of the full list in the rows of fluid particles: the pair interactions
    /// one evaluation of a rate counts (a pair of two fluid particles counts twice, as it
    /// updates two rows).
    pub fn fluid_entries(&self) -> u64 {
        self.fluid_entries
    }

    /// Row offsets (`len() + 1` entries).
    pub fn offsets(&self) -> &[usize] {
        &self.offsets
    }

    /// Neighbour indices, row after row.
    pub fn indices(&self) -> &[u32] {
        &self.indices
    }

    /// Gradients, in the order of [`indices`](Self::indices).
    pub fn gradients(&self) -> &[[T; D]] {
        &self.gradients
    }
}

/// $\nabla_i W_{ij}$ from the separation `xij`.
#[inline(always)]
fn gradient<T: Real, const D: usize, K: Kernel<T, D>>(kernel: &K, xij: [T; D], h: T) -> [T; D] {
    if D == 1 {
        // sqrt(x^2) == |x| exactly in IEEE arithmetic; the 1D gradient needs no division.
        let r = xij[0].abs();
        let dwdr = kernel.dw_dr(r, h);
        let mut g = [T::zero(); D];
        g[0] = if xij[0] > T::zero() {
            dwdr
        } else if xij[0] < T::zero() {
            -dwdr
        } else {
            T::zero()
        };
        g
    } else {
        let rij = dot(&xij, &xij).sqrt();
        kernel.gradient(xij, rij, h)
    }
}
