//! The examples' plotting renders a valid, non-empty PNG on a machine without system
//! fonts (the font ships in examples/assets).

#[allow(dead_code)]
#[path = "../examples/common/plot.rs"]
mod plot;

use plot::{Mark, Plot, Series};

#[test]
fn renders_a_valid_png() {
    let dir = std::env::temp_dir().join(format!("sph-acoustics-figure-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("test.png");
    let line: Vec<(f64, f64)> = (0..100)
        .map(|i| (i as f64 * 0.1, (i as f64 * 0.1).sin()))
        .collect();
    let log: Vec<(f64, f64)> = (1..20).map(|i| (i as f64, (i as f64).powf(1.4))).collect();
    Plot::new("sine", "x (m)", "p (Pa)")
        .with(Series::new("sin", line, Mark::Line))
        .write_png(&path, 400, 300)
        .unwrap();
    let image = image::open(&path).unwrap().to_rgb8();
    assert_eq!(image.dimensions(), (400, 300));
    let dark = image
        .pixels()
        .filter(|p| p.0.iter().all(|&c| c < 100))
        .count();
    let coloured = image
        .pixels()
        .filter(|p| p.0.iter().max().unwrap() - p.0.iter().min().unwrap() > 80)
        .count();
    assert!(
        dark > 500,
        "axes and text must be drawn ({dark} dark pixels)"
    );
    assert!(
        coloured > 200,
        "the series must be drawn ({coloured} coloured pixels)"
    );

    let path = dir.join("loglog.png");
    Plot::new("power law", "dx (m)", "eps")
        .log_log()
        .with(Series::new("x^1.4", log, Mark::LinePoints))
        .write_png(&path, 400, 300)
        .unwrap();
    assert_eq!(image::open(&path).unwrap().width(), 400);
    std::fs::remove_dir_all(&dir).ok();
}
