//! Ready-made validation scenes: particle layouts, sources and their exact solutions.
//!
//! [`Pipe1d`] is the paper's one-dimensional pipe; the others are the 1D, 2D and 3D
//! checks of `docs/scenes.md`. Scenes of your own are built with
//! [`LatticeScene`](crate::LatticeScene) ([`lattice`](crate::lattice)).

mod pipe_1d;

pub use pipe_1d::{Pipe1d, PipeSimulation};

mod reflection_1d;

pub use reflection_1d::{PipeEnd, PulseReflection1d, ReflectionOutcome};

mod standing_wave_1d;

pub use standing_wave_1d::{StandingWave1d, StandingWaveOutcome};

mod interface_1d;
/// A pulse crossing the interface between two fluids in 1D.
pub use interface_1d::{Interface1d, InterfaceOutcome};

mod refraction_2d;
/// An oblique wave refracting at an interface between two fluids in 2D.
pub use refraction_2d::{Refraction2d, RefractionOutcome};

mod interference_1d;

pub use interference_1d::{Interference1d, InterferenceOutcome};

mod sponge_tone_1d;

pub use sponge_tone_1d::SpongeTone1d;

mod point_source;
mod radial_cache;

pub use point_source::{PointSource, PointSourceOutcome};

mod wall_reflection_2d;

pub use wall_reflection_2d::{
    WallReflection2d, WallReflectionCentroid, WallReflectionOutcome, WallReflectionSnapshot,
    MAX_GROUP_TURN_DEG, WALL_REFLECTION_MAX_PARTICLES,
};

mod tone_line;

mod moving_source_1d;
/// A tone from a source moving along a 1D line: the Doppler shift ahead and behind.
pub use moving_source_1d::{MovingSource1d, MovingSourceOutcome};

mod moving_source_2d;
/// A tone from a source moving through a 2D fluid: the Doppler shift on its path.
pub use moving_source_2d::MovingSource2d;

mod piston_1d;
/// A vibrating piston at the end of a 1D pipe.
pub use piston_1d::{Piston1d, PistonOutcome};

mod moving_reflector_1d;
/// A tone reflected by a wall moving at constant speed in 1D: the Doppler shift.
pub use moving_reflector_1d::{MovingReflector1d, MovingReflectorOutcome};

mod plane_wave_2d;

pub use plane_wave_2d::{PlaneWave2d, PlaneWave2dOutcome};
