//! What equations that precompute per-particle geometry read: the correction matrices
//! of a kernel gradient correction, computed once for fixed particles and again after
//! every move.

use crate::kernel::Kernel;
use crate::neighbor::{Domain, NeighborList};
use crate::particles::Particles;
use crate::scalar::Real;

/// Partners that are not particles (mirror images), as the geometry pass sees them.
///
/// [`MirrorWalls`](crate::MirrorWalls) implements it, so that an equation that sums over
/// neighbours when the geometry changes (a correction matrix) sees the same images as
/// its rates do.
pub trait ImagePartners<T: Real, const D: usize>: Sync {
    /// Calls `image(j, x_image)` for every image within `support` (m) of particle `i`:
    /// `j` is the particle the image is of, `x_image` its position (m).
    fn for_each_image(
        &self,
        i: usize,
        particles: &Particles<T, D>,
        neighbors: &NeighborList,
        support: T,
        image: &mut dyn FnMut(usize, [T; D]),
    );
}

/// What [`AcousticEquations::update_geometry`](crate::AcousticEquations::update_geometry)
/// reads: the kernel and `h` (m), the domain, the particles, the full neighbour list (a
/// superset of the pairs within the support) and the mirror images, if any.
pub struct GeometryContext<'a, T: Real, const D: usize, K, B> {
    /// The kernel.
    pub kernel: &'a K,
    /// Smoothing length (m).
    pub h: T,
    /// The domain that measures separations (minimum image in a periodic box).
    pub domain: &'a B,
    /// The particles, driven ones included, at their current positions.
    pub particles: &'a Particles<T, D>,
    /// Every particle's neighbours, both directions.
    pub neighbors: &'a NeighborList,
    /// The images of a wrapper such as [`MirrorWalls`](crate::MirrorWalls), `None` in
    /// open space.
    pub images: Option<&'a dyn ImagePartners<T, D>>,
}

impl<T: Real, const D: usize, K, B> core::fmt::Debug for GeometryContext<'_, T, D, K, B> {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("GeometryContext")
            .field("particles", &self.particles.len())
            .field("images", &self.images.is_some())
            .finish()
    }
}

impl<T: Real, const D: usize, K: Kernel<T, D>, B: Domain<T, D>> GeometryContext<'_, T, D, K, B> {
    /// Calls `partner(j, xij, grad)` for every partner of particle `i` within the
    /// kernel support: its neighbours (`xij = x_i - x_j` measured in the domain) and
    /// then its images, with $\nabla_i W$ at that separation.
    #[inline]
    pub fn for_each_partner(&self, i: usize, mut partner: impl FnMut(usize, [T; D], [T; D])) {
        let x = self.particles.x();
        let support = self.kernel.support_radius(self.h);
        let support_squared = support * support;
        let mut visit = |j: usize, xij: [T; D]| {
            let r2 = crate::scalar::norm_squared(&xij);
            if r2 < support_squared && r2 > T::zero() {
                partner(j, xij, self.kernel.gradient(xij, r2.sqrt(), self.h));
            }
        };
        for &j in self.neighbors.neighbors(i) {
            let j = j as usize;
            visit(j, self.domain.xij(&x[i], &x[j]));
        }
        if let Some(images) = self.images {
            images.for_each_image(i, self.particles, self.neighbors, support, &mut |j, xj| {
                visit(j, crate::scalar::sub(&x[i], &xj))
            });
        }
    }
}
