// SPDX-License-Identifier: MIT OR Apache-2.0
// fog_planes.wgsl: pass (receiver). Mitchell's light shafts through any method's visibility:
// view-aligned planes between the scene's near and far bounds, depth-tested against the opaque
// scene, each fragment adding the in-scattered light of its slab of fog.
// Paper: McGuire & Enderton 2011, Figures 3 and 4 (light shafts by combining CSSM with Mitchell
//   2004: the shaft is white before the blue statue and blue after it).
// requires: shadow_space.wgsl shadow_receiver.wgsl fog_scattering.wgsl
// composes-with: visibility_*.wgsl (concatenated before this file: the method's shadow group)
// pipeline: 6 vertices per instance, one instance per plane, from an instance-rate FogPlane
//   stream (24 bytes: ndc_rect = the screen rectangle x0, y0, x1, y1 it covers; depth_spacing =
//   its distance along camera_forward and the spacing to the next); blend One, One; depth test
//   Less against the opaque depth, no depth write; cull none. Clip each rectangle to the light's
//   volume on the CPU (fog outside it scatters nothing): fewer fragments, the same image.
// conventions: see fog_scattering.wgsl. Explicit derivatives: a plane at distance d moves
//   d * right * 2 / width per pixel in x (d * up * 2 / height in -y): exact, in any control flow.

struct FogPlane {
    @location(0) ndc_rect: vec4f,
    @location(1) depth_spacing: vec2f,
}

struct FogVaryings {
    @builtin(position) clip_position: vec4f,
    @location(0) world_position: vec3f,
    @location(1) @interpolate(flat) depth_spacing: vec2f,
}

@group(0) @binding(0) var<uniform> view: ReceiverView;
@group(0) @binding(2) var<uniform> fog: FogUniforms;

@vertex
fn vs_fog_plane(@builtin(vertex_index) vertex_index: u32, plane: FogPlane) -> FogVaryings {
    const corners = array<vec2f, 6>(
        vec2f(0.0, 0.0), vec2f(1.0, 0.0), vec2f(1.0, 1.0),
        vec2f(0.0, 0.0), vec2f(1.0, 1.0), vec2f(0.0, 1.0),
    );
    let c = corners[vertex_index % 6u];
    let ndc = mix(plane.ndc_rect.xy, plane.ndc_rect.zw, c);
    let d = plane.depth_spacing.x;
    var out: FogVaryings;
    out.world_position = view.camera_position.xyz
        + d * (fog.camera_forward.xyz + ndc.x * fog.camera_right.xyz + ndc.y * fog.camera_up.xyz);
    out.clip_position = view.clip_from_world * vec4f(out.world_position, 1.0);
    out.depth_spacing = plane.depth_spacing;
    return out;
}

@fragment
fn fs_fog_plane(in: FogVaryings) -> @location(0) vec4f {
    let p = in.world_position;
    let d = in.depth_spacing.x;
    let s = receiver_shadow_coord(view, p);
    let dx = receiver_shadow_delta(view, p, s, fog.camera_right.xyz * (2.0 * d * view.viewport.z)).xy;
    let dy = receiver_shadow_delta(view, p, s, fog.camera_up.xyz * (-2.0 * d * view.viewport.w)).xy;
    let visibility = shadow_visibility(s, dx, dy, vec2f(0.0), receiver_depth_bias(view));
    // The slab between this plane and the next, along the view ray through this pixel.
    let along_ray = in.depth_spacing.y * length(p - view.camera_position.xyz) / d;
    return vec4f(fog_inscatter(view, fog, p, visibility, along_ray), 1.0);
}
