//! The translucent caster pass: the kit's casters (the entities [`crate::auto`] marked) extracted
//! with their meshes, transforms and transmissions, drawn each frame into each cascade's
//! coloured map (cleared to 1.0, MIN-blended: the paper's CSSM2 steps 7-8) before any camera
//! renders, from the shadow-casting directional light's cascades for the first active 3D camera
//! (Bevy's reverse-Z matrices turned into the kit's forward depth).

use std::collections::HashMap;

use bevy::core_pipeline::schedule::camera_driver;
use bevy::light::{Cascades, DirectionalLight};
use bevy::mesh::{MeshVertexBufferLayoutRef, VertexBufferLayout};
use bevy::prelude::*;
use bevy::render::mesh::allocator::MeshAllocator;
use bevy::render::mesh::{RenderMesh, RenderMeshBufferInfo};
use bevy::render::render_asset::RenderAssets;
use bevy::render::render_resource::binding_types::uniform_buffer;
use bevy::render::render_resource::*;
use bevy::render::renderer::{
    RenderContext, RenderDevice, RenderGraph, RenderGraphSystems, RenderQueue,
};
use bevy::render::texture::GpuImage;
use bevy::render::{Extract, ExtractSchedule, Render, RenderApp, RenderSystems};

use crate::auto::CssmKitCaster;
use crate::spot::{spots_to_cast, write_light_table, ExtractedSpot};
use crate::{shaders, CssmSettings, CssmShadowMap, SeedPerFrame, MAX_CASCADES};
use bevy::camera::primitives::Aabb;
use bevy::light::SpotLight;
use bevy::render::camera::TemporalJitter;
use bevy::render::sync_world::RenderEntity;

/// `CssmPass` of caster.wgsl.
#[derive(ShaderType, Clone, Default)]
struct PassUniform {
    light_from_world: Mat4,
    seed: u32,
    one_for_all: u32,
    pad0: u32,
    pad1: u32,
}

/// `CssmCasterDraw` of caster.wgsl.
#[derive(ShaderType, Clone, Default)]
struct DrawUniform {
    world_from_local: Mat4,
    transmission: Vec4,
}

struct ExtractedCaster {
    mesh: AssetId<Mesh>,
    draw: DrawUniform,
}

/// What the pass draws this frame (render world).
#[derive(Resource, Default)]
struct CssmFrame {
    /// The seed to draw with (the settings' own, advanced per frame as they say).
    seed: u32,
    /// The maps to draw and each one's world to light clip space in the kit's forward depth:
    /// the cascades of the shadow-casting directional light for the 3D camera (at most
    /// [`MAX_CASCADES`]), then the spot lights (at most [`crate::MAX_SPOTS`]).
    passes: Vec<(Slot, Mat4)>,
    casters: Vec<ExtractedCaster>,
}

/// Which of [`CssmShadowMap`]'s maps a pass draws.
#[derive(Clone, Copy, Debug)]
enum Slot {
    Cascade(usize),
    Spot(usize),
}

/// The spot lights the kit casts for this frame (render world), in [`CssmShadowMap::spots`]'
/// order: what the receivers' light table says.
#[derive(Resource, Default)]
pub(crate) struct ExtractedSpots(pub Vec<ExtractedSpot>);

#[derive(Resource)]
struct CasterPipeline {
    layout: BindGroupLayoutDescriptor,
    /// One pipeline per vertex layout of the casters' meshes (positions at location 0).
    by_layout: HashMap<MeshVertexBufferLayoutRef, CachedRenderPipelineId>,
}

#[derive(Resource, Default)]
struct CasterBuffers {
    /// One per cascade.
    passes: DynamicUniformBuffer<PassUniform>,
    pass_offsets: Vec<u32>,
    draws: DynamicUniformBuffer<DrawUniform>,
    offsets: Vec<u32>,
    bind_group: Option<BindGroup>,
}

pub fn build(app: &mut App) {
    let Some(render_app) = app.get_sub_app_mut(RenderApp) else {
        return;
    };
    render_app
        .init_resource::<CssmFrame>()
        .init_resource::<ExtractedSpots>()
        .init_resource::<CasterBuffers>()
        .add_systems(bevy::render::RenderStartup, init_pipeline)
        .add_systems(ExtractSchedule, extract_casters)
        .add_systems(
            Render,
            (
                queue_pipelines.in_set(RenderSystems::Queue),
                prepare_buffers.in_set(RenderSystems::PrepareBindGroups),
                // After Bevy's prepare_lights (RenderSystems::CreateViews) numbered its lights.
                write_light_table.in_set(RenderSystems::PrepareBindGroups),
            ),
        )
        .add_systems(
            RenderGraph,
            caster_pass
                .in_set(RenderGraphSystems::Render)
                .before(camera_driver),
        );
}

/// Bevy's cascades map near to 1 and far to 0; the kit's depth is 0 near, 1 far: z' = w - z.
fn forward_depth(reverse_z: Mat4) -> Mat4 {
    Mat4::from_cols(
        Vec4::X,
        Vec4::Y,
        Vec4::new(0.0, 0.0, -1.0, 0.0),
        Vec4::new(0.0, 0.0, 1.0, 1.0),
    ) * reverse_z
}

/// A 3D camera: whether it renders, and whether TAA jitters it.
type CameraQuery = (Entity, &'static Camera, Has<TemporalJitter>);

/// A kit caster: its mesh, transform, classification, visibility and bounds (for a spot's near
/// plane).
type CasterQuery = (
    &'static Mesh3d,
    &'static GlobalTransform,
    &'static CssmKitCaster,
    &'static InheritedVisibility,
    Option<&'static Aabb>,
);

/// A spot light, with its render-world entity.
type SpotQuery = (
    &'static SpotLight,
    &'static GlobalTransform,
    &'static InheritedVisibility,
    &'static RenderEntity,
);

#[allow(clippy::too_many_arguments)]
fn extract_casters(
    mut frame: ResMut<CssmFrame>,
    lights: Extract<Query<(&DirectionalLight, &Cascades)>>,
    cameras: Extract<Query<CameraQuery, With<Camera3d>>>,
    casters: Extract<Query<CasterQuery>>,
    spots: Extract<Query<SpotQuery>>,
    mut extracted_spots: ResMut<ExtractedSpots>,
    settings: Extract<Option<Res<CssmSettings>>>,
    mut warned: Local<bool>,
    mut warned_spots: Local<bool>,
    mut frames: Local<u32>,
) {
    // The maps are drawn for the one directional light with shadow maps (the receivers find the
    // same light among Bevy's by its shadow flag) and the cascades of the first active 3D camera
    // (Bevy also computes cascades for 2D cameras: the receivers read the 3D camera's).
    let shadowed: Vec<&Cascades> = lights
        .iter()
        .filter(|(l, _)| l.shadow_maps_enabled)
        .map(|(_, c)| c)
        .collect();
    let active: Vec<(Entity, bool)> = cameras
        .iter()
        .filter(|(_, c, _)| c.is_active)
        .map(|(e, _, jitter)| (e, jitter))
        .collect();
    let settings = settings.as_deref().cloned().unwrap_or_default();
    let advance = match settings.seed_per_frame {
        SeedPerFrame::Always => true,
        SeedPerFrame::Never => false,
        SeedPerFrame::WithTemporalJitter => active.first().is_some_and(|(_, jitter)| *jitter),
    };
    *frames = frames.wrapping_add(1);
    frame.seed = if advance {
        settings.seed.wrapping_add(*frames)
    } else {
        settings.seed
    };
    if (shadowed.len() > 1 || active.len() > 1) && !*warned {
        warn!(
            "cssm: {} shadow-casting directional lights and {} active 3D cameras; the plugin supports one of each and uses the first",
            shadowed.len(),
            active.len()
        );
        *warned = true;
    }
    frame.passes.clear();
    if let (Some(cascades), Some((camera, _))) = (shadowed.first(), active.first()) {
        if let Some(list) = cascades.cascades.get(camera) {
            frame.passes.extend(
                list.iter()
                    .take(MAX_CASCADES)
                    .enumerate()
                    .map(|(k, c)| (Slot::Cascade(k), forward_depth(c.clip_from_world))),
            );
        }
    }
    // Spot lights with shadows, fitted to the casters' bounds.
    let boxes: Vec<(Mat4, &Aabb)> = casters
        .iter()
        .filter_map(|(_, t, _, _, aabb)| aabb.map(|a| (t.to_matrix(), a)))
        .collect();
    extracted_spots.0 = spots_to_cast(
        spots.iter().map(|(s, t, v, e)| (s, t, v.get(), e.id())),
        boxes.iter().copied(),
        &mut warned_spots,
    );
    frame.passes.extend(
        extracted_spots
            .0
            .iter()
            .enumerate()
            .map(|(k, spot)| (Slot::Spot(k), spot.light_from_world)),
    );
    frame.casters.clear();
    for (mesh, transform, caster, visible, _) in &casters {
        // Hidden glass casts nothing (Bevy's shadow pass skips hidden meshes too), nor does a
        // surface that blocks no light.
        if !visible.get() || caster.alpha <= 0.0 {
            continue;
        }
        frame.casters.push(ExtractedCaster {
            mesh: mesh.id(),
            draw: DrawUniform {
                world_from_local: transform.to_matrix(),
                transmission: caster.t.extend(caster.alpha),
            },
        });
    }
}

fn init_pipeline(mut commands: Commands) {
    let layout = BindGroupLayoutDescriptor::new(
        "cssm_caster",
        &BindGroupLayoutEntries::sequential(
            ShaderStages::VERTEX_FRAGMENT,
            (
                uniform_buffer::<PassUniform>(true),
                uniform_buffer::<DrawUniform>(true),
            ),
        ),
    );
    commands.insert_resource(CasterPipeline {
        layout,
        by_layout: HashMap::new(),
    });
}

fn descriptor(
    layout: &BindGroupLayoutDescriptor,
    vertex: VertexBufferLayout,
) -> RenderPipelineDescriptor {
    // MIN over colour and alpha, factors One (WebGPU's Min ignores them, but they must be valid).
    let min = BlendComponent {
        src_factor: BlendFactor::One,
        dst_factor: BlendFactor::One,
        operation: BlendOperation::Min,
    };
    RenderPipelineDescriptor {
        label: Some("cssm_translucent_casters".into()),
        layout: vec![layout.clone()],
        vertex: VertexState {
            shader: shaders::CASTER,
            shader_defs: vec![],
            entry_point: Some("vertex".into()),
            buffers: vec![vertex],
        },
        // Both faces: a pane is one sheet of glass whichever way the light crosses it.
        primitive: PrimitiveState {
            cull_mode: None,
            ..default()
        },
        fragment: Some(FragmentState {
            shader: shaders::CASTER,
            shader_defs: vec![],
            entry_point: Some("fragment".into()),
            targets: vec![Some(ColorTargetState {
                format: TextureFormat::Rgba16Float,
                blend: Some(BlendState {
                    color: min,
                    alpha: min,
                }),
                write_mask: ColorWrites::ALL,
            })],
        }),
        ..default()
    }
}

fn queue_pipelines(
    frame: Res<CssmFrame>,
    meshes: Res<RenderAssets<RenderMesh>>,
    cache: Res<PipelineCache>,
    mut pipeline: ResMut<CasterPipeline>,
) {
    for caster in &frame.casters {
        let Some(mesh) = meshes.get(caster.mesh) else {
            continue;
        };
        if pipeline.by_layout.contains_key(&mesh.layout) {
            continue;
        }
        let vertex = match mesh
            .layout
            .0
            .get_layout(&[Mesh::ATTRIBUTE_POSITION.at_shader_location(0)])
        {
            Ok(v) => v,
            Err(e) => {
                error!("cssm: a caster's mesh has no positions: {e}");
                continue;
            }
        };
        let id = cache.queue_render_pipeline(descriptor(&pipeline.layout, vertex));
        pipeline.by_layout.insert(mesh.layout.clone(), id);
    }
}

fn prepare_buffers(
    frame: Res<CssmFrame>,
    settings: Option<Res<CssmSettings>>,
    pipeline: Res<CasterPipeline>,
    cache: Res<PipelineCache>,
    device: Res<RenderDevice>,
    queue: Res<RenderQueue>,
    mut buffers: ResMut<CasterBuffers>,
) {
    let settings = settings.map(|s| s.clone()).unwrap_or_default();
    let buffers = &mut *buffers;
    buffers.passes.clear();
    buffers.pass_offsets.clear();
    for (_, light_from_world) in &frame.passes {
        let offset = buffers.passes.push(&PassUniform {
            light_from_world: *light_from_world,
            seed: frame.seed,
            one_for_all: settings.one_for_all as u32,
            ..default()
        });
        buffers.pass_offsets.push(offset);
    }
    if frame.passes.is_empty() {
        buffers.passes.push(&PassUniform::default());
    }
    buffers.passes.write_buffer(&device, &queue);
    buffers.draws.clear();
    buffers.offsets.clear();
    for caster in &frame.casters {
        let offset = buffers.draws.push(&caster.draw);
        buffers.offsets.push(offset);
    }
    // A dynamic buffer needs one element for its binding even when nothing is drawn.
    if frame.casters.is_empty() {
        buffers.draws.push(&DrawUniform::default());
    }
    buffers.draws.write_buffer(&device, &queue);
    let (Some(pass), Some(draws)) = (buffers.passes.binding(), buffers.draws.binding()) else {
        buffers.bind_group = None;
        return;
    };
    buffers.bind_group = Some(device.create_bind_group(
        "cssm_caster",
        &cache.get_bind_group_layout(&pipeline.layout),
        &BindGroupEntries::sequential((pass, draws)),
    ));
}

#[allow(clippy::too_many_arguments)]
fn caster_pass(
    mut ctx: RenderContext,
    frame: Res<CssmFrame>,
    map: Option<Res<CssmShadowMap>>,
    images: Res<RenderAssets<GpuImage>>,
    meshes: Res<RenderAssets<RenderMesh>>,
    allocator: Res<MeshAllocator>,
    pipeline: Res<CasterPipeline>,
    cache: Res<PipelineCache>,
    buffers: Res<CasterBuffers>,
    settings: Option<Res<CssmSettings>>,
) {
    // Off: no pass at all (the receivers ignore the map), so the kit costs nothing.
    if settings.is_some_and(|s| !s.enabled) {
        return;
    }
    let (Some(map), Some(bind_group)) = (map, &buffers.bind_group) else {
        return;
    };
    for ((slot, _), pass_offset) in frame.passes.iter().zip(&buffers.pass_offsets) {
        let image = match slot {
            Slot::Cascade(k) => &map.cascades[*k],
            Slot::Spot(k) => &map.spots[*k],
        };
        let Some(target) = images.get(image) else {
            continue;
        };
        let mut pass = ctx
            .command_encoder()
            .begin_render_pass(&RenderPassDescriptor {
                label: Some("cssm_translucent_casters"),
                color_attachments: &[Some(RenderPassColorAttachment {
                    view: &target.texture_view,
                    depth_slice: None,
                    resolve_target: None,
                    ops: Operations {
                        // The kit's maps start at the far plane: no occluder in any channel.
                        load: LoadOp::Clear(LinearRgba::WHITE.into()),
                        store: StoreOp::Store,
                    },
                })],
                ..default()
            });
        for (caster, offset) in frame.casters.iter().zip(&buffers.offsets) {
            let Some(mesh) = meshes.get(caster.mesh) else {
                continue;
            };
            let Some(render_pipeline) = pipeline
                .by_layout
                .get(&mesh.layout)
                .and_then(|id| cache.get_render_pipeline(*id))
            else {
                continue;
            };
            let Some(vertices) = allocator.mesh_vertex_slice(&caster.mesh) else {
                continue;
            };
            pass.set_pipeline(render_pipeline);
            pass.set_bind_group(0, bind_group, &[*pass_offset, *offset]);
            pass.set_vertex_buffer(0, *vertices.buffer.slice(..));
            match &mesh.buffer_info {
                RenderMeshBufferInfo::Indexed {
                    count,
                    index_format,
                } => {
                    let Some(indices) = allocator.mesh_index_slice(&caster.mesh) else {
                        continue;
                    };
                    pass.set_index_buffer(*indices.buffer.slice(..), *index_format);
                    pass.draw_indexed(
                        indices.range.start..indices.range.start + count,
                        vertices.range.start as i32,
                        0..1,
                    );
                }
                RenderMeshBufferInfo::NonIndexed => pass.draw(vertices.range.clone(), 0..1),
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn bevy_reverse_z_cascades_become_the_kits_forward_depth() {
        // A cascade as bevy_light builds it (cascade.rs, 0.19.1): z' = z / (max - min) + 1, the
        // near plane (z = 0 in light view) at 1, the far one (z = -(max - min)) at 0.
        let range = 8.0;
        let reverse = Mat4::from_cols(
            Vec4::X,
            Vec4::Y,
            Vec4::new(0.0, 0.0, 1.0 / range, 0.0),
            Vec4::new(0.0, 0.0, 1.0, 1.0),
        );
        let forward = forward_depth(reverse);
        let depth = |z: f32| {
            let c = forward * Vec4::new(0.3, -0.2, z, 1.0);
            c.z / c.w
        };
        assert!((depth(0.0) - 0.0).abs() < 1e-6, "near plane at 0");
        assert!((depth(-range) - 1.0).abs() < 1e-6, "far plane at 1");
        assert!(
            depth(1.0) < 0.0,
            "casters between the light and the near plane stay in front"
        );
        assert_eq!((forward * Vec4::new(0.3, -0.2, -2.0, 1.0)).x, 0.3);
    }
}
