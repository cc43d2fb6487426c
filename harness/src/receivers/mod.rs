//! Receivers: what looks a method's shadow up. Each is a kit module composed after any method's
//! visibility module (`visibility_*.wgsl`), so a receiver is written once for every method.
//! `RECEIVERS` is their one table; the camera pass (`camera`) draws every camera receiver the
//! scene has, in its order. Shared by all: `view::ReceiverView` (wgsl/shadow_receiver.wgsl),
//! filled from the scene. Adding a receiver is its file and one row.

pub mod camera;
pub mod camera_receiver;
pub mod fog;
pub mod meshes;
pub mod particles;
pub mod pipeline;
pub mod probe;
pub mod shading_points;
pub mod shadow_motion;
pub mod temporal_history;
pub mod view;

use camera_receiver::{BuiltReceiver, CameraSetup};

/// One row of the receiver table.
pub struct ReceiverSpec {
    pub name: &'static str,
    /// The modules (kit names) composed after a method's visibility module.
    pub modules: &'static [&'static str],
    /// Its camera-pass form, built where the scene has it (None inside: the scene has none of
    /// it); None for receivers outside the camera pass.
    pub camera: Option<fn(&CameraSetup<'_>) -> BuiltReceiver>,
}

/// Every receiver, in the order the camera pass builds and draws them.
pub const RECEIVERS: &[ReceiverSpec] = &[
    ReceiverSpec {
        name: "meshes",
        modules: &[meshes::MODULE],
        camera: Some(meshes::Meshes::build),
    },
    ReceiverSpec {
        name: "particles",
        modules: &[particles::MODULE],
        camera: Some(particles::Particles::build),
    },
    ReceiverSpec {
        name: "fog",
        modules: &[fog::PLANES_MODULE, fog::RAYMARCH_MODULE],
        camera: Some(fog::FogReceiver::build),
    },
    ReceiverSpec {
        name: "shading points",
        modules: &[shading_points::MODULE],
        camera: None,
    },
    ReceiverSpec {
        name: "probes",
        modules: &[probe::MODULE],
        camera: None,
    },
];
