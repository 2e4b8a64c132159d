//! Plane walls by mirror images, as a wrapper around pairwise equations.

use super::wall::Wall;
use crate::equations::{AcousticEquations, PairContext, PairState, PairwiseEquations};
use crate::kernel::Kernel;
use crate::neighbor::NeighborList;
use crate::particles::{Particles, Role};
use crate::scalar::{norm_squared, sub, Real};

/// Equations `E` with plane walls: the rates of `E` plus, for every [`Wall`], the pair
/// terms of the mirror images of the particles across it.
///
/// The image of particle `j` across a wall sits at $\mathbf x_j' = \mathbf x_j - 2 d_j \mathbf n$
/// ($d_j$ the distance from the wall, $\mathbf n$ the normal into the fluid) and carries
/// the state of [`Wall::image_state`]. Since
/// $|\mathbf x_i - \mathbf x_j'|^2 = |\mathbf x_i - \mathbf x_j|^2 + 4 d_i d_j \ge |\mathbf x_i - \mathbf x_j|^2$,
/// every image within the kernel support of `i` is the image of a neighbour of `i` or of
/// `i` itself: the existing neighbour list suffices, nothing is stored, and only
/// particles closer to a wall than the kernel support do extra work. With the wall
/// midway between two lattice planes the images complete the kernel support exactly as
/// ghost layers of depth `support` would.
///
/// Limits: each wall is mirrored on its own (single reflections). Two walls closer than
/// two kernel supports (a thin pipe) or meeting at a corner need images of images as
/// well, which are not added: keep walls at least `2 * support` apart and use single
/// walls (1D ends, half-spaces). Particles behind a wall get no image.
///
/// ```
/// use sph_acoustics::*;
///
/// // Two particles next to a rigid wall at x = 0: the images complete the support.
/// let particles = Particles::<f64, 1>::at_rest(vec![[0.05], [0.15]], 0.1, vec![Role::Fluid; 2]).unwrap();
/// let eq = MirrorWalls::new(LinearAcoustics::new(1.0, 340.0).unwrap(), vec![Wall::rigid([0.0], [1.0]).unwrap()]);
/// let mut neighbors = NeighborList::new();
/// AllPairs.find(particles.x(), 0.26, &mut neighbors);
/// let mut rate = vec![0.0; 2];
/// let pairs = eq.density_rate(&CubicSpline, 0.13, &particles, &neighbors, &mut rate);
/// assert_eq!(pairs, 2 + 3); // two direct pairs; images: 0 sees both, 1 sees that of 0
/// assert_eq!(rate, vec![0.0, 0.0]); // fluid at rest stays at rest
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct MirrorWalls<E, T, const D: usize> {
    inner: E,
    walls: Vec<Wall<T, D>>,
}

impl<E, T: Real, const D: usize> MirrorWalls<E, T, D> {
    /// The equations `inner` bounded by `walls` (none: exactly `inner`'s rates).
    pub fn new(inner: E, walls: Vec<Wall<T, D>>) -> Self {
        Self { inner, walls }
    }

    /// The wrapped equations.
    pub fn inner(&self) -> &E {
        &self.inner
    }

    /// The walls.
    pub fn walls(&self) -> &[Wall<T, D>] {
        &self.walls
    }

    /// Calls `visit(i, j, state_i, image_state_j, grad)` for every fluid particle `i`
    /// and every image `j'` within the support of `i`; returns the number of visits.
    #[inline(always)]
    fn for_each_image<K: Kernel<T, D>>(
        &self,
        kernel: &K,
        h: T,
        particles: &Particles<T, D>,
        neighbors: &NeighborList,
        mut visit: impl FnMut(usize, &PairState<T, D>, &PairState<T, D>, &[T; D]),
    ) -> u64 {
        let (x, u, drho, mass, role) = (
            particles.x(),
            particles.u(),
            particles.drho(),
            particles.mass(),
            particles.role(),
        );
        let support = kernel.support_radius(h);
        let support_squared = support * support;
        let mut pairs = 0u64;
        for wall in &self.walls {
            for i in 0..particles.len() {
                if role[i] != Role::Fluid {
                    continue;
                }
                let di = wall.signed_distance(&x[i]);
                if di < T::zero() || di >= support {
                    continue;
                }
                let a = PairState {
                    u: u[i],
                    drho: drho[i],
                    mass: mass[i],
                };
                let row = neighbors.neighbors(i);
                for j in core::iter::once(i).chain(row.iter().map(|&j| j as usize)) {
                    if wall.signed_distance(&x[j]) < T::zero() {
                        continue;
                    }
                    let xij = sub(&x[i], &wall.image_point(&x[j]));
                    let rij_squared = norm_squared(&xij);
                    if rij_squared >= support_squared {
                        continue;
                    }
                    let grad = kernel.gradient(xij, rij_squared.sqrt(), h);
                    let (u_image, drho_image) = wall.image_state(&u[j], drho[j]);
                    let b = PairState {
                        u: u_image,
                        drho: drho_image,
                        mass: mass[j],
                    };
                    visit(i, &a, &b, &grad);
                    pairs += 1;
                }
            }
        }
        pairs
    }
}

impl<E, T, const D: usize> AcousticEquations<T, D> for MirrorWalls<E, T, D>
where
    T: Real,
    E: PairwiseEquations<T, D>,
{
    #[inline(always)]
    fn pressure(&self, drho: T) -> T {
        self.inner.pressure(drho)
    }

    fn advects(&self) -> bool {
        self.inner.advects()
    }

    fn density_rate<K: Kernel<T, D>>(
        &self,
        kernel: &K,
        h: T,
        particles: &Particles<T, D>,
        neighbors: &NeighborList,
        out: &mut [T],
    ) -> u64 {
        let direct = self
            .inner
            .density_rate(kernel, h, particles, neighbors, out);
        if self.walls.is_empty() {
            return direct;
        }
        let inner = &self.inner;
        direct
            + self.for_each_image(kernel, h, particles, neighbors, |i, a, b, grad| {
                out[i] = out[i] + inner.density_pair(a, b, grad);
            })
    }

    fn velocity_rate<K: Kernel<T, D>>(
        &self,
        kernel: &K,
        h: T,
        particles: &Particles<T, D>,
        neighbors: &NeighborList,
        out: &mut [[T; D]],
    ) -> u64 {
        let direct = self
            .inner
            .velocity_rate(kernel, h, particles, neighbors, out);
        if self.walls.is_empty() {
            return direct;
        }
        let inner = &self.inner;
        direct
            + self.for_each_image(kernel, h, particles, neighbors, |i, a, b, grad| {
                let term = inner.velocity_pair(a, b, grad);
                for k in 0..D {
                    out[i][k] = out[i][k] + term[k];
                }
            })
    }

    /// The inner equations' pair-list rates (each pair once, stored gradients) plus the
    /// image terms. Images are placed in open space, so, as for the full-row rates, a
    /// periodic domain is refused (`supports_periodic` stays `false`).
    fn density_rate_pairs<K: Kernel<T, D>>(
        &self,
        context: &PairContext<'_, T, D, K>,
        particles: &Particles<T, D>,
        scratch: &mut Vec<T>,
        out: &mut [T],
    ) -> u64 {
        let direct = self
            .inner
            .density_rate_pairs(context, particles, scratch, out);
        if self.walls.is_empty() {
            return direct;
        }
        let inner = &self.inner;
        direct
            + self.for_each_image(
                context.kernel,
                context.h,
                particles,
                context.neighbors,
                |i, a, b, grad| {
                    out[i] = out[i] + inner.density_pair(a, b, grad);
                },
            )
    }

    /// The velocity rate from the pair list plus the image terms; see
    /// [`density_rate_pairs`](Self::density_rate_pairs).
    fn velocity_rate_pairs<K: Kernel<T, D>>(
        &self,
        context: &PairContext<'_, T, D, K>,
        particles: &Particles<T, D>,
        scratch: &mut Vec<T>,
        out: &mut [[T; D]],
    ) -> u64 {
        let direct = self
            .inner
            .velocity_rate_pairs(context, particles, scratch, out);
        if self.walls.is_empty() {
            return direct;
        }
        let inner = &self.inner;
        direct
            + self.for_each_image(
                context.kernel,
                context.h,
                particles,
                context.neighbors,
                |i, a, b, grad| {
                    let term = inner.velocity_pair(a, b, grad);
                    for k in 0..D {
                        out[i][k] = out[i][k] + term[k];
                    }
                },
            )
    }
}

impl<E, T, const D: usize> PairwiseEquations<T, D> for MirrorWalls<E, T, D>
where
    T: Real,
    E: PairwiseEquations<T, D>,
{
    #[inline(always)]
    fn density_pair(&self, a: &PairState<T, D>, b: &PairState<T, D>, grad: &[T; D]) -> T {
        self.inner.density_pair(a, b, grad)
    }

    #[inline(always)]
    fn velocity_pair(&self, a: &PairState<T, D>, b: &PairState<T, D>, grad: &[T; D]) -> [T; D] {
        self.inner.velocity_pair(a, b, grad)
    }
}
