//! Scenes from files: OBJ and glTF 2.0 (`.gltf`, `.glb`), picked by
//! content, and the readers of the files they refer to.

pub(crate) mod gltf_scene;
pub(crate) mod loader;
pub(crate) mod obj;
pub(crate) mod resources;
