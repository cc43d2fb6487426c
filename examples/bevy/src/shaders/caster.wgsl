// SPDX-License-Identifier: MIT OR Apache-2.0
// caster.wgsl (cssm-bevy): the translucent caster pass of CSSM2, drawn through Bevy's mesh path
// (the plugin's `CssmCasterPhase` on Bevy's shadow views: skinned, morphed, instanced and
// culled like Bevy's own shadow casters). Each fragment writes the kit's stochastic decision
// (cssm2_decision.wgsl, McGuire & Enderton 2011 sec. 3.3 steps 7-8) into the Rgba16Float map
// under MIN blending.
// requires: cssm2_decision.wgsl
// conventions: the kit's (shadow_space.wgsl): light depth 0 at the near plane, 1 far. Bevy's
//   cascade matrices are reverse-Z, so the plugin hands this pass w - z (CssmPass.light_from_world).
//   Groups 0-2 are Bevy's prepass view, empty and mesh groups (its shadow pass's layout).

#import bevy_pbr::{
    mesh_bindings::mesh,
    mesh_functions,
    skinning,
    morph,
    morph::morph_position,
}

struct CssmPass {
    light_from_world: mat4x4f,
    seed: u32,
    // 1: one xi for the three channels (the kit's default), 0: one per channel (the paper's).
    one_for_all: u32,
    pad0: u32,
    pad1: u32,
}

struct CssmCasterDraw {
    // rgb: the surface's transmission, a: its coverage (the plugin's classification).
    transmission: vec4f,
}

@group(3) @binding(0) var<uniform> cssm_pass: CssmPass;
@group(3) @binding(1) var<uniform> cssm_draw: CssmCasterDraw;

struct CasterVertex {
    @builtin(instance_index) instance_index: u32,
    @location(0) position: vec3f,
#ifdef SKINNED
    @location(5) joint_indices: vec4u,
    @location(6) joint_weights: vec4f,
#endif
#ifdef MORPH_TARGETS
    @builtin(vertex_index) index: u32,
#endif
}

struct CasterVarying {
    @builtin(position) position: vec4f,
    @location(0) world_position: vec3f,
    // Light depth is affine in the map's screen space (z / w, orthographic or perspective), so it
    // is interpolated linearly there, not perspective-corrected.
    @location(1) @interpolate(linear) light_depth: f32,
}

#ifdef MORPH_TARGETS
// As bevy_pbr's prepass.wgsl (morph_vertex, positions only); instance_index must be the
// vertex's own (a wgpu DX12 workaround there, gfx-rs/naga#2416).
fn morph_caster_vertex(vertex_in: CasterVertex, instance_index: u32) -> CasterVertex {
    var vertex = vertex_in;
    let vertex_index = vertex.index - mesh[instance_index].first_vertex_index;
    let weight_count = morph::layer_count(instance_index);
    for (var i = 0u; i < weight_count; i++) {
        let weight = morph::weight_at(i, instance_index);
        if weight == 0.0 {
            continue;
        }
        vertex.position += weight * morph_position(vertex_index, i, instance_index);
    }
    return vertex;
}
#endif

@vertex
fn vertex(vertex_no_morph: CasterVertex) -> CasterVarying {
#ifdef MORPH_TARGETS
    let vertex = morph_caster_vertex(vertex_no_morph, vertex_no_morph.instance_index);
#else
    let vertex = vertex_no_morph;
#endif
#ifdef SKINNED
    let world_from_local = skinning::skin_model(
        vertex.joint_indices,
        vertex.joint_weights,
        vertex_no_morph.instance_index,
    );
#else
    let world_from_local = mesh_functions::get_world_from_local(vertex_no_morph.instance_index);
#endif
    let world = mesh_functions::mesh_position_local_to_world(world_from_local, vec4f(vertex.position, 1.0));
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
