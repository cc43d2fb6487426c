//! The translucent caster pass: which of Bevy's shadow views the kit draws into its coloured
//! maps (each cascade of the shadow-casting directional light for the first active 3D camera,
//! then each spot light of [`crate::spot`]), what it extracts (the settings, the seed, the
//! casters' classifications) and where its systems run. The passes ([`crate::caster_draw`]) are
//! recorded inside Bevy's `Core3d` runs right after its own early shadow passes: the indirect
//! draw parameters that Bevy's GPU preprocessing wrote for the kit's phase are valid there (the
//! late pass rewrites them, bevy_pbr 0.19.1 src/render/gpu_preprocess.rs:436-451).

use bevy::core_pipeline::mip_generation::experimental::depth::early_downsample_depth;
use bevy::core_pipeline::schedule::Core3d;
use bevy::pbr::{
    init_prepass_pipeline, per_view_shadow_pass, prepare_lights, shared_shadow_pass, LightEntity,
    MeshPipeline, PrepassPipeline, EARLY_SHADOW_PASS,
};
use bevy::platform::collections::{HashMap, HashSet};
use bevy::prelude::*;
use bevy::render::batching::gpu_preprocessing::{GpuPreprocessingMode, GpuPreprocessingSupport};
use bevy::render::camera::{DirtySpecializationSystems, DirtySpecializations};
use bevy::render::render_phase::{
    AddRenderCommand, BinnedRenderPhasePlugin, DrawFunctions, ViewBinnedRenderPhases,
};
use bevy::render::render_resource::binding_types::uniform_buffer;
use bevy::render::render_resource::*;
use bevy::render::sync_world::{MainEntity, MainEntityHashMap, RenderEntity};
use bevy::render::view::{ExtractedView, NoIndirectDrawing};
use bevy::render::{
    Extract, ExtractSchedule, Render, RenderApp, RenderDebugFlags, RenderStartup, RenderSystems,
};

use crate::auto::CssmKitCaster;
use crate::caster_draw::{
    draw_cascades, draw_spots, prepare_bind_group, prepare_uniforms, CasterBindGroup, DrawUniform,
    PassUniform,
};
use crate::caster_phase::{
    queue_casters, CasterPipeline, CssmCasterPhase, DrawCssmCaster, FreshCasterViews,
    PendingCasterQueues,
};
use crate::light_views::CssmSpotFit;
use crate::spot::{spots_to_cast, write_light_table, ExtractedSpot};
use crate::{CssmSettings, SeedPerFrame, MAX_CASCADES};
use bevy::light::SpotLight;
use bevy::render::camera::TemporalJitter;

/// What the kit draws this frame (render world).
#[derive(Resource, Default)]
pub(crate) struct CssmFrame {
    /// The seed to draw with (the settings' own, advanced per frame as they say).
    pub seed: u32,
    /// The shadow-casting directional light (render entity) and the 3D camera whose cascades
    /// the kit draws.
    pub directional: Option<(Entity, MainEntity)>,
}

/// Which of [`CssmShadowMap`]'s maps a light view draws.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) enum Slot {
    Cascade(usize),
    Spot(usize),
}

/// On each of Bevy's light views that the kit draws (render world, this frame).
#[derive(Component, Clone, Copy)]
pub(crate) struct CssmLightView {
    pub slot: Slot,
    /// World to the kit's light clip space (forward depth).
    pub light_from_world: Mat4,
    /// This view's `CssmPass` in the pass buffer.
    pub pass_offset: u32,
}

/// The spot lights the kit casts for this frame (render world), in [`CssmShadowMap::spots`]'
/// order: what the receivers' light table says.
#[derive(Resource, Default)]
pub(crate) struct ExtractedSpots(pub Vec<ExtractedSpot>);

/// The kit's casters (render world), kept across frames: each entity's slot in a table of the
/// distinct transmissions (so instances of one glass share a slot, and a batch).
#[derive(Resource, Default)]
pub(crate) struct RenderCssmCasters {
    pub slots: MainEntityHashMap<u32>,
    /// rgb: transmission, a: coverage, per slot; with how many entities use each.
    pub(crate) values: Vec<(Vec4, u32)>,
    by_value: HashMap<[u32; 4], u32>,
    free: Vec<u32>,
    pub(crate) table_changed: bool,
}

impl RenderCssmCasters {
    /// The transmission an entity casts now.
    fn value_of(&self, entity: MainEntity) -> Option<Vec4> {
        self.slots
            .get(&entity)
            .map(|slot| self.values[*slot as usize].0)
    }

    fn release(&mut self, entity: MainEntity) {
        let Some(slot) = self.slots.remove(&entity) else {
            return;
        };
        let (value, users) = &mut self.values[slot as usize];
        *users -= 1;
        if *users == 0 {
            self.by_value.remove(&value.to_array().map(f32::to_bits));
            self.free.push(slot);
        }
    }

    fn assign(&mut self, entity: MainEntity, value: Vec4) {
        let bits = value.to_array().map(f32::to_bits);
        let slot = match self.by_value.get(&bits) {
            Some(&slot) => slot,
            None => {
                let slot = match self.free.pop() {
                    Some(slot) => {
                        self.values[slot as usize] = (value, 0);
                        slot
                    }
                    None => {
                        self.values.push((value, 0));
                        self.values.len() as u32 - 1
                    }
                };
                self.by_value.insert(bits, slot);
                self.table_changed = true;
                slot
            }
        };
        self.values[slot as usize].1 += 1;
        self.slots.insert(entity, slot);
    }
}

pub fn build(app: &mut App) {
    app.add_plugins(
        BinnedRenderPhasePlugin::<CssmCasterPhase, MeshPipeline>::new(RenderDebugFlags::default()),
    );
    let Some(render_app) = app.get_sub_app_mut(RenderApp) else {
        return;
    };
    render_app
        .init_resource::<CssmFrame>()
        .init_resource::<ExtractedSpots>()
        .init_resource::<RenderCssmCasters>()
        .init_resource::<CasterBindGroup>()
        .init_resource::<DrawFunctions<CssmCasterPhase>>()
        .init_resource::<SpecializedMeshPipelines<CasterPipeline>>()
        .init_resource::<PendingCasterQueues>()
        .init_resource::<FreshCasterViews>()
        .add_render_command::<CssmCasterPhase, DrawCssmCaster>()
        .add_systems(RenderStartup, init_pipeline.after(init_prepass_pipeline))
        .add_systems(
            ExtractSchedule,
            (
                extract_frame,
                extract_casters.in_set(DirtySpecializationSystems::CheckForChanges),
            ),
        )
        .add_systems(
            Render,
            (
                prepare_light_views
                    .in_set(RenderSystems::CreateViews)
                    .after(prepare_lights),
                queue_casters.in_set(RenderSystems::QueueMeshes),
                (prepare_uniforms, prepare_bind_group)
                    .chain()
                    .in_set(RenderSystems::PrepareBindGroups),
                // After Bevy's prepare_lights (RenderSystems::CreateViews) numbered its lights.
                write_light_table.in_set(RenderSystems::PrepareBindGroups),
            ),
        )
        .add_systems(
            Core3d,
            (
                draw_cascades
                    .after(per_view_shadow_pass::<EARLY_SHADOW_PASS>)
                    .before(early_downsample_depth),
                draw_spots
                    .after(shared_shadow_pass::<EARLY_SHADOW_PASS>)
                    .before(early_downsample_depth),
            ),
        );
}

fn init_pipeline(mut commands: Commands, prepass: Res<PrepassPipeline>) {
    let kit_layout = BindGroupLayoutDescriptor::new(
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
        prepass: prepass.clone(),
        kit_layout,
    });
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

/// A spot light (visible in some camera's clusters, as Bevy extracts them), with its render-world
/// entity and its nearest caster.
type SpotQuery = (
    &'static SpotLight,
    &'static GlobalTransform,
    &'static ViewVisibility,
    &'static RenderEntity,
    &'static CssmSpotFit,
);

#[allow(clippy::too_many_arguments)]
fn extract_frame(
    mut frame: ResMut<CssmFrame>,
    lights: Extract<Query<(&RenderEntity, &DirectionalLight)>>,
    cameras: Extract<Query<CameraQuery, With<Camera3d>>>,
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
    let shadowed: Vec<Entity> = lights
        .iter()
        .filter(|(_, l)| l.shadow_maps_enabled)
        .map(|(e, _)| e.id())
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
    frame.directional = shadowed
        .first()
        .zip(active.first())
        .map(|(light, (camera, _))| (*light, MainEntity::from(*camera)));
    extracted_spots.0 = spots_to_cast(
        spots
            .iter()
            .map(|(s, t, v, e, fit)| (s, t, v.get(), e.id(), fit.nearest)),
        &mut warned_spots,
    );
}

/// The kit casters' classifications, as they change. An entity whose classification changed
/// (or that left the kit) goes into Bevy's `DirtySpecializations`, so that Bevy's `Shadow` phase
/// and the kit's both take it out of their bins and queue it again where it now belongs (Bevy's
/// `queue_shadows` checks the `NotShadowCaster` flag only when it queues).
fn extract_casters(
    mut casters: ResMut<RenderCssmCasters>,
    changed: Extract<Query<(Entity, &CssmKitCaster), Changed<CssmKitCaster>>>,
    mut removed: Extract<RemovedComponents<CssmKitCaster>>,
    mut dirty: ResMut<DirtySpecializations>,
) {
    for entity in removed.read() {
        let entity = MainEntity::from(entity);
        casters.release(entity);
        dirty.changed_renderables.insert(entity);
    }
    for (entity, caster) in &changed {
        let entity = MainEntity::from(entity);
        // A surface that blocks no light casts nothing.
        let value = (caster.alpha > 0.0).then(|| caster.t.extend(caster.alpha));
        if value.is_some() && casters.value_of(entity) == value {
            continue;
        }
        casters.release(entity);
        if let Some(value) = value {
            casters.assign(entity, value);
        }
        dirty.changed_renderables.insert(entity);
    }
}

/// One of Bevy's light views, whether it draws without indirect parameters, and whether the
/// kit drew it last frame.
type LightViewQuery = (
    Entity,
    &'static ExtractedView,
    &'static LightEntity,
    Has<NoIndirectDrawing>,
    Option<&'static mut CssmLightView>,
);

/// Marks the light views the kit draws this frame and gives each a phase (after Bevy's
/// prepare_lights made the views; the phase's preprocessing mode is Bevy's for the view).
#[allow(clippy::too_many_arguments)]
fn prepare_light_views(
    mut commands: Commands,
    frame: Res<CssmFrame>,
    spots: Res<ExtractedSpots>,
    mut views: Query<LightViewQuery>,
    gpu_preprocessing: Res<GpuPreprocessingSupport>,
    mut phases: ResMut<ViewBinnedRenderPhases<CssmCasterPhase>>,
    mut fresh: ResMut<FreshCasterViews>,
    mut live: Local<HashSet<bevy::render::view::RetainedViewEntity>>,
) {
    live.clear();
    fresh.clear();
    for (entity, view, light, no_indirect, marked) in &mut views {
        let drawn = match *light {
            LightEntity::Directional {
                light_entity,
                cascade_index,
            } => frame
                .directional
                .filter(|(light, camera)| {
                    *light == light_entity
                        && view.retained_view_entity.auxiliary_entity == *camera
                        && cascade_index < MAX_CASCADES
                })
                .and(view.clip_from_world)
                .map(|clip| (Slot::Cascade(cascade_index), forward_depth(clip))),
            LightEntity::Spot { light_entity } => spots
                .0
                .iter()
                .position(|s| s.render_entity == light_entity)
                .map(|k| (Slot::Spot(k), spots.0[k].light_from_world)),
            LightEntity::Point { .. } => None,
        };
        let Some((slot, light_from_world)) = drawn else {
            if marked.is_some() {
                commands.entity(entity).remove::<CssmLightView>();
            }
            continue;
        };
        // Bevy keeps its light views across frames: the mark is updated in place.
        match marked {
            Some(mut marked) => {
                marked.slot = slot;
                marked.light_from_world = light_from_world;
            }
            None => {
                commands.entity(entity).insert(CssmLightView {
                    slot,
                    light_from_world,
                    pass_offset: 0,
                });
            }
        }
        let rve = view.retained_view_entity;
        let mode = if no_indirect {
            gpu_preprocessing.min(GpuPreprocessingMode::PreprocessingOnly)
        } else {
            gpu_preprocessing.max_supported_mode
        };
        if !phases.contains_key(&rve) {
            fresh.insert(rve);
        }
        phases.prepare_for_new_frame(rve, mode);
        live.insert(rve);
    }
    phases.retain(|rve, _| live.contains(rve));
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

    #[test]
    fn instances_of_one_glass_share_a_slot_and_a_freed_slot_is_reused() {
        let mut casters = RenderCssmCasters::default();
        let red = Vec4::new(1.0, 0.2, 0.2, 0.8);
        let (a, b, c) = (
            MainEntity::from(Entity::from_raw_u32(1).unwrap()),
            MainEntity::from(Entity::from_raw_u32(2).unwrap()),
            MainEntity::from(Entity::from_raw_u32(3).unwrap()),
        );
        casters.assign(a, red);
        casters.assign(b, red);
        assert_eq!(casters.slots[&a], casters.slots[&b]);
        assert_eq!(casters.values.len(), 1);
        casters.release(a);
        casters.release(b);
        casters.assign(c, Vec4::ONE);
        assert_eq!(casters.values.len(), 1, "the freed slot is reused");
        assert_eq!(casters.values[casters.slots[&c] as usize].0, Vec4::ONE);
    }
}
