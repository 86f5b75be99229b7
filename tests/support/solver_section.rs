//! What the scene-file tests share: a small valid scene file, the same
//! with a given `[solver]` section, and its check.

use sph::scene_file::{check, SceneFile};
use std::path::Path;

/// A small valid scene file: a water column against the left wall of a
/// 0.4 × 0.3 m tank, 1 cm spacing, run for 0.01 s.
pub const BASE: &str = r#"[scene]
name = "t"
dimension = 2
spacing = 0.01
domain = { min = [-0.05, -0.05], max = [0.45, 0.4] }

[[material]]
name = "water"
rest_density = 1000.0
sound_speed = 20.0
rheology = { model = "newtonian", viscosity = 1e-3 }

[[geometry]]
kind = "fluid_box"
name = "column"
material = "water"
min = [0, 0]
max = [0.1, 0.2]

[[geometry]]
kind = "tank"
name = "tank"
material = "water"
min = [0, 0]
max = [0.4, 0.3]
layers = 3

[run]
t_end = 0.01
"#;

/// [`BASE`] with `solver` as its `[solver]` section.
pub fn file(solver: &str) -> String {
    format!("{BASE}\n[solver]\n{solver}\n")
}

/// The scene-file check of [`file`]`(solver)` under the name `name`, its
/// error as text.
pub fn checked(name: &str, solver: &str) -> Result<(), String> {
    let path = Path::new(name);
    let f = SceneFile::parse(&file(solver), path, &[]).map_err(|e| e.to_string())?;
    check(&f, path).map(|_| ()).map_err(|e| e.to_string())
}
