//! The scheme choices every example offers on its command line (kernel, correction,
//! integrator), and a static dispatch from those names to the crate's types.

use clap::ValueEnum;
use sph_acoustics::*;

/// Smoothing kernels.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, ValueEnum)]
pub enum KernelName {
    /// Monaghan-Lattanzio cubic spline, support 2h (default, the paper's).
    Cubic,
    /// Wendland C2, support 2h.
    WendlandC2,
    /// Wendland C4, support 2h.
    WendlandC4,
    /// Quintic spline, support 3h.
    Quintic,
    /// The cubic spline made fourth order (`FourthOrder<CubicSpline>`: zero second
    /// moment, a negative outer lobe), support 2h.
    Cubic4,
    /// The cubic spline tuned on the lattice at the run's h/dx
    /// (`LatticeTuned<CubicSpline>`: fourth-order phase error with a correction),
    /// support 2h.
    CubicTuned,
}

/// Corrections of the SPH operators.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, ValueEnum)]
pub enum CorrectionName {
    /// Standard SPH, the paper's eqs (10)-(11).
    None,
    /// Kernel gradient correction (first-order consistent), `CorrectedAcoustics`.
    Kgc,
    /// The corrected gradient with its adjoint divergence (first-order consistent and
    /// energy-conserving), `AdjointCorrectedAcoustics`.
    Adjoint,
}

/// Complete configurations for the multi-dimensional scenes: kernel, operators, h/dx
/// and time step.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum SchemeName {
    /// The paper's standard SPH: cubic spline, symmetric operators, the example's own
    /// h/dx and Courant number.
    Standard,
    /// The cubic spline tuned on the lattice (`LatticeTuned<CubicSpline>`) at h/dx 1.3
    /// with the corrected gradient and its adjoint divergence: fourth-order phase error
    /// on the lattice; leap-frog at c0 dt / dx = 0.5.
    FourthOrder,
}

impl SchemeName {
    /// The command-line spelling, printed as `scheme=`.
    pub fn name(self) -> &'static str {
        match self {
            SchemeName::Standard => "standard",
            SchemeName::FourthOrder => "fourth-order",
        }
    }

    /// The name for `scheme=`: this scheme's, or `custom` when the kernel, h/dx or Courant
    /// number differs from the scheme's own (the standard scheme's h/dx and Courant number
    /// are the example's, so only its kernel counts).
    pub fn name_with(self, kernel: KernelName, h_ratio: f64, courant: f64) -> &'static str {
        let same =
            |own: Option<f64>, used: f64| own.map_or(true, |v| (v - used).abs() <= 1e-12 * v);
        if kernel == self.kernel() && same(self.h_ratio(), h_ratio) && same(self.courant(), courant)
        {
            self.name()
        } else {
            "custom"
        }
    }

    /// The kernel.
    pub fn kernel(self) -> KernelName {
        match self {
            SchemeName::Standard => KernelName::Cubic,
            SchemeName::FourthOrder => KernelName::CubicTuned,
        }
    }

    /// The operator pair.
    pub fn operators(self) -> Operators {
        match self {
            SchemeName::Standard => Operators::Standard,
            SchemeName::FourthOrder => Operators::AdjointCorrected,
        }
    }

    /// The correction, as the 1D and analysis examples name it.
    pub fn correction(self) -> CorrectionName {
        match self {
            SchemeName::Standard => CorrectionName::None,
            SchemeName::FourthOrder => CorrectionName::Adjoint,
        }
    }

    /// h/dx, `None` for the example's own default.
    pub fn h_ratio(self) -> Option<f64> {
        match self {
            SchemeName::Standard => None,
            SchemeName::FourthOrder => Some(FOURTH_ORDER_H_RATIO),
        }
    }

    /// The Courant number c0 dt / h, `None` for the example's own default.
    pub fn courant(self) -> Option<f64> {
        match self {
            SchemeName::Standard => None,
            SchemeName::FourthOrder => Some(FOURTH_ORDER_DX_COURANT / FOURTH_ORDER_H_RATIO),
        }
    }
}

/// A scheme with its parts resolved against the command line's overrides.
#[derive(Debug, Clone, Copy)]
pub struct Choice {
    /// The scheme named.
    pub scheme: SchemeName,
    /// The kernel used.
    pub kernel: KernelName,
    /// h/dx used.
    pub h_ratio: f64,
    /// The Courant number c0 dt / h used.
    pub courant: f64,
}

impl Choice {
    /// `scheme`, with each part the override where given, else the scheme's, else the
    /// example's own (`h_ratio`, `courant`: what standard SPH runs at there).
    pub fn resolve(
        scheme: SchemeName,
        kernel: Option<KernelName>,
        overrides: (Option<f64>, Option<f64>),
        example: (f64, f64),
    ) -> Self {
        Choice {
            scheme,
            kernel: kernel.unwrap_or(scheme.kernel()),
            h_ratio: overrides.0.or(scheme.h_ratio()).unwrap_or(example.0),
            courant: overrides.1.or(scheme.courant()).unwrap_or(example.1),
        }
    }

    /// `scheme=` of the summary line: the scheme's name, or `custom` when a part is
    /// overridden.
    pub fn name(&self) -> &'static str {
        self.scheme
            .name_with(self.kernel, self.h_ratio, self.courant)
    }
}

/// h/dx of the fourth-order scheme: the support (2.6 dx) and neighbours of standard SPH
/// at the same h/dx.
pub const FOURTH_ORDER_H_RATIO: f64 = 1.3;

/// `c0 dt / dx` of the fourth-order scheme: the leap-frog's phase lead
/// `(omega dt)^2 / 24` (0.4% at 10 points per wavelength, 0.1% at 20) offsets the
/// lattice's lag (0.5% and 0.03%).
pub const FOURTH_ORDER_DX_COURANT: f64 = 0.5;

impl KernelName {
    /// Every kernel, in the order of the tables.
    pub const ALL: [KernelName; 6] = [
        KernelName::Cubic,
        KernelName::WendlandC2,
        KernelName::WendlandC4,
        KernelName::Quintic,
        KernelName::Cubic4,
        KernelName::CubicTuned,
    ];

    /// The command-line spelling.
    pub fn name(self) -> &'static str {
        match self {
            KernelName::Cubic => "cubic",
            KernelName::WendlandC2 => "wendland-c2",
            KernelName::WendlandC4 => "wendland-c4",
            KernelName::Quintic => "quintic",
            KernelName::Cubic4 => "cubic4",
            KernelName::CubicTuned => "cubic-tuned",
        }
    }
}

impl CorrectionName {
    /// The command-line spelling.
    pub fn name(self) -> &'static str {
        match self {
            CorrectionName::None => "none",
            CorrectionName::Kgc => "kgc",
            CorrectionName::Adjoint => "adjoint",
        }
    }
}

/// Time integrators.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum IntegratorName {
    /// Symplectic kick-drift-kick leap-frog (default).
    LeapFrog,
    /// Liu & Liu predictor-corrector leap-frog.
    PredictorCorrector,
}

/// Something to do with a fully typed scheme: `visit` is monomorphised for every
/// combination, so the hot loops see concrete types.
pub trait SchemeVisitor<const D: usize> {
    /// What the visit returns.
    type Output;
    /// Called once with the chosen parts.
    fn visit<K, E, I>(self, kernel: K, equations: E, integrator: I) -> Self::Output
    where
        K: Kernel<f64, D> + Copy,
        E: AcousticEquations<f64, D>,
        I: Integrator<f64, D>;
}

/// The parts named on the command line, for a medium `rho0`, `c0`.
#[derive(Debug, Clone, Copy)]
pub struct Scheme {
    /// Kernel.
    pub kernel: KernelName,
    /// Correction.
    pub correction: CorrectionName,
    /// Integrator.
    pub integrator: IntegratorName,
    /// Density factors.
    pub linearisation: Linearisation,
    /// h/dx of the run (what [`KernelName::CubicTuned`] is tuned for).
    pub h_ratio: f64,
}

impl Scheme {
    /// Builds the parts and calls `visitor` with them.
    pub fn dispatch<const D: usize, V: SchemeVisitor<D>>(
        &self,
        rho0: f64,
        c0: f64,
        visitor: V,
    ) -> Result<V::Output> {
        struct Parts<'a, V> {
            scheme: &'a Scheme,
            rho0: f64,
            c0: f64,
            visitor: V,
        }
        impl<const D: usize, V: SchemeVisitor<D>> KernelVisitor<D> for Parts<'_, V> {
            type Output = Result<V::Output>;
            fn visit<K: Kernel<f64, D> + Copy>(self, kernel: K) -> Self::Output {
                self.scheme
                    .with_kernel(self.rho0, self.c0, kernel, self.visitor)
            }
        }
        let parts = Parts {
            scheme: self,
            rho0,
            c0,
            visitor,
        };
        self.kernel.with(self.h_ratio, parts)?
    }

    fn with_kernel<const D: usize, K: Kernel<f64, D> + Copy, V: SchemeVisitor<D>>(
        &self,
        rho0: f64,
        c0: f64,
        kernel: K,
        visitor: V,
    ) -> Result<V::Output> {
        let standard = LinearAcoustics::new(rho0, c0)?.with_linearisation(self.linearisation);
        let corrected = CorrectedAcoustics::new(rho0, c0)?.with_linearisation(self.linearisation);
        let adjoint =
            AdjointCorrectedAcoustics::new(rho0, c0)?.with_linearisation(self.linearisation);
        Ok(match (self.correction, self.integrator) {
            (CorrectionName::None, IntegratorName::LeapFrog) => {
                visitor.visit(kernel, standard, LeapFrog::new())
            }
            (CorrectionName::None, IntegratorName::PredictorCorrector) => {
                visitor.visit(kernel, standard, PredictorCorrector::new())
            }
            (CorrectionName::Kgc, IntegratorName::LeapFrog) => {
                visitor.visit(kernel, corrected, LeapFrog::new())
            }
            (CorrectionName::Kgc, IntegratorName::PredictorCorrector) => {
                visitor.visit(kernel, corrected, PredictorCorrector::new())
            }
            (CorrectionName::Adjoint, IntegratorName::LeapFrog) => {
                visitor.visit(kernel, adjoint, LeapFrog::new())
            }
            (CorrectionName::Adjoint, IntegratorName::PredictorCorrector) => {
                visitor.visit(kernel, adjoint, PredictorCorrector::new())
            }
        })
    }

    /// Runs `f` with the kernel alone (for analyses that need no simulation).
    pub fn kernel_value<const D: usize, R>(&self, f: impl KernelFn<D, R>) -> Result<R> {
        struct ByReference<F, R>(F, core::marker::PhantomData<R>);
        impl<const D: usize, R, F: KernelFn<D, R>> KernelVisitor<D> for ByReference<F, R> {
            type Output = R;
            fn visit<K: Kernel<f64, D> + Copy>(self, kernel: K) -> R {
                self.0.call(&kernel)
            }
        }
        self.kernel
            .with(self.h_ratio, ByReference(f, core::marker::PhantomData))
    }
}

/// Something to do with an owned kernel in `D` dimensions; see [`KernelName::with`].
pub trait KernelVisitor<const D: usize> {
    /// What the visit returns.
    type Output;
    /// Called once with the kernel (the same type serves `f64` and `f32` runs).
    fn visit<K: Kernel<f64, D> + Kernel<f32, D> + Copy>(self, kernel: K) -> Self::Output;
}

impl KernelName {
    /// Builds the named kernel (`cubic-tuned` tuned for `h_ratio`) and calls `visitor`
    /// with it: the one place a kernel name becomes a type.
    pub fn with<const D: usize, V: KernelVisitor<D>>(
        self,
        h_ratio: f64,
        visitor: V,
    ) -> Result<V::Output> {
        Ok(match self {
            KernelName::Cubic => visitor.visit(CubicSpline),
            KernelName::WendlandC2 => visitor.visit(WendlandC2),
            KernelName::WendlandC4 => visitor.visit(WendlandC4),
            KernelName::Quintic => visitor.visit(QuinticSpline),
            KernelName::Cubic4 => visitor.visit(FourthOrder::new(CubicSpline)),
            KernelName::CubicTuned => visitor.visit(LatticeTuned::new(CubicSpline, h_ratio)?),
        })
    }
}

/// A function generic over the kernel, for [`Scheme::kernel_value`].
pub trait KernelFn<const D: usize, R> {
    /// Called with the chosen kernel.
    fn call<K: Kernel<f64, D>>(self, kernel: &K) -> R;
}
