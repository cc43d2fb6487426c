//! The per-material plan (scene/caster_class.rs): each material's class comes from the texels
//! its own triangles sample, not from the whole texture; cut-outs go to the opaque pass with an
//! alpha test (wgsl/cutout_depth.wgsl) and change the image only within noise.

mod common;

use std::path::{Path, PathBuf};

use common::*;
use cssm::gpu::scene::GpuScene;
use cssm::methods::{self, MethodOptions};
use cssm::scene::caster_class::CasterClass;
use cssm::scene::Scene;

#[test]
fn the_footprint_not_the_atlas_decides_on_the_atlas_scene() {
    let scene = load("scenes/atlas/atlas.toml");
    // One atlas for all: it has solid, binary and fractional tiles.
    for (name, expected) in [
        ("grass", CasterClass::Opaque),
        ("dirt", CasterClass::Opaque),
        ("wood", CasterClass::Opaque),
        ("leaves_oak", CasterClass::Cutout),
        ("leaves_birch", CasterClass::Cutout),
        ("fence", CasterClass::Cutout),
        ("water", CasterClass::Stochastic),
        ("glass_red", CasterClass::Stochastic),
        ("glass_blue", CasterClass::Stochastic),
    ] {
        assert_eq!(material_class(&scene, name), expected, "{name}");
    }
    let summary = cssm::scene::materials::summary(&scene.materials);
    assert!(
        summary.contains("3 cut-out (leaves_oak, leaves_birch, fence)")
            && summary.contains("3 stochastic (water, glass_red, glass_blue)"),
        "{summary}"
    );
}

/// A scene of two cards side by side, `left` and `right`, both naming `mask.png` with the UV
/// ranges given (u0, u1 of the texture's width; full height).
fn two_cards(
    name: &str,
    mask: &[u8],
    width: u32,
    left: (f32, f32),
    right: (f32, f32),
    extra: &str,
) -> PathBuf {
    let d = std::env::temp_dir().join(format!("cssm_caster_classes_{name}"));
    std::fs::create_dir_all(&d).unwrap();
    image::save_buffer(d.join("mask.png"), mask, width, 1, image::ColorType::L8).unwrap();
    let mut obj = String::from("mtllib cards.mtl\n");
    let mut vt = 0;
    for (k, (u0, u1)) in [left, right].into_iter().enumerate() {
        let x = k as f32 * 2.0;
        obj.push_str(&format!(
            "v {x} 1 0\nv {} 1 0\nv {} 1 1\nv {x} 1 1\nvt {u0} 0\nvt {u1} 0\nvt {u1} 1\nvt {u0} 1\n",
            x + 1.0,
            x + 1.0
        ));
        let m = ["left", "right"][k];
        let v = |i: usize| 4 * k + i + 1;
        obj.push_str(&format!(
            "usemtl {m}\nf {}/{} {}/{} {}/{}\nf {}/{} {}/{} {}/{}\n",
            v(0),
            vt + 1,
            v(1),
            vt + 2,
            v(2),
            vt + 3,
            v(0),
            vt + 1,
            v(2),
            vt + 3,
            v(3),
            vt + 4
        ));
        vt += 4;
    }
    std::fs::write(d.join("cards.obj"), obj).unwrap();
    std::fs::write(
        d.join("cards.mtl"),
        "newmtl left\nKd 1 1 1\nmap_d mask.png\nnewmtl right\nKd 1 1 1\nmap_d mask.png\n",
    )
    .unwrap();
    let toml = d.join("cards.toml");
    std::fs::write(&toml, format!("obj = \"cards.obj\"\n{extra}")).unwrap();
    toml
}

fn load_path(path: &Path) -> Scene {
    cssm::scene::config::load(path).unwrap_or_else(|e| panic!("{}: {e:#}", path.display()))
}

#[test]
fn one_fractional_texel_in_the_footprint_makes_a_material_stochastic() {
    // 16 texels: the left half binary, the right half binary but for one texel of 128.
    let mut mask: Vec<u8> = (0..16).map(|i| if i % 3 == 0 { 0 } else { 255 }).collect();
    mask[12] = 128;
    let path = two_cards("fractional", &mask, 16, (0.0, 0.5), (0.5, 1.0), "");
    let scene = load_path(&path);
    assert_eq!(material_class(&scene, "left"), CasterClass::Cutout);
    assert_eq!(material_class(&scene, "right"), CasterClass::Stochastic);
    // A footprint that stops one texel short of the fractional one stays a cut-out.
    let path = two_cards("short", &mask, 16, (0.0, 0.5), (0.5, 12.0 / 16.0), "");
    assert_eq!(
        material_class(&load_path(&path), "right"),
        CasterClass::Cutout
    );
    // A footprint wrapping past u = 1 (repeat) reads the left edge: the
    // covered texels 13-14 with 15 and 0 (holes) are a cut-out, while 13-14 alone are opaque.
    let path = two_cards(
        "wrap",
        &mask,
        16,
        (13.0 / 16.0, 17.0 / 16.0),
        (13.0 / 16.0, 15.0 / 16.0),
        "",
    );
    let scene = load_path(&path);
    assert_eq!(material_class(&scene, "left"), CasterClass::Cutout);
    assert_eq!(material_class(&scene, "right"), CasterClass::Opaque);
}

#[test]
fn a_scene_file_forces_a_class_and_refuses_unknown_ones() {
    let mask: Vec<u8> = (0..16).map(|i| if i % 2 == 0 { 0 } else { 255 }).collect();
    let extra = "[materials.left]\nclass = \"stochastic\"\n[materials.right]\nclass = \"cutout\"\n";
    let path = two_cards("forced", &mask, 16, (0.0, 0.5), (0.5, 1.0), extra);
    let scene = load_path(&path);
    assert_eq!(material_class(&scene, "left"), CasterClass::Stochastic);
    assert_eq!(material_class(&scene, "right"), CasterClass::Cutout);
    let path = two_cards(
        "bad",
        &mask,
        16,
        (0.0, 0.5),
        (0.5, 1.0),
        "[materials.left]\nclass = \"glass\"\n",
    );
    let err = format!("{:#}", cssm::scene::config::load(&path).unwrap_err());
    assert!(
        err.contains("cards.toml") && err.contains("glass") && err.contains("cutout"),
        "{err}"
    );
}

/// Mean over `seeds` seeds of the camera image of `algo` on `scene`.
fn mean_image(scene: &Scene, algo: &str, plan: bool, seeds: u32) -> Vec<f32> {
    let ctx = context();
    let mut scene = scene.clone();
    let mut sum: Vec<f32> = Vec::new();
    for seed in 1..=seeds {
        scene.seed = seed;
        let gpu_scene = GpuScene::upload(&ctx, &scene).unwrap();
        let options = MethodOptions {
            shadow_map_size: scene.shadow_map_size,
            plan,
            ..Default::default()
        };
        let method = methods::create(algo, &ctx, &gpu_scene, &options).unwrap();
        let out =
            cssm::receivers::camera::render(&ctx, &scene, &gpu_scene, method.as_ref()).unwrap();
        let flat: Vec<f32> = out
            .radiance
            .iter()
            .flat_map(|p| [p[0], p[1], p[2]])
            .collect();
        if sum.is_empty() {
            sum = flat;
        } else {
            sum.iter_mut().zip(flat).for_each(|(a, b)| *a += b);
        }
    }
    sum.iter().map(|v| v / seeds as f32).collect()
}

#[test]
fn cut_outs_in_the_opaque_pass_change_the_image_only_within_noise() {
    let mut scene = load("scenes/atlas/atlas.toml");
    scene.image_size = (240, 135);
    scene.shadow_map_size = 512;
    let seeds = 8;
    let planned = mean_image(&scene, "cssm2", true, seeds);
    let full = mean_image(&scene, "cssm2", false, seeds);
    let n = planned.len() as f64;
    let mean = |v: &[f32]| v.iter().map(|&x| x as f64).sum::<f64>() / n;
    // Leaves neither vanish nor fatten: the mean radiance agrees to 1 % (a leaf shadow's worth of
    // pixels that vanished would move it by several per cent).
    let (a, b) = (mean(&planned), mean(&full));
    assert!(
        (a - b).abs() < 0.01 * b,
        "mean radiance {a} planned, {b} full"
    );
    // Pixel by pixel within the full pipeline's noise: the 13-tap mean of one seed has a standard
    // deviation of at most sqrt(0.25 / 13) = 0.139 per unit of light, 0.049 over 8 seeds; the
    // two means differ by the noise of both, so 2 x 0.049 x the light's largest channel (1.3)
    // bounds the RMS difference where the full pipeline is noisiest; the whole image's is less.
    let rms = (planned
        .iter()
        .zip(&full)
        .map(|(&p, &f)| ((p - f) as f64).powi(2))
        .sum::<f64>()
        / n)
        .sqrt();
    assert!(rms < 2.0 * 0.049 * 1.3, "RMS difference {rms}");
}
