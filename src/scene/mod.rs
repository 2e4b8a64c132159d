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

pub use point_source::{PointSource, PointSourceOutcome};

mod wall_reflection_2d;

pub use wall_reflection_2d::{
    WallReflection2d, WallReflectionCentroid, WallReflectionOutcome, WallReflectionSnapshot,
    MAX_GROUP_TURN_DEG, WALL_REFLECTION_MAX_PARTICLES,
};

mod plane_wave_2d;

pub use plane_wave_2d::{PlaneWave2d, PlaneWave2dOutcome};
