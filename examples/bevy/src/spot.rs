//! Spot lights: each shadow-casting `SpotLight` (up to [`MAX_SPOTS`]) gets a coloured map of its
//! own, drawn from a perspective projection fitted to the kit's casters, and the receivers
//! reweight that light's term (found among Bevy's clustered lights by its index) by the kit's
//! visibility in it.
//!
//! Bevy's own spot shadow view is an infinite reverse-Z perspective (bevy_pbr 0.19.1
//! src/render/light.rs, `create_spot_shadow_map`): its depth 1 - near / d leaves an Rgba16Float
//! map a depth step of d^2 / near x 2^-11 (half a metre at 10 m for Bevy's near of 0.1 m), so the
//! kit's map has its own near plane, just in front of the nearest caster, and its far plane at the
//! light's range.

use bevy::pbr::GlobalClusterableObjectMeta;
use bevy::prelude::*;
use bevy::render::render_asset::RenderAssets;
use bevy::render::render_resource::{encase, ShaderSize, ShaderType};
use bevy::render::renderer::RenderQueue;
use bevy::render::storage::GpuShaderBuffer;

use crate::CssmShadowMap;

/// The most spot lights the kit casts for.
pub const MAX_SPOTS: usize = 2;

/// A spot light the kit casts for (render world).
#[derive(Clone, Copy, Debug)]
pub(crate) struct ExtractedSpot {
    /// The light's render-world entity (Bevy's clustered-light table is keyed by it).
    pub render_entity: Entity,
    /// World to the kit's light clip space (forward depth, 0 near).
    pub light_from_world: Mat4,
}

/// `CssmSpot` of receiver.wgsl (`active` is a WGSL reserved word: `used`).
#[derive(ShaderType, Clone, Copy, Default)]
pub(crate) struct GpuSpot {
    light_from_world: Mat4,
    /// Bevy's index of the light in `clustered_lights.data`.
    index: u32,
    /// 0: no light in this slot.
    used: u32,
    pad0: u32,
    pad1: u32,
}

/// `CssmLights` of receiver.wgsl: the receivers' per-frame light table.
#[derive(ShaderType, Clone, Copy, Default)]
pub(crate) struct GpuLights {
    spots: [GpuSpot; MAX_SPOTS],
}

/// The table's size in bytes (the storage buffer the plugin makes for it).
pub(crate) fn table_size() -> usize {
    GpuLights::SHADER_SIZE.get() as usize
}

/// The spot lights the kit casts for: the first [`MAX_SPOTS`] visible ones with shadows (in query
/// order; more get one warning), each with its projection fitted to its nearest caster.
pub(crate) fn spots_to_cast<'a>(
    spots: impl Iterator<Item = (&'a SpotLight, &'a GlobalTransform, bool, Entity, f32)>,
    warned: &mut bool,
) -> Vec<ExtractedSpot> {
    let shadowed: Vec<_> = spots
        .filter(|(s, _, visible, _, _)| s.shadow_maps_enabled && *visible)
        .collect();
    if shadowed.len() > MAX_SPOTS && !*warned {
        warn!(
            "cssm: {} shadow-casting spot lights; the plugin casts for the first {MAX_SPOTS}",
            shadowed.len()
        );
        *warned = true;
    }
    shadowed
        .into_iter()
        .take(MAX_SPOTS)
        .map(
            |(spot, transform, _, render_entity, nearest)| ExtractedSpot {
                render_entity,
                light_from_world: spot_light_from_world(transform.to_matrix(), spot, nearest),
            },
        )
        .collect()
}

/// The nearest the kit's near plane comes to a spot light: Bevy's `shadow_map_near_z`, and at
/// least 1/1000 of the range.
pub(crate) fn near_floor(spot: &SpotLight) -> f32 {
    spot.shadow_map_near_z.max(spot.range.max(1e-3) * 1e-3)
}

/// The kit's projection for a spot at `world_from_light` (looking down its -Z, Bevy's forward):
/// a perspective of twice the outer angle out to the light's range, its near plane just in front
/// of `nearest` (the depth along the axis of the nearest caster beyond [`near_floor`],
/// [`crate::light_views`]; infinite for none).
pub(crate) fn spot_light_from_world(
    world_from_light: Mat4,
    spot: &SpotLight,
    nearest: f32,
) -> Mat4 {
    let far = spot.range.max(1e-3);
    let floor = near_floor(spot);
    let near = if nearest.is_finite() {
        (0.9 * nearest).clamp(floor, 0.5 * far)
    } else {
        floor
    };
    let fov = (2.0 * spot.outer_angle).clamp(1e-3, std::f32::consts::PI - 1e-3);
    Mat4::perspective_rh(fov, 1.0, near, far) * world_from_light.inverse()
}

/// Writes the receivers' light table: each spot's projection and Bevy's index for it (known
/// only once Bevy has prepared its lights this frame).
pub(crate) fn write_light_table(
    spots: Res<crate::caster_pass::ExtractedSpots>,
    meta: Option<Res<GlobalClusterableObjectMeta>>,
    map: Option<Res<CssmShadowMap>>,
    buffers: Res<RenderAssets<GpuShaderBuffer>>,
    queue: Res<RenderQueue>,
) {
    let (Some(meta), Some(map)) = (meta, map) else {
        return;
    };
    let Some(buffer) = buffers.get(&map.lights) else {
        return;
    };
    let mut table = GpuLights::default();
    for (slot, spot) in table.spots.iter_mut().zip(&spots.0) {
        let Some(index) = meta.entity_to_index.get(&spot.render_entity) else {
            continue;
        };
        *slot = GpuSpot {
            light_from_world: spot.light_from_world,
            index: *index as u32,
            used: 1,
            ..default()
        };
    }
    let mut bytes = encase::StorageBuffer::new(Vec::new());
    bytes
        .write(&table)
        .expect("the light table encodes into a Vec");
    queue.write_buffer(&buffer.buffer, 0, bytes.as_ref());
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::light_views::nearest_depth;
    use bevy::camera::primitives::Aabb;

    #[test]
    fn a_spots_near_plane_sits_in_front_of_its_nearest_caster() {
        // A spot 12 m up looking down, a pane whose top is 10 m below it (a 1 m box centred 2.5
        // m below the top, rotated and moved: its nearest point is what counts), and a box behind
        // the light (its depth is below the floor: it does not count).
        let world_from_light = Mat4::from_translation(Vec3::new(0.0, 12.0, 0.0))
            * Mat4::from_rotation_x(-std::f32::consts::FRAC_PI_2);
        let light_from_world = world_from_light.inverse();
        let pane = Aabb::from_min_max(Vec3::new(-1.0, -3.0, -0.5), Vec3::new(1.0, -2.0, 0.5));
        let pane_at = Mat4::from_translation(Vec3::new(0.5, 4.0, 0.0)) * Mat4::from_rotation_y(0.7);
        let behind = Aabb::from_min_max(Vec3::splat(-1.0), Vec3::splat(1.0));
        let behind_at = Mat4::from_translation(Vec3::new(0.0, 20.0, 0.0));
        let spot = SpotLight {
            outer_angle: 0.6,
            range: 30.0,
            shadow_map_near_z: 0.1,
            ..default()
        };
        let pane_depth = nearest_depth(light_from_world, pane_at, &pane);
        assert!((pane_depth - 10.0).abs() < 1e-4, "{pane_depth}");
        assert!(nearest_depth(light_from_world, behind_at, &behind) < near_floor(&spot));
        let m = spot_light_from_world(world_from_light, &spot, pane_depth);
        let depth = |p: Vec3| {
            let c = m * p.extend(1.0);
            c.z / c.w
        };
        // Near at 0.9 x 10 m: the caster is in front of the far plane, behind the near one.
        assert!(
            (depth(Vec3::new(0.0, 3.0, 0.0)) - 0.0).abs() < 1e-4,
            "near plane at 9 m"
        );
        assert!(
            (depth(Vec3::new(0.0, -18.0, 0.0)) - 1.0).abs() < 1e-4,
            "far plane at the range"
        );
        let caster = depth(Vec3::new(0.5, 2.0, 0.0));
        assert!(caster > 0.0 && caster < 1.0, "{caster}");
        // The straight-down axis lands on the map's centre.
        let c = m * Vec4::new(0.0, 0.0, 0.0, 1.0);
        assert!((c.x / c.w).abs() < 1e-5 && (c.y / c.w).abs() < 1e-5);
        // No caster: the near plane at the floor.
        let bare = spot_light_from_world(world_from_light, &spot, f32::INFINITY);
        let c = bare * Vec4::new(0.0, 12.0 - near_floor(&spot), 0.0, 1.0);
        assert!((c.z / c.w).abs() < 1e-4);
    }
}
