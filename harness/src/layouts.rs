//! The one list of Rust structs that mirror WGSL structs (uniform blocks, instance data), each
//! declared beside its type by that module's `mirrors()`. A test checks every entry against
//! naga's layout of the WGSL side, and that every `#[repr(C)]` struct of the harness is listed
//! here, so a struct added without its mirror fails a test instead of corrupting a buffer.

use crate::kit::mirror::Mirror;

/// Every mirrored struct of the harness.
pub fn all() -> Vec<Mirror> {
    [
        crate::methods::casters::mirrors(),
        crate::methods::cssm1::mirrors(),
        crate::methods::cssm2::mirrors(),
        crate::methods::cssm2::tiles::mirrors(),
        crate::gpu::scene::mirrors(),
        crate::receivers::view::mirrors(),
        crate::receivers::fog::mirrors(),
        crate::receivers::probe::mirrors(),
        crate::receivers::temporal_history::mirrors(),
        crate::receivers::shadow_motion::mirrors(),
    ]
    .concat()
}

/// One vertex or instance stream: the wgpu buffer layout the harness draws with, the entry
/// point that reads it, and the Rust field behind each location.
pub struct StreamMirror {
    pub rust: &'static str,
    pub layout: wgpu::VertexBufferLayout<'static>,
    /// The kit files composed to reach the entry point.
    pub parts: &'static [&'static str],
    pub entry: &'static str,
    /// `size_of` the Rust type (the layout's stride must be it).
    pub size: usize,
    /// (location, offset of the Rust field that fills it).
    pub fields: Vec<(u32, usize)>,
}

/// Every vertex and instance stream of the harness.
pub fn streams() -> Vec<StreamMirror> {
    use crate::gpu::streams::{self, ParticleInstance};
    use crate::receivers::fog::{self, FogPlane};
    use crate::scene::Vertex;
    use std::mem::{offset_of, size_of};
    let vertex = vec![
        (0, offset_of!(Vertex, position)),
        (1, offset_of!(Vertex, normal)),
        (2, offset_of!(Vertex, uv)),
    ];
    vec![
        StreamMirror {
            rust: "Vertex",
            layout: streams::vertex_layout(),
            parts: &["caster_mesh.wgsl"],
            entry: "vs_caster_mesh",
            size: size_of::<Vertex>(),
            fields: vertex.clone(),
        },
        StreamMirror {
            rust: "Vertex",
            layout: streams::vertex_layout(),
            parts: &["harness/visibility_none.wgsl", "harness/lit_surface.wgsl"],
            entry: "vs_lit",
            size: size_of::<Vertex>(),
            fields: vertex,
        },
        StreamMirror {
            rust: "Vertex (position only)",
            layout: streams::position_layout(),
            parts: &["caster_mesh.wgsl"],
            entry: "vs_caster_mesh_position",
            size: size_of::<Vertex>(),
            fields: vec![(0, offset_of!(Vertex, position))],
        },
        StreamMirror {
            rust: "ParticleInstance",
            layout: streams::particle_layout(),
            parts: &["caster_particles.wgsl"],
            entry: "vs_caster_particles",
            size: size_of::<ParticleInstance>(),
            fields: vec![
                (0, offset_of!(ParticleInstance, center_radius)),
                (1, offset_of!(ParticleInstance, translucency)),
            ],
        },
        StreamMirror {
            rust: "FogPlane",
            layout: fog::plane_layout(),
            parts: &["harness/visibility_none.wgsl", "fog_planes.wgsl"],
            entry: "vs_fog_plane",
            size: size_of::<FogPlane>(),
            fields: vec![
                (0, offset_of!(FogPlane, ndc_rect)),
                (1, offset_of!(FogPlane, depth_spacing)),
            ],
        },
    ]
}
