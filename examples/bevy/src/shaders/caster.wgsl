// SPDX-License-Identifier: MIT OR Apache-2.0
// caster.wgsl (cssm-bevy): the translucent caster pass of CSSM2 for meshes from Bevy's mesh
// allocator. Each fragment writes the kit's stochastic decision (cssm2_decision.wgsl,
// McGuire & Enderton 2011 sec. 3.3 steps 7-8) into the Rgba16Float map under MIN blending.
// requires: cssm2_decision.wgsl
// conventions: the kit's (shadow_space.wgsl): light depth 0 at the near plane, 1 far. Bevy's
//   cascade matrices are reverse-Z, so the plugin hands this pass 1 - z (CssmPass.light_from_world).

struct CssmPass {
    light_from_world: mat4x4f,
    seed: u32,
    // 1: one xi for the three channels (the kit's default), 0: one per channel (the paper's).
    one_for_all: u32,
    pad0: u32,
    pad1: u32,
}

struct CssmCasterDraw {
    world_from_local: mat4x4f,
    // rgb: the pane's transmission (Bevy's base colour), a: its coverage (base colour alpha).
    transmission: vec4f,
}

@group(0) @binding(0) var<uniform> cssm_pass: CssmPass;
@group(0) @binding(1) var<uniform> cssm_draw: CssmCasterDraw;

struct CasterVarying {
    @builtin(position) position: vec4f,
    @location(0) world_position: vec3f,
    // Light depth is affine in the map's screen space (z / w, orthographic or perspective), so it
    // is interpolated linearly there, not perspective-corrected.
    @location(1) @interpolate(linear) light_depth: f32,
}

@vertex
fn vertex(@location(0) position: vec3f) -> CasterVarying {
    let world = cssm_draw.world_from_local * vec4f(position, 1.0);
    let clip = cssm_pass.light_from_world * world;
    var out: CasterVarying;
    // Bevy fits a cascade's near plane to the camera's frustum slice, so casters between the light
    // and that slice lie in front of it (z < 0). Bevy's own shadow pass keeps them with unclipped
    // depth; this pass has no depth attachment, so it rasterises every caster at mid-depth (never
    // clipped) and carries the true depth in a varying: a negative depth still occludes.
    out.position = vec4f(clip.xy, 0.5 * clip.w, clip.w);
    out.light_depth = clip.z / clip.w;
    out.world_position = world.xyz;
    return out;
}

@fragment
fn fragment(in: CasterVarying) -> @location(0) vec4f {
    let t = cssm_draw.transmission;
    if (t.a <= 0.0) {
        discard;
    }
    let xi = cssm2_xi(in.world_position, cssm_pass.seed, cssm_pass.one_for_all != 0u);
    return cssm2_translucent_depths(xi, in.light_depth, t.rgb, t.a);
}
