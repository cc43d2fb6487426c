// SPDX-License-Identifier: MIT OR Apache-2.0
// temporal_visibility.wgsl: pass (compute). Temporal accumulation of the shadow term: each pixel's
// visibility of this frame blended exponentially with last frame's, found by reprojecting the
// pixel's world position into the previous view; history that disagrees in depth is rejected,
// and history outside the current 3x3 neighbourhood's range is clamped to it (no ghosts).
// Paper: McGuire & Enderton 2011 do not address motion (sec. 6); the filter is the usual
//   temporal reprojection (Nehab et al., "Accelerating real-time shading with reverse
//   reprojection caching", GH 2007) with neighbourhood clamping (Karis, "High quality temporal
//   supersampling", SIGGRAPH 2014 course).
// requires: none
// pipeline: one invocation per pixel, workgroups of 8x8 over `size`. Ping-pong two history
//   textures (Rgba16Float, storage-write and sampled): read last frame's, write this frame's.
// conventions: current_visibility.rgb is any method's shadow_visibility at the pixel (a: unused);
//   current_position.xyz its world position, w = 1 where the pixel has a surface. History rgb is
//   the filtered visibility, a the depth (clip z / w) it was written at, -1 for none. Clip space
//   is WebGPU's (y up, z in [0, 1]); uv has v down. blend is the current frame's weight (1: no
//   history); depth_tolerance a relative depth difference.

struct TemporalParams {
    clip_from_world: mat4x4f,
    previous_clip_from_world: mat4x4f,
    size: vec2u,
    blend: f32,
    depth_tolerance: f32,
}

@group(0) @binding(0) var<uniform> temporal: TemporalParams;
@group(0) @binding(1) var current_visibility: texture_2d<f32>;
@group(0) @binding(2) var current_position: texture_2d<f32>;
@group(0) @binding(3) var history_in: texture_2d<f32>;
@group(0) @binding(4) var history_out: texture_storage_2d<rgba16float, write>;

fn temporal_depth(clip_from_world: mat4x4f, world: vec3f) -> vec4f {
    return clip_from_world * vec4f(world, 1.0);
}

@compute @workgroup_size(8, 8)
fn cs_temporal_visibility(@builtin(global_invocation_id) id: vec3u) {
    if (any(id.xy >= temporal.size)) {
        return;
    }
    let p = vec2i(id.xy);
    let current = textureLoad(current_visibility, p, 0).rgb;
    let position = textureLoad(current_position, p, 0);
    if (position.w < 0.5) {
        textureStore(history_out, p, vec4f(current, -1.0));
        return;
    }
    let here = temporal_depth(temporal.clip_from_world, position.xyz);
    let depth = here.z / here.w;
    // The range of this frame's visibility around the pixel, over pixels with a surface: history
    // outside it belongs to a shadow that has moved.
    var lo = current;
    var hi = current;
    let last = vec2i(temporal.size) - vec2i(1);
    for (var dy = -1; dy <= 1; dy++) {
        for (var dx = -1; dx <= 1; dx++) {
            let q = clamp(p + vec2i(dx, dy), vec2i(0), last);
            if (textureLoad(current_position, q, 0).w > 0.5) {
                let v = textureLoad(current_visibility, q, 0).rgb;
                lo = min(lo, v);
                hi = max(hi, v);
            }
        }
    }
    var filtered = current;
    let before = temporal_depth(temporal.previous_clip_from_world, position.xyz);
    if (before.w > 0.0) {
        let ndc = before.xyz / before.w;
        let uv = vec2f(ndc.x * 0.5 + 0.5, 0.5 - ndc.y * 0.5);
        let q = vec2i(floor(uv * vec2f(temporal.size)));
        if (all(q >= vec2i(0)) && all(q <= last)) {
            let history = textureLoad(history_in, q, 0);
            let agrees = history.a >= 0.0
                && abs(history.a - ndc.z) <= temporal.depth_tolerance * max(ndc.z, 1e-6);
            if (agrees) {
                filtered = mix(clamp(history.rgb, lo, hi), current, temporal.blend);
            }
        }
    }
    textureStore(history_out, p, vec4f(filtered, depth));
}
