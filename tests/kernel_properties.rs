//! Kernel properties, checked through the public checker (`kernel::checks`) that users
//! run on their own kernels.

use proptest::prelude::*;
use sph_acoustics::kernel::checks::{self, KernelViolation};
use sph_acoustics::{CubicSpline, Kernel, QuinticSpline, Real, WendlandC2, WendlandC4};

fn point_strategy<const D: usize>() -> impl Strategy<Value = [f64; D]> {
    // Offsets up to 2.5 h (beyond the 2h support) for h = 1; scaled below.
    proptest::array::uniform::<_, D>(-2.5f64..2.5)
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn cubic_spline_1d_f64(h in 1e-3f64..1e3, pts in proptest::collection::vec(point_strategy::<1>(), 1..16)) {
        let pts: Vec<[f64; 1]> = pts.iter().map(|p| [p[0] * h]).collect();
        prop_assert_eq!(checks::check_all::<f64, 1, _>(&CubicSpline, h, &pts), Ok(()));
    }

    #[test]
    fn cubic_spline_2d_f64(h in 1e-3f64..1e3, pts in proptest::collection::vec(point_strategy::<2>(), 1..16)) {
        let pts: Vec<[f64; 2]> = pts.iter().map(|p| [p[0] * h, p[1] * h]).collect();
        prop_assert_eq!(checks::check_all::<f64, 2, _>(&CubicSpline, h, &pts), Ok(()));
    }

    #[test]
    fn cubic_spline_3d_f64(h in 1e-3f64..1e3, pts in proptest::collection::vec(point_strategy::<3>(), 1..16)) {
        let pts: Vec<[f64; 3]> = pts.iter().map(|p| [p[0] * h, p[1] * h, p[2] * h]).collect();
        prop_assert_eq!(checks::check_all::<f64, 3, _>(&CubicSpline, h, &pts), Ok(()));
    }

    #[test]
    fn cubic_spline_f32_all_dimensions(h in 1e-2f32..1e2, pts in proptest::collection::vec(point_strategy::<3>(), 1..16)) {
        let p1: Vec<[f32; 1]> = pts.iter().map(|p| [p[0] as f32 * h]).collect();
        let p2: Vec<[f32; 2]> = pts.iter().map(|p| [p[0] as f32 * h, p[1] as f32 * h]).collect();
        let p3: Vec<[f32; 3]> = pts.iter().map(|p| [p[0] as f32 * h, p[1] as f32 * h, p[2] as f32 * h]).collect();
        prop_assert_eq!(checks::check_all::<f32, 1, _>(&CubicSpline, h, &p1), Ok(()));
        prop_assert_eq!(checks::check_all::<f32, 2, _>(&CubicSpline, h, &p2), Ok(()));
        prop_assert_eq!(checks::check_all::<f32, 3, _>(&CubicSpline, h, &p3), Ok(()));
    }

    /// The kernel values and gradients are non-negative / point inward, and vanish at
    /// and beyond the support, at any distance.
    #[test]
    fn cubic_spline_shape(q in 0.0f64..3.0) {
        let h = 0.13;
        let w = Kernel::<f64, 1>::value(&CubicSpline, q * h, h);
        let dwdr = Kernel::<f64, 1>::dw_dr(&CubicSpline, q * h, h);
        prop_assert!(w >= 0.0);
        prop_assert!(dwdr <= 0.0);
        if q >= 2.0 {
            prop_assert_eq!((w, dwdr), (0.0, 0.0));
        }
    }
}

#[test]
fn normalisation_is_one_to_round_off_in_1d_2d_3d() {
    for h in [1e-6, 0.13, 7.0, 1e6] {
        approx::assert_relative_eq!(
            checks::normalisation::<f64, 1, _>(&CubicSpline, h),
            1.0,
            max_relative = 1e-12
        );
        approx::assert_relative_eq!(
            checks::normalisation::<f64, 2, _>(&CubicSpline, h),
            1.0,
            max_relative = 1e-12
        );
        approx::assert_relative_eq!(
            checks::normalisation::<f64, 3, _>(&CubicSpline, h),
            1.0,
            max_relative = 1e-12
        );
    }
}

/// The lattice sum `sum_j W(x_j) dx` used by SPH is 1 on a uniform 1D lattice at the
/// paper's h/dx = 3.25 (to about 1e-4, the known lattice error of the cubic spline).
#[test]
fn lattice_sum_matches_the_integral() {
    let dx = 0.04;
    let h = 3.25 * dx;
    let sum: f64 = (-20..=20)
        .map(|i| Kernel::<f64, 1>::value(&CubicSpline, (i as f64 * dx).abs(), h) * dx)
        .sum();
    approx::assert_relative_eq!(sum, 1.0, epsilon = 1e-3);
}

/// The paper's printed normalisation `alpha_1 = 1/h` with its polynomial integrates to
/// 3/2 (each side contributes 11/16 + 1/16 = 3/4 of h): the checker must reject such a
/// kernel. (The project notes say 4/3; the integral is 3/2, see docs/theory.md.)
#[test]
fn checker_rejects_the_papers_misprinted_normalisation() {
    struct Misprinted;
    impl<T: Real> Kernel<T, 1> for Misprinted {
        fn support_radius(&self, h: T) -> T {
            T::of(2.0) * h
        }
        fn value(&self, r: T, h: T) -> T {
            // 1/h instead of 2/(3h)
            Kernel::<T, 1>::value(&CubicSpline, r, h) * T::of(1.5)
        }
        fn dw_dr(&self, r: T, h: T) -> T {
            Kernel::<T, 1>::dw_dr(&CubicSpline, r, h) * T::of(1.5)
        }
    }
    let integral = checks::normalisation::<f64, 1, _>(&Misprinted, 0.13);
    approx::assert_relative_eq!(integral, 1.5, max_relative = 1e-12);
    assert!(matches!(
        checks::check_all::<f64, 1, _>(&Misprinted, 0.13, &[[0.1]]),
        Err(KernelViolation::Normalisation { .. })
    ));
}

/// A kernel whose derivative is wrong by a sign is caught by the finite-difference check.
#[test]
fn checker_rejects_a_wrong_derivative() {
    struct WrongSign;
    impl Kernel<f64, 1> for WrongSign {
        fn support_radius(&self, h: f64) -> f64 {
            2.0 * h
        }
        fn value(&self, r: f64, h: f64) -> f64 {
            Kernel::<f64, 1>::value(&CubicSpline, r, h)
        }
        fn dw_dr(&self, r: f64, h: f64) -> f64 {
            -Kernel::<f64, 1>::dw_dr(&CubicSpline, r, h)
        }
    }
    assert!(matches!(
        checks::check_all::<f64, 1, _>(&WrongSign, 0.13, &[[0.1]]),
        Err(KernelViolation::Derivative { .. })
    ));
}

/// With no points of its own, the checker still finds a wrong derivative (at its
/// built-in sample points).
#[test]
fn checker_needs_no_points_to_find_a_wrong_derivative() {
    struct Doubled;
    impl Kernel<f64, 1> for Doubled {
        fn support_radius(&self, h: f64) -> f64 {
            2.0 * h
        }
        fn value(&self, r: f64, h: f64) -> f64 {
            Kernel::<f64, 1>::value(&CubicSpline, r, h)
        }
        fn dw_dr(&self, r: f64, h: f64) -> f64 {
            2.0 * Kernel::<f64, 1>::dw_dr(&CubicSpline, r, h)
        }
    }
    assert!(matches!(
        checks::check_all::<f64, 1, _>(&Doubled, 0.13, &[]),
        Err(KernelViolation::Derivative { .. })
    ));
    assert_eq!(
        checks::check_all::<f64, 1, _>(&CubicSpline, 0.13, &[]),
        Ok(())
    );
}

/// A kernel that is NaN somewhere inside its support, infinite at `r = 0`, or has a NaN
/// support radius is refused as non-finite.
#[test]
fn checker_rejects_non_finite_kernels() {
    /// The cubic spline with a defect chosen by `kind`.
    struct Broken {
        kind: u8,
    }
    impl Kernel<f64, 1> for Broken {
        fn support_radius(&self, h: f64) -> f64 {
            if self.kind == 2 {
                f64::NAN
            } else {
                2.0 * h
            }
        }
        fn value(&self, r: f64, h: f64) -> f64 {
            match self.kind {
                0 if (0.8 * h..0.9 * h).contains(&r) => f64::NAN,
                1 if r == 0.0 => f64::INFINITY,
                _ => Kernel::<f64, 1>::value(&CubicSpline, r, h),
            }
        }
        fn dw_dr(&self, r: f64, h: f64) -> f64 {
            Kernel::<f64, 1>::dw_dr(&CubicSpline, r, h)
        }
    }
    for kind in 0..3 {
        let found = checks::check_all::<f64, 1, _>(&Broken { kind }, 0.13, &[]);
        assert!(
            matches!(found, Err(KernelViolation::NonFinite { .. })),
            "kind {kind}: {found:?}"
        );
    }
}

/// A kernel cut off at its support radius (normalised, but not zero at the edge) is
/// refused as discontinuous.
#[test]
fn checker_rejects_a_kernel_cut_off_at_its_support() {
    /// The Gaussian `exp(-q^2) / (sqrt(pi) h)` cut at `q = 1.5`, renormalised.
    struct CutGaussian;
    const Q: f64 = 1.5;
    /// erf(1.5).
    const ERF_Q: f64 = 0.966_105_146_475_310_7;
    impl Kernel<f64, 1> for CutGaussian {
        fn support_radius(&self, h: f64) -> f64 {
            Q * h
        }
        fn value(&self, r: f64, h: f64) -> f64 {
            let q = r / h;
            if q < Q {
                (-q * q).exp() / (std::f64::consts::PI.sqrt() * h * ERF_Q)
            } else {
                0.0
            }
        }
        fn dw_dr(&self, r: f64, h: f64) -> f64 {
            let q = r / h;
            if q < Q {
                -2.0 * q / h * self.value(r, h)
            } else {
                0.0
            }
        }
    }
    assert!(matches!(
        checks::check_all::<f64, 1, _>(&CutGaussian, 0.13, &[]),
        Err(KernelViolation::Discontinuous { .. })
    ));
}

/// The same properties for every kernel the crate ships, in 1D, 2D, 3D, f64 and f32.
macro_rules! kernel_suite {
    ($name:ident, $kernel:expr, $support:expr) => {
        mod $name {
            use super::*;

            proptest! {
                #![proptest_config(ProptestConfig::with_cases(48))]

                #[test]
                fn properties_f64(h in 1e-3f64..1e3, pts in proptest::collection::vec(proptest::array::uniform3(-1.25f64..1.25), 1..12)) {
                    let s = $support * h;
                    let p1: Vec<[f64; 1]> = pts.iter().map(|p| [p[0] * s]).collect();
                    let p2: Vec<[f64; 2]> = pts.iter().map(|p| [p[0] * s, p[1] * s]).collect();
                    let p3: Vec<[f64; 3]> = pts.iter().map(|p| [p[0] * s, p[1] * s, p[2] * s]).collect();
                    prop_assert_eq!(checks::check_all::<f64, 1, _>(&$kernel, h, &p1), Ok(()));
                    prop_assert_eq!(checks::check_all::<f64, 2, _>(&$kernel, h, &p2), Ok(()));
                    prop_assert_eq!(checks::check_all::<f64, 3, _>(&$kernel, h, &p3), Ok(()));
                }

                #[test]
                fn properties_f32(h in 1e-2f32..1e2, pts in proptest::collection::vec(proptest::array::uniform3(-1.25f32..1.25), 1..12)) {
                    let s = $support * h;
                    let p1: Vec<[f32; 1]> = pts.iter().map(|p| [p[0] * s]).collect();
                    let p3: Vec<[f32; 3]> = pts.iter().map(|p| [p[0] * s, p[1] * s, p[2] * s]).collect();
                    prop_assert_eq!(checks::check_all::<f32, 1, _>(&$kernel, h, &p1), Ok(()));
                    prop_assert_eq!(checks::check_all::<f32, 3, _>(&$kernel, h, &p3), Ok(()));
                }
            }

            #[test]
            fn support_and_normalisation() {
                let h = 0.37;
                assert_eq!(Kernel::<f64, 2>::support_radius(&$kernel, h), $support * h);
                approx::assert_relative_eq!(checks::normalisation::<f64, 1, _>(&$kernel, h), 1.0, max_relative = 1e-12);
                approx::assert_relative_eq!(checks::normalisation::<f64, 2, _>(&$kernel, h), 1.0, max_relative = 1e-12);
                approx::assert_relative_eq!(checks::normalisation::<f64, 3, _>(&$kernel, h), 1.0, max_relative = 1e-12);
            }
        }
    };
}

kernel_suite!(cubic_spline_suite, CubicSpline, 2.0);
kernel_suite!(wendland_c2_suite, WendlandC2, 2.0);
kernel_suite!(wendland_c4_suite, WendlandC4, 2.0);
kernel_suite!(quintic_spline_suite, QuinticSpline, 3.0);
