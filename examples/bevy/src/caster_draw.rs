//! The caster pass's GPU side (render world): the per-view and per-caster uniforms and their one
//! bind group, and the passes themselves, each light view's phase drawn into its map (cleared to
//! 1.0, MIN-blended: the paper's CSSM2 steps 7-8) inside Bevy's `Core3d` runs
//! ([`crate::caster_pass`] schedules them).

use bevy::ecs::system::SystemParam;
use bevy::pbr::{ShadowView, ViewLightEntities};
use bevy::prelude::*;
use bevy::render::render_asset::RenderAssets;
use bevy::render::render_phase::ViewBinnedRenderPhases;
use bevy::render::render_resource::*;
use bevy::render::renderer::{RenderContext, RenderDevice, RenderQueue, ViewQuery};
use bevy::render::texture::GpuImage;
use bevy::render::view::ExtractedView;

use crate::caster_pass::{CssmFrame, CssmLightView, RenderCssmCasters, Slot};
use crate::caster_phase::{CasterPipeline, CssmCasterPhase};
use crate::{CssmSettings, CssmShadowMap};

/// `CssmPass` of caster.wgsl.
#[derive(ShaderType, Clone, Default)]
pub(crate) struct PassUniform {
    light_from_world: Mat4,
    seed: u32,
    one_for_all: u32,
    pad0: u32,
    pad1: u32,
}

/// `CssmCasterDraw` of caster.wgsl: one per distinct caster.
#[derive(ShaderType, Clone, Copy, Default)]
pub(crate) struct DrawUniform {
    pub transmission: Vec4,
}

/// The caster pass's buffers and its one bind group (made again only when a buffer grows).
#[derive(Resource, Default)]
pub(crate) struct CasterBindGroup {
    passes: DynamicUniformBuffer<PassUniform>,
    draws: DynamicUniformBuffer<DrawUniform>,
    pub slot_offsets: Vec<u32>,
    pub group: Option<BindGroup>,
    made_with: Option<(BufferId, BufferId)>,
}

pub(crate) fn prepare_uniforms(
    frame: Res<CssmFrame>,
    settings: Option<Res<CssmSettings>>,
    mut views: Query<&mut CssmLightView>,
    mut casters: ResMut<RenderCssmCasters>,
    mut buffers: ResMut<CasterBindGroup>,
    device: Res<RenderDevice>,
    queue: Res<RenderQueue>,
) {
    let one_for_all = settings.is_none_or(|s| s.one_for_all) as u32;
    let buffers = &mut *buffers;
    buffers.passes.clear();
    for mut view in &mut views {
        view.pass_offset = buffers.passes.push(&PassUniform {
            light_from_world: view.light_from_world,
            seed: frame.seed,
            one_for_all,
            ..default()
        });
    }
    // A dynamic buffer needs one element for its binding even when nothing is drawn.
    if buffers.passes.is_empty() {
        buffers.passes.push(&PassUniform::default());
    }
    buffers.passes.write_buffer(&device, &queue);
    if casters.table_changed || buffers.slot_offsets.is_empty() {
        casters.table_changed = false;
        buffers.draws.clear();
        buffers.slot_offsets = casters
            .values
            .iter()
            .map(|(value, _)| {
                buffers.draws.push(&DrawUniform {
                    transmission: *value,
                })
            })
            .collect();
        if buffers.slot_offsets.is_empty() {
            buffers.draws.push(&DrawUniform::default());
        }
        buffers.draws.write_buffer(&device, &queue);
    }
}

pub(crate) fn prepare_bind_group(
    mut buffers: ResMut<CasterBindGroup>,
    pipeline: Res<CasterPipeline>,
    cache: Res<PipelineCache>,
    device: Res<RenderDevice>,
) {
    let buffers = &mut *buffers;
    let (Some(passes), Some(draws)) = (buffers.passes.buffer(), buffers.draws.buffer()) else {
        return;
    };
    let ids = (passes.id(), draws.id());
    if buffers.made_with == Some(ids) {
        return;
    }
    let (Some(pass), Some(draw)) = (buffers.passes.binding(), buffers.draws.binding()) else {
        return;
    };
    buffers.group = Some(device.create_bind_group(
        "cssm_caster",
        &cache.get_bind_group_layout(&pipeline.kit_layout),
        &BindGroupEntries::sequential((pass, draw)),
    ));
    buffers.made_with = Some(ids);
}

/// What every light view's pass reads.
#[derive(SystemParam)]
pub(crate) struct PassResources<'w> {
    phases: Res<'w, ViewBinnedRenderPhases<CssmCasterPhase>>,
    map: Option<Res<'w, CssmShadowMap>>,
    images: Res<'w, RenderAssets<GpuImage>>,
    settings: Option<Res<'w, CssmSettings>>,
}

impl PassResources<'_> {
    /// The maps, where the kit draws at all (off: no pass, and the receivers ignore the maps).
    fn map(&self) -> Option<&CssmShadowMap> {
        let enabled = self.settings.as_ref().is_none_or(|s| s.enabled);
        self.map.as_deref().filter(|_| enabled)
    }
}

/// Draws one light view's phase into its map (cleared first: the kit's maps start at the far
/// plane, no occluder in any channel).
fn draw_view(
    world: &World,
    resources: &PassResources,
    ctx: &mut RenderContext,
    view_entity: Entity,
    view: &ExtractedView,
    light_view: &CssmLightView,
) {
    let Some(map) = resources.map() else {
        return;
    };
    let (phases, images) = (&resources.phases, &resources.images);
    let image = match light_view.slot {
        Slot::Cascade(k) => &map.cascades[k],
        Slot::Spot(k) => &map.spots[k],
    };
    let (Some(target), Some(phase)) = (images.get(image), phases.get(&view.retained_view_entity))
    else {
        return;
    };
    let mut pass = ctx.begin_tracked_render_pass(RenderPassDescriptor {
        label: Some("cssm_translucent_casters"),
        color_attachments: &[Some(RenderPassColorAttachment {
            view: &target.texture_view,
            depth_slice: None,
            resolve_target: None,
            ops: Operations {
                load: LoadOp::Clear(LinearRgba::WHITE.into()),
                store: StoreOp::Store,
            },
        })],
        depth_stencil_attachment: None,
        timestamp_writes: None,
        occlusion_query_set: None,
        multiview_mask: None,
    });
    if let Err(err) = phase.render(&mut pass, world, view_entity) {
        error!("cssm: the translucent caster pass failed: {err:?}");
    }
}

/// The cascades, in the camera's own `Core3d` run (Bevy's cascade views are in its
/// `ViewLightEntities`).
pub(crate) fn draw_cascades(
    world: &World,
    camera: ViewQuery<&ViewLightEntities>,
    lights: Query<(&ExtractedView, &CssmLightView)>,
    resources: PassResources,
    mut ctx: RenderContext,
) {
    for &entity in &camera.into_inner().lights {
        if let Ok((view, light_view)) = lights.get(entity) {
            draw_view(world, &resources, &mut ctx, entity, view, light_view);
        }
    }
}

/// The spot lights, in their own `Core3d` runs (Bevy runs one per spot view, before the cameras).
pub(crate) fn draw_spots(
    world: &World,
    spot: ViewQuery<(Entity, &ExtractedView, &CssmLightView), With<ShadowView>>,
    resources: PassResources,
    mut ctx: RenderContext,
) {
    let (entity, view, light_view) = spot.into_inner();
    if matches!(light_view.slot, Slot::Spot(_)) {
        draw_view(world, &resources, &mut ctx, entity, view, light_view);
    }
}
