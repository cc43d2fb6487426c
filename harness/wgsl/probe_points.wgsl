// SPDX-License-Identifier: MIT OR Apache-2.0
// harness/wgsl/probe_points.wgsl: pass module of the harness. Evaluates the visibility I / L of
// whichever method's visibility_*.wgsl precedes it (the real kit function) at a list of
// world-space points in a compute shader, for `cssm probe` and the accuracy tests.
// Paper: McGuire & Enderton 2011, sec. 3.2 (shadowedLightColor, evaluated per point).
// requires: shadow_space.wgsl
// composes-with: visibility_*.wgsl (concatenated before this file: the method's shadow group)
// provides:
//   struct ProbeParams { light_from_world: mat4x4f @0, ds_dx: vec2f @64, ds_dy: vec2f @72, count: u32 @80 } (96 bytes)
//   @compute @workgroup_size(64) fn cs_probe(@builtin(global_invocation_id) id: vec3u)
// bindings:
//   @group(0) @binding(0) var<uniform> probe: ProbeParams                 (96 bytes)
//   @group(0) @binding(1) var<storage, read> points: array<vec4f>          (xyz = world position,
//                                                                          w = its depth bias)
//   @group(0) @binding(2) var<storage, read_write> visibility: array<vec4f> (rgb = I / L)
//   @group(3): the visibility module's resources.
// conventions: see shadow_space.wgsl. A compute shader has no screen derivatives, so the probe
//   passes explicit ones (ds_dx, ds_dy, UV units per "pixel"): the harness uses a footprint of one
//   shadow-map texel per pixel unless told otherwise. Each point carries its own depth bias in
//   points[i].w (constant + slope-scaled from the point's normal, as the camera pass computes it).

struct ProbeParams {
    light_from_world: mat4x4f,
    ds_dx: vec2f,
    ds_dy: vec2f,
    count: u32,
}

@group(0) @binding(0) var<uniform> probe: ProbeParams;
@group(0) @binding(1) var<storage, read> points: array<vec4f>;
@group(0) @binding(2) var<storage, read_write> visibility: array<vec4f>;

@compute @workgroup_size(64)
fn cs_probe(@builtin(global_invocation_id) id: vec3u) {
    let i = id.x;
    if (i >= probe.count) {
        return;
    }
    let s = shadow_coord_from_light_clip(probe.light_from_world * vec4f(points[i].xyz, 1.0));
    visibility[i] = vec4f(shadow_visibility(s, probe.ds_dx, probe.ds_dy, points[i].w), 1.0);
}
