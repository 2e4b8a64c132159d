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
