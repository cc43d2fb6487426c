//! What a filtered lookup must average to: the exact expectation of CSSM2's 13-tap lookup at a
//! receiver, from the reference. Each tap reads one texel, whose stochastic value has the
//! expectation of the exact transmittance at that texel's centre (the rasterised sample point)
//! at the receiver's light depth; the lookup's expectation is their mean. Written from the
//! paper's eq. 2-4, not from the kit's WGSL, so a test of the GPU lookup against it is
//! independent. The difference between this and the point value is the filter's blur.

use glam::{Vec2, Vec3};

use super::Reference;
use crate::methods::{self, MethodOptions};
use crate::scene::Scene;

/// Eq. 3's tap offsets in texels.
pub const CSSM2_TAPS: [(f32, f32); 13] = [
    (0.0, 0.0),
    (3.0, 3.0),
    (-3.0, 3.0),
    (3.0, -3.0),
    (-3.0, -3.0),
    (4.0, 0.0),
    (-4.0, 0.0),
    (0.0, 4.0),
    (0.0, -4.0),
    (7.0, 0.0),
    (-7.0, 0.0),
    (0.0, 7.0),
    (0.0, -7.0),
];

/// Eq. 4 for a footprint of `footprint` texels per pixel along both screen axes, in texels;
/// the footprint clamped at 1/12 texel as the kit does (wgsl/shadow_jitter.wgsl).
pub fn jitter(s_texels: Vec2, footprint: f32) -> Vec2 {
    let p = 5.0 * s_texels;
    let noise = p - 2.0 * (p * 0.5).floor() - Vec2::ONE;
    noise / (6.0 * footprint.max(1.0 / 12.0))
}

impl Reference {
    /// The expectation of CSSM2's lookup at `p` (surface normal `normal`) on a map of `size`
    /// texels, for the probe's footprint (texels per pixel), with the lookup's receiver-plane
    /// bias (wgsl/shadow_space.wgsl) times `bias_scale`: each tap compares the casters along
    /// the light through its texel's centre against the receiver's plane extended there, less
    /// the constant bias and half a texel of the plane's slope.
    pub fn cssm2_expectation(
        &self,
        scene: &Scene,
        p: Vec3,
        normal: Option<Vec3>,
        size: u32,
        footprint: f32,
        bias_scale: f32,
    ) -> Vec3 {
        let light_from_world = scene.light_from_world();
        let world_from_light = light_from_world.inverse();
        let clip = light_from_world * p.extend(1.0);
        let ndc = clip.truncate() / clip.w;
        let s = Vec2::new(0.5 * ndc.x + 0.5, 0.5 - 0.5 * ndc.y);
        if !(0.0..=1.0).contains(&s.x)
            || !(0.0..=1.0).contains(&s.y)
            || !(0.0..=1.0).contains(&ndc.z)
        {
            return Vec3::ONE;
        }
        let g = scene.receiver_depth_gradient(p, normal) / size as f32;
        // CSSM2's default colour target.
        let constant = scene.depth_bias(methods::cssm2::default_depth_bias_for(
            MethodOptions::default().color_format,
        ));
        let depth_bias = bias_scale * (constant + 0.5 * (g.x.abs() + g.y.abs()));
        // The bias as a distance along the light: light depth per world unit towards it.
        let towards = -scene.light_direction_at(p);
        let step = light_from_world.project_point3(p + towards).z - ndc.z;
        let skip = if step.abs() > 1e-12 {
            depth_bias / step.abs()
        } else {
            0.0
        };
        let s_texels = s * size as f32;
        let delta = jitter(s_texels, footprint);
        let mut sum = Vec3::ZERO;
        for (dx, dy) in CSSM2_TAPS {
            let offset = Vec2::new(dx, dy) + delta;
            let texel = (s_texels + offset).floor();
            if texel.x < 0.0 || texel.y < 0.0 || texel.x >= size as f32 || texel.y >= size as f32 {
                sum += Vec3::ONE;
                continue;
            }
            // The texel's centre at the depth of the receiver's plane at the tap, in world space.
            let centre = (texel + Vec2::splat(0.5)) / size as f32;
            let depth = ndc.z + g.dot(offset);
            let q = world_from_light
                * glam::Vec4::new(2.0 * centre.x - 1.0, 1.0 - 2.0 * centre.y, depth, 1.0);
            sum += self.visibility_beyond(q.truncate() / q.w, skip);
        }
        sum / CSSM2_TAPS.len() as f32
    }
}
