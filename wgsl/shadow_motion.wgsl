// SPDX-License-Identifier: MIT OR Apache-2.0
// shadow_motion.wgsl: library. How far a receiver's shadow has slid since last frame under a
// moving light, for temporal_visibility.wgsl's light-aware history (its visibility input's a):
// a history older than the time its shadow took to cross a fraction of the filter is stale.
// Paper: McGuire & Enderton 2011 do not address motion (sec. 6). The blocker search is that of
//   percentage-closer soft shadows (Fernando, SIGGRAPH 2005 sketch), here keeping the nearest
//   blocker, whose shadow moves furthest.
// requires: shadow_space.wgsl
// conventions: see shadow_space.wgsl (receivers outside the map are unshadowed: no motion; the
//   search compares against the receiver plane, reach 0.5). depth_map: a depth shadow map of
//   every caster, translucent ones included (an engine's ordinary shadow map drawn with its
//   glass), bound as unfilterable-float (WebGPU binds a depth32float view so; naga cannot emit
//   GLSL for loads from a texture_depth_2d); its texels are the unit of every result.
//   light_from_world and world_from_light: this frame's light and its inverse;
//   previous_light_from_world: last frame's. Divide the slide by the lookup's filter radius in
//   the same texels (CSSM2 and its MSAA form: 7 x CSSM2_TAP_SCALE; 9-tap PCF: 2; deep: 1) before
//   handing it to temporal_visibility.wgsl.

// The depth of the nearest caster in front of the receiver at s within radius_texels of it (a
// 3 x 3 grid over the lookup's footprint, each tap against the receiver's plane), or s.z where
// there is none.
fn shadow_motion_blocker_depth(depth_map: texture_2d<f32>, s: vec3f, radius_texels: f32, depth_gradient: vec2f, depth_bias: f32) -> f32 {
    let size = vec2i(textureDimensions(depth_map));
    let plane = shadow_receiver_plane(s, depth_gradient, vec2f(size), 0.5, depth_bias);
    var nearest = s.z;
    for (var j = -1; j <= 1; j++) {
        for (var i = -1; i <= 1; i++) {
            let offset = vec2f(f32(i), f32(j)) * radius_texels;
            let t = vec2i(floor(s.xy * vec2f(size) + offset));
            if (any(t < vec2i(0)) || any(t >= size)) {
                continue;
            }
            let d = textureLoad(depth_map, t, 0).r;
            if (d < shadow_tap_depth(plane, offset)) {
                nearest = min(nearest, d);
            }
        }
    }
    return nearest;
}

// Texels the shadow of a caster at blocker_depth over the receiver at world has slid across the
// receiver since last frame. This frame the two lie on one ray of the light; last frame's light
// projects them apart by exactly that slide (both points in the previous map). 0 where no caster
// is in front (blocker_depth >= the receiver's depth), outside the map or under a still light.
// Where it cannot be known (a point behind last frame's spot light, a degenerate matrix) it is
// the whole map, which turns the history off rather than trusting it; never above that.
fn shadow_motion_texels(
    world: vec3f,
    blocker_depth: f32,
    light_from_world: mat4x4f,
    world_from_light: mat4x4f,
    previous_light_from_world: mat4x4f,
    map_size: vec2f,
) -> f32 {
    let unknown = max(map_size.x, map_size.y);
    let s = shadow_coord_from_light_clip(light_from_world * vec4f(world, 1.0));
    if (s.z != s.z) {
        return unknown;
    }
    if (!shadow_coord_in_map(s) || !(blocker_depth < s.z)) {
        return 0.0;
    }
    let b = world_from_light * vec4f(2.0 * s.x - 1.0, 1.0 - 2.0 * s.y, blocker_depth, 1.0);
    let here_clip = previous_light_from_world * vec4f(world, 1.0);
    let there_clip = previous_light_from_world * vec4f(b.xyz / b.w, 1.0);
    if (!(here_clip.w > 0.0) || !(there_clip.w > 0.0)) {
        return unknown;
    }
    let here = shadow_coord_from_light_clip(here_clip);
    let there = shadow_coord_from_light_clip(there_clip);
    let slide = length((there.xy - here.xy) * map_size);
    // NaN (a degenerate matrix) is unknown; anything larger than the map is the map.
    return select(unknown, min(slide, unknown), slide == slide);
}
