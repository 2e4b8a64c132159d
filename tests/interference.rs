//! Two coherent sources in 1D against the superposed analytic field.

use sph_acoustics::scene::Interference1d;

/// At h/dx 3 (no lattice dispersion) the relative L2 error converges at second order in
/// dx (it is the smoothing error of the phase speed, -(k h)^2 / 6, accumulated over
/// eight wavelengths of travel): 0.21 at 100 and 0.052 at 200 particles per wavelength
/// (measured). The nodes stay within 0.5% of a wavelength of the exact ones, since both
/// waves lag alike and the pattern stays centred.
#[test]
fn two_sources_converge_to_the_superposed_field() {
    let coarse = Interference1d {
        dx: 0.0025,
        ..Interference1d::default()
    }
    .run::<f64>()
    .unwrap();
    let fine = Interference1d::default().run::<f64>().unwrap();
    assert!(fine.rel_err < 0.06, "{}", fine.rel_err);
    let order = (coarse.rel_err / fine.rel_err).log2();
    assert!((order - 2.0).abs() < 0.2, "order {order}");
    let wavelength = Interference1d::default().wavelength;
    assert!(fine.nodes >= 5, "{} nodes", fine.nodes);
    assert!(fine.node_err < 5e-3 * wavelength, "{}", fine.node_err);
}

/// Too coarse a lattice or too short a pipe is an error.
#[test]
fn bad_interference_cases_are_errors() {
    let coarse = Interference1d {
        dx: 0.1,
        ..Interference1d::default()
    };
    assert!(coarse.run::<f64>().is_err());
    let short = Interference1d {
        length: 0.3,
        ..Interference1d::default()
    };
    assert!(short.run::<f64>().is_err());
}
