//! The camera pass end to end against an independent CPU reference, compared with FLIP
//! (nv-flip, as wgpu's own tests do). The reference is ray cast on the CPU from the scene's
//! construction: a camera looking straight down at a white floor under translucent panes that
//! hang above it (out of the camera's view), a white light straight down, no ambient light, so
//! every floor pixel is albedo * product over the panes above it of (1 - (1 - t) alpha). On failure
//! the test writes the actual, reference and FLIP error images next to the target folder.

mod common;

use common::*;
use cssm::gpu::scene::GpuScene;
use cssm::methods::{self, MethodOptions};
use cssm::scene::{self, Scene};
use glam::{Vec3, Vec4Swizzles as _};

const SIZE: u32 = 256;
const SEEDS: u32 = 32;
const ALBEDO: f32 = 0.8;

/// (x0, x1, z0, z1, t, alpha) of each pane, all at heights above the camera.
const PANES: [(f32, f32, f32, f32, [f32; 3], f32); 3] = [
    (-4.0, -0.5, -3.0, 3.0, [0.1, 0.9, 0.1], 1.0),
    (-2.0, 3.0, -3.0, 3.0, [0.8, 0.3, 0.9], 1.0),
    (3.5, 6.0, -2.0, 2.0, [0.5, 0.5, 0.5], 0.25),
];

/// Pixels whose floor point lies within this distance of a pane's edge are left out: the 13-tap
/// filter blurs edges over 7 + 2 texels (0.18 m on this 1024 map over about 20 m), which the
/// reference does not model.
const EDGE_MARGIN: f32 = 0.35;

/// Mean FLIP error allowed over the image. What remains after 32 seeds is noise: one lookup's
/// visibility has a standard deviation of at most 0.14 (sqrt(0.25 / 13)), 0.025 after 32 seeds,
/// i.e. about 0.02 in linear radiance, a few 8-bit sRGB steps. 0.05 leaves room for that noise
/// and for sRGB rounding, while a visibly wrong shadow colour scores far above it: Williams 78's
/// black under glass is asserted below to exceed 4 times this threshold.
const FLIP_THRESHOLD: f32 = 0.05;

fn write_scene(dir: &std::path::Path) -> Scene {
    std::fs::create_dir_all(dir).unwrap();
    let mut mtl = String::from("newmtl floor\nKd 0.8 0.8 0.8\n");
    let mut obj = String::from("mtllib s.mtl\no floor\nusemtl floor\nv -10 0 -10\nv 10 0 -10\nv 10 0 10\nv -10 0 10\nvn 0 1 0\nf 4//1 3//1 2//1 1//1\n");
    for (k, (x0, x1, z0, z1, t, a)) in PANES.iter().enumerate() {
        let y = 5.0 + 2.0 * k as f32;
        mtl.push_str(&format!(
            "newmtl pane{k}\nKd 0.1 0.1 0.1\nTf {} {} {}\nd {a}\n",
            t[0], t[1], t[2]
        ));
        let b = 5 + 4 * k;
        obj.push_str(&format!(
            "o pane{k}\nusemtl pane{k}\nv {x0} {y} {z0}\nv {x1} {y} {z0}\nv {x1} {y} {z1}\nv {x0} {y} {z1}\nf {} {} {} {}\n",
            b + 3,
            b + 2,
            b + 1,
            b
        ));
    }
    std::fs::write(dir.join("s.mtl"), mtl).unwrap();
    std::fs::write(dir.join("s.obj"), obj).unwrap();
    std::fs::write(
        dir.join("s.toml"),
        format!(
            "obj = \"s.obj\"\nseed = 1\nshadow_map_size = 1024\nimage_size = [{SIZE}, {SIZE}]\nambient = [0.0, 0.0, 0.0]\n\
             [light]\ntype = \"directional\"\ndirection = [0.0, -1.0, 0.0]\n\
             [camera]\nposition = [0.0, 4.0, 0.0]\ntarget = [0.0, 0.0, 0.0]\nup = [0.0, 0.0, -1.0]\nfov_y_deg = 100\n"
        ),
    )
    .unwrap();
    scene::config::load(&dir.join("s.toml")).unwrap()
}

fn srgb8(linear: f32) -> u8 {
    (cssm::plot::image_io::linear_to_srgb(linear) * 255.0 + 0.5) as u8
}

fn linear(srgb: u8) -> f32 {
    let s = srgb as f32 / 255.0;
    if s <= 0.04045 {
        s / 12.92
    } else {
        ((s + 0.055) / 1.055).powf(2.4)
    }
}

/// The CPU reference (RGB8) and the mask of pixels it models exactly.
fn reference(scene: &Scene) -> (Vec<u8>, Vec<bool>) {
    let world_from_clip = scene.clip_from_world().inverse();
    let mut rgb = Vec::new();
    let mut exact = Vec::new();
    for py in 0..SIZE {
        for px in 0..SIZE {
            let ndc = glam::Vec2::new(
                (px as f32 + 0.5) / SIZE as f32 * 2.0 - 1.0,
                1.0 - (py as f32 + 0.5) / SIZE as f32 * 2.0,
            );
            let near = world_from_clip * ndc.extend(0.0).extend(1.0);
            let far = world_from_clip * ndc.extend(1.0).extend(1.0);
            let (a, b) = (near.xyz() / near.w, far.xyz() / far.w);
            let t = a.y / (a.y - b.y);
            let hit = a + (b - a) * t;
            let mut vis = Vec3::ONE;
            let mut near_edge = false;
            for (x0, x1, z0, z1, tr, alpha) in PANES {
                let inside = hit.x > x0 && hit.x < x1 && hit.z > z0 && hit.z < z1;
                let d = (hit.x - x0)
                    .abs()
                    .min((hit.x - x1).abs())
                    .min((hit.z - z0).abs())
                    .min((hit.z - z1).abs());
                let within = hit.x > x0 - EDGE_MARGIN
                    && hit.x < x1 + EDGE_MARGIN
                    && hit.z > z0 - EDGE_MARGIN
                    && hit.z < z1 + EDGE_MARGIN;
                if within && d < EDGE_MARGIN {
                    near_edge = true;
                }
                if inside {
                    vis *= Vec3::ONE - (Vec3::ONE - Vec3::from(tr)) * alpha;
                }
            }
            let radiance = vis * ALBEDO;
            rgb.extend_from_slice(&[srgb8(radiance.x), srgb8(radiance.y), srgb8(radiance.z)]);
            exact.push(!near_edge && hit.x.abs() < 10.0 && hit.z.abs() < 10.0);
        }
    }
    (rgb, exact)
}

/// The harness's render averaged over SEEDS seeds in linear radiance, as RGB8 sRGB.
fn render_mean(scene: &Scene, algo: &str) -> Vec<u8> {
    let ctx = context();
    let gpu_scene = GpuScene::upload(&ctx, scene).unwrap();
    let options = MethodOptions {
        shadow_map_size: scene.shadow_map_size,
        ..Default::default()
    };
    let method = methods::create(algo, &ctx, &gpu_scene, &options).unwrap();
    let mut sum = vec![0f32; (SIZE * SIZE * 3) as usize];
    let pipelines =
        cssm::receivers::camera::LitPipelines::new(&ctx, scene, &gpu_scene, method.as_ref())
            .unwrap();
    let mut s = scene.clone();
    for k in 0..SEEDS {
        s.seed = scene.seed + k;
        let out =
            cssm::receivers::camera::render_with(&ctx, &s, &gpu_scene, method.as_ref(), &pipelines)
                .unwrap();
        for (i, px) in out.image.chunks_exact(4).enumerate() {
            for c in 0..3 {
                sum[3 * i + c] += linear(px[c]);
            }
        }
    }
    sum.iter().map(|v| srgb8(v / SEEDS as f32)).collect()
}

/// Mean FLIP error over the exactly modelled pixels (others are copied from the reference, so they
/// contribute nothing). Writes the images on request.
fn flip_error(reference: &[u8], actual: &[u8], exact: &[bool], dump: Option<&str>) -> f32 {
    let mut test = actual.to_vec();
    for (i, &e) in exact.iter().enumerate() {
        if !e {
            test[3 * i..3 * i + 3].copy_from_slice(&reference[3 * i..3 * i + 3]);
        }
    }
    let error = nv_flip::flip(
        nv_flip::FlipImageRgb8::with_data(SIZE, SIZE, reference),
        nv_flip::FlipImageRgb8::with_data(SIZE, SIZE, &test),
        nv_flip::DEFAULT_PIXELS_PER_DEGREE,
    );
    let mean = nv_flip::FlipPool::from_image(&error).mean();
    if let Some(name) = dump {
        let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("image_reference");
        std::fs::create_dir_all(&dir).unwrap();
        let save = |file: &str, rgb: &[u8]| {
            image::save_buffer(dir.join(file), rgb, SIZE, SIZE, image::ColorType::Rgb8).unwrap()
        };
        save(&format!("{name}_actual.png"), actual);
        save(&format!("{name}_reference.png"), reference);
        save(
            &format!("{name}_flip.png"),
            &error.apply_color_lut(&nv_flip::magma_lut()).to_vec(),
        );
        eprintln!(
            "wrote {}/{name}_{{actual,reference,flip}}.png",
            dir.display()
        );
    }
    mean
}

#[test]
fn cssm2_render_matches_the_ray_cast_reference_under_flip() {
    let scene = write_scene(
        &std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("image_reference_scene"),
    );
    let (reference, exact) = reference(&scene);
    assert!(
        exact.iter().filter(|e| **e).count() > (SIZE * SIZE / 2) as usize,
        "most pixels must be modelled"
    );
    let actual = render_mean(&scene, "cssm2");
    let error = flip_error(
        &reference,
        &actual,
        &exact,
        std::env::var_os("CSSM_DUMP_IMAGES").map(|_| "cssm2"),
    );
    if error > FLIP_THRESHOLD {
        flip_error(&reference, &actual, &exact, Some("cssm2"));
    }
    assert!(
        error <= FLIP_THRESHOLD,
        "mean FLIP {error} > {FLIP_THRESHOLD} against the CPU reference"
    );

    // The metric tells right from wrong: Williams 78 casts black shadows under the glass.
    let wrong = render_mean(&scene, "wil78");
    let wrong_error = flip_error(&reference, &wrong, &exact, None);
    eprintln!("mean FLIP against the reference: cssm2 {error:.4}, wil78 {wrong_error:.4}");
    assert!(
        wrong_error > 4.0 * FLIP_THRESHOLD,
        "wil78 should fail the comparison clearly, mean FLIP {wrong_error}"
    );
}
