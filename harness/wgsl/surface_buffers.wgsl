// SPDX-License-Identifier: MIT OR Apache-2.0
// harness/wgsl/surface_buffers.wgsl: pass (receiver) of the harness: the camera's shading points
// for `cssm accuracy`. fs_surface_buffers writes, per pixel of the nearest opaque surface, its
// world position and the diffuse light it would receive unshadowed; fs_surface_visibility the
// method's visibility there, computed as lit_surface.wgsl does (same derivatives and bias), so
// the lit image is ambient + direct * visibility for any method or the reference.
// Paper: McGuire & Enderton 2011, sec. 3.2 (shadowedLightColor = L * visibility).
// requires: harness/surface.wgsl
// composes-with: visibility_*.wgsl (concatenated before this file: the method's shadow group)
// pipeline: opaque meshes only, depth test Less with depth write, no blending. Targets:
//   Rgba32Float (position, w = 1 where covered), Rgba16Float (direct), Rgba16Float (ambient): 32
//   bytes per pixel, WebGPU's maxColorAttachmentBytesPerSample, so the normal travels
//   octahedron-encoded (Cigolle et al., JCGT 3(2) 2014) in the alphas of direct and ambient. The
//   visibility pass: one Rgba16Float target.
// conventions: see harness/surface.wgsl. direct = albedo * max(n.l, 0) * L (in the cone),
//   ambient = albedo * ambient light; no highlights (accuracy is about the diffuse shadow).

struct SurfaceBuffers {
    @location(0) position: vec4f,
    @location(1) direct: vec4f,
    @location(2) ambient: vec4f,
}

// Unit vector to the octahedron's [-1, 1]^2 square (Cigolle et al. 2014, listing 1).
fn octahedron_encode(n: vec3f) -> vec2f {
    let p = n.xy / (abs(n.x) + abs(n.y) + abs(n.z));
    let sign_p = select(vec2f(-1.0), vec2f(1.0), p >= vec2f(0.0));
    return select(p, (1.0 - abs(p.yx)) * sign_p, n.z < 0.0);
}

// True for the translucent population: a pixel where the surface's coverage is 0 is a hole,
// not a shading point (the surface behind it is).
override SURFACE_HOLES_DISCARDED: bool = false;

@fragment
fn fs_surface_buffers(in: SurfaceVaryings) -> SurfaceBuffers {
    let p = surface_point(in);
    if (SURFACE_HOLES_DISCARDED && p.coverage <= 0.0) {
        discard;
    }
    var out: SurfaceBuffers;
    out.position = vec4f(in.world_position, 1.0);
    let oct = octahedron_encode(p.normal);
    out.direct = vec4f(p.albedo * max(p.n_dot_l, 0.0) * p.light, oct.x);
    out.ambient = vec4f(p.albedo * view.ambient.rgb, oct.y);
    return out;
}

@fragment
fn fs_surface_visibility(in: SurfaceVaryings) -> @location(0) vec4f {
    let p = surface_point(in);
    if (SURFACE_HOLES_DISCARDED && p.coverage <= 0.0) {
        discard;
    }
    return vec4f(shadow_visibility(p.s, p.ds_dx, p.ds_dy, p.depth_gradient, receiver_depth_bias(view)), 1.0);
}
