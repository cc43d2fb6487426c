//! Harness for the CSSM WGSL kit: validates the modules, runs them headless (lavapipe or any
//! Vulkan adapter, falling back to GL) over OBJ scenes, and measures what they compute.

pub mod accuracy;
pub mod bench;
pub mod casters;
pub mod compare;
pub mod diagnostics;
pub mod fog;
pub mod generate;
pub mod gpu;
pub mod gpu_scene;
pub mod image_io;
pub mod kit;
pub mod measure;
pub mod methods;
pub mod mirror;
pub mod plot;
pub mod probe;
pub mod receivers;
pub mod reference;
pub mod render;
pub mod scene;
pub mod stress;
pub mod text;
pub mod validate;
pub mod variants;
pub mod wesl;
