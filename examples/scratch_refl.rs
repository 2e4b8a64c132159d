use sph_acoustics::scene::Interference1d;
fn main() {
    for hr in [3.25, 3.0] {
        for dx in [0.005, 0.0025, 0.00125, 0.000625] {
            let o = Interference1d {
                dx,
                h_ratio: hr,
                ..Default::default()
            }
            .run::<f64>()
            .unwrap();
            println!(
                "hr {hr} dx {dx} rel {:.3e} node_err {:.3e} nodes {} wall {:.3}",
                o.rel_err,
                o.node_err,
                o.nodes,
                o.stats.wall_s()
            );
        }
    }
}
