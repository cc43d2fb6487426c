//! The `cssm-bevy` plugin's integration tests, headless (lavapipe in CI), in one test binary: each
//! Bevy test binary took about 24 s to compile and link on the 2-core CI machine, so six took
//! more than two minutes of CI (measured at 128af7e). A module per scene; `common` holds what
//! they share.

mod common;

mod bevy_glass;
mod bevy_gltf;
mod bevy_gltf_spot;
mod bevy_instances;
mod bevy_limits;
mod bevy_mesh_path;
