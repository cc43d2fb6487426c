//! Light space: the light's view-projection, the light as the shadow passes see it, and the
//! depth-bias quantities derived from it (texel size, receiver planes, rounding).

use glam::{DVec3, Mat4, Vec2, Vec3};

use super::{LightKind, Scene};

impl Scene {
    /// The light's view-projection (`light_from_world`, shadow_space.wgsl conventions), fitted to
    /// the scene bounds so the depth range is as tight (and precise) as the scene allows.
    pub fn light_from_world(&self) -> Mat4 {
        let (lo, hi) = self.bounds();
        let center = (lo + hi) * 0.5;
        let radius = ((hi - lo).length() * 0.5).max(1e-3);
        let corners: Vec<Vec3> = (0..8)
            .map(|i| {
                Vec3::new(
                    if i & 1 == 0 { lo.x } else { hi.x },
                    if i & 2 == 0 { lo.y } else { hi.y },
                    if i & 4 == 0 { lo.z } else { hi.z },
                )
            })
            .collect();
        match self.light.kind {
            LightKind::Directional { direction } => {
                let dir = direction.normalize();
                let eye = center - dir * radius * 2.0;
                let view = Mat4::look_at_rh(eye, center, any_up(dir));
                let (mut vlo, mut vhi) =
                    (Vec3::splat(f32::INFINITY), Vec3::splat(f32::NEG_INFINITY));
                for c in &corners {
                    let p = view.transform_point3(*c);
                    vlo = vlo.min(p);
                    vhi = vhi.max(p);
                }
                // A small margin keeps surfaces on the bounds off the map's border and clip planes.
                let margin = (vhi - vlo).max_element() * 0.01 + 1e-3;
                let proj = Mat4::orthographic_rh(
                    vlo.x - margin,
                    vhi.x + margin,
                    vlo.y - margin,
                    vhi.y + margin,
                    -vhi.z - margin,
                    -vlo.z + margin,
                );
                proj * view
            }
            LightKind::Spot {
                position,
                direction,
                cone_angle_deg,
            } => {
                let dir = direction.normalize();
                let view = Mat4::look_at_rh(position, position + dir, any_up(dir));
                // Fit near and far to the geometry in front of the light: perspective depth
                // z / w packs everything beyond a few times `near` into the last few 2^-11 steps
                // of an Rgba16Float map, so a near plane far in front of the nearest caster would
                // leave no precision between casters and receivers.
                let (mut near, mut far) = (f32::INFINITY, 1e-3f32);
                for v in self.meshes.iter().flat_map(|m| &m.vertices) {
                    let depth = -view.transform_point3(Vec3::from(v.position)).z;
                    far = far.max(depth);
                    if depth > 0.0 {
                        near = near.min(depth);
                    }
                }
                let far = far * 1.01 + 1e-3;
                let near = (near * 0.95).clamp((far * 1e-3).max(1e-3), far * 0.5);
                let fov = cone_angle_deg.clamp(1.0, 170.0).to_radians();
                Mat4::perspective_rh(fov, 1.0, near, far) * view
            }
        }
    }

    /// The light as the shadow passes and receivers see it.
    pub fn shadow_light(&self) -> ShadowLight {
        ShadowLight {
            light_from_world: self.light_from_world(),
            light_position: self.light_position_uniform(),
        }
    }

    /// World-space width of one shadow-map texel at `p` (exact for directional lights; for spot
    /// lights at p's distance), for sizing filter footprints.
    pub fn texel_world_size(&self, p: Vec3) -> f32 {
        let m = self.light_from_world();
        let right = match self.light.kind {
            LightKind::Directional { direction } => {
                let d = direction.normalize();
                any_up(d).cross(d).normalize()
            }
            LightKind::Spot { position, .. } => {
                let d = (p - position).normalize_or(Vec3::NEG_Y);
                any_up(d).cross(d).normalize()
            }
        };
        let a = m.project_point3(p);
        let b = m.project_point3(p + right);
        // NDC spans 2 over the map's width.
        2.0 / (self.shadow_map_size as f32 * (b - a).truncate().length().max(1e-12))
    }

    /// Unit vector towards the light (directional) for shading, or the spot's position.
    pub fn light_position_uniform(&self) -> [f32; 4] {
        match self.light.kind {
            LightKind::Directional { direction } => {
                let d = -direction.normalize();
                [d.x, d.y, d.z, 0.0]
            }
            LightKind::Spot { position, .. } => [position.x, position.y, position.z, 1.0],
        }
    }

    /// The constant depth bias in light-depth units: the scene's `[shadow] depth_bias`, else
    /// `default` (the method's: `methods::default_depth_bias`, which covers its depth format's
    /// rounding). Slopes are the receiver plane's (`receiver_depth_gradient`), not a bigger
    /// constant.
    pub fn depth_bias(&self, default: f32) -> f32 {
        self.bias
            .constant
            .unwrap_or_else(|| default + self.position_rounding_depth())
    }

    /// How far f32 rounding of world positions can move a light depth in this scene: the
    /// shadow pass and the receiver transform the same points by different paths (vertex
    /// shader, interpolation, the light matrix's large translation), each rounding by half an
    /// ulp of the coordinate, so a scene 1e5 from the origin moves depths by about 0.01 world
    /// units, more than the format's step. Two ulps of the farthest coordinate, in light depth:
    /// negligible near the origin (1e-7 for the sample scenes).
    pub fn position_rounding_depth(&self) -> f32 {
        let (lo, hi) = self.bounds();
        if !lo.is_finite() || !hi.is_finite() {
            return 0.0;
        }
        let far = lo.abs().max(hi.abs()).max_element();
        2.0 * far * f32::EPSILON * self.light_depth_per_world()
    }

    /// Light depth per world unit along the light, from the centre of the bounds over their
    /// extent (exact for a directional light, a mean for a spot's perspective depth): the scale
    /// between a depth bias and a distance.
    pub fn light_depth_per_world(&self) -> f32 {
        let (lo, hi) = self.bounds();
        let extent = (hi - lo).max_element().max(1e-3);
        let c = (lo + hi) * 0.5;
        let light_from_world = self.light_from_world();
        (light_from_world
            .project_point3(c + self.light_direction_at(c) * extent)
            .z
            - light_from_world.project_point3(c).z)
            .abs()
            / extent
    }

    /// d(depth)/d(s.xy) of the receiver plane at `p` with normal `n` (zero without one), as
    /// wgsl/shadow_receiver.wgsl's receiver_depth_gradient computes it, in f64.
    pub fn receiver_depth_gradient(&self, p: Vec3, n: Option<Vec3>) -> Vec2 {
        self.receiver_depth_gradient_in(self.light_from_world(), p, n)
    }

    /// `receiver_depth_gradient` under `light_from_world` (this scene's, computed once for many
    /// points: finding it walks every vertex for the scene's bounds).
    pub fn receiver_depth_gradient_in(
        &self,
        light_from_world: Mat4,
        p: Vec3,
        n: Option<Vec3>,
    ) -> Vec2 {
        let Some(n) = n.filter(|n| n.length_squared() > 0.0) else {
            return Vec2::ZERO;
        };
        let m = light_from_world.as_dmat4();
        let (p, n) = (p.as_dvec3(), n.as_dvec3().normalize());
        let helper = if n.x.abs() > 0.7 { DVec3::Y } else { DVec3::X };
        let a = n.cross(helper).normalize();
        let b = n.cross(a);
        let coord = |q: DVec3| {
            let c = m * q.extend(1.0);
            DVec3::new(0.5 * c.x / c.w + 0.5, 0.5 - 0.5 * c.y / c.w, c.z / c.w)
        };
        let step = |d: DVec3| match self.light.kind {
            LightKind::Directional { .. } => {
                let l = m * d.extend(0.0);
                DVec3::new(0.5 * l.x, -0.5 * l.y, l.z)
            }
            LightKind::Spot { position, .. } => {
                let h = 0.01 * (position.as_dvec3() - p).length().max(1e-3);
                (coord(p + d * h) - coord(p)) / h
            }
        };
        let (da, db) = (step(a), step(b));
        let det = da.x * db.y - db.x * da.y;
        let scale = da
            .truncate()
            .length_squared()
            .max(db.truncate().length_squared());
        // NaN-safe: a NaN det or scale fails the comparison and falls back to zero.
        let spans_a_plane = det.abs() > 1e-6 * scale && scale > 0.0;
        if !spans_a_plane {
            return Vec2::ZERO;
        }
        let g = glam::DVec2::new(db.y * da.z - da.y * db.z, da.x * db.z - db.x * da.z) / det;
        if g.abs().max_element() < 1e30 {
            g.as_vec2()
        } else {
            Vec2::ZERO
        }
    }

    /// Unit direction the light travels at point `p`.
    pub fn light_direction_at(&self, p: Vec3) -> Vec3 {
        match self.light.kind {
            LightKind::Directional { direction } => direction.normalize(),
            LightKind::Spot { position, .. } => (p - position).normalize_or(Vec3::NEG_Y),
        }
    }

    /// The camera's clip_from_world for the scene's image aspect.
    pub fn clip_from_world(&self) -> Mat4 {
        let (w, h) = self.image_size;
        let (lo, hi) = self.bounds();
        let reach = (self.camera.position - (lo + hi) * 0.5).length() + (hi - lo).length();
        let near = (reach * 1e-4).max(1e-3);
        let view = Mat4::look_at_rh(self.camera.position, self.camera.target, self.camera.up);
        Mat4::perspective_rh(
            self.camera.fov_y_deg.to_radians(),
            w as f32 / h as f32,
            near,
            reach * 2.0,
        ) * view
    }
}

/// An up vector not parallel to `dir`. For a light straight down, -Z keeps +X to the right of
/// the shadow map, as a camera looking towards -Z sees it.
fn any_up(dir: Vec3) -> Vec3 {
    if dir.y.abs() > 0.99 {
        Vec3::NEG_Z
    } else {
        Vec3::Y
    }
}

/// The light as the shadow passes see it (shadow_caster.wgsl conventions).
#[derive(Clone, Copy, Debug)]
pub struct ShadowLight {
    pub light_from_world: Mat4,
    /// w = 0: unit vector towards a directional light; w = 1: a spot light's position.
    pub light_position: [f32; 4],
}

impl ShadowLight {
    pub fn directional(light_from_world: Mat4, travel: Vec3) -> Self {
        let d = -travel.normalize();
        Self {
            light_from_world,
            light_position: [d.x, d.y, d.z, 0.0],
        }
    }
}
