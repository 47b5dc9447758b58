//! The bundled scenes the unit tests render (`scenes/` at the workspace's root).

use gse_core::scene::Scene;
use std::path::Path;

/// The bundled scene `scenes/{name}.toml`.
pub fn bundled(name: &str) -> Scene {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../../scenes/{name}.toml"));
    Scene::load(&path).unwrap_or_else(|e| panic!("{e}"))
}
