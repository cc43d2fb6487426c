// SPDX-License-Identifier: MIT OR Apache-2.0
// shadow_space.wgsl: library. The light-space conventions of every shadow pass and lookup.
// Paper: McGuire & Enderton 2011, sec. 3.2 (shadowedLightColor step 1: "the projected shadow map
//   texture coordinate and depth value").
// requires: none
// conventions: stated once here for the whole kit.
//   light_from_world   world -> the light's clip space, WebGPU conventions: x, y in [-1, 1] with
//                      +y up, z in [0, 1] with 0 at the near plane. Orthographic for directional
//                      lights, perspective for spot lights.
//   shadow coordinate  s = (u, v, depth): u = 0.5 x + 0.5, v = 0.5 - 0.5 y (origin at the
//                      top-left corner of texel (0, 0), v down, as WebGPU textures), depth = z / w.
//   texel space        s.xy * map_size; texel (i, j) covers [i, i + 1) x [j, j + 1).
//   depth maps         cleared to 1.0 (farthest). A stored depth greater than the receiver's
//                      means lit, as GLSL shadow2D's LESS compare.
//   depth bias         receiver-plane (Isidoro 2006, GDC): a tap at offset o texels compares
//                      against the receiver's plane extended to it, s.z + depth_gradient . o /
//                      map_size, less the constant depth_bias (format quantisation) and the
//                      plane's change from the tap to the texel centres it reads (reach_texels:
//                      0.5 for one texel, 1 for bilinear PCF). depth_gradient = d(depth)/d(s.xy)
//                      of the receiver's tangent plane; vec2f(0.0) where there is none
//                      (particles, fog): constant bias only.

// Projects a light-clip-space position to the shadow coordinate s = (u, v, depth).
fn shadow_coord_from_light_clip(light_clip: vec4f) -> vec3f {
    let ndc = light_clip.xyz / light_clip.w;
    return vec3f(0.5 * ndc.x + 0.5, 0.5 - 0.5 * ndc.y, ndc.z);
}

// True when s lies inside the light's frustum. Receivers outside it are treated as unshadowed
// by every lookup in the kit, as an unshadowed light would treat them.
fn shadow_coord_in_map(s: vec3f) -> bool {
    return all(s >= vec3f(0.0)) && all(s <= vec3f(1.0));
}

// d(depth)/d(s.xy) of the plane through two independent steps ds_a, ds_b of the shadow coordinate
// (screen derivatives dpdx(s), dpdy(s), or two tangent steps): solves [ds_a.xy ds_b.xy] g' = (ds_a.z,
// ds_b.z) for g = g'. Steps that do not span a plane (an edge-on receiver) give 0.
fn shadow_depth_gradient(ds_a: vec3f, ds_b: vec3f) -> vec2f {
    let det = ds_a.x * ds_b.y - ds_b.x * ds_a.y;
    let scale = max(dot(ds_a.xy, ds_a.xy), dot(ds_b.xy, ds_b.xy));
    if (!(abs(det) > 1e-6 * scale) || !(scale > 0.0)) {
        return vec2f(0.0);
    }
    let g = vec2f(ds_b.y * ds_a.z - ds_a.y * ds_b.z, ds_a.x * ds_b.z - ds_b.x * ds_a.z) / det;
    // NaN or inf (overflow) falls back to the constant bias.
    return select(vec2f(0.0), g, all(abs(g) < vec2f(1e30)));
}

// The receiver plane in texels, once per lookup: xy = d(depth)/d(texel), z = the depth a tap at
// the receiver compares against (the depth-bias convention above, both allowances subtracted).
fn shadow_receiver_plane(s: vec3f, depth_gradient: vec2f, map_size: vec2f, reach_texels: f32, depth_bias: f32) -> vec3f {
    let g = depth_gradient / map_size;
    return vec3f(g, s.z - reach_texels * (abs(g.x) + abs(g.y)) - depth_bias);
}

// The depth a tap offset_texels from the receiver compares against: one multiply-add per axis,
// so the 13-tap loop stays as cheap as with a constant bias.
fn shadow_tap_depth(plane: vec3f, offset_texels: vec2f) -> f32 {
    return plane.z + dot(plane.xy, offset_texels);
}
