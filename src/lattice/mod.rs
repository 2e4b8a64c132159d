//! The scene builder: particles on a lattice in 1D, 2D or 3D, filled from [`Region`]s,
//! with driven regions, walls, sponge layers and periodic boxes, validated before
//! anything is allocated.

mod lattice_scene;
mod region;

pub use lattice_scene::{
    DomainSpec, LatticeScene, LayerSet, NoSponge, NoWalls, Periodic, SceneParts, SpongeLayers,
    WallSet, Walls, DEFAULT_MAX_PARTICLES, WALL_CLEARANCE,
};
pub use region::Region;

/// Refuses a particle count above `limit` with [`Error::TooManyParticles`](crate::Error::TooManyParticles)
/// (a count computed in `f64` from user numbers, so that it cannot overflow; NaN is
/// refused too). Scenes call it before they allocate.
pub fn check_count(count: f64, limit: usize) -> crate::Result<()> {
    if count.is_nan() || count > limit as f64 {
        return Err(crate::Error::TooManyParticles { count, limit });
    }
    Ok(())
}

/// Every integer vector of `[-m, m]^D`, the first component running fastest: the lattice
/// points of a cube, for stencils and lattice-filled scenes.
pub(crate) fn cube_indices<const D: usize>(m: i64) -> impl Iterator<Item = [i64; D]> {
    let side = (2 * m.max(0) + 1) as u64;
    let total = side.checked_pow(D as u32).unwrap_or(u64::MAX);
    (0..total).map(move |index| {
        let mut n = [0i64; D];
        let mut rest = index;
        for c in n.iter_mut() {
            *c = (rest % side) as i64 - m;
            rest /= side;
        }
        n
    })
}
