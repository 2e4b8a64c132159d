//! The choice of SPH operator pair a scene runs, by name.

/// Which pair of gradient and divergence operators a scene builds its equations from.
///
/// Both pairs are skew-adjoint in strictly linear form (the momentum and continuity
/// operators are each other's negative adjoints), so both conserve the acoustic energy
/// with every boundary the crate offers.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Operators {
    /// The paper's standard SPH ([`LinearAcoustics`](crate::LinearAcoustics)): symmetric
    /// momentum, difference-form continuity.
    #[default]
    Standard,
    /// The corrected gradient and its adjoint divergence
    /// ([`AdjointCorrectedAcoustics`](crate::AdjointCorrectedAcoustics)): exact for
    /// linear fields on any arrangement, at the cost per pair of standard SPH.
    AdjointCorrected,
}
