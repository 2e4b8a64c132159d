//! Boundaries as equation wrappers: plane mirror walls and absorbing sponge layers.
//!
//! Both wrap an [`AcousticEquations`](crate::AcousticEquations) and add their terms to
//! the inner rates, so a scene with no boundaries pays nothing for them and the driver
//! needs no change:
//!
//! - [`MirrorWalls`] adds, for every plane [`Wall`], the pair contributions of the mirror
//!   images of the particles across the wall: a rigid wall ([`WallKind::Rigid`], zero
//!   normal velocity, pressure reflection coefficient +1) or a pressure-release wall
//!   ([`WallKind::Soft`], zero pressure, -1). No ghost particles are stored: an image
//!   within the kernel support of a particle is always the image of one of its
//!   neighbours or of itself.
//! - [`Sponge`] damps `drho` and `u` at rates `sigma(x)` rising smoothly over a
//!   [`SpongeLayer`], a non-reflecting end.

pub(crate) mod mirror_walls;
mod sponge;
mod wall;

pub use mirror_walls::MirrorWalls;
pub use sponge::{Sponge, SpongeLayer};
pub use wall::{Wall, WallKind, WallMotion};
