// SPDX-License-Identifier: MIT OR Apache-2.0
// harness/wgsl/lit_surface.wgsl: pass (receiver) of the harness, an example of kit use, not part
// of the drop-in kit: the camera pass of meshes, Lambert albedo * (ambient + max(n.l, 0) * L *
// visibility) plus a Blinn-Phong highlight (MTL Ks, Ns), through whichever method's
// visibility_*.wgsl precedes it.
// Paper: McGuire & Enderton 2011, sec. 3.2, appendix (eye-ray blending).
// requires: harness/surface.wgsl
// composes-with: visibility_*.wgsl (concatenated before this file: the method's shadow group)
// pipeline: translucent surfaces far to near, two passes each (appendix, "transmission"):
//   fs_lit_transmit multiplies the background by the transmitted fraction, then fs_lit_reflect
//   adds the reflected light premultiplied by coverage.
// conventions: see harness/surface.wgsl. Transmitting surfaces also reflect a Fresnel share
//   (Schlick, F0 = 0.04) of the sky, so glass shows as glass. Output is linear radiance (the
//   harness converts to sRGB).

@fragment
fn fs_lit_reflect(in: SurfaceVaryings) -> @location(0) vec4f {
    let p = surface_point(in);
    let visibility = shadow_visibility(p.s, p.ds_dx, p.ds_dy, p.depth_gradient, receiver_depth_bias(view));
    let light = p.light * visibility;
    let direct = max(p.n_dot_l, 0.0) * light;
    // Normalised Blinn-Phong, only where the light reaches the front.
    let h = normalize(p.to_light + p.to_eye);
    let shininess = max(material.specular.w, 1.0);
    let highlight = select(0.0, (shininess + 8.0) / 8.0 * pow(max(dot(p.normal, h), 0.0), shininess), p.n_dot_l > 0.0);
    let fresnel = surface_fresnel(dot(p.normal, p.to_eye));
    let reflected = p.albedo * (view.ambient.rgb + direct) + material.specular.rgb * highlight * light
        + fresnel * SURFACE_SKY * view.ambient.rgb;
    return vec4f(reflected * p.coverage, 1.0);
}

// Fraction of the background that survives: uncovered (1 - alpha) plus covered and transmitted.
@fragment
fn fs_lit_transmit(in: SurfaceVaryings) -> @location(0) vec4f {
    let coverage = surface_coverage(in.uv);
    let fresnel = surface_fresnel(dot(surface_normal(in), normalize(view.camera_position.xyz - in.world_position)));
    let t = surface_transmission(in.uv) * (1.0 - fresnel);
    return vec4f(vec3f(1.0 - coverage) + coverage * t, 1.0);
}
