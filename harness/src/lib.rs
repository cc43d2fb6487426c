//! Harness for the CSSM WGSL kit: validates the modules, runs them headless (lavapipe or any
//! Vulkan adapter, falling back to GL) over OBJ scenes, and measures what they compute.

pub mod kit;
pub mod validate;
