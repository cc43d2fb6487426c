// SPDX-License-Identifier: MIT OR Apache-2.0
// harness/wgsl/probe_points.wgsl: pass (compute) of the harness. The visibility I / L of
// whichever method's visibility_*.wgsl precedes it (the real kit function) at a list of
// world-space points, for `cssm probe` and the accuracy tests.
// Paper: McGuire & Enderton 2011, sec. 3.2 (shadowedLightColor, evaluated per point).
// requires: shadow_space.wgsl
// composes-with: visibility_*.wgsl (concatenated before this file: the method's shadow group)
// conventions: see shadow_space.wgsl. visibility: rgb = I / L per point. A compute shader has no
//   screen derivatives, so the probe passes explicit ones (ds_dx, ds_dy, UV units per "pixel"):
//   the harness uses a footprint of one shadow-map texel per pixel unless told otherwise. Each
//   point carries its constant bias and its receiver plane's depth gradient (from its normal, as
//   the camera pass computes it; zero without one).

struct ProbeParams {
    light_from_world: mat4x4f,
    ds_dx: vec2f,
    ds_dy: vec2f,
    count: u32,
}

struct ProbeReceiver {
    position: vec3f,
    depth_bias: f32,
    depth_gradient: vec2f,
}

@group(0) @binding(0) var<uniform> probe: ProbeParams;
@group(0) @binding(1) var<storage, read> points: array<ProbeReceiver>;
@group(0) @binding(2) var<storage, read_write> visibility: array<vec4f>;

@compute @workgroup_size(64)
fn cs_probe(@builtin(global_invocation_id) id: vec3u) {
    let i = id.x;
    if (i >= probe.count) {
        return;
    }
    let r = points[i];
    let s = shadow_coord_from_light_clip(probe.light_from_world * vec4f(r.position, 1.0));
    visibility[i] = vec4f(shadow_visibility(s, probe.ds_dx, probe.ds_dy, r.depth_gradient, r.depth_bias), 1.0);
}
