//! The pair engine: one loop that every SPH equation of the crate runs on.
//!
//! An equation states what it does for one rate ([`PairEquation`]): the values it reads
//! of each particle (`initialize`), the terms of one pair, added to both rows at once
//! (`pair`), and each fluid row's rate from its sum (`finish`), with optional terms of
//! invented partners such as mirror images (`add_images`). The [`PairEngine`] runs that
//! over the half [`PairList`](crate::PairList):
//!
//! - **initialize** is a map over the particles into a contiguous buffer of values, so
//!   that the pair loop reads each partner's values from one place;
//! - **the pair loop** walks the rows of the half list once; each pair's gradient comes
//!   from the list's stored factor ([`GradientStorage::Stored`](crate::GradientStorage))
//!   or from the kernel, evaluated 256 pairs at a time in a loop that vectorises; row
//!   `i`'s sum stays in registers while its pairs are visited, row `j`'s is updated in
//!   place; the loop is compiled again for AVX-512F and AVX2 and the widest copy the CPU
//!   runs is chosen once per call; with the `parallel` feature, the rows run in fixed
//!   blocks (even blocks, then odd ones), so the result does not depend on the thread
//!   count;
//! - **finish** is a map over the fluid rows.
//!
//! The equation's `pair` is inlined into that loop: an equation written once, in the
//! crate or outside it, gets every variant at the speed of a hand-written loop.
//!
//! What an equation may do in `pair`: read the pair's geometry and the two particles'
//! values, and add to the two sums. What it may not: read other particles, keep state,
//! or depend on the order of the pairs beyond rounding. Values depend on the particle's
//! own state only; what needs sums over neighbours (a correction matrix, a Shepard
//! sum) is accumulated in the row's `Sum` and used in `finish`.

mod forward;
mod geometry;
mod gradients;
mod pair_engine;
mod pair_equation;
mod scatter;

pub(crate) use forward::forward_to_inner;
pub use geometry::{GeometryContext, ImagePartners};
pub use pair_engine::{evaluate_rates, flush_threshold, PairContext, PairEngine};
pub use pair_equation::{Continuity, Momentum, Pair, PairEquation, ParticleState, RowContext};

#[cfg(test)]
mod tests;
