// SPDX-License-Identifier: MIT OR Apache-2.0
// cutout_depth.wgsl: pass (fragment stage). Cut-out casters (binary coverage wherever they are
// sampled, no transmission: leaves, fences) in every method's opaque pass with an alpha test: a
// depth write and no noise, where the translucent passes would spend a blend and a hash on a
// decision that is always 0 or 1.
// Paper: McGuire & Enderton 2011, sec. 3.1, eq. 1 with t = 0 and alpha in {0, 1}: rho in {0, 1},
//   so the stochastic decision xi >= rho is deterministic and an alpha test makes it exactly.
// requires: shadow_caster.wgsl shadow_pass_binding.wgsl translucency.wgsl stochastic_hash.wgsl
// composes-with: caster_mesh.wgsl (concatenated before this file: the vertex stage, the caster
//   and caster_coverage_at_level)
// pipeline: as the opaque depth pass (depth write on, compare Less, cull none), drawn in it;
//   fs_cutout_depth has no colour output, fs_cutout_color writes the depth to a colour target too
//   (CSSM2's opaque pass in direct mode, as cssm2_opaque_color.wgsl).
// conventions: see shadow_space.wgsl. CUTOUT_TEST picks the coverage the test reads (measured
//   in docs/materials.md): 0 (the default) level 0 of the coverage texture against 0.5: crisp
//   and noise-free; where the map is coarser than the texture each texel point-samples the mask,
//   which keeps the mean coverage on irregular foliage but aliases on regular patterns; 1 the
//   sampler's own mip level against 0.5 (engines' usual test: leaves vanish where their mip's
//   coverage drops below one half); 2 hashed: the mip level's coverage against xi (Wyman &
//   McGuire 2017, hashed alpha testing): unbiased on any pattern, noisy where a mip blends leaf
//   and hole; 3 by footprint: level 0 where the map is at least as fine as the texture, hashed
//   where it is coarser (the mean survives on any pattern). Level 0 had the lowest error on
//   every scene measured and no noise (engines' usual fix for vanishing foliage is the same: the
//   shadow pass reads mip 0); a material whose regular pattern is finer than the map (a weave, a
//   mesh screen) is partial coverage: give it `class = "stochastic"` or use 2.

override CUTOUT_TEST: u32 = 0u;

const CUTOUT_THRESHOLD: f32 = 0.5;

fn cutout_covered(in: CasterVaryings) -> bool {
    // Derivatives and implicit-derivative sampling first, in uniform control flow.
    let lod = caster_coverage_lod(in);
    let mip_coverage = caster_translucency(in).coverage;
    let hashed = cssm_xi(in.world_position, shadow_pass.seed).x < mip_coverage;
    switch (CUTOUT_TEST) {
        case 1u: {
            return mip_coverage >= CUTOUT_THRESHOLD;
        }
        case 2u: {
            return hashed;
        }
        case 3u: {
            if (lod > 0.0) {
                return hashed;
            }
        }
        default: {}
    }
    return caster_coverage_at_level(in, 0.0) >= CUTOUT_THRESHOLD;
}

@fragment
fn fs_cutout_depth(in: CasterVaryings) {
    if (!cutout_covered(in)) {
        discard;
    }
}

@fragment
fn fs_cutout_color(in: CasterVaryings) -> @location(0) vec4f {
    if (!cutout_covered(in)) {
        discard;
    }
    return vec4f(caster_depth(in));
}
