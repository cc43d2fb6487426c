// SPDX-License-Identifier: MIT OR Apache-2.0
// harness/wgsl/shadow_motion_points.wgsl: pass (compute) of the harness. At each pixel's world
// position, how far its shadow slid since last frame in filter radii (wgsl/shadow_motion.wgsl over
// a Williams depth map of every caster), for the a channel of temporal_visibility.wgsl's
// input: what an engine's lighting pass would compute next to its visibility.
// Paper: McGuire & Enderton 2011 do not address motion (sec. 6).
// requires: shadow_space.wgsl shadow_motion.wgsl
// conventions: see shadow_space.wgsl. MotionPoint: a pixel's world position, surface = 1 where
//   it has one (motion 0 elsewhere), and its receiver plane's depth gradient for this frame's
//   light. radius_texels: the method's filter radius in texels of this map.

struct MotionParams {
    light_from_world: mat4x4f,
    world_from_light: mat4x4f,
    previous_light_from_world: mat4x4f,
    radius_texels: f32,
    depth_bias: f32,
    count: u32,
}

@group(0) @binding(0) var<uniform> motion: MotionParams;
struct MotionPoint {
    position: vec3f,
    surface: f32,
    depth_gradient: vec2f,
}

@group(0) @binding(1) var<storage, read> points: array<MotionPoint>;
@group(0) @binding(2) var<storage, read_write> radii: array<f32>;
@group(0) @binding(3) var depth_map: texture_2d<f32>;

@compute @workgroup_size(64)
fn cs_shadow_motion(@builtin(global_invocation_id) id: vec3u) {
    let i = id.x;
    if (i >= motion.count) {
        return;
    }
    let p = points[i];
    if (p.surface < 0.5) {
        radii[i] = 0.0;
        return;
    }
    let s = shadow_coord_from_light_clip(motion.light_from_world * vec4f(p.position, 1.0));
    let map_size = vec2f(textureDimensions(depth_map));
    let blocker = shadow_motion_blocker_depth(depth_map, s, motion.radius_texels, p.depth_gradient, motion.depth_bias);
    let texels = shadow_motion_texels(
        p.position,
        blocker,
        motion.light_from_world,
        motion.world_from_light,
        motion.previous_light_from_world,
        map_size,
    );
    radii[i] = texels / max(motion.radius_texels, 1e-3);
}
