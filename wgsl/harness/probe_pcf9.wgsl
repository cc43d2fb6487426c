// SPDX-License-Identifier: MIT OR Apache-2.0
// harness/probe_pcf9.wgsl: pass module of the harness. Evaluates the 9-tap PCF (Williams 78, End10) (visibility I / L, the
// real kit function) at a list of world-space points in a compute shader, for `cssm probe` and
// the accuracy tests.
// Paper: McGuire & Enderton 2011, sec. 4.2.
// requires: shadow_space.wgsl pcf9_lookup.wgsl harness/probe_common.wgsl
// provides:
//   @compute @workgroup_size(64) fn cs_probe(@builtin(global_invocation_id) id: vec3u)
// bindings:
//   @group(0) @binding(0) var<uniform> probe: ProbeParams
//   @group(0) @binding(1) var<storage, read> points: array<vec4f>          (xyz = world position,
//                                                                          w = its depth bias)
//   @group(0) @binding(2) var<storage, read_write> visibility: array<vec4f> (rgb = I / L)
//   @group(0) @binding(3) var depth_map: texture_depth_2d
//   @group(0) @binding(4) var compare_sampler: sampler_comparison
// conventions: see shadow_space.wgsl and harness/probe_common.wgsl.

@group(0) @binding(0) var<uniform> probe: ProbeParams;
@group(0) @binding(1) var<storage, read> points: array<vec4f>;
@group(0) @binding(2) var<storage, read_write> visibility: array<vec4f>;
@group(0) @binding(3) var depth_map: texture_depth_2d;
@group(0) @binding(4) var compare_sampler: sampler_comparison;

@compute @workgroup_size(64)
fn cs_probe(@builtin(global_invocation_id) id: vec3u) {
    let i = id.x;
    if (i >= probe.count) {
        return;
    }
    let s = shadow_coord_from_light_clip(probe.light_from_world * vec4f(points[i].xyz, 1.0));
    visibility[i] = vec4f(vec3f(pcf9_visibility(depth_map, compare_sampler, s, points[i].w)), 1.0);
}
