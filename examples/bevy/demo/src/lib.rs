//! The `cssm-bevy` plugin's demo and test bench (not the plugin: a user depends on `cssm-bevy`
//! alone): the demo scene, a windowless app that renders into an image and reads it back, and
//! a harness scene file (`scenes/*.toml`) spawned as Bevy entities.

pub mod demo;
pub mod headless;
pub mod scene_file;
