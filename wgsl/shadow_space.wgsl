// SPDX-License-Identifier: MIT OR Apache-2.0
// shadow_space.wgsl: light-space conventions shared by every shadow pass and lookup in the kit.
// Paper: McGuire & Enderton 2011, sec. 3.2 (shadowedLightColor step 1: "the projected shadow map
//   texture coordinate and depth value").
// requires: none
// provides:
//   fn shadow_coord_from_light_clip(light_clip: vec4f) -> vec3f
//   fn shadow_coord_in_map(s: vec3f) -> bool
// bindings: none (library module)
// conventions (stated once here for the whole kit):
//   light_from_world   maps world space to the light's clip space with WebGPU's clip conventions:
//                      x, y in [-1, 1] with +y up, z in [0, 1] with 0 at the light's near plane.
//                      Orthographic for directional lights, perspective for spot lights.
//   shadow coordinate  s = (u, v, depth): u = 0.5 x + 0.5, v = 0.5 - 0.5 y (UV origin at the top-left
//                      corner of texel (0, 0), v down, as WebGPU textures), depth = z / w in [0, 1].
//   texel space        s.xy * map_size; texel (i, j) covers [i, i + 1) x [j, j + 1).
//   depth maps         cleared to 1.0 (farthest). A stored depth greater than the receiver's depth
//                      means the light reaches the receiver ("lit"), as GLSL shadow2D's LESS compare.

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
