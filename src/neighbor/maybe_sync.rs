//! `Sync` when the `parallel` feature is on, nothing otherwise.

/// A bound that means `Sync` with the `parallel` feature and nothing without it.
///
/// Kernels and domains are shared between threads when the feature is on, so the
/// parallel build asks for `Sync`; the serial build asks for nothing. Every plain-data
/// kernel and domain is `Sync`.
#[cfg(feature = "parallel")]
pub trait MaybeSync: Sync {}
#[cfg(feature = "parallel")]
impl<X: Sync + ?Sized> MaybeSync for X {}

/// A bound that means `Sync` with the `parallel` feature and nothing without it.
///
/// Kernels and domains are shared between threads when the feature is on, so the
/// parallel build asks for `Sync`; the serial build asks for nothing. Every plain-data
/// kernel and domain is `Sync`.
#[cfg(not(feature = "parallel"))]
pub trait MaybeSync {}
#[cfg(not(feature = "parallel"))]
impl<X: ?Sized> MaybeSync for X {}
