//! Particles and fog planes as casters and receivers, by numbers: stacks of particles transmit
//! the product of 1 - (1 - t) alpha; a particle receives the colour of a pane above it and is not
//! shadowed by itself, those below it are; light-facing billboards make the shadow map
//! independent of the camera; every method takes particles; Figure 4's shaft is white before the
//! statue and blue after it; Figure 6's smoke darkens towards the bottom.

mod common;

use std::path::{Path, PathBuf};

use common::*;
use cssm::gpu::scene::GpuScene;
use cssm::methods::{self, MethodOptions};
use cssm::reference::Reference;
use cssm::scene::Scene;
use glam::Vec3;

const SEEDS: u32 = 24;

fn dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("particles")
        .join(name);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A floor (y = 0, [-6, 6]^2, white, opaque) with `extra_mtl`/`extra_obj` geometry, the particles
/// of `csv` with a solid white texture (coverage = alpha exactly), a white light straight down.
fn particle_scene(name: &str, csv: &str, extra: &str, toml_extra: &str) -> Scene {
    let d = dir(name);
    image::save_buffer(
        d.join("solid.png"),
        &[255u8; 16],
        4,
        4,
        image::ColorType::L8,
    )
    .unwrap();
    std::fs::write(d.join("p.csv"), csv).unwrap();
    std::fs::write(
        d.join("s.mtl"),
        "newmtl floor\nKd 1 1 1\nnewmtl pane\nKd 0 0 0\nTf 0.2 0.7 0.9\nillum 4\n",
    )
    .unwrap();
    std::fs::write(
        d.join("s.obj"),
        format!("mtllib s.mtl\no floor\nusemtl floor\nv -6 0 -6\nv 6 0 -6\nv 6 0 6\nv -6 0 6\nf 4 3 2 1\n{extra}"),
    )
    .unwrap();
    std::fs::write(
        d.join("s.toml"),
        format!(
            "obj = \"s.obj\"\nseed = 1\nshadow_map_size = 512\nimage_size = [256, 256]\nambient = [0.0, 0.0, 0.0]\n{toml_extra}\
             [light]\ntype = \"directional\"\ndirection = [0.0, -1.0, 0.0]\n\
             [[particles]]\npoints = \"p.csv\"\ntexture = \"solid.png\"\nalbedo = [1.0, 1.0, 1.0]\nsoft_fade = 0.0\n"
        ),
    )
    .unwrap();
    cssm::scene::config::load(&d.join("s.toml")).unwrap_or_else(|e| panic!("{e:#}"))
}

fn options(scene: &Scene) -> MethodOptions {
    MethodOptions {
        shadow_map_size: scene.shadow_map_size,
        ..Default::default()
    }
}

#[test]
fn particle_stacks_transmit_the_product_of_their_layers() {
    // Three stacks over the floor: 1, 2 and 3 particles (radius 1.2, 0.6 m apart along the light).
    let layers = [
        (0.5, [0.0, 0.0, 0.0]),
        (0.8, [0.9, 0.3, 0.1]),
        (0.4, [0.2, 0.6, 0.9]),
    ];
    let mut csv = String::new();
    // Not through the particles' centres: a ray there crosses the quads' diagonals.
    let xs = [-3.5, 0.0, 3.5];
    for (k, x) in xs.iter().enumerate() {
        for (a, t) in layers.iter().take(k + 1) {
            let y = 2.0
                + 0.6
                    * csv
                        .lines()
                        .filter(|l| l.starts_with(&format!("{x},")))
                        .count() as f32;
            csv.push_str(&format!("{x},{y},0,1.2,{a},{},{},{}\n", t[0], t[1], t[2]));
        }
    }
    let scene = particle_scene("stacks", &csv, "", "");
    let expected: Vec<Vec3> = (0..3)
        .map(|k| {
            layers.iter().take(k + 1).fold(Vec3::ONE, |v, (a, t)| {
                v * (Vec3::ONE - (Vec3::ONE - Vec3::from(*t)) * *a)
            })
        })
        .collect();
    let points: Vec<Vec3> = xs.iter().map(|&x| Vec3::new(x + 0.3, 0.0, 0.2)).collect();
    // The reference ray cast agrees with the closed form (it covers particles too).
    let reference = Reference::new(&scene);
    for (p, e) in points.iter().zip(&expected) {
        assert!((reference.visibility(*p) - *e).abs().max_element() < 1e-5);
    }
    let ctx = context();
    for algo in ["cssm2", "cssm1", "cssm2-msaa"] {
        if !runnable(&ctx, algo) {
            continue;
        }
        let r = probe_scene(&ctx, &scene, algo, &options(&scene), &points, SEEDS);
        for (i, e) in expected.iter().enumerate() {
            assert_expected(
                &r,
                i,
                *e,
                &format!("{algo}: a stack of {} particles", i + 1),
            );
        }
    }
}

/// Mean linear radiance over the pixels within `radius` of the projection of `p`, over seeds.
fn mean_pixel(scene: &Scene, p: Vec3, radius: f32, seeds: u32) -> Vec3 {
    let ctx = context();
    let gpu_scene = GpuScene::upload(&ctx, scene).unwrap();
    let method = methods::create("cssm2", &ctx, &gpu_scene, &options(scene)).unwrap();
    let pipelines =
        cssm::receivers::camera::LitPipelines::new(&ctx, scene, &gpu_scene, method.as_ref())
            .unwrap();
    let clip = scene.clip_from_world() * p.extend(1.0);
    let (w, h) = scene.image_size;
    let cx = (clip.x / clip.w * 0.5 + 0.5) * w as f32;
    let cy = (0.5 - clip.y / clip.w * 0.5) * h as f32;
    let (mut sum, mut n) = (Vec3::ZERO, 0.0);
    let mut s = scene.clone();
    for k in 0..seeds {
        s.seed = scene.seed + k;
        let out =
            cssm::receivers::camera::render_with(&ctx, &s, &gpu_scene, method.as_ref(), &pipelines)
                .unwrap();
        for y in 0..h {
            for x in 0..w {
                let (dx, dy) = (x as f32 + 0.5 - cx, y as f32 + 0.5 - cy);
                if dx * dx + dy * dy <= radius * radius {
                    let t = out.radiance[(y * w + x) as usize];
                    sum += Vec3::new(t[0], t[1], t[2]);
                    n += 1.0;
                }
            }
        }
    }
    assert!(n > 0.0, "no pixel near {p}");
    sum / n
}

/// A camera looking horizontally at the column of particles.
const SIDE_CAMERA: &str =
    "[camera]\nposition = [0.0, 3.0, 14.0]\ntarget = [0.0, 3.0, 0.0]\nfov_y_deg = 40\n";

#[test]
fn a_particle_is_lit_by_what_is_above_it_and_not_by_itself() {
    // A column: particles of alpha 0.5 at heights 1 to 5, radius 0.35, straight under the light.
    let csv: String = (1..=5).map(|y| format!("0,{y},0,0.35,0.5\n")).collect();
    for lighting in ["fragment", "vertex"] {
        let scene = particle_scene(
            &format!("column_{lighting}"),
            &csv,
            "",
            &format!("particle_lighting = \"{lighting}\"\n{SIDE_CAMERA}"),
        );
        column_visibility(&scene, lighting);
    }
}

fn column_visibility(scene: &Scene, lighting: &str) {
    // Each particle's centre pixel: coverage 0.5 of albedo 1 x L x visibility over the clear
    // colour behind (a render without particles gives it). Visibility = 0.5^(particles above).
    for y in [5.0f32, 4.0, 2.0] {
        let p = Vec3::new(0.0, y, 0.0);
        let lit = mean_pixel(scene, p, 2.0, 8);
        let bg = Vec3::new(0.02, 0.02, 0.025);
        let visibility = (lit - bg * 0.5) / 0.5;
        let above = 5 - y as i32;
        let want = 0.5f32.powi(above);
        // 8 seeds x ~12 pixels x 13 taps: a standard error below 0.03 for any p.
        for c in 0..3 {
            assert!(
                (visibility[c] - want).abs() < 0.08,
                "{lighting} lookup: particle at height {y}: visibility {visibility}, expected {want} (not shadowed by itself, {above} above)"
            );
        }
    }
}

#[test]
fn a_particle_under_a_coloured_pane_receives_its_colour() {
    let pane = "o pane\nusemtl pane\nv -2 4 -2\nv 2 4 -2\nv 2 4 2\nv -2 4 2\nf 8 7 6 5\n";
    let scene = particle_scene("under_pane", "0,2,0,0.4,1.0\n", pane, SIDE_CAMERA);
    // Alpha 1: the particle hides the background, so its pixels are L x visibility = t.
    let lit = mean_pixel(&scene, Vec3::new(0.0, 2.0, 0.0), 2.0, 8);
    let t = Vec3::new(0.2, 0.7, 0.9);
    assert!(
        (lit - t).abs().max_element() < 0.06,
        "particle under the pane: {lit}, pane t {t}"
    );
}

#[test]
fn light_facing_billboards_give_the_same_shadow_map_from_any_camera() {
    let csv: String = (0..20)
        .map(|i| {
            format!(
                "{},{},{},0.5,0.6\n",
                (i % 5) as f32 - 2.0,
                2.0 + (i / 5) as f32 * 0.5,
                (i % 3) as f32 - 1.0
            )
        })
        .collect();
    let a = particle_scene("any_camera", &csv, "", SIDE_CAMERA);
    let mut b = a.clone();
    b.camera.position = Vec3::new(9.0, 9.0, -5.0);
    let ctx = context();
    let picture = |s: &Scene| {
        let gpu_scene = GpuScene::upload(&ctx, s).unwrap();
        let method = methods::create("cssm2", &ctx, &gpu_scene, &options(s)).unwrap();
        cssm::receivers::camera::render(&ctx, s, &gpu_scene, method.as_ref()).unwrap();
        method.shadow_map_picture(&ctx).unwrap()
    };
    let (pa, pb) = (picture(&a), picture(&b));
    assert!(pa == pb, "the shadow map changed with the camera");
    // And the camera image did change (the cameras differ).
    let covered = pa.2.chunks_exact(4).filter(|p| p[0] < 250).count();
    assert!(covered > 100, "{covered} texels hold particles");
}

#[test]
fn every_method_casts_particles_and_lights_them() {
    let scene = load("scenes/smoke_pipes/smoke_pipes.toml");
    let mut small = scene.clone();
    small.image_size = (96, 54);
    let ctx = context();
    let reference = Reference::new(&small);
    // A ground point under the smoke, outside the pipes' shadows.
    // (Its light ray passes between the cyan and the orange pipes.)
    let p = Vec3::new(-0.6, 0.0, 0.0);
    let exact = reference.visibility(p);
    assert!(
        exact.x > 0.02 && exact.x < 0.9,
        "the smoke shadows the ground partly: {exact}"
    );
    for spec in methods::METHODS {
        if !runnable(&ctx, spec.name) {
            continue;
        }
        let gpu_scene = GpuScene::upload(&ctx, &small).unwrap();
        let method = methods::create(spec.name, &ctx, &gpu_scene, &options(&small)).unwrap();
        let out =
            cssm::receivers::camera::render(&ctx, &small, &gpu_scene, method.as_ref()).unwrap();
        assert!(
            out.image.chunks_exact(4).any(|px| px[0] > 60),
            "{}: empty image",
            spec.name
        );
        let r = probe_up(&ctx, &small, spec.name, &[p], 8);
        let v = r.mean[0];
        match spec.name {
            // Williams 78 draws the smoke's quads opaque where they have coverage: black.
            "wil78" => assert!(v.max_element() < 0.05, "wil78 under smoke: {v}"),
            // Everyone else lets a partial, neutral amount through.
            _ => assert!(v.x > 0.01 && v.x < 0.95, "{} under smoke: {v}", spec.name),
        }
    }
}

#[test]
fn figure_4_the_shaft_is_white_before_the_statue_and_blue_after_it() {
    use cssm::generate::hall;
    let fogged = load("scenes/hall/hall_fog.toml");
    let mut clear = fogged.clone();
    clear.fog = None;
    // Fog off: the fog-free image, bit for bit (density 0 draws the planes but adds nothing).
    let mut zero = fogged.clone();
    zero.fog.as_mut().unwrap().density = 0.0;
    let ctx = context();
    let render = |s: &Scene| {
        let gpu_scene = GpuScene::upload(&ctx, s).unwrap();
        let method = methods::create("cssm2", &ctx, &gpu_scene, &options(s)).unwrap();
        cssm::receivers::camera::render(&ctx, s, &gpu_scene, method.as_ref()).unwrap()
    };
    let (mut small_fog, mut small_clear, mut small_zero) = (fogged.clone(), clear.clone(), zero);
    for s in [&mut small_fog, &mut small_clear, &mut small_zero] {
        s.image_size = (320, 180);
        s.shadow_map_size = 1024;
    }
    let without = render(&small_clear);
    assert!(
        render(&small_zero).image == without.image,
        "zero fog changed the image"
    );
    // The fog's own light: the difference of the two renders, averaged over seeds, around the
    // shaft's axis 3 m inside the window (before the statue) and 6.5 m beyond the statue.
    let axis = hall::shaft_direction();
    let window = Vec3::from(hall::WINDOW_CENTRE);
    let before = window + axis * 3.0;
    let after = window + axis * 12.5;
    let mut fog_light = |p: Vec3| {
        let mut sum = Vec3::ZERO;
        let seeds = 4;
        for k in 0..seeds {
            small_fog.seed = 1 + k;
            let a = render(&small_fog);
            let clip = small_fog.clip_from_world() * p.extend(1.0);
            let (w, h) = small_fog.image_size;
            let cx = ((clip.x / clip.w * 0.5 + 0.5) * w as f32) as i32;
            let cy = ((0.5 - clip.y / clip.w * 0.5) * h as f32) as i32;
            assert!(
                cx >= 3 && cy >= 3 && cx + 3 < w as i32 && cy + 3 < h as i32,
                "{p} is off screen"
            );
            for y in cy - 3..=cy + 3 {
                for x in cx - 3..=cx + 3 {
                    let i = (y as u32 * w + x as u32) as usize;
                    let (f, c) = (a.radiance[i], without.radiance[i]);
                    sum += Vec3::new(f[0] - c[0], f[1] - c[1], f[2] - c[2]) / (49.0 * seeds as f32);
                }
            }
        }
        sum
    };
    let white = fog_light(before);
    let blue = fog_light(after);
    eprintln!("fog light before the statue {white}, after it {blue}");
    assert!(
        white.min_element() > 0.02,
        "the shaft before the statue is lit: {white}"
    );
    // White: the window's glass is grey, so the channels agree (to the noise of the lookups).
    assert!(
        (white.max_element() - white.min_element()) < 0.08 * white.max_element(),
        "the shaft before the statue is not white: {white}"
    );
    // Blue: the statue's t is (0.15, 0.3, 0.9), 6 : 3 : 1 blue to red; the pixel's view ray also
    // crosses white parts of the shaft, which dilute it, so the claim is a clear blue cast
    // (the white shaft's channels agree to within 8 %).
    assert!(
        blue.z > 1.5 * blue.x && blue.z > 1.5 * blue.y,
        "the shaft after the statue is not blue: {blue}"
    );
}

#[test]
fn figure_6_the_smoke_darkens_towards_the_bottom() {
    let mut scene = load("scenes/smoke_pipes/smoke_pipes.toml");
    // Light straight down, so each column's rays stay inside the smoke and clear of the pipes
    // (cyan at z -1.2, 0.2, 1.5; orange at -0.8, 0.9; white at x +-1.8, z 0.6): then every lower
    // point has strictly more smoke above it, and the exact expectation falls monotonically.
    scene.light.kind = cssm::scene::LightKind::Directional {
        direction: Vec3::NEG_Y,
    };
    let reference = Reference::new(&scene);
    let columns = [(-0.6, -0.3), (0.7, 0.5), (-2.4, -0.3)];
    let heights = [6.3, 5.0, 3.8, 2.6, 1.4];
    let points: Vec<Vec3> = columns
        .iter()
        .flat_map(|&(x, z)| heights.iter().map(move |&y| Vec3::new(x, y, z)))
        .collect();
    let ctx = context();
    let r = probe_scene(&ctx, &scene, "cssm2", &options(&scene), &points, SEEDS);
    for (c, _) in columns.iter().enumerate() {
        let mut previous = f32::INFINITY;
        for (k, &y) in heights.iter().enumerate() {
            let i = c * heights.len() + k;
            let p = points[i];
            let expected =
                reference.cssm2_expectation(&scene, p, None, scene.shadow_map_size, 1.0, 1.0);
            assert_expected_binomial(&r, i, expected, 13.0, "inside the smoke");
            // Monotone: more smoke above every lower point (in expectation, exactly).
            assert!(
                expected.x < previous,
                "column {c}: not darker at height {y}: {expected} after {previous}"
            );
            previous = expected.x;
        }
        let (top, bottom) = (
            r.mean[c * heights.len()],
            r.mean[c * heights.len() + heights.len() - 1],
        );
        assert!(
            top.x > bottom.x + 0.2,
            "column {c}: top {top}, bottom {bottom}"
        );
    }
}
