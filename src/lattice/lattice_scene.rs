//! A general scene builder: particles on a cell-centred lattice, roles, walls, sponges
//! and periodic boxes assigned by region, validated, handed to a [`SimulationBuilder`].
//! See [`LatticeScene`].

use crate::boundary::{MirrorWalls, Sponge, SpongeLayer, Wall};
use crate::equations::AcousticEquations;
use crate::error::{positive, Error, Result};
use crate::integrator::LeapFrog;
use crate::kernel::CubicSpline;
use crate::neighbor::{AllPairs, Domain, Open, PeriodicBox};
use crate::particles::{Particles, Role};
use crate::scalar::Real;
use crate::simulation::SimulationBuilder;

use super::Region;

/// The largest lattice a scene builds unless told otherwise
/// ([`LatticeScene::max_particles`]): 2^24 = 16 777 216 lattice points.
pub const DEFAULT_MAX_PARTICLES: usize = 1 << 24;

/// The smallest distance, in units of `dx`, a wall may pass from a lattice point it
/// keeps: closer, a particle and its mirror image (nearly) coincide. A wall midway
/// between two lattice planes, as [`MirrorWalls`] wants it, is `dx / 2` from both.
pub const WALL_CLEARANCE: f64 = 0.25;

/// Walls of a scene as a type: [`NoWalls`] or [`Walls`]. It decides the equations type.
pub trait WallSet<T: Real, const D: usize> {
    /// The equations `E` bounded by these walls.
    type Equations<E>;
    /// The walls (none for [`NoWalls`]).
    fn as_slice(&self) -> &[Wall<T, D>];
    /// These walls and one more.
    fn with(self, wall: Wall<T, D>) -> Walls<T, D>;
    /// Wraps `inner` in the walls ([`NoWalls`]: `inner` itself).
    fn wrap<E: AcousticEquations<T, D>>(self, inner: E) -> Self::Equations<E>;
}

/// A scene without walls: its equations are the plain ones.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct NoWalls;

/// A scene's walls, turned into [`MirrorWalls`].
#[derive(Debug, Clone, PartialEq)]
pub struct Walls<T, const D: usize>(Vec<Wall<T, D>>);

impl<T: Real, const D: usize> WallSet<T, D> for NoWalls {
    type Equations<E> = E;
    fn as_slice(&self) -> &[Wall<T, D>] {
        &[]
    }
    fn with(self, wall: Wall<T, D>) -> Walls<T, D> {
        Walls(vec![wall])
    }
    fn wrap<E: AcousticEquations<T, D>>(self, inner: E) -> E {
        inner
    }
}

impl<T: Real, const D: usize> WallSet<T, D> for Walls<T, D> {
    type Equations<E> = MirrorWalls<E, T, D>;
    fn as_slice(&self) -> &[Wall<T, D>] {
        &self.0
    }
    fn with(mut self, wall: Wall<T, D>) -> Walls<T, D> {
        self.0.push(wall);
        self
    }
    fn wrap<E: AcousticEquations<T, D>>(self, inner: E) -> MirrorWalls<E, T, D> {
        MirrorWalls::new(inner, self.0)
    }
}

/// Sponge layers of a scene as a type: [`NoSponge`] or [`SpongeLayers`].
pub trait LayerSet<T: Real, const D: usize> {
    /// The equations `E` with these layers.
    type Equations<E>;
    /// The layers (none for [`NoSponge`]).
    fn as_slice(&self) -> &[SpongeLayer<T, D>];
    /// These layers and one more.
    fn with(self, layer: SpongeLayer<T, D>) -> SpongeLayers<T, D>;
    /// Wraps `inner` in the layers ([`NoSponge`]: `inner` itself).
    fn wrap<E>(self, inner: E) -> Self::Equations<E>;
}

/// A scene without absorbing layers.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct NoSponge;

/// A scene's absorbing layers, turned into [`Sponge`].
#[derive(Debug, Clone, PartialEq)]
pub struct SpongeLayers<T, const D: usize>(Vec<SpongeLayer<T, D>>);

impl<T: Real, const D: usize> LayerSet<T, D> for NoSponge {
    type Equations<E> = E;
    fn as_slice(&self) -> &[SpongeLayer<T, D>] {
        &[]
    }
    fn with(self, layer: SpongeLayer<T, D>) -> SpongeLayers<T, D> {
        SpongeLayers(vec![layer])
    }
    fn wrap<E>(self, inner: E) -> E {
        inner
    }
}

impl<T: Real, const D: usize> LayerSet<T, D> for SpongeLayers<T, D> {
    type Equations<E> = Sponge<E, T, D>;
    fn as_slice(&self) -> &[SpongeLayer<T, D>] {
        &self.0
    }
    fn with(mut self, layer: SpongeLayer<T, D>) -> SpongeLayers<T, D> {
        self.0.push(layer);
        self
    }
    fn wrap<E>(self, inner: E) -> Sponge<E, T, D> {
        Sponge::new(inner, self.0)
    }
}

/// A scene on a cell-centred lattice of spacing `dx` (m): the particles of a filled
/// region, with roles, walls `W`, sponge layers `A` and domain `B`.
///
/// It fills a bounded [`Region`] with particles at the centres of the cubic
/// cells of spacing `dx` (`x = origin + (m + 1/2) dx`, `m` an integer vector), each of
/// mass `rho0 dx^D`, and then
///
/// - marks the particles inside [`driven`](LatticeScene::driven) regions as
///   [`Role::Driven`] (their fields come from the simulation's source),
/// - leaves out those inside [`exclude`](LatticeScene::exclude) regions and those behind
///   a [`wall`](LatticeScene::wall) (a wall bounds the fluid; rigid or soft, through
///   [`MirrorWalls`]),
/// - damps in absorbing [`sponge`](LatticeScene::sponge) layers (through [`Sponge`]),
/// - or makes the filled box [`periodic`](LatticeScene::periodic) (a [`PeriodicBox`]
///   domain).
///
/// The scene carries only what it was asked for, in its type: walls and sponges are
/// type parameters ([`NoWalls`]/[`Walls`], [`NoSponge`]/[`SpongeLayers`],
/// [`Open`]/[`Periodic`]),
/// so [`parts`](LatticeScene::parts) hands back exactly `E` for a scene without walls
/// or sponges, `MirrorWalls<E, T, D>` with walls, `Sponge<MirrorWalls<E, T, D>, T, D>`
/// with both: a scene with no walls pays nothing for them.
///
/// Lattice positions and the mass are computed in `f64` and rounded once to `T`.
///
/// Validation (errors, never panics): `dx` and `rho0` finite and > 0; the fill region
/// bounded; a box fill whose faces lie on lattice cell faces (a whole number of `dx`
/// from the lattice origin, to 1e-6 dx plus the round-off of `T`); at most
/// [`max_particles`](Self::max_particles) lattice points, refused before anything is
/// allocated ([`Error::TooManyParticles`]); no wall within
/// [`WALL_CLEARANCE`]` dx` of a lattice point it keeps ([`Error::WallThroughParticle`]);
/// at least one fluid particle ([`Error::EmptyDomain`]); every sponge layer over at
/// least one fluid particle; a periodic box only for a box fill. With `h` and `dt`
/// ([`SceneParts::into_builder`]): no particle within the kernel support of two walls
/// that are not perpendicular ([`MirrorWalls`] adds the images of perpendicular corners
/// only) and
/// `sigma_max dt <= 1` for every sponge layer.
///
/// # Example: a 2D duct, driven at one end, absorbing at the other
///
/// Rigid side walls midway between the lattice rows complete the kernel support
/// exactly, so a plane wave stays plane (open edges, by contrast, are particle-deficient
/// free boundaries that scatter the wave: bound a 2D or 3D scene with walls, sponges or
/// periodic axes).
///
/// ```
/// use sph_acoustics::lattice::{LatticeScene, Region};
/// use sph_acoustics::*;
///
/// let dx = 0.02_f64;
/// // Fluid in [0, 1] x [0, 0.3], driven particles in [-0.06, 0) along x.
/// let scene = LatticeScene::new(Region::cuboid([-0.06, 0.0], [1.0, 0.3])?, dx, 1.0)?
///     .driven(Region::half_space([0.0, 0.0], [-1.0, 0.0])?)
///     .wall(Wall::rigid([0.0, 0.0], [0.0, 1.0])?)
///     .wall(Wall::rigid([0.0, 0.3], [0.0, -1.0])?)
///     .sponge(SpongeLayer::with_round_trip([0.7, 0.0], [1.0, 0.0], 0.3, 340.0, 1e-3)?);
/// let linear = LinearAcoustics::new(1.0, 340.0)?.with_linearisation(Linearisation::Strict);
/// let parts = scene.parts(linear)?;
/// assert_eq!(parts.particles.len(), 53 * 15);
/// assert_eq!(parts.particles.fluid_count(), 50 * 15);
/// // The equations type says what the scene holds: walls and a sponge.
/// let _: &Sponge<MirrorWalls<LinearAcoustics<f64>, f64, 2>, f64, 2> = &parts.equations;
/// let h = 1.3 * dx;
/// let source = PlaneWave::new(1.0, 2000.0 * std::f64::consts::PI, 340.0, 1.0, [1.0, 0.0])?;
/// let mut sim = parts.into_builder(source, h, 0.5 * h / 340.0)?.build()?;
/// sim.run(1e-3)?;
/// // Still a plane wave: every column of 15 particles at one pressure.
/// for i in (0..sim.particles().len()).step_by(15) {
///     for j in i..i + 15 {
///         assert!((sim.pressure(j) - sim.pressure(i)).abs() < 1e-9);
///     }
/// }
/// # Ok::<(), sph_acoustics::Error>(())
/// ```
#[derive(Debug, Clone)]
pub struct LatticeScene<T, const D: usize, W = NoWalls, A = NoSponge, B = Open> {
    fill: Region<T, D>,
    dx: T,
    rho0: T,
    origin: Option<[T; D]>,
    driven: Vec<Region<T, D>>,
    excluded: Vec<Region<T, D>>,
    max_particles: usize,
    walls: W,
    layers: A,
    domain: B,
}

/// What a [`LatticeScene`] builds: the particles, the equations (wrapped in the scene's
/// walls and sponges, if any) and the domain, ready for a [`SimulationBuilder`].
///
/// Edit the particles (initial fields, for example through
/// [`Particles::fields_mut`]) before [`into_builder`](Self::into_builder).
#[derive(Debug, Clone)]
pub struct SceneParts<T, const D: usize, E, B> {
    /// The particles, at rest, in lattice order (axis 0 slowest).
    pub particles: Particles<T, D>,
    /// The equations with the scene's boundaries.
    pub equations: E,
    /// [`Open`] space or the [`PeriodicBox`].
    pub domain: B,
    walls: Vec<Wall<T, D>>,
    layers: Vec<SpongeLayer<T, D>>,
}

impl<T: Real, const D: usize> LatticeScene<T, D> {
    /// A scene filling the bounded region `fill` with particles at spacing `dx` (m), of
    /// mass `rho0 dx^D` (`rho0` in kg/m^D), all fluid, in open space. The lattice origin
    /// (a cell corner) is the lower corner of `fill`'s bounding box unless
    /// [`lattice_origin`](Self::lattice_origin) moves it.
    pub fn new(fill: Region<T, D>, dx: T, rho0: T) -> Result<Self> {
        positive("dx", dx.as_f64())?;
        positive("rho0", rho0.as_f64())?;
        if D == 0 {
            return Err(Error::InvalidParameter {
                name: "D",
                value: 0.0,
                reason: "a lattice needs at least one dimension",
            });
        }
        if fill.bounds().is_none() {
            return Err(Error::InvalidParameter {
                name: "fill",
                value: f64::INFINITY,
                reason: "the filled region must be bounded (a box or a ball, not a half-space)",
            });
        }
        Ok(Self {
            fill,
            dx,
            rho0,
            origin: None,
            driven: Vec::new(),
            excluded: Vec::new(),
            max_particles: DEFAULT_MAX_PARTICLES,
            walls: NoWalls,
            layers: NoSponge,
            domain: Open,
        })
    }
}

impl<T: Real, const D: usize, W, A, B> LatticeScene<T, D, W, A, B> {
    /// Moves the lattice: its cells have a corner at `origin` (m). A box fill's faces
    /// must still lie on cell faces.
    pub fn lattice_origin(mut self, origin: [T; D]) -> Self {
        self.origin = Some(origin);
        self
    }

    /// Marks the particles inside `region` as [`Role::Driven`] (several calls add up).
    pub fn driven(mut self, region: Region<T, D>) -> Self {
        self.driven.push(region);
        self
    }

    /// Leaves out the lattice points inside `region` (an obstacle, a cavity).
    pub fn exclude(mut self, region: Region<T, D>) -> Self {
        self.excluded.push(region);
        self
    }

    /// Raises or lowers the largest number of lattice points the scene will scan and
    /// allocate (default [`DEFAULT_MAX_PARTICLES`]).
    pub fn max_particles(mut self, limit: usize) -> Self {
        self.max_particles = limit;
        self
    }

    /// Particle spacing (m).
    pub fn dx(&self) -> T {
        self.dx
    }

    /// Mass of each particle, `rho0 dx^D` (kg; per unit cross-section in 1D).
    pub fn mass(&self) -> T {
        T::of(self.rho0.as_f64() * self.dx.as_f64().powi(D as i32))
    }

    /// The scene with `wall` too: a rigid or soft plane through [`MirrorWalls`]; lattice
    /// points behind it are left out if it is at rest, and kept (outside the fluid until
    /// it uncovers them) if it moves ([`WallMotion`](crate::WallMotion)).
    pub fn wall(self, wall: Wall<T, D>) -> LatticeScene<T, D, Walls<T, D>, A, B>
    where
        T: Real,
        W: WallSet<T, D>,
    {
        LatticeScene {
            fill: self.fill,
            dx: self.dx,
            rho0: self.rho0,
            origin: self.origin,
            driven: self.driven,
            excluded: self.excluded,
            max_particles: self.max_particles,
            walls: self.walls.with(wall),
            layers: self.layers,
            domain: self.domain,
        }
    }

    /// The scene with the absorbing `layer` too (through [`Sponge`]); it must lie over
    /// at least one fluid particle.
    pub fn sponge(self, layer: SpongeLayer<T, D>) -> LatticeScene<T, D, W, SpongeLayers<T, D>, B>
    where
        T: Real,
        A: LayerSet<T, D>,
    {
        LatticeScene {
            fill: self.fill,
            dx: self.dx,
            rho0: self.rho0,
            origin: self.origin,
            driven: self.driven,
            excluded: self.excluded,
            max_particles: self.max_particles,
            walls: self.walls,
            layers: self.layers.with(layer),
            domain: self.domain,
        }
    }
}

/// The domain of a scene as a type: [`Open`] space or [`Periodic`] axes of the filled
/// box.
pub trait DomainSpec<T: Real, const D: usize> {
    /// The [`Domain`] the simulation measures separations in.
    type Domain;
    /// The domain for a fill with bounding box `(lo, hi)` (m); `is_box` tells whether
    /// the fill is that box.
    fn domain(&self, lo: [T; D], hi: [T; D], is_box: bool) -> Result<Self::Domain>;
}

/// Periodic along the axes marked `true`: the filled box becomes a [`PeriodicBox`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Periodic<const D: usize>(pub [bool; D]);

impl<T: Real, const D: usize> DomainSpec<T, D> for Open {
    type Domain = Open;
    fn domain(&self, _lo: [T; D], _hi: [T; D], _is_box: bool) -> Result<Open> {
        Ok(Open)
    }
}

impl<T: Real, const D: usize> DomainSpec<T, D> for Periodic<D> {
    type Domain = PeriodicBox<T, D>;
    fn domain(&self, lo: [T; D], hi: [T; D], is_box: bool) -> Result<PeriodicBox<T, D>> {
        if !is_box && self.0.iter().any(|&p| p) {
            return Err(Error::InvalidParameter {
                name: "fill",
                value: f64::NAN,
                reason: "a periodic scene must fill a box",
            });
        }
        PeriodicBox::new(lo, hi, self.0)
    }
}

impl<T: Real, const D: usize, W, A> LatticeScene<T, D, W, A, Open> {
    /// Makes the filled box periodic along the axes marked `true` (a [`PeriodicBox`]
    /// from the box's lower to its upper corner); fails at [`parts`](Self::parts)
    /// unless the fill is a box. The simulation builder refuses equations that place
    /// partners in open space (at present mirror walls; sponges run in the box).
    pub fn periodic(self, axes: [bool; D]) -> LatticeScene<T, D, W, A, Periodic<D>> {
        LatticeScene {
            fill: self.fill,
            dx: self.dx,
            rho0: self.rho0,
            origin: self.origin,
            driven: self.driven,
            excluded: self.excluded,
            max_particles: self.max_particles,
            walls: self.walls,
            layers: self.layers,
            domain: Periodic(axes),
        }
    }
}

/// Tolerance (in `dx`) for a box face on a cell face, plus 16 units of round-off of `T`
/// per cell of distance from the origin.
const FACE_TOLERANCE: f64 = 1e-6;

impl<T, const D: usize, W, A, B> LatticeScene<T, D, W, A, B>
where
    T: Real,
    W: WallSet<T, D>,
    A: LayerSet<T, D>,
    B: DomainSpec<T, D>,
{
    /// The cell index ranges `lo..hi` to scan along each axis, and the lattice origin.
    fn index_ranges(&self) -> Result<([i64; D], [i64; D], [f64; D])> {
        let dx = self.dx.as_f64();
        // `new` refused unbounded fills.
        let (lo, hi) = self.fill.bounds().ok_or(Error::InvalidParameter {
            name: "fill",
            value: f64::INFINITY,
            reason: "the filled region must be bounded",
        })?;
        let origin = match self.origin {
            Some(o) => {
                for c in o.iter() {
                    crate::error::finite("lattice origin", c.as_f64())?;
                }
                o.map(|c| c.as_f64())
            }
            None => lo.map(|c| c.as_f64()),
        };
        let (mut first, mut last) = ([0i64; D], [0i64; D]);
        let mut count = 1.0f64;
        let epsilon = T::epsilon().as_f64();
        for k in 0..D {
            let a = (lo[k].as_f64() - origin[k]) / dx;
            let b = (hi[k].as_f64() - origin[k]) / dx;
            let (fa, fb) = if self.fill.is_cuboid() {
                for (name, v) in [("box lo", a), ("box hi", b)] {
                    let tolerance = FACE_TOLERANCE + 16.0 * epsilon * v.abs().max(1.0);
                    if !v.is_finite() || (v - v.round()).abs() > tolerance {
                        return Err(Error::InvalidParameter {
                            name,
                            value: v,
                            reason: "a box fill's faces must lie on lattice cell faces: \
                                     a whole number of dx from the lattice origin \
                                     (value: the distance in dx)",
                        });
                    }
                }
                (a.round(), b.round())
            } else {
                (a.floor(), b.ceil())
            };
            let cells = fb - fa;
            count *= cells;
            if count.is_nan() || count > self.max_particles as f64 || fa.abs().max(fb.abs()) > 1e15
            {
                return Err(Error::TooManyParticles {
                    count,
                    limit: self.max_particles,
                });
            }
            first[k] = fa as i64;
            last[k] = fb as i64;
        }
        Ok((first, last, origin))
    }

    /// Visits the scene's points whose cell index along axis 0 lies in `planes`, in
    /// lattice order (axis 0 slowest): `visit(plane, x, role)`. Fails for a wall
    /// through a point.
    fn scan(
        &self,
        (first, last, origin): ([i64; D], [i64; D], [f64; D]),
        planes: core::ops::Range<i64>,
        mut visit: impl FnMut(i64, [T; D], Role),
    ) -> Result<()> {
        let dx = self.dx.as_f64();
        let clearance = WALL_CLEARANCE * dx;
        for plane in planes {
            let mut m = first;
            m[0] = plane;
            'scan: loop {
                let mut xi = [T::zero(); D];
                for k in 0..D {
                    xi[k] = T::of(origin[k] + (m[k] as f64 + 0.5) * dx);
                }
                let keep = (self.fill.is_cuboid() || self.fill.contains(&xi))
                    && !self.excluded.iter().any(|r| r.contains(&xi));
                let mut behind = false;
                if keep {
                    for (w, wall) in self.walls.as_slice().iter().enumerate() {
                        let d = wall.signed_distance(&xi).as_f64();
                        if d.abs() < clearance {
                            return Err(Error::WallThroughParticle {
                                wall: w,
                                distance: d,
                                clearance,
                            });
                        }
                        // Behind a moving wall a point stays: the wall may uncover it.
                        behind |= d < 0.0 && !wall.is_moving();
                    }
                }
                if keep && !behind {
                    let role = if self.driven.iter().any(|r| r.contains(&xi)) {
                        Role::Driven
                    } else {
                        Role::Fluid
                    };
                    visit(plane, xi, role);
                }
                // Next multi-index within the plane, the last axis fastest.
                let mut k = D;
                loop {
                    if k <= 1 {
                        break 'scan;
                    }
                    k -= 1;
                    m[k] += 1;
                    if m[k] < last[k] {
                        break;
                    }
                    m[k] = first[k];
                }
            }
        }
        Ok(())
    }

    /// Number of lattice points the scene scans (the fill's bounding lattice box),
    /// an upper bound on the particles; fails as [`parts`](Self::parts) does for a
    /// misaligned box or too many points.
    pub fn lattice_points(&self) -> Result<usize> {
        let (first, last, _) = self.index_ranges()?;
        Ok((0..D).map(|k| (last[k] - first[k]) as usize).product())
    }

    /// Builds the particles (at rest, in lattice order: axis 0 slowest) and wraps
    /// `equations` in the scene's walls and sponges; validates everything (see
    /// [`LatticeScene`]).
    #[allow(clippy::type_complexity)]
    pub fn parts<E: AcousticEquations<T, D>>(
        self,
        equations: E,
    ) -> Result<SceneParts<T, D, A::Equations<W::Equations<E>>, B::Domain>> {
        let (first, last, origin) = self.index_ranges()?;
        let (lo, hi) = self.fill.bounds().ok_or(Error::EmptyDomain {
            what: "unbounded fill",
        })?;
        let domain = self.domain.domain(lo, hi, self.fill.is_cuboid())?;
        let mass = self.mass();
        let capacity: usize = (0..D).map(|k| (last[k] - first[k]) as usize).product();
        let mut x: Vec<[T; D]> = Vec::with_capacity(capacity);
        let mut role = Vec::with_capacity(capacity);
        self.scan((first, last, origin), first[0]..last[0], |_, xi, r| {
            x.push(xi);
            role.push(r);
        })?;
        if !role.contains(&Role::Fluid) {
            return Err(Error::EmptyDomain {
                what: "the scene holds no fluid particle",
            });
        }
        for layer in self.layers.as_slice() {
            let covers = x
                .iter()
                .zip(&role)
                .any(|(xi, r)| *r == Role::Fluid && layer.sigma(xi) > T::zero());
            if !covers {
                return Err(Error::EmptyDomain {
                    what: "a sponge layer lies over no fluid particle (outside the domain)",
                });
            }
        }
        let walls = self.walls.as_slice().to_vec();
        let layers = self.layers.as_slice().to_vec();
        let particles = Particles::at_rest(x, mass, role)?;
        Ok(SceneParts {
            particles,
            equations: self.layers.wrap(self.walls.wrap(equations)),
            domain,
            walls,
            layers,
        })
    }

    /// This rank's share of the scene, for a distributed run whose ranks never hold the
    /// whole scene: every rank of `comm` calls it with the same scene, and each makes
    /// only the particles within `halo_width` (m) of its own slab, with their indices in
    /// the whole scene. The slabs are cut across axis 0 (orient the scene so that it is
    /// the longest), balanced by particle count from a histogram of the lattice planes
    /// that the ranks count together (each scans `1/ranks` of the planes, then its own
    /// share).
    ///
    /// `halo_width` must cover the run's halo (`halo_depth x (support + skin)` plus the
    /// migration margin; the build says when it does not, with
    /// [`Error::Decomposition`]). The parts' domain is a
    /// [`Distributed`](crate::distributed::Distributed) that knows the share: set its
    /// options through the `domain` field (`parts.domain = parts.domain.overlap(true)`).
    /// The run is then that of the whole scene distributed with
    /// [`SimulationBuilder::distributed`]: bitwise the one-process run's fields (tested).
    /// Every error is returned on every rank.
    #[allow(clippy::type_complexity)]
    pub fn parts_on_rank<E: AcousticEquations<T, D>, C: crate::distributed::Communicator>(
        self,
        equations: E,
        comm: C,
        halo_width: T,
    ) -> Result<
        SceneParts<
            T,
            D,
            A::Equations<W::Equations<E>>,
            crate::distributed::Distributed<C, B::Domain>,
        >,
    >
    where
        B::Domain: Domain<T, D>,
    {
        use crate::distributed::slabs::SlabCuts;
        use crate::distributed::{Distributed, RankShare, Reduce};
        let (rank, ranks) = (comm.rank(), comm.size());
        let agreeing = Distributed::new(&comm);
        let agree =
            |local: Result<()>| crate::distributed::Distribution::<T, D>::agree(&agreeing, local);
        // The lattice's own checks, on every rank together (a rank whose scene fails
        // them must not leave the others waiting in the counts below).
        let (lattice, checked) =
            match positive("halo_width", halo_width.as_f64()).and_then(|_| self.index_ranges()) {
                Ok(lattice) => (Some(lattice), Ok(())),
                Err(e) => (None, Err(e)),
            };
        agree(checked)?;
        let lattice = lattice.expect("checked on every rank");
        let (first, last, origin) = lattice;
        // Every rank must describe the same lattice before they count it together.
        let mut description = vec![self.dx.as_f64(), D as f64];
        description.extend(first.iter().chain(&last).map(|&v| v as f64));
        description.extend(origin);
        let mut low = description.clone();
        let mut high = description;
        comm.all_reduce(&mut low, Reduce::Min);
        comm.all_reduce(&mut high, Reduce::Max);
        if low != high {
            return Err(Error::MismatchedRanks { what: "lattice" });
        }
        let planes = (last[0] - first[0]) as usize;
        let dx = self.dx.as_f64();
        // Pass 1: the particles (and fluid particles) of every plane, and which sponge
        // layers cover fluid, each rank counting its planes.
        let (begin, end) = (
            first[0] + (planes * rank / ranks) as i64,
            first[0] + (planes * (rank + 1) / ranks) as i64,
        );
        let mut counts = vec![0.0f64; 2 * planes];
        let mut covers = vec![0.0f64; self.layers.as_slice().len()];
        let counted = self.scan(lattice, begin..end, |plane, xi, role| {
            let k = (plane - first[0]) as usize;
            counts[k] += 1.0;
            if role == Role::Fluid {
                counts[planes + k] += 1.0;
                for (layer, cover) in self.layers.as_slice().iter().zip(covers.iter_mut()) {
                    if layer.sigma(&xi) > T::zero() {
                        *cover = 1.0;
                    }
                }
            }
        });
        agree(counted)?;
        comm.all_reduce(&mut counts, Reduce::Sum);
        comm.all_reduce(&mut covers, Reduce::Max);
        if counts[planes..].iter().all(|&c| c == 0.0) {
            return Err(Error::EmptyDomain {
                what: "the scene holds no fluid particle",
            });
        }
        if covers.contains(&0.0) {
            return Err(Error::EmptyDomain {
                what: "a sponge layer lies over no fluid particle (outside the domain)",
            });
        }
        let (lo, hi) = self.fill.bounds().ok_or(Error::EmptyDomain {
            what: "unbounded fill",
        })?;
        let domain = self.domain.domain(lo, hi, self.fill.is_cuboid())?;
        let periodic = domain
            .periodic_box()
            .and_then(|b| b.periodic()[0].then(|| (b.lo()[0].as_f64(), b.length()[0].as_f64())));
        let (lo0, hi0) = match periodic {
            Some((lo, length)) => (lo, lo + length),
            None => (
                origin[0] + first[0] as f64 * dx,
                origin[0] + last[0] as f64 * dx,
            ),
        };
        let cover = halo_width.as_f64();
        let per_plane: Vec<usize> = counts[..planes].iter().map(|&c| c as usize).collect();
        let cuts = SlabCuts::from_histogram(0, ranks, cover, periodic, (lo0, hi0), &per_plane)?;
        let centre = |k: usize| origin[0] + (first[0] as f64 + k as f64 + 0.5) * dx;
        let mut owned = vec![0usize; ranks];
        for (k, &count) in per_plane.iter().enumerate() {
            owned[cuts.owner(centre(k))] += count;
        }
        if owned.contains(&0) {
            return Err(SlabCuts::empty_or_thin(ranks, hi0 - lo0, cover));
        }
        // Pass 2: this rank's share, the planes within the halo width of its slab, with
        // their scene indices (the planes before them come first in lattice order).
        let mut offset = 0usize;
        let mut share_planes = Vec::new();
        for (k, &count) in per_plane.iter().enumerate() {
            if cuts.distance(centre(k), rank) < cover {
                share_planes.push((first[0] + k as i64, offset));
            }
            offset += count;
        }
        let total = offset;
        let size: usize = share_planes
            .iter()
            .map(|&(plane, _)| per_plane[(plane - first[0]) as usize])
            .sum();
        let mut x: Vec<[T; D]> = Vec::with_capacity(size);
        let mut role = Vec::with_capacity(size);
        let mut original = Vec::with_capacity(size);
        for &(plane, start) in &share_planes {
            let before = x.len();
            self.scan(lattice, plane..plane + 1, |_, xi, r| {
                x.push(xi);
                role.push(r);
            })?;
            original.extend(start..start + (x.len() - before));
        }
        let checksum: f64 = per_plane
            .iter()
            .enumerate()
            .map(|(k, &c)| (k % 7 + 1) as f64 * c as f64)
            .sum();
        let walls = self.walls.as_slice().to_vec();
        let layers = self.layers.as_slice().to_vec();
        let particles = Particles::at_rest(x, self.mass(), role)?;
        let share = RankShare {
            cuts,
            cover,
            original,
            fingerprint: [total as f64, checksum],
        };
        Ok(SceneParts {
            particles,
            equations: self.layers.wrap(self.walls.wrap(equations)),
            domain: Distributed::over(domain, comm).with_share(share),
            walls,
            layers,
        })
    }

    /// [`parts`](Self::parts), then [`SceneParts::into_builder`]: the scene ready for a
    /// [`SimulationBuilder`] with `source`, `h` (m) and `dt` (s).
    #[allow(clippy::type_complexity)]
    pub fn builder<E: AcousticEquations<T, D>, S>(
        self,
        equations: E,
        source: S,
        h: T,
        dt: T,
    ) -> Result<
        SimulationBuilder<
            T,
            D,
            CubicSpline,
            AllPairs,
            A::Equations<W::Equations<E>>,
            LeapFrog<T, D>,
            S,
            B::Domain,
        >,
    >
    where
        B::Domain: Domain<T, D>,
    {
        self.parts(equations)?.into_builder(source, h, dt)
    }
}

impl<T: Real, const D: usize, E, B> SceneParts<T, D, E, B> {
    /// The walls the equations hold.
    pub fn walls(&self) -> &[Wall<T, D>] {
        &self.walls
    }

    /// The sponge layers the equations hold.
    pub fn layers(&self) -> &[SpongeLayer<T, D>] {
        &self.layers
    }

    /// Sets `drho` and `u` of every particle from `fields(x)` (kg/m^D, m/s): an initial
    /// state (driven particles are overwritten by the source when the simulation is
    /// built).
    pub fn set_fields(&mut self, mut fields: impl FnMut(&[T; D]) -> (T, [T; D])) {
        let f = self.particles.fields_mut();
        for i in 0..f.x.len() {
            let (drho, u) = fields(&f.x[i]);
            f.drho[i] = drho;
            f.u[i] = u;
        }
    }

    /// Checks the parts against the kernel support `support` (m) and the time step `dt`
    /// (s), as the simulation builder does with the kernel it is given
    /// ([`AcousticEquations::check_scene`]): no fluid particle within `support` of two
    /// walls that are not perpendicular (a thin gap or an oblique corner, where the
    /// mirror images, corner images included, do not complete the support), and
    /// `sigma_max dt <= 1` for every sponge layer (the explicit damping's limit).
    pub fn check(&self, support: T, dt: T) -> Result<()>
    where
        E: AcousticEquations<T, D>,
    {
        positive("support", support.as_f64())?;
        positive("dt", dt.as_f64())?;
        self.equations.check_scene(&self.particles, support, dt)
    }

    /// A [`SimulationBuilder`] for these parts, with `source`, smoothing length `h` (m)
    /// and time step `dt` (s), and the default kernel, search and integrator. Its
    /// `build` runs [`check`](Self::check) with the support of the kernel it ends up
    /// with (a wider kernel swapped in with `.kernel(..)` is checked as itself).
    #[allow(clippy::type_complexity)]
    pub fn into_builder<S>(
        self,
        source: S,
        h: T,
        dt: T,
    ) -> Result<SimulationBuilder<T, D, CubicSpline, AllPairs, E, LeapFrog<T, D>, S, B>>
    where
        B: Domain<T, D>,
    {
        positive("h", h.as_f64())?;
        Ok(
            SimulationBuilder::new(self.particles, self.equations, source, h, dt)
                .domain(self.domain),
        )
    }
}
