// SPDX-License-Identifier: MIT OR Apache-2.0
// temporal_visibility.wgsl: pass (compute). Temporal accumulation of the shadow term: each pixel's
// visibility of this frame blended exponentially with last frame's, found by reprojecting the
// pixel's world position into the previous view (bilinear over the texels whose depth agrees);
// history that disagrees in depth is rejected, and history outside the current 3x3
// neighbourhood's range, or further from the current frame than its noise allows, is clamped
// to it (no ghosts); under a moving light the history is shortened so that it lags its moving
// shadow by at most TEMPORAL_MAX_LAG filter radii.
// Paper: McGuire & Enderton 2011 do not address motion (sec. 6); the filter is the usual
//   temporal reprojection (Nehab et al., "Accelerating real-time shading with reverse
//   reprojection caching", GH 2007) with neighbourhood clamping (Karis, "High quality temporal
//   supersampling", SIGGRAPH 2014 course).
// requires: none
// pipeline: one invocation per pixel, workgroups of 8x8 over `size`. Ping-pong two history
//   textures (Rgba16Float, storage-write and sampled): read last frame's, write this frame's.
// conventions: current_visibility.rgb is any method's shadow_visibility at the pixel, a the
//   distance its shadow slid since last frame in filter radii (shadow_motion.wgsl; 0: no motion,
//   as under a still light or where the engine does not compute it);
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

// The noise clamp: history further than TEMPORAL_NOISE_SIGMAS standard deviations of the current
// frame's own noise from it is pulled in, the standard deviation that of a mean of
// TEMPORAL_NOISE_SAMPLES independent binary taps, sqrt(v (1 - v) / n) (13: CSSM2's lookup),
// floored at half a tap so that a lookup that read all-lit or all-shadowed still moves. Under a
// moving light the 3x3 range at a shadow edge spans lit and shadowed pixels and lets stale
// history through; this bound does not (docs/accuracy.md, Motion). 0 sigmas: off.
override TEMPORAL_NOISE_SAMPLES: f32 = 13.0;
override TEMPORAL_NOISE_SIGMAS: f32 = 2.0;

// The light-aware history: an exponential history of weight w has a mean age of (1 - w) / w
// frames, so a shadow sliding m filter radii a frame leaves it m (1 - w) / w radii behind; the
// current frame's weight is raised to m / (m + TEMPORAL_MAX_LAG) where that exceeds blend. The
// noise clamp stops history further from the frame than its noise, but a slowly sliding edge's
// stale history stays within that noise and lags (Sibenik under a turning sun:
// docs/accuracy.md, Motion); this bound does not. 0: off (a ignored).
override TEMPORAL_MAX_LAG: f32 = 0.5;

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
    let input = textureLoad(current_visibility, p, 0);
    let current = input.rgb;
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
        // Last frame's history at the point, bilinear over the four texels around it, each kept
        // only where its depth agrees (a texel of another surface must not bleed in): a nearest
        // fetch would move the history by up to half a pixel per frame under a moving camera,
        // and the drift would add up over the frames (measured: docs/accuracy.md, Motion).
        let t = uv * vec2f(temporal.size) - 0.5;
        let corner = vec2i(floor(t));
        let f = t - floor(t);
        var sum = vec3f(0.0);
        var weight = 0.0;
        for (var j = 0; j < 2; j++) {
            for (var i = 0; i < 2; i++) {
                let q = corner + vec2i(i, j);
                if (any(q < vec2i(0)) || any(q > last)) {
                    continue;
                }
                let history = textureLoad(history_in, q, 0);
                let agrees = history.a >= 0.0
                    && abs(history.a - ndc.z) <= temporal.depth_tolerance * max(ndc.z, 1e-6);
                let w = select(1.0 - f.x, f.x, i == 1) * select(1.0 - f.y, f.y, j == 1);
                if (agrees && w > 0.0) {
                    sum += w * history.rgb;
                    weight += w;
                }
            }
        }
        // Too little agreeing history (a disocclusion, the screen's edge): start again.
        if (weight > 0.25) {
            var h = clamp(sum / weight, lo, hi);
            if (TEMPORAL_NOISE_SIGMAS > 0.0) {
                let n = max(TEMPORAL_NOISE_SAMPLES, 1.0);
                let v = clamp(current, vec3f(0.0), vec3f(1.0));
                let sigma = sqrt(max(v * (1.0 - v), vec3f(0.25 / n)) / n);
                h = clamp(h, current - TEMPORAL_NOISE_SIGMAS * sigma, current + TEMPORAL_NOISE_SIGMAS * sigma);
            }
            var blend = temporal.blend;
            if (TEMPORAL_MAX_LAG > 0.0 && input.a > 0.0) {
                // min: an infinite slide (a half-float overflow) would give inf / inf.
                let m = min(input.a, 1e6);
                blend = max(blend, m / (m + TEMPORAL_MAX_LAG));
            }
            filtered = mix(h, current, blend);
        }
    }
    textureStore(history_out, p, vec4f(filtered, depth));
}
