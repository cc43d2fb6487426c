// SPDX-License-Identifier: MIT OR Apache-2.0
// fog_raymarch.wgsl: pass (receiver). fog_planes.wgsl's single-scattering integral ray marched
// per pixel from the camera to the opaque surface (or the fog's far bound) with a jittered
// start, through any method's visibility, as Bevy's volumetric fog: noise instead of banding.
// Paper: McGuire & Enderton 2011, Figures 3-4 (light shafts through CSSM), beyond the paper.
// requires: shadow_space.wgsl shadow_receiver.wgsl fog_scattering.wgsl fullscreen_triangle.wgsl stochastic_hash.wgsl
// composes-with: visibility_*.wgsl (concatenated before this file: the method's shadow group)
// pipeline: 3 vertices, blend One, One, no depth attachment, after the opaque scene; scene_depth
//   is the opaque depth bound as unfilterable-float.
// conventions: see fog_scattering.wgsl. fog.march.x equal steps per ray, the first at a random
//   fraction of a step (a hash of the pixel and fog.march.y): unbiased, its error is noise.
//   Derivatives: a point at distance t moves about t * 2 / width * right per pixel (the planes'
//   formula), valid in any control flow.

@group(0) @binding(0) var<uniform> view: ReceiverView;
@group(0) @binding(1) var scene_depth: texture_2d<f32>;
@group(0) @binding(2) var<uniform> fog: FogUniforms;

@vertex
fn vs_fog_raymarch(@builtin(vertex_index) i: u32) -> @builtin(position) vec4f {
    return fullscreen_triangle_position(i);
}

@fragment
fn fs_fog_raymarch(@builtin(position) frag_coord: vec4f) -> @location(0) vec4f {
    let pixel = vec2i(floor(frag_coord.xy));
    let ndc = vec2f(2.0, -2.0) * frag_coord.xy * view.viewport.zw + vec2f(-1.0, 1.0);
    let eye = view.camera_position.xyz;
    let surface = receiver_world_from_ndc(view, vec3f(ndc, textureLoad(scene_depth, pixel, 0).r));
    let dir = normalize(surface - eye);
    // March to the opaque surface, but not beyond the fog's far bound.
    let cos_axis = max(dot(dir, fog.camera_forward.xyz), 1e-3);
    let end = min(length(surface - eye), fog.march.z / cos_axis);
    let steps = max(u32(fog.march.x), 1u);
    let step = end / f32(steps);
    let jitter = cssm_xi(vec3f(frag_coord.xy, 0.0), bitcast<u32>(fog.march.y)).x;
    var radiance = vec3f(0.0);
    for (var k = 0u; k < steps; k++) {
        let t = (f32(k) + jitter) * step;
        let p = eye + dir * t;
        let s = receiver_shadow_coord(view, p);
        let depth = t * cos_axis;
        let dx = receiver_shadow_delta(view, p, s, fog.camera_right.xyz * (2.0 * depth * view.viewport.z)).xy;
        let dy = receiver_shadow_delta(view, p, s, fog.camera_up.xyz * (-2.0 * depth * view.viewport.w)).xy;
        let visibility = shadow_visibility(s, dx, dy, vec2f(0.0), receiver_depth_bias(view));
        radiance += fog_inscatter(view, fog, p, visibility, step);
    }
    return vec4f(radiance, 1.0);
}
