// SPDX-License-Identifier: MIT OR Apache-2.0
// fog_scattering.wgsl: library. Single scattering of the shadowed light in a homogeneous fog,
// shared by fog_planes.wgsl and fog_raymarch.wgsl: the fog's uniforms, the Henyey-Greenstein
// phase function, the in-scattered radiance of a slab of fog at a point.
// Paper: McGuire & Enderton 2011, sec. 2 and Figures 3-4 ("renders a traditional shadow map ...
//   fills the scene with hundreds of translucent fog planes that receive the shadowing ... it
//   naturally extends to use the new CSSM"); Mitchell 2004, "Light Shafts" (ShaderX3).
// requires: shadow_space.wgsl shadow_receiver.wgsl
// conventions: see shadow_receiver.wgsl. The fog passes bind FogUniforms at @group(0)
//   @binding(2). camera_right / camera_up: the camera's unit axes times tan(half field of view),
//   so a plane at distance d along camera_forward spans d * (right, up) over NDC [-1, 1]^2.
//   scattering: rgb = density per world unit times the fog's colour (albedo), w = anisotropy g.
//   march: x = ray-march steps, y = the frame's seed, z = the fog's far bound along
//   camera_forward. Fog outside the light's volume (the map's frustum) scatters nothing.

struct FogUniforms {
    camera_right: vec4f,
    camera_up: vec4f,
    camera_forward: vec4f,
    scattering: vec4f,
    march: vec4f,
}

// Henyey-Greenstein, scaled so that isotropic fog (g = 0) has phase 1: the fog's radiance is then
// density * colour * L * visibility * length, Mitchell's plane formula.
fn fog_phase(cos_theta: f32, g: f32) -> f32 {
    let g2 = g * g;
    return (1.0 - g2) / pow(max(1.0 + g2 - 2.0 * g * cos_theta, 1e-4), 1.5);
}

// Radiance scattered towards the camera by `length` world units of fog at p, lit by the light
// times `visibility` (the method's I / L at p).
fn fog_inscatter(view: ReceiverView, fog: FogUniforms, p: vec3f, visibility: vec3f, length: f32) -> vec3f {
    let s = receiver_shadow_coord(view, p);
    if (!shadow_coord_in_map(s)) {
        return vec3f(0.0);
    }
    let to_light = receiver_to_light(view, p);
    let to_eye = normalize(view.camera_position.xyz - p);
    // The angle between the light's travel and the view ray towards the eye.
    let phase = fog_phase(dot(-to_light, -to_eye), fog.scattering.w);
    let light = receiver_in_cone(view, p) * view.light_color.rgb * visibility;
    return fog.scattering.rgb * light * phase * length;
}
