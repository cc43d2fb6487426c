// SPDX-License-Identifier: MIT OR Apache-2.0
// harness/probe_cssm2.wgsl: pass module of the harness. Evaluates the CSSM2 lookup (visibility
// I / L, the real kit function) at a list of world-space points in a compute shader, for
// `cssm probe` and the accuracy tests.
// Paper: McGuire & Enderton 2011, sec. 3.3-3.4, eq. 2-4.
// requires: shadow_space.wgsl shadow_jitter.wgsl cssm2_lookup.wgsl
// provides:
//   @compute @workgroup_size(64) fn cs_probe_cssm2(@builtin(global_invocation_id) id: vec3u)
// bindings:
//   @group(0) @binding(0) var<uniform> probe: ProbeParams
//   @group(0) @binding(1) var<storage, read> points: array<vec4f>          (xyz = world position)
//   @group(0) @binding(2) var<storage, read_write> visibility: array<vec4f> (rgb = I / L)
//   @group(0) @binding(3) var shadow_map: texture_2d<f32>
// conventions: see shadow_space.wgsl. A compute shader has no screen derivatives, so the probe
//   passes explicit ones (probe.ds_dx, probe.ds_dy, UV units per "pixel"): the harness uses a
//   footprint of one shadow-map texel per pixel unless told otherwise.

struct ProbeParams {
    light_from_world: mat4x4f,
    ds_dx: vec2f,
    ds_dy: vec2f,
    depth_bias: f32,
    count: u32,
}

@group(0) @binding(0) var<uniform> probe: ProbeParams;
@group(0) @binding(1) var<storage, read> points: array<vec4f>;
@group(0) @binding(2) var<storage, read_write> visibility: array<vec4f>;
@group(0) @binding(3) var shadow_map: texture_2d<f32>;

@compute @workgroup_size(64)
fn cs_probe_cssm2(@builtin(global_invocation_id) id: vec3u) {
    let i = id.x;
    if (i >= probe.count) {
        return;
    }
    let s = shadow_coord_from_light_clip(probe.light_from_world * vec4f(points[i].xyz, 1.0));
    let v = cssm2_visibility_grad(shadow_map, s, probe.ds_dx, probe.ds_dy, probe.depth_bias);
    visibility[i] = vec4f(v, 1.0);
}
