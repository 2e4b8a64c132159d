//! Plane walls by mirror images, as a wrapper around pairwise equations.

use super::wall::{Wall, WallMotion};
use crate::engine::{
    Continuity, GeometryContext, ImagePartners, Momentum, Pair, PairEquation, ParticleState,
    RowContext,
};
use crate::equations::AcousticEquations;
use crate::error::{Error, Result};
use crate::kernel::Kernel;
use crate::neighbor::{Domain, NeighborList};
use crate::particles::{Particles, Role};
use crate::scalar::{dot, norm_squared, sub, Real};

/// Equations `E` with plane walls: the rates of `E` plus, for every [`Wall`], the pair
/// terms of the mirror images of the particles across it, added to each row's sum
/// before `E`'s finish ([`PairEquation::add_images`]; for
/// [`CorrectedAcoustics`](crate::CorrectedAcoustics) the images complete the correction
/// matrix too).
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
/// Corners: walls with perpendicular normals (the sides of a rectangle or a box) also
/// give the images across two (in 3D: two or three) of them at once, the image of the
/// image, so that a particle in a corner sees the full support; since the reflections
/// across perpendicular walls commute and
/// $|\mathbf x_i - \mathbf x_j''|^2 = |\mathbf x_i - \mathbf x_j|^2 + 4 d_{ia} d_{ja} + 4 d_{ib} d_{jb}$,
/// the neighbour list still suffices. A 2D box or a 3D room with rigid or soft walls
/// works this way.
///
/// Limits: parallel walls are mirrored one at a time (no repeated reflections), so two
/// parallel walls must be at least two kernel supports apart (not a thin pipe); walls
/// meeting at an angle other than 90 degrees get no corner images. Particles behind a
/// wall get no image.
///
/// ```
/// use sph_acoustics::*;
///
/// // Two particles next to a rigid wall at x = 0: the images complete the support.
/// let particles = Particles::<f64, 1>::at_rest(vec![[0.05], [0.15]], 0.1, vec![Role::Fluid; 2])?;
/// let eq = MirrorWalls::new(LinearAcoustics::new(1.0, 340.0)?, vec![Wall::rigid([0.0], [1.0])?]);
/// let (kernel, h) = (CubicSpline, 0.13);
/// let mut neighbors = NeighborList::new();
/// AllPairs.find(particles.x(), 0.26, &mut neighbors);
/// let mut pairs = PairList::new();
/// pairs.build(&neighbors, particles.role());
/// pairs.update_gradients(&kernel, h, &Open, particles.x());
/// let context = PairContext { kernel: &kernel, h, neighbors: &neighbors, pairs: &pairs };
/// let mut rate = vec![0.0; 2];
/// let terms = PairEngine::new().density_rate(&eq, &context, &particles, &mut rate);
/// assert_eq!(terms, 2 + 3); // two direct pair entries; images: 0 sees both, 1 sees that of 0
/// assert_eq!(rate, vec![0.0, 0.0]); // fluid at rest stays at rest
/// # Ok::<(), sph_acoustics::Error>(())
/// ```
#[derive(Debug, Clone, PartialEq)]
pub struct MirrorWalls<E, T, const D: usize> {
    inner: E,
    walls: Vec<Wall<T, D>>,
    corners: Vec<Vec<usize>>,
    /// Whether some wall moves: then particles behind a wall are masked out.
    moving: bool,
    /// Whether particles crossing a moving wall fade ([`Wall::weight`]): when the
    /// particles are fixed and the wall moves through them. Moving particles follow
    /// the wall and count fully on its fluid side.
    fade: bool,
}

/// Whether two unit normals are perpendicular (to round-off).
pub(crate) fn perpendicular<T: Real, const D: usize>(a: &Wall<T, D>, b: &Wall<T, D>) -> bool {
    dot(&a.normal(), &b.normal()).as_f64().abs() < 1e-9
}

/// Every set of at least two pairwise perpendicular walls (indices in increasing
/// order), grown from `set` by walls after its last member.
fn corner_sets<T: Real, const D: usize>(
    walls: &[Wall<T, D>],
    set: &mut Vec<usize>,
    out: &mut Vec<Vec<usize>>,
) {
    let next = set.last().map_or(0, |&last| last + 1);
    for w in next..walls.len() {
        if set.iter().all(|&v| perpendicular(&walls[v], &walls[w])) {
            set.push(w);
            if set.len() >= 2 {
                out.push(set.clone());
            }
            corner_sets(walls, set, out);
            set.pop();
        }
    }
}

impl<E, T: Real, const D: usize> MirrorWalls<E, T, D> {
    /// The equations `inner` bounded by `walls` (none: exactly `inner`'s rates).
    ///
    /// Walls with perpendicular normals meet at corners (the edges and corners of a
    /// box): for every such set, each particle near all of its walls also gets the
    /// images across all of them (the image of the image; in 3D also the image of that).
    pub fn new(inner: E, walls: Vec<Wall<T, D>>) -> Self
    where
        E: AcousticEquations<T, D>,
    {
        let mut corners = Vec::new();
        corner_sets(&walls, &mut Vec::new(), &mut corners);
        let moving = walls.iter().any(Wall::is_moving);
        let fade = moving && !inner.advects();
        Self {
            inner,
            walls,
            corners,
            moving,
            fade,
        }
    }

    /// The weight (0 to 1) of a particle at `x` (m) in the fluid: the product of the
    /// moving walls' [`Wall::weight`]s, 1 with every wall at rest. A particle of weight
    /// 0 is outside the fluid: it takes part in no pair (the inner equations see it
    /// with no mass) and does not change (zero rates); one of weight `w` counts with
    /// `w` of its mass, as its image does.
    #[inline(always)]
    fn weight(&self, x: &[T; D]) -> T {
        if !self.moving {
            return T::one();
        }
        self.walls.iter().fold(T::one(), |w, wall| {
            if !wall.is_moving() {
                w
            } else if self.fade {
                w * wall.weight(x)
            } else if wall.signed_distance(x) < T::zero() {
                T::zero()
            } else {
                w
            }
        })
    }

    /// The sets of pairwise perpendicular walls whose combined images are added
    /// (indices into [`walls`](Self::walls)).
    pub fn corners(&self) -> &[Vec<usize>] {
        &self.corners
    }

    /// The wrapped equations.
    pub fn inner(&self) -> &E {
        &self.inner
    }

    /// The walls.
    pub fn walls(&self) -> &[Wall<T, D>] {
        &self.walls
    }

    /// Adds to row `i`'s sum the terms of `E`'s rate `R` with every image within the
    /// support of `i` (row `i` only: an image has no rate); returns their number.
    #[inline(always)]
    fn images<R, K: Kernel<T, D>>(
        &self,
        context: &RowContext<'_, T, D, K>,
        i: usize,
        values: &<E as PairEquation<T, D, R>>::Values,
        sum: &mut <E as PairEquation<T, D, R>>::Sum,
    ) -> u64
    where
        E: PairEquation<T, D, R>,
    {
        let particles = context.particles;
        let (x, u, drho, mass) = (
            particles.x(),
            particles.u(),
            particles.drho(),
            particles.mass(),
        );
        let (kernel, h) = (context.kernel, context.h);
        let support = kernel.support_radius(h);
        let support_squared = support * support;
        let mut discard = *sum;
        let mut terms = 0u64;
        let walls = WallImages {
            walls: &self.walls,
            corners: &self.corners,
            fade: self.fade,
        };
        walls.visit(
            i,
            particles,
            context.neighbors,
            support,
            |j, x_image, u_image, drho_image, reflect| {
                let xij = sub(&x[i], &x_image);
                let rij_squared = norm_squared(&xij);
                if rij_squared >= support_squared {
                    return;
                }
                let grad = kernel.gradient(xij, rij_squared.sqrt(), h);
                let mass_j = mass[j] * self.weight(&x[j]);
                let image = PairEquation::<T, D, R>::image_values(
                    &self.inner,
                    &ParticleState {
                        x: x_image,
                        u: u_image,
                        drho: drho_image,
                        mass: mass_j,
                        index: j,
                    },
                    &ParticleState {
                        x: x[j],
                        u: u[j],
                        drho: drho[j],
                        mass: mass_j,
                        index: j,
                    },
                    reflect,
                );
                let pair = Pair { xij, grad };
                PairEquation::<T, D, R>::pair(
                    &self.inner,
                    &pair,
                    values,
                    &image,
                    sum,
                    &mut discard,
                );
                terms += 1;
            },
        );
        terms
    }
}

/// The walls and corner sets of a [`MirrorWalls`], borrowed apart from its inner
/// equations.
struct WallImages<'a, T, const D: usize> {
    walls: &'a [Wall<T, D>],
    corners: &'a [Vec<usize>],
    /// Whether moving walls' crossing particles fade ([`MirrorWalls`]' `fade`).
    fade: bool,
}

impl<T: Real, const D: usize> WallImages<'_, T, D> {
    /// The signed distance (m) from which `wall`'s particles count: half a spacing
    /// behind a moving wall whose crossing particles fade, the plane otherwise.
    #[inline(always)]
    fn depth(&self, wall: &Wall<T, D>) -> T {
        if self.fade {
            wall.fade_depth()
        } else {
            T::zero()
        }
    }

    /// Calls `image(j, x_image, u_image, drho_image, reflect)` for the image of `i` and
    /// of every neighbour of `i` across each wall within `support` of `i`, and across each
    /// corner set `i` is near (images beyond the support included: the caller tests the
    /// distance); `reflect` is the walls' map of velocities.
    #[inline(always)]
    fn visit(
        &self,
        i: usize,
        particles: &Particles<T, D>,
        neighbors: &NeighborList,
        support: T,
        mut image: impl FnMut(usize, [T; D], [T; D], T, &dyn Fn([T; D]) -> [T; D]),
    ) {
        let (x, u, drho) = (particles.x(), particles.u(), particles.drho());
        let row = neighbors.neighbors(i);
        for wall in self.walls {
            // A moving wall's particles count from half a spacing behind it.
            let behind = self.depth(wall);
            let di = wall.signed_distance(&x[i]);
            if di < behind || di >= support {
                continue;
            }
            for j in core::iter::once(i).chain(row.iter().map(|&j| j as usize)) {
                // Weight 0 (at or beyond `behind` for a moving wall): no image.
                let dj = wall.signed_distance(&x[j]);
                let outside = if self.fade && wall.is_moving() {
                    dj <= behind
                } else {
                    dj < behind
                };
                if outside {
                    continue;
                }
                let (u_image, drho_image) = wall.image_state(&u[j], drho[j]);
                let reflect = |v: [T; D]| wall.reflect(&v);
                image(j, wall.image_point(&x[j]), u_image, drho_image, &reflect);
            }
        }
        for corner in self.corners {
            let near = corner.iter().all(|&w| {
                let d = self.walls[w].signed_distance(&x[i]);
                d >= self.depth(&self.walls[w]) && d < support
            });
            if !near {
                continue;
            }
            for j in core::iter::once(i).chain(row.iter().map(|&j| j as usize)) {
                let inside = corner
                    .iter()
                    .all(|&w| self.walls[w].signed_distance(&x[j]) >= self.depth(&self.walls[w]));
                if !inside {
                    continue;
                }
                let (mut xj, mut uj, mut dj) = (x[j], u[j], drho[j]);
                for &w in corner {
                    let wall = &self.walls[w];
                    xj = wall.image_point(&xj);
                    (uj, dj) = wall.image_state(&uj, dj);
                }
                let reflect = |mut v: [T; D]| {
                    for &w in corner {
                        v = self.walls[w].reflect(&v);
                    }
                    v
                };
                image(j, xj, uj, dj, &reflect);
            }
        }
    }
}

impl<T: Real, const D: usize> ImagePartners<T, D> for WallImages<'_, T, D> {
    fn for_each_image(
        &self,
        i: usize,
        particles: &Particles<T, D>,
        neighbors: &NeighborList,
        support: T,
        image: &mut dyn FnMut(usize, [T; D]),
    ) {
        self.visit(i, particles, neighbors, support, |j, x_image, _, _, _| {
            image(j, x_image)
        });
    }
}

/// Forwards one rate to the inner equations, adding the image terms.
macro_rules! walls_rate {
    ($rate:ty, $value:ty, $zero:expr) => {
        impl<E, T, const D: usize> PairEquation<T, D, $rate> for MirrorWalls<E, T, D>
        where
            T: Real,
            E: AcousticEquations<T, D>,
        {
            type Values = <E as PairEquation<T, D, $rate>>::Values;
            type Sum = <E as PairEquation<T, D, $rate>>::Sum;
            type Rate = $value;

            #[inline(always)]
            fn initialize(&self, particle: &ParticleState<T, D>) -> Self::Values {
                if self.moving {
                    let weighted = ParticleState {
                        mass: particle.mass * self.weight(&particle.x),
                        ..*particle
                    };
                    return PairEquation::<T, D, $rate>::initialize(&self.inner, &weighted);
                }
                PairEquation::<T, D, $rate>::initialize(&self.inner, particle)
            }

            #[inline(always)]
            fn empty_sum(&self) -> Self::Sum {
                PairEquation::<T, D, $rate>::empty_sum(&self.inner)
            }

            #[inline(always)]
            fn pair(
                &self,
                pair: &Pair<T, D>,
                a: &Self::Values,
                b: &Self::Values,
                sum_i: &mut Self::Sum,
                sum_j: &mut Self::Sum,
            ) {
                PairEquation::<T, D, $rate>::pair(&self.inner, pair, a, b, sum_i, sum_j)
            }

            #[inline(always)]
            fn finish(&self, particle: &ParticleState<T, D>, sum: Self::Sum) -> $value {
                if self.moving && self.weight(&particle.x) == T::zero() {
                    return $zero;
                }
                PairEquation::<T, D, $rate>::finish(&self.inner, particle, sum)
            }

            #[inline(always)]
            fn has_images(&self) -> bool {
                !self.walls.is_empty() || PairEquation::<T, D, $rate>::has_images(&self.inner)
            }

            #[inline(always)]
            fn image_values(
                &self,
                image: &ParticleState<T, D>,
                original: &ParticleState<T, D>,
                reflect: &dyn Fn([T; D]) -> [T; D],
            ) -> Self::Values {
                PairEquation::<T, D, $rate>::image_values(&self.inner, image, original, reflect)
            }

            fn add_images<K: Kernel<T, D>>(
                &self,
                context: &RowContext<'_, T, D, K>,
                i: usize,
                values: &Self::Values,
                sum: &mut Self::Sum,
            ) -> u64 {
                PairEquation::<T, D, $rate>::add_images(&self.inner, context, i, values, sum)
                    + self.images::<$rate, K>(context, i, values, sum)
            }
        }
    };
}

walls_rate!(Continuity, T, T::zero());
walls_rate!(Momentum, [T; D], [T::zero(); D]);

impl<E, T, const D: usize> AcousticEquations<T, D> for MirrorWalls<E, T, D>
where
    T: Real,
    E: AcousticEquations<T, D>,
{
    #[inline(always)]
    fn pressure(&self, drho: T) -> T {
        self.inner.pressure(drho)
    }

    fn advects(&self) -> bool {
        self.inner.advects()
    }

    /// The inner equations' geometry, with the images of the walls as partners.
    fn update_geometry<K: Kernel<T, D>, B: Domain<T, D>>(
        &mut self,
        context: &GeometryContext<'_, T, D, K, B>,
    ) {
        let walls = WallImages {
            walls: &self.walls,
            corners: &self.corners,
            fade: self.fade,
        };
        let with_images = GeometryContext {
            kernel: context.kernel,
            h: context.h,
            domain: context.domain,
            particles: context.particles,
            neighbors: context.neighbors,
            images: Some(&walls),
        };
        self.inner.update_geometry(&with_images);
    }

    fn warnings(&self) -> Vec<crate::stability::Warning> {
        self.inner.warnings()
    }

    fn keeps_geometry(&self) -> bool {
        self.inner.keeps_geometry()
    }

    fn halo_depth(&self) -> usize {
        self.inner.halo_depth()
    }

    fn density_rate_reads(&self) -> crate::equations::HaloFields {
        self.inner.density_rate_reads()
    }

    fn velocity_rate_reads(&self) -> crate::equations::HaloFields {
        self.inner.velocity_rate_reads()
    }

    /// Moves the walls to where their motion has them at `t` (s); `None` leaves them.
    fn set_time(&mut self, t: Option<T>) {
        if let Some(t) = t {
            for wall in &mut self.walls {
                wall.at_time(t);
            }
        }
        self.inner.set_time(t);
    }

    /// Images are placed in open space: a periodic box is refused when there are walls.
    fn supports_periodic(&self) -> bool {
        self.walls.is_empty() && self.inner.supports_periodic()
    }

    /// No fluid particle within `support` of two walls that are not perpendicular (a
    /// thin gap or an oblique corner, where the mirror images, corner images included,
    /// do not complete the support), at the walls' positions at the build; moving walls
    /// only over inner equations that keep no per-particle geometry (it would be that
    /// of the build's wall positions), and a translating wall (a moving mirror) only
    /// over fixed particles, which it passes (it does not push moving ones); then the
    /// inner equations' checks.
    fn check_scene(&self, particles: &Particles<T, D>, support: T, dt: T) -> Result<()> {
        if self.moving && self.inner.keeps_geometry() {
            return Err(Error::InvalidParameter {
                name: "wall motion",
                value: 0.0,
                reason: "moving walls need equations without per-particle geometry: the \
                         corrected operators' matrices would stay those of the build",
            });
        }
        let translating = self
            .walls
            .iter()
            .any(|w| matches!(w.motion(), WallMotion::Translating { .. }));
        if translating && self.inner.advects() {
            return Err(Error::InvalidParameter {
                name: "wall motion",
                value: 0.0,
                reason: "a translating wall is a moving mirror over fixed particles; moving \
                         particles need a piston, which pushes them",
            });
        }
        if self.walls.len() >= 2 {
            let (x, role) = (particles.x(), particles.role());
            for (i, xi) in x.iter().enumerate() {
                if role[i] != Role::Fluid {
                    continue;
                }
                let near: Vec<&Wall<T, D>> = self
                    .walls
                    .iter()
                    .filter(|w| {
                        let d = w.signed_distance(xi);
                        d < support && (!w.is_moving() || d >= w.fade_depth())
                    })
                    .collect();
                // Perpendicular walls meet at corners, whose images are added; any
                // other pair (a thin gap, an oblique corner) would need more.
                let covered = near
                    .iter()
                    .enumerate()
                    .all(|(a, wa)| near[a + 1..].iter().all(|wb| perpendicular(wa, wb)));
                if !covered {
                    return Err(Error::InvalidParameter {
                        name: "walls",
                        value: support.as_f64(),
                        reason: "a particle lies within the kernel support (value) of two \
                                 walls that are not perpendicular: thin gaps and oblique \
                                 corners need images of images, which MirrorWalls does not add",
                    });
                }
            }
        }
        self.inner.check_scene(particles, support, dt)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::boundary::WallKind;
    use crate::engine::evaluate_rates;
    use crate::equations::{LinearAcoustics, Linearisation};
    use crate::kernel::CubicSpline;
    use crate::neighbor::{AllPairs, CellList, NeighborList, NeighborSearch};
    use crate::simulation::SimulationBuilder;
    use crate::source::NoSource;
    use crate::stability::lattice_symbol;
    use core::ops::ControlFlow;

    /// A deterministic number in [-1, 1).
    fn noise(seed: u64) -> f64 {
        let mut z = seed.wrapping_add(0x9E37_79B9_7F4A_7C15);
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        (z >> 11) as f64 / (1u64 << 52) as f64 - 1.0
    }

    /// Jittered particles in the corner `[0, 0.6)^D` with random fields and masses.
    fn corner_scene<const D: usize>(dx: f64) -> Particles<f64, D> {
        let per_side: usize = 6;
        let mut x = Vec::new();
        for n in 0..per_side.pow(D as u32) {
            let mut p = [0.0; D];
            let mut rest = n;
            for (k, c) in p.iter_mut().enumerate() {
                *c = ((rest % per_side) as f64 + 0.5 + 0.3 * noise((n * D + k) as u64)) * dx;
                rest /= per_side;
            }
            x.push(p);
        }
        let n = x.len();
        let u = (0..n)
            .map(|i| core::array::from_fn(|k| 1e-3 * noise(1000 + (i * D + k) as u64)))
            .collect();
        let drho = (0..n).map(|i| 1e-4 * noise(5000 + i as u64)).collect();
        let mass = (0..n)
            .map(|i| dx.powi(D as i32) * (1.0 + 0.2 * noise(9000 + i as u64)))
            .collect();
        Particles::new(x, u, drho, mass, vec![Role::Fluid; n]).unwrap()
    }

    /// The particles plus explicit ghosts: their images across every non-empty set of
    /// the (pairwise perpendicular) walls, as driven particles.
    fn with_all_ghosts<const D: usize>(
        p: &Particles<f64, D>,
        walls: &[Wall<f64, D>],
    ) -> Particles<f64, D> {
        let n = p.len();
        let (mut x, mut u, mut drho, mut mass) = (
            p.x().to_vec(),
            p.u().to_vec(),
            p.drho().to_vec(),
            p.mass().to_vec(),
        );
        let mut role = vec![Role::Fluid; n];
        for subset in 1..(1usize << walls.len()) {
            for i in 0..n {
                let (mut xi, mut ui, mut di) = (p.x()[i], p.u()[i], p.drho()[i]);
                for (w, wall) in walls.iter().enumerate() {
                    if subset & (1 << w) != 0 {
                        xi = wall.image_point(&xi);
                        (ui, di) = wall.image_state(&ui, di);
                    }
                }
                x.push(xi);
                u.push(ui);
                drho.push(di);
                mass.push(p.mass()[i]);
                role.push(Role::Driven);
            }
        }
        Particles::new(x, u, drho, mass, role).unwrap()
    }

    fn corner_equals_ghosts<const D: usize>(kinds: [WallKind; D]) {
        let dx = 0.1;
        let h = 1.3 * dx;
        let walls: Vec<Wall<f64, D>> = (0..D)
            .map(|a| {
                let normal = core::array::from_fn(|k| if k == a { 1.0 } else { 0.0 });
                Wall::new([0.0; D], normal, kinds[a]).unwrap()
            })
            .collect();
        let p = corner_scene::<D>(dx);
        let ghosts = with_all_ghosts(&p, &walls);
        for linearisation in [Linearisation::Paper, Linearisation::Strict] {
            let linear = LinearAcoustics::new(1.2, 340.0)
                .unwrap()
                .with_linearisation(linearisation);
            let mirrored = MirrorWalls::new(linear, walls.clone());
            assert_eq!(mirrored.corners().len(), (1 << D) - 1 - D);
            let n = p.len();
            let mut list = NeighborList::new();
            AllPairs.find(p.x(), 2.0 * h, &mut list);
            let mut glist = NeighborList::new();
            AllPairs.find(ghosts.x(), 2.0 * h, &mut glist);
            let (drate, urate, _) = evaluate_rates(&mirrored, &CubicSpline, h, &p, &list);
            let (gd, gu, _) = evaluate_rates(&linear, &CubicSpline, h, &ghosts, &glist);
            let dscale = gd.iter().fold(0.0f64, |m, v| m.max(v.abs()));
            let uscale = gu.iter().flatten().fold(0.0f64, |m, v| m.max(v.abs()));
            for i in 0..n {
                assert!(
                    (drate[i] - gd[i]).abs() <= 1e-12 * dscale,
                    "{kinds:?} density row {i}: {} vs {}",
                    drate[i],
                    gd[i]
                );
                for k in 0..D {
                    assert!(
                        (urate[i][k] - gu[i][k]).abs() <= 1e-12 * uscale,
                        "{kinds:?} velocity row {i}: {:?} vs {:?}",
                        urate[i],
                        gu[i]
                    );
                }
            }
        }
    }

    #[test]
    fn corner_images_equal_explicit_ghosts() {
        use WallKind::{Rigid, Soft};
        corner_equals_ghosts::<2>([Rigid, Rigid]);
        corner_equals_ghosts::<2>([Soft, Soft]);
        corner_equals_ghosts::<2>([Rigid, Soft]);
        corner_equals_ghosts::<3>([Rigid, Rigid, Rigid]);
        corner_equals_ghosts::<3>([Rigid, Soft, Rigid]);
    }

    #[test]
    fn parallel_and_oblique_walls_get_no_corner_images() {
        let linear = LinearAcoustics::<f64>::new(1.2, 340.0).unwrap();
        let walls = vec![
            Wall::rigid([0.0, 0.0], [1.0, 0.0]).unwrap(),
            Wall::rigid([1.0, 0.0], [-1.0, 0.0]).unwrap(),
            Wall::rigid([0.0, 0.0], [1.0, 1.0]).unwrap(),
        ];
        assert!(MirrorWalls::new(linear, walls).corners().is_empty());
        // A rectangle: four corners, no set of three.
        let walls = vec![
            Wall::rigid([0.0, 0.0], [1.0, 0.0]).unwrap(),
            Wall::rigid([1.0, 0.0], [-1.0, 0.0]).unwrap(),
            Wall::rigid([0.0, 0.0], [0.0, 1.0]).unwrap(),
            Wall::rigid([0.0, 1.0], [0.0, -1.0]).unwrap(),
        ];
        assert_eq!(
            MirrorWalls::new(linear, walls).corners(),
            &[vec![0, 2], vec![0, 3], vec![1, 2], vec![1, 3]]
        );
    }

    /// The mode `cos(pi x / L) cos(pi y / L)` of a square box with four rigid walls: with
    /// the corner images the mirror walls make it an exact eigenvector of the discrete
    /// operator, so the field stays that shape and oscillates at the lattice frequency
    /// `c0 |g(k)|` (leap-frog mapped); without them the corners spoil both.
    fn box_mode(corners: bool) -> (f64, f64) {
        let (l, dx, c0, rho0) = (1.0_f64, 0.05, 340.0, 1.2);
        let h = 2.0 * dx;
        let n_side = (l / dx).round() as usize;
        let mut x = Vec::new();
        for j in 0..n_side {
            for i in 0..n_side {
                x.push([(i as f64 + 0.5) * dx, (j as f64 + 0.5) * dx]);
            }
        }
        let k = core::f64::consts::PI / l;
        let shape: Vec<f64> = x
            .iter()
            .map(|p| (k * p[0]).cos() * (k * p[1]).cos())
            .collect();
        let n = x.len();
        let drho = shape.iter().map(|s| 1e-6 * s).collect();
        let particles = Particles::new(
            x,
            vec![[0.0; 2]; n],
            drho,
            vec![rho0 * dx * dx; n],
            vec![Role::Fluid; n],
        )
        .unwrap();
        let linear = LinearAcoustics::new(rho0, c0)
            .unwrap()
            .with_linearisation(Linearisation::Strict);
        let walls = vec![
            Wall::rigid([0.0, 0.0], [1.0, 0.0]).unwrap(),
            Wall::rigid([l, 0.0], [-1.0, 0.0]).unwrap(),
            Wall::rigid([0.0, 0.0], [0.0, 1.0]).unwrap(),
            Wall::rigid([0.0, l], [0.0, -1.0]).unwrap(),
        ];
        let mut equations = MirrorWalls::new(linear, walls);
        if !corners {
            equations.corners.clear();
        }
        let dt = h / c0;
        let mut sim = SimulationBuilder::new(particles, equations, NoSource, h, dt)
            .search(CellList::new())
            .build()
            .unwrap();
        let norm: f64 = shape.iter().map(|s| s * s).sum();
        let mut a = vec![1e-6];
        let mut residual = 0.0_f64;
        let g = lattice_symbol::<f64, 2, _>(&CubicSpline, h, dx, [k, k]);
        let omega = c0 * (g[0] * g[0] + g[1] * g[1]).sqrt();
        let period = 2.0 * core::f64::consts::PI / omega;
        let stats = sim
            .run_with(2.0 * period, |view| {
                let d = view.particles.drho();
                let amp = d.iter().zip(&shape).map(|(d, s)| d * s).sum::<f64>() / norm;
                let off: f64 = d
                    .iter()
                    .zip(&shape)
                    .map(|(d, s)| (d - amp * s).powi(2))
                    .sum();
                residual = residual.max((off / norm).sqrt() / 1e-6);
                a.push(amp);
                ControlFlow::Continue(())
            })
            .unwrap();
        // a_{n+1} + a_{n-1} = 2 cos(omega dt) a_n for an exact eigenvector.
        let (mut num, mut den) = (0.0, 0.0);
        for n in 1..a.len() - 1 {
            num += a[n] * (a[n + 1] + a[n - 1]);
            den += 2.0 * a[n] * a[n];
        }
        let dt = stats.dt;
        let measured = (num / den).acos() / dt;
        let leap_frog = 2.0 / dt * (omega * dt / 2.0).asin();
        (measured / leap_frog - 1.0, residual)
    }

    #[test]
    fn rigid_box_mode_is_exact_with_corner_images() {
        let (frequency_error, residual) = box_mode(true);
        eprintln!("corner images: frequency error {frequency_error:.2e}, shape residual {residual:.2e}; without: {:?}", box_mode(false));
        assert!(frequency_error.abs() < 1e-9, "{frequency_error}");
        assert!(residual < 1e-9, "{residual}");
        // The test can fail: without the corner images the mode is no eigenvector.
        let (frequency_error, residual) = box_mode(false);
        assert!(
            frequency_error.abs() > 1e-6 || residual > 1e-4,
            "{frequency_error} {residual}"
        );
    }
}
