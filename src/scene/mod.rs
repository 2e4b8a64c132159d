//! Ready-made scenes: particle layouts, sources and their exact solutions.
//!
//! [`Pipe1d`] is the paper's one-dimensional pipe.

mod pipe_1d;

pub use pipe_1d::{Pipe1d, PipeSimulation};
