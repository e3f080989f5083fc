//! The scene file: binary glTF 2.0 (`.glb`) with `EXT_mesh_gpu_instancing`.
//!
//! (Implemented by the scene-file work; see `write` and `read`.)
