//! Harness for the CSSM WGSL kit: validates the modules, runs them headless (lavapipe or any
//! Vulkan adapter, falling back to GL) over OBJ and glTF scenes, and measures what they compute.
//!
//! The folders are the architecture, each using only those above it in this list (the order
//! `tests/architecture.rs` checks):
//! - `testing`: how a test that cannot run something here says so.
//! - `plot`: pictures: PNG output, text, charts.
//! - `scene`: the scene model (OBJ, MTL, glTF, textures, scene files, particles); no GPU types.
//! - `kit`: the WGSL kit as files: headers, composition, naga reflection, validation, WESL.
//! - `gpu`: the device, shader modules, passes, the scene uploaded to the GPU, vertex streams.
//! - `methods`: shadow methods (one table), their caster passes and visibility bindings.
//! - `reference`: the exact CPU ray cast the measurements compare against.
//! - `receivers`: what looks a method's shadow up (one table): the camera pass, fog, probes,
//!   shading points.
//! - `generate`: the paper's scenes as deterministic generators.
//! - `studies`: measurements: accuracy, bench, stress, compare, plots, the design studies.
//! - `layouts`: every Rust struct that mirrors a WGSL one, checked against naga.
//! - `cli`: the `cssm` command, one file per subcommand.

pub mod cli;
pub mod generate;
pub mod gpu;
pub mod kit;
pub mod layouts;
pub mod methods;
pub mod plot;
pub mod receivers;
pub mod reference;
pub mod scene;
pub mod studies;
pub mod testing;
