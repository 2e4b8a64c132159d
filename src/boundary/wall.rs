//! A plane wall, how it moves, and the mirror map across it.

use crate::error::{finite, positive, Result};
use crate::scalar::{dot, norm_squared, sub, Real};
use crate::source::RampedTone;

/// What a wall does to a sound wave.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum WallKind {
    /// Rigid (sound-hard): zero normal velocity, `dp/dn = 0`; pressure reflection
    /// coefficient +1. The image of a particle has the same `drho` and its velocity with
    /// the normal component reversed.
    Rigid,
    /// Pressure release (sound-soft): zero pressure; reflection coefficient -1. The image
    /// has `-drho` and the velocity with the tangential components reversed (in 1D: the
    /// same velocity).
    Soft,
}

/// How a wall's plane moves along its normal (positive: into the fluid), from `t = 0`.
///
/// A moving wall ([`Wall::with_motion`]) is placed where its motion has taken it before
/// every rate evaluation ([`AcousticEquations::set_time`](crate::AcousticEquations::set_time)).
/// Particles cross it smoothly: a particle at signed distance `d` counts with the weight
/// `w = clamp(d / dx + 1/2, 0, 1)` of its mass, and so does its image (`dx` the
/// particle spacing given with the motion). On a lattice this keeps the mass of the
/// particles and images near the wall that of a uniform fluid wherever the wall is,
/// so the discrete wall does not jump as particles pass it. Particles more than `dx/2`
/// behind it are outside the fluid: they neither interact nor change (a receding wall
/// gives them back with the state they had when it covered them, at rest for a wall
/// that starts in front of them).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum WallMotion<T> {
    /// At rest.
    Fixed,
    /// A moving mirror for sound: the plane travels at the constant `speed` (m/s,
    /// positive into the fluid) and the images reflect the acoustic velocity as at a
    /// wall at rest. By linearity this is the sound of a wall moving through a fluid at
    /// rest, less the uniform flow the motion itself drives (`u = speed` behind a front
    /// that leaves at `c0`), which does not interact with it: the Doppler-shifted
    /// reflection of an incoming wave.
    Translating {
        /// Speed of the plane along its normal (m/s).
        speed: T,
    },
    /// A piston: the plane's normal velocity (m/s) is `velocity` (a tone switched on
    /// smoothly; its displacement is the tone's running integral), and the images carry
    /// it (`u_n' = 2 v - u_n`), so that the wall pushes the fluid and radiates
    /// `p = rho0 c0 v` at small amplitude.
    Piston {
        /// The wall's normal velocity (m/s) against time.
        velocity: RampedTone<T>,
    },
}

/// A plane wall through `point` (m) with unit `normal` pointing into the fluid, at rest
/// or moving along its normal ([`WallMotion`]).
///
/// Fluid particles must lie on the side the normal points to (signed distance >= 0);
/// particles behind the wall get no image.
///
/// ```
/// use sph_acoustics::{Wall, WallKind};
///
/// // The right end of a pipe at x = 2 m, fluid on its left.
/// let wall = Wall::<f64, 1>::rigid([2.0], [-1.0]).unwrap();
/// assert_eq!(wall.signed_distance(&[1.5]), 0.5);
/// assert_eq!(wall.image_point(&[1.5]), [2.5]);
/// assert_eq!(wall.image_state(&[3.0], 0.1), ([-3.0], 0.1));
/// let soft = Wall::<f64, 1>::soft([2.0], [-1.0]).unwrap();
/// assert_eq!(soft.image_state(&[3.0], 0.1), ([3.0], -0.1));
/// assert!(Wall::<f64, 1>::rigid([0.0], [0.0]).is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Wall<T, const D: usize> {
    /// A point on the plane at the time of the latest [`at_time`](Self::at_time).
    point: [T; D],
    normal: [T; D],
    kind: WallKind,
    motion: WallMotion<T>,
    /// A point on the plane at `t = 0`.
    origin: [T; D],
    /// The normal velocity (m/s) the images carry (a piston's), at the latest time.
    image_speed: T,
    /// The particle spacing (m) over which a moving wall's crossing particles fade.
    spacing: T,
}

impl<T: Real, const D: usize> Wall<T, D> {
    /// A wall of `kind` through `point` (m) with `normal` pointing into the fluid
    /// (normalised here; must be finite and non-zero).
    pub fn new(point: [T; D], normal: [T; D], kind: WallKind) -> Result<Self> {
        for c in point.iter() {
            finite("wall point", c.as_f64())?;
        }
        for c in normal.iter() {
            finite("wall normal", c.as_f64())?;
        }
        let norm = norm_squared(&normal).sqrt();
        positive("|wall normal|", norm.as_f64())?;
        let mut unit = normal;
        for c in unit.iter_mut() {
            *c = *c / norm;
        }
        Ok(Self {
            point,
            normal: unit,
            kind,
            motion: WallMotion::Fixed,
            origin: point,
            image_speed: T::zero(),
            spacing: T::zero(),
        })
    }

    /// The wall moving with `motion` from its `point` at `t = 0` (a finite speed;
    /// a piston only on a rigid wall), through particles of spacing `dx` (m, > 0: the
    /// width over which a particle crossing the wall fades in or out).
    pub fn with_motion(mut self, motion: WallMotion<T>, dx: T) -> Result<Self> {
        positive("dx", dx.as_f64())?;
        match motion {
            WallMotion::Fixed => {}
            WallMotion::Translating { speed } => {
                finite("wall speed", speed.as_f64())?;
            }
            WallMotion::Piston { .. } => {
                if self.kind != WallKind::Rigid {
                    return Err(crate::Error::InvalidParameter {
                        name: "wall motion",
                        value: 0.0,
                        reason: "a piston must be a rigid wall",
                    });
                }
            }
        }
        self.motion = motion;
        self.spacing = dx;
        self.at_time(T::zero());
        Ok(self)
    }

    /// The signed distance (m) from which particles count: `-dx/2` for a moving wall,
    /// 0 at rest (particles behind a wall at rest get no image).
    #[inline(always)]
    pub(crate) fn fade_depth(&self) -> T {
        if self.is_moving() {
            -self.spacing * T::of(0.5)
        } else {
            T::zero()
        }
    }

    /// The weight (0 to 1) of a particle at `x` (m) in the fluid of a moving wall,
    /// `clamp(d / dx + 1/2, 0, 1)`; 1 at a wall at rest.
    #[inline(always)]
    pub fn weight(&self, x: &[T; D]) -> T {
        if !self.is_moving() {
            return T::one();
        }
        let w = self.signed_distance(x) / self.spacing + T::of(0.5);
        w.max(T::zero()).min(T::one())
    }

    /// How the wall moves.
    pub fn motion(&self) -> WallMotion<T> {
        self.motion
    }

    /// Whether the wall moves.
    pub fn is_moving(&self) -> bool {
        self.motion != WallMotion::Fixed
    }

    /// The wall's displacement along its normal (m) and normal velocity (m/s) at time
    /// `t` (s).
    pub fn displacement_and_velocity(&self, t: T) -> (T, T) {
        match self.motion {
            WallMotion::Fixed => (T::zero(), T::zero()),
            WallMotion::Translating { speed } => (speed * t, speed),
            WallMotion::Piston { velocity } => (velocity.integral(t), velocity.value(t)),
        }
    }

    /// Moves the wall to where its motion has it at time `t` (s).
    pub fn at_time(&mut self, t: T) {
        if !self.is_moving() {
            return;
        }
        let (s, v) = self.displacement_and_velocity(t);
        for k in 0..D {
            self.point[k] = self.origin[k] + s * self.normal[k];
        }
        self.image_speed = match self.motion {
            WallMotion::Piston { .. } => v,
            _ => T::zero(),
        };
    }

    /// A rigid wall ([`WallKind::Rigid`]).
    pub fn rigid(point: [T; D], normal: [T; D]) -> Result<Self> {
        Self::new(point, normal, WallKind::Rigid)
    }

    /// A pressure-release wall ([`WallKind::Soft`]).
    pub fn soft(point: [T; D], normal: [T; D]) -> Result<Self> {
        Self::new(point, normal, WallKind::Soft)
    }

    /// A point on the wall (m), where its motion had it at the latest
    /// [`at_time`](Self::at_time).
    pub fn point(&self) -> [T; D] {
        self.point
    }

    /// The unit normal, pointing into the fluid.
    pub fn normal(&self) -> [T; D] {
        self.normal
    }

    /// Rigid or soft.
    pub fn kind(&self) -> WallKind {
        self.kind
    }

    /// Signed distance (m) of `x` from the wall, positive on the fluid side.
    #[inline(always)]
    pub fn signed_distance(&self, x: &[T; D]) -> T {
        dot(&sub(x, &self.point), &self.normal)
    }

    /// The mirror image of the point `x` (m) across the wall.
    #[inline(always)]
    pub fn image_point(&self, x: &[T; D]) -> [T; D] {
        let twice = T::of(2.0) * self.signed_distance(x);
        let mut out = *x;
        for k in 0..D {
            out[k] = x[k] - twice * self.normal[k];
        }
        out
    }

    /// The velocity (m/s) and density perturbation (kg/m^D) of the image of a particle
    /// with velocity `u` and perturbation `drho` (a piston's image also carries twice its
    /// velocity).
    #[inline(always)]
    pub fn image_state(&self, u: &[T; D], drho: T) -> ([T; D], T) {
        let (mut image, drho) = self.reflect_state(u, drho);
        if let WallMotion::Piston { .. } = self.motion {
            let twice = T::of(2.0) * self.image_speed;
            for (c, n) in image.iter_mut().zip(&self.normal) {
                *c = *c + twice * *n;
            }
        }
        (image, drho)
    }

    /// The mirror map of a vector (the linear part of [`image_state`](Self::image_state)
    /// on velocities: no wall velocity added).
    #[inline(always)]
    pub fn reflect(&self, v: &[T; D]) -> [T; D] {
        self.reflect_state(v, T::zero()).0
    }

    #[inline(always)]
    fn reflect_state(&self, u: &[T; D], drho: T) -> ([T; D], T) {
        let twice = T::of(2.0) * dot(u, &self.normal);
        let mut reflected = *u;
        for k in 0..D {
            reflected[k] = u[k] - twice * self.normal[k];
        }
        match self.kind {
            WallKind::Rigid => (reflected, drho),
            WallKind::Soft => {
                for c in reflected.iter_mut() {
                    *c = -*c;
                }
                (reflected, -drho)
            }
        }
    }
}
