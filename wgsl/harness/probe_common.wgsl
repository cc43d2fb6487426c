// SPDX-License-Identifier: MIT OR Apache-2.0
// harness/probe_common.wgsl: the uniform block shared by the harness's probe pass modules
// (harness/probe_*.wgsl), which evaluate a method's kit lookup at world-space points.
// Paper: McGuire & Enderton 2011, sec. 3.2 (shadowedLightColor, evaluated per point).
// requires: none
// provides:
//   struct ProbeParams { light_from_world, ds_dx, ds_dy, count, wavelengths }
// bindings: none (library module); probe modules bind ProbeParams at @group(0) @binding(0), the
//   points at 1, the results at 2 and the method's shadow resources from 3.
// conventions: see shadow_space.wgsl. A compute shader has no screen derivatives, so the probe
//   passes explicit ones (ds_dx, ds_dy, UV units per "pixel"): the harness uses a footprint of one
//   shadow-map texel per pixel unless told otherwise. Each point carries its own depth bias in
//   points[i].w (constant + slope-scaled from the point's normal, as the camera pass computes it).

struct ProbeParams {
    light_from_world: mat4x4f,
    ds_dx: vec2f,
    ds_dy: vec2f,
    count: u32,
    // Wavelength count (CSSM1); other methods ignore it.
    wavelengths: u32,
}
