//! The kit's casters in Bevy's per-light visible lists (main world). Bevy's shadow views see
//! only shadow casters: `check_dir_light_mesh_visibility` and `check_point_light_mesh_visibility`
//! (bevy_light 0.19.1 src/lib.rs:342, 517) skip every `NotShadowCaster`, and the plugin makes the
//! kit's casters `NotShadowCaster`s so that Bevy's depth pass stops casting them black. This adds
//! them back to the lists of every shadow-casting directional light's cascades and spot light
//! with Bevy's own frustum tests, so that the kit's phase ([`crate::caster_phase`]) is culled and
//! queued per light view exactly as Bevy's `Shadow` phase is, and marks them visible, so that a
//! pane outside every camera's view is still extracted and still casts. (Bevy's `queue_shadows`
//! skips them again: a `NotShadowCaster`'s render instance has no `SHADOW_CASTER` flag.)
//!
//! It also measures, for each spot light, the nearest kit caster in front of it (the spot's
//! near plane, [`crate::spot`]).

use bevy::camera::primitives::{Aabb, CascadesFrusta, Frustum, Sphere};
use bevy::camera::visibility::{
    CascadesVisibleEntities, NoCpuCulling, NoFrustumCulling, RenderLayers, SetViewVisibility,
    VisibilityRange, VisibleEntityRanges, VisibleMeshEntities,
};
use bevy::math::Vec3A;
use bevy::prelude::*;

use crate::auto::CssmKitCaster;

/// The depth along a spot light's axis of the nearest kit caster in front of it, this frame
/// (infinite where none is): the plugin fits the spot's near plane to it. A required component
/// of `SpotLight`.
#[derive(Component, Clone, Copy, Debug, Reflect)]
#[reflect(Component)]
pub struct CssmSpotFit {
    pub nearest: f32,
}

impl Default for CssmSpotFit {
    fn default() -> Self {
        Self {
            nearest: f32::INFINITY,
        }
    }
}

/// A kit caster as the light views test it.
type CasterQuery = (
    Entity,
    &'static CssmKitCaster,
    &'static InheritedVisibility,
    &'static mut ViewVisibility,
    Option<&'static RenderLayers>,
    Option<&'static Aabb>,
    &'static GlobalTransform,
    Has<NoFrustumCulling>,
    Has<VisibilityRange>,
);

/// The kit's casters: Bevy's visibility skips them as `NotShadowCaster`s; `NoCpuCulling` ones are
/// in Bevy's GPU-culled lists of every light view already (bevy_pbr src/render/mesh.rs:2263).
type CasterFilter = (
    With<CssmKitCaster>,
    With<Mesh3d>,
    Without<NoCpuCulling>,
    Without<DirectionalLight>,
    Without<SpotLight>,
);

type DirectionalQuery = (
    &'static DirectionalLight,
    &'static CascadesFrusta,
    &'static mut CascadesVisibleEntities,
    Option<&'static RenderLayers>,
);

type SpotQuery = (
    &'static SpotLight,
    &'static ViewVisibility,
    &'static GlobalTransform,
    &'static Frustum,
    &'static mut VisibleMeshEntities,
    Option<&'static RenderLayers>,
    &'static mut CssmSpotFit,
);

/// Runs after Bevy's light visibility (which rebuilds the lists each frame) and before hidden
/// entities are marked invisible. Only for the views the kit draws: the cascades of the first
/// shadow-casting directional light for the first active 3D camera (as
/// [`crate::caster_pass`] picks them), and every shadow-casting spot light Bevy extracts (its
/// `ViewVisibility`).
pub(crate) fn add_casters_to_light_views(
    mut directional: Query<DirectionalQuery, Without<SpotLight>>,
    mut spots: Query<SpotQuery, Without<DirectionalLight>>,
    mut casters: Query<CasterQuery, CasterFilter>,
    cameras: Query<(Entity, &Camera), With<Camera3d>>,
    ranges: Option<Res<VisibleEntityRanges>>,
) {
    let camera = cameras.iter().find(|(_, c)| c.is_active).map(|(e, _)| e);
    let sun = directional.iter_mut().find(|(l, ..)| l.shadow_maps_enabled);
    if let (Some((_, frusta, mut visible, light_layers)), Some(view)) = (sun, camera) {
        let light_layers = light_layers.unwrap_or_default();
        if let Some(view_frusta) = frusta.frusta.get(&view) {
            // Bevy's system made one list per cascade frustum for this view.
            let lists = visible
                .entities
                .entry(view)
                .or_insert_with(|| vec![VisibleMeshEntities::default(); view_frusta.len()]);
            let mut added = false;
            for (
                entity,
                caster,
                inherited,
                mut view_visibility,
                layers,
                aabb,
                transform,
                no_culling,
                has_range,
            ) in &mut casters
            {
                // A surface that blocks no light casts nothing; an out-of-range level of detail
                // neither (as Bevy's own test).
                if !casts_into(caster, inherited, layers, light_layers)
                    || (has_range
                        && ranges
                            .as_ref()
                            .is_some_and(|r| !r.entity_is_in_range_of_view(entity, view)))
                {
                    continue;
                }
                let mut seen = false;
                for (frustum, list) in view_frusta.iter().zip(lists.iter_mut()) {
                    // No near-plane test: a caster may lie before the cascade's near plane
                    // (as Bevy's own test).
                    let inside = no_culling
                        || aabb.is_none_or(|aabb| {
                            frustum.intersects_obb(aabb, &transform.affine(), false, true)
                        });
                    if inside {
                        list.entities.push(entity);
                        seen = true;
                    }
                }
                if seen {
                    view_visibility.set_visible();
                    added = true;
                }
            }
            if added {
                lists.iter_mut().for_each(keep_sorted);
            }
        }
    }
    for (spot, spot_visibility, transform, frustum, mut visible, light_layers, mut fit) in
        &mut spots
    {
        let mut nearest = f32::INFINITY;
        if spot.shadow_maps_enabled && spot_visibility.get() {
            let light_layers = light_layers.unwrap_or_default();
            let reach = Sphere {
                center: Vec3A::from(transform.translation()),
                radius: spot.range,
            };
            let light_from_world = transform.to_matrix().inverse();
            let floor = crate::spot::near_floor(spot);
            let mut added = false;
            // Visibility ranges are not tested for spots (Bevy measures them from its shadow LOD
            // origin, `get_shadow_lod_origin`): every level of detail casts into a spot's map.
            for (
                entity,
                caster,
                inherited,
                mut view_visibility,
                layers,
                aabb,
                caster_at,
                no_culling,
                _,
            ) in &mut casters
            {
                if !casts_into(caster, inherited, layers, light_layers) {
                    continue;
                }
                let affine = caster_at.affine();
                let inside = no_culling
                    || aabb.is_none_or(|aabb| {
                        reach.intersects_obb(aabb, &affine)
                            && frustum.intersects_obb(aabb, &affine, true, true)
                    });
                if !inside {
                    continue;
                }
                visible.entities.push(entity);
                view_visibility.set_visible();
                added = true;
                if let Some(aabb) = aabb {
                    let depth = nearest_depth(light_from_world, caster_at.to_matrix(), aabb);
                    // A box reaching behind the near floor does not pull the plane in.
                    if depth > floor {
                        nearest = nearest.min(depth);
                    }
                }
            }
            if added {
                keep_sorted(&mut visible);
            }
        }
        if fit.nearest != nearest {
            fit.nearest = nearest;
        }
    }
}

/// Whether a kit caster casts into a light's views at all: it blocks some light (coverage above
/// 0; an additive surface blocks none), it is visible, and it shares a render layer with the light.
fn casts_into(
    caster: &CssmKitCaster,
    inherited: &InheritedVisibility,
    layers: Option<&RenderLayers>,
    light_layers: &RenderLayers,
) -> bool {
    caster.alpha > 0.0 && inherited.get() && light_layers.intersects(layers.unwrap_or_default())
}

/// The render world diffs the visible lists by binary search: they stay sorted, without repeats.
fn keep_sorted(list: &mut VisibleMeshEntities) {
    list.entities.sort_unstable();
    list.entities.dedup();
}

/// A box's nearest depth along a light's axis (its -Z): its centre's, less its half extents
/// carried onto the axis (exact for the oriented box).
pub(crate) fn nearest_depth(light_from_world: Mat4, world_from_local: Mat4, aabb: &Aabb) -> f32 {
    let light_from_local = light_from_world * world_from_local;
    let centre = light_from_local.transform_point3(aabb.center.into());
    let reach = light_from_local
        .row(2)
        .truncate()
        .abs()
        .dot(aabb.half_extents.into());
    -centre.z - reach
}
