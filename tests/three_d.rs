//! The solver is dimension-generic: the same source runs a 3-D dam break.

use sph::core::{Material, SceneBuilder, Solver, SolverConfig};
use sph::eos::Tait;
use sph::kernels::WendlandC2;
use sph::rheology::Newtonian;

#[test]
fn three_dimensional_column_collapses_and_conserves_mass() {
    let dx = 0.02;
    let mut b =
        SceneBuilder::<3, Tait, Newtonian>::new(dx, [-0.1, -0.1, -0.1], [0.5, 0.3, 0.5]).unwrap();
    let w = b
        .add_material(Material::new(
            "water",
            Tait::new(1000.0, 15.0).unwrap(),
            Newtonian::new(1e-3).unwrap(),
        ))
        .unwrap();
    b.fill_box("column", w, [0.0, 0.0, 0.0], [0.1, 0.2, 0.2])
        .unwrap();
    b.add_tank("tank", w, [0.0, 0.0, 0.0], [0.4, 0.2, 0.4], 3)
        .unwrap();
    let config = SolverConfig {
        density_diffusion: Some(0.1),
        ..SolverConfig::default()
    };
    let mut s = Solver::new(
        b.build().unwrap(),
        WendlandC2::<3>::new(1.5 * dx).unwrap(),
        config,
    )
    .unwrap();
    let g0 = s.phase_gauges()[0];
    s.run_until(0.1, |_| {}).unwrap();
    let g = s.phase_gauges()[0];
    println!(
        "3-D: front {:.3} m -> {:.3} m after 0.1 s; {}",
        g0.front_x,
        g.front_x,
        s.summary()
    );
    assert_eq!(g.mass, g0.mass);
    // Ritter: the front of a dry-bed release moves at up to 2 sqrt(g h0);
    // after 0.1 s it must have advanced but not beyond 2 sqrt(g h0) t.
    let advance = g.front_x - g0.front_x;
    assert!(
        advance > 0.02 && advance < 2.0 * (9.81f64 * 0.2).sqrt() * 0.1,
        "advance {advance}"
    );
}
