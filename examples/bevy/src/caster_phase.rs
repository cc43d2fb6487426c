//! The kit's casters as a render phase of Bevy's own shadow views: `CssmCasterPhase`, binned and
//! GPU-preprocessed like Bevy's `Shadow` phase (bevy_pbr 0.19.1 src/render/light.rs:2688), queued
//! from the same per-light visible lists (the kit's casters are in them through
//! [`crate::light_views`]) and drawn with Bevy's mesh draw commands, so skinned, morphed and
//! instanced glass deforms, batches and is culled as Bevy's opaque casters are. Bins are kept
//! between frames: an entity is queued again only when it becomes visible in a view or is
//! dirty in Bevy's `DirtySpecializations` (where the plugin also puts an entity whose
//! classification changed, [`crate::caster_pass`]).

use std::ops::Range;

use bevy::asset::UntypedAssetId;
use bevy::ecs::query::ROQueryItem;
use bevy::ecs::system::lifetimeless::{Read, SRes};
use bevy::ecs::system::SystemParamItem;
use bevy::mesh::MeshVertexBufferLayoutRef;
use bevy::pbr::{
    setup_morph_and_skinning_defs, DrawMesh, LightEntity, MeshPipelineKey, PrepassPipeline,
    RenderMeshInstances, SetMeshBindGroup, SetPrepassViewBindGroup, SetPrepassViewEmptyBindGroup,
};
use bevy::platform::collections::HashSet;
use bevy::prelude::*;
use bevy::render::batching::gpu_preprocessing::GpuPreprocessingSupport;
use bevy::render::camera::{DirtySpecializations, PendingQueues};
use bevy::render::mesh::allocator::{MeshAllocator, MeshSlabs};
use bevy::render::mesh::RenderMesh;
use bevy::render::render_asset::RenderAssets;
use bevy::render::render_phase::{
    BinnedPhaseItem, BinnedRenderPhaseType, CachedRenderPipelinePhaseItem, DrawFunctionId,
    DrawFunctions, PhaseItem, PhaseItemBatchSetKey, PhaseItemExtraIndex, RenderCommand,
    RenderCommandResult, SetItemPipeline, TrackedRenderPass, ViewBinnedRenderPhases,
};
use bevy::render::render_resource::*;
use bevy::render::sync_world::MainEntity;
use bevy::render::view::{
    ExtractedView, RenderShadowMapVisibleEntities, RenderVisibleEntities, RetainedViewEntity,
};

use crate::caster_draw::CasterBindGroup;
use crate::caster_pass::{CssmLightView, RenderCssmCasters};
use crate::shaders;

/// One kit caster drawn into one light view's coloured map.
pub struct CssmCasterPhase {
    pub batch_set_key: CasterBatchSetKey,
    pub bin_key: CasterBinKey,
    pub representative_entity: (Entity, MainEntity),
    pub batch_range: Range<u32>,
    pub extra_index: PhaseItemExtraIndex,
}

/// What must match for casters to be multi-drawn together: the pipeline, the caster's
/// transmission (its slot in the plugin's table: a dynamic offset of group 3) and the mesh slabs.
#[derive(Clone, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct CasterBatchSetKey {
    pub pipeline: CachedRenderPipelineId,
    pub draw_function: DrawFunctionId,
    pub transmission_slot: u32,
    pub slabs: MeshSlabs,
}

impl PhaseItemBatchSetKey for CasterBatchSetKey {
    fn indexed(&self) -> bool {
        self.slabs.index_slab_id.is_some()
    }
}

#[derive(Clone, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub struct CasterBinKey {
    pub asset_id: UntypedAssetId,
}

impl PhaseItem for CssmCasterPhase {
    fn entity(&self) -> Entity {
        self.representative_entity.0
    }
    fn main_entity(&self) -> MainEntity {
        self.representative_entity.1
    }
    fn draw_function(&self) -> DrawFunctionId {
        self.batch_set_key.draw_function
    }
    fn batch_range(&self) -> &Range<u32> {
        &self.batch_range
    }
    fn batch_range_mut(&mut self) -> &mut Range<u32> {
        &mut self.batch_range
    }
    fn extra_index(&self) -> PhaseItemExtraIndex {
        self.extra_index.clone()
    }
    fn batch_range_and_extra_index_mut(&mut self) -> (&mut Range<u32>, &mut PhaseItemExtraIndex) {
        (&mut self.batch_range, &mut self.extra_index)
    }
}

impl BinnedPhaseItem for CssmCasterPhase {
    type BatchSetKey = CasterBatchSetKey;
    type BinKey = CasterBinKey;

    fn new(
        batch_set_key: CasterBatchSetKey,
        bin_key: CasterBinKey,
        representative_entity: (Entity, MainEntity),
        batch_range: Range<u32>,
        extra_index: PhaseItemExtraIndex,
    ) -> Self {
        Self {
            batch_set_key,
            bin_key,
            representative_entity,
            batch_range,
            extra_index,
        }
    }
}

impl CachedRenderPipelinePhaseItem for CssmCasterPhase {
    fn cached_pipeline(&self) -> CachedRenderPipelineId {
        self.batch_set_key.pipeline
    }
}

/// Bevy's shadow pass layout (its prepass view, empty and mesh groups at 0-2, bevy_pbr 0.19.1
/// src/prepass/mod.rs:400-554) and the kit's group 3: the light view's pass and the caster's
/// transmission.
pub(crate) type DrawCssmCaster = (
    SetItemPipeline,
    SetPrepassViewBindGroup<0>,
    SetPrepassViewEmptyBindGroup<1>,
    SetMeshBindGroup<2>,
    SetCssmCasterBindGroup<3>,
    DrawMesh,
);

/// Binds group 3 at the view's pass offset and the item's transmission slot.
pub(crate) struct SetCssmCasterBindGroup<const I: usize>;

impl<const I: usize> RenderCommand<CssmCasterPhase> for SetCssmCasterBindGroup<I> {
    type Param = SRes<CasterBindGroup>;
    type ViewQuery = Read<CssmLightView>;
    type ItemQuery = ();

    fn render<'w>(
        item: &CssmCasterPhase,
        view: ROQueryItem<'w, '_, Self::ViewQuery>,
        _entity: Option<()>,
        bind_group: SystemParamItem<'w, '_, Self::Param>,
        pass: &mut TrackedRenderPass<'w>,
    ) -> RenderCommandResult {
        let bind_group = bind_group.into_inner();
        let (Some(group), Some(&slot_offset)) = (
            &bind_group.group,
            bind_group
                .slot_offsets
                .get(item.batch_set_key.transmission_slot as usize),
        ) else {
            return RenderCommandResult::Skip;
        };
        pass.set_bind_group(I, group, &[view.pass_offset, slot_offset]);
        RenderCommandResult::Success
    }
}

/// The caster pipeline: Bevy's prepass layouts (so that `SetMeshBindGroup` and the prepass view
/// group bind as in Bevy's shadow pass) with the kit's fragment stage and group 3.
#[derive(Resource)]
pub struct CasterPipeline {
    pub prepass: PrepassPipeline,
    pub kit_layout: BindGroupLayoutDescriptor,
}

impl SpecializedMeshPipeline for CasterPipeline {
    type Key = MeshPipelineKey;

    fn specialize(
        &self,
        key: MeshPipelineKey,
        layout: &MeshVertexBufferLayoutRef,
    ) -> Result<RenderPipelineDescriptor, SpecializedMeshPipelineError> {
        let mut shader_defs = Vec::new();
        let mut attributes = vec![Mesh::ATTRIBUTE_POSITION.at_shader_location(0)];
        // SKINNED and MORPH_TARGETS as Bevy's prepass sets them (joints at locations 5 and 6).
        let mesh_layout = setup_morph_and_skinning_defs(
            &self.prepass.mesh_layouts,
            layout,
            5,
            &key,
            &mut shader_defs,
            &mut attributes,
            self.prepass.skins_use_uniform_buffers,
        );
        // MIN over colour and alpha, factors One (WebGPU's Min ignores them, but they must be
        // valid).
        let min = BlendComponent {
            src_factor: BlendFactor::One,
            dst_factor: BlendFactor::One,
            operation: BlendOperation::Min,
        };
        Ok(RenderPipelineDescriptor {
            label: Some("cssm_translucent_casters".into()),
            layout: vec![
                self.prepass.view_layout_no_motion_vectors.clone(),
                self.prepass.empty_layout.clone(),
                mesh_layout,
                self.kit_layout.clone(),
            ],
            vertex: VertexState {
                shader: shaders::CASTER,
                shader_defs: shader_defs.clone(),
                entry_point: Some("vertex".into()),
                buffers: vec![layout.0.get_layout(&attributes)?],
            },
            // Both faces: a pane is one sheet of glass whichever way the light crosses it.
            primitive: PrimitiveState {
                topology: key.primitive_topology(),
                strip_index_format: key.strip_index_format(),
                cull_mode: None,
                ..default()
            },
            fragment: Some(FragmentState {
                shader: shaders::CASTER,
                shader_defs,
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
        })
    }
}

/// Meshes that could not be queued yet (not extracted or not loaded), per view.
#[derive(Resource, Default, Deref, DerefMut)]
pub struct PendingCasterQueues(pub PendingQueues);

/// Light views whose phase was created this frame: every visible caster is queued in them.
#[derive(Resource, Default, Deref, DerefMut)]
pub struct FreshCasterViews(pub HashSet<RetainedViewEntity>);

/// A light view's visible meshes (bevy_pbr's `get_shadow_map_visible_entities`, light.rs:2915,
/// which is private and panics where this returns `None`).
fn visible_in<'w>(
    lists: &'w Query<&RenderShadowMapVisibleEntities>,
    light: &LightEntity,
    view: &ExtractedView,
) -> Option<&'w RenderVisibleEntities> {
    match light {
        LightEntity::Directional { light_entity, .. } => lists
            .get(*light_entity)
            .ok()?
            .subviews
            .get(&view.retained_view_entity),
        LightEntity::Spot { light_entity } => {
            let key = RetainedViewEntity {
                main_entity: view.retained_view_entity.main_entity,
                auxiliary_entity: MainEntity::from(Entity::PLACEHOLDER),
                subview_index: 0,
            };
            lists.get(*light_entity).ok()?.subviews.get(&key)
        }
        LightEntity::Point { .. } => None,
    }
}

/// Queues the kit's casters into each light view's phase (`RenderSystems::QueueMeshes`), as
/// bevy_pbr's `queue_shadows` (light.rs:2556) does for Bevy's casters.
#[allow(clippy::too_many_arguments)]
pub fn queue_casters(
    casters: Res<RenderCssmCasters>,
    mesh_instances: Res<RenderMeshInstances>,
    render_meshes: Res<RenderAssets<RenderMesh>>,
    mesh_allocator: Res<MeshAllocator>,
    gpu_preprocessing: Res<GpuPreprocessingSupport>,
    draw_functions: Res<DrawFunctions<CssmCasterPhase>>,
    pipeline: Res<CasterPipeline>,
    mut pipelines: ResMut<SpecializedMeshPipelines<CasterPipeline>>,
    cache: Res<PipelineCache>,
    mut phases: ResMut<ViewBinnedRenderPhases<CssmCasterPhase>>,
    views: Query<(
        &ExtractedView,
        &LightEntity,
        Option<&bevy::camera::visibility::RenderLayers>,
    )>,
    lists: Query<&RenderShadowMapVisibleEntities>,
    dirty: Res<DirtySpecializations>,
    mut pending: ResMut<PendingCasterQueues>,
    fresh: Res<FreshCasterViews>,
) {
    let draw_function = draw_functions.read().id::<DrawCssmCaster>();
    let mut live = HashSet::new();
    for (view, light, view_layers) in &views {
        let rve = view.retained_view_entity;
        let Some(phase) = phases.get_mut(&rve) else {
            continue;
        };
        live.insert(rve);
        let Some(visible) = visible_in(&lists, light, view).and_then(|v| v.get::<Mesh3d>()) else {
            continue;
        };
        let view_pending = pending.prepare_for_new_frame(rve);
        // Entities that left the view or are dirty (a changed classification included:
        // [`crate::caster_pass`] marks those in `DirtySpecializations`).
        for main_entity in dirty.iter_to_dequeue(rve, visible) {
            phase.remove(*main_entity);
        }
        // Newly visible or dirty entities (all visible ones in a fresh phase), and those that
        // could not be queued before.
        let to_queue: HashSet<(Entity, MainEntity)> = if fresh.contains(&rve) {
            visible.iter_visible().map(|(e, m)| (*e, *m)).collect()
        } else {
            dirty
                .iter_to_queue(rve, visible, &view_pending.prev_frame)
                .map(|(e, m)| (*e, *m))
                .collect()
        };
        let view_layers = view_layers.cloned().unwrap_or_default();
        for (render_entity, main_entity) in to_queue {
            let Some(&slot) = casters.slots.get(&main_entity) else {
                // Not a kit caster (Bevy's own casters are in the same lists).
                continue;
            };
            let (Some(instance), Some(mesh)) = (
                mesh_instances.render_mesh_queue_data(main_entity),
                mesh_instances
                    .mesh_asset_id(main_entity)
                    .and_then(|id| render_meshes.get(id)),
            ) else {
                view_pending
                    .current_frame
                    .insert((render_entity, main_entity));
                continue;
            };
            if !view_layers.intersects(instance.render_layers.as_ref().unwrap_or_default()) {
                continue;
            }
            let mut key = MeshPipelineKey::from_bits_retain(mesh.key_bits.bits());
            // The mesh bind group Bevy binds for a lightmapped mesh has its lightmap entries
            // (bevy_pbr light.rs:2460).
            if instance.lightmap_slab_index().is_some() {
                key |= MeshPipelineKey::LIGHTMAPPED;
            }
            let pipeline_id = match pipelines.specialize(&cache, &pipeline, key, &mesh.layout) {
                Ok(id) => id,
                Err(err) => {
                    error!("cssm: a caster's mesh cannot be drawn: {err}");
                    continue;
                }
            };
            let Some(slabs) = mesh_allocator.mesh_slabs(&instance.mesh_asset_id()) else {
                view_pending
                    .current_frame
                    .insert((render_entity, main_entity));
                continue;
            };
            phase.add(
                CasterBatchSetKey {
                    pipeline: pipeline_id,
                    draw_function,
                    transmission_slot: slot,
                    slabs,
                },
                CasterBinKey {
                    asset_id: instance.mesh_asset_id().into(),
                },
                (render_entity, main_entity),
                instance.current_uniform_index,
                BinnedRenderPhaseType::mesh(instance.should_batch(), &gpu_preprocessing),
            );
        }
    }
    pending.expire_stale_views(&live);
}
