//! The material conventions of docs/materials.md, one test per row: each writes a small OBJ + MTL
//! the way exporters do, loads it, and checks the visibility the card casts on the floor under a
//! light straight down (CSSM2 through the probe, K_SIGMA standard errors over seeds) or the
//! warning the load gives.

mod common;

use std::path::{Path, PathBuf};

use common::*;
use cssm::methods::MethodOptions;
use cssm::scene::materials::MaterialClass;
use cssm::scene::Scene;
use glam::Vec3;

const SEEDS: u32 = 32;

fn dir(name: &str) -> PathBuf {
    let d = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("materials")
        .join(name);
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// A white floor (y = 0, x, z in [-4, 4]) under a card (y = 2, x, z in [-2, 2]) of material
/// `card`, whose MTL body is `body`; kit uv = ((x + 2) / 4, (z + 2) / 4). Light straight down.
fn card(name: &str, body: &str, scene_extra: &str) -> (PathBuf, Scene) {
    let d = dir(name);
    std::fs::write(
        d.join("card.mtl"),
        format!("newmtl floor\nKd 0.8 0.8 0.8\n\nnewmtl card\n{body}\n"),
    )
    .unwrap();
    std::fs::write(
        d.join("card.obj"),
        "mtllib card.mtl\no floor\nusemtl floor\nv -4 0 -4\nv 4 0 -4\nv 4 0 4\nv -4 0 4\nf 4 3 2 1\n\
         o card\nusemtl card\nv -2 2 -2\nv 2 2 -2\nv 2 2 2\nv -2 2 2\n\
         vt 0 1\nvt 1 1\nvt 1 0\nvt 0 0\nf 5/1 6/2 7/3 8/4\n",
    )
    .unwrap();
    std::fs::write(
        d.join("card.toml"),
        format!(
            "obj = \"card.obj\"\nseed = 3\nshadow_map_size = 256\n[light]\ntype = \"directional\"\ndirection = [0.0, -1.0, 0.0]\n{scene_extra}"
        ),
    )
    .unwrap();
    let scene =
        cssm::scene::config::load(&d.join("card.toml")).unwrap_or_else(|e| panic!("{name}: {e:#}"));
    (d, scene)
}

/// Floor points under the card at these x (z = 0), probed with CSSM2.
fn probe_at(scene: &Scene, xs: &[f32]) -> cssm::receivers::probe::ProbeResult {
    let ctx = context();
    let points: Vec<Vec3> = xs.iter().map(|&x| Vec3::new(x, 0.0, 0.0)).collect();
    let options = MethodOptions {
        shadow_map_size: 256,
        ..Default::default()
    };
    probe_scene(&ctx, scene, "cssm2", &options, &points, SEEDS)
}

/// The card's shadow at the floor's centre region equals `expected`.
fn assert_shadow(scene: &Scene, expected: Vec3, what: &str) {
    let xs = [-0.8, 0.0, 0.8];
    let r = probe_at(scene, &xs);
    for i in 0..xs.len() {
        assert_expected(&r, i, expected, what);
    }
}

fn png(d: &Path, file: &str, w: u32, h: u32, color: image::ColorType, data: &[u8]) {
    image::save_buffer(d.join(file), data, w, h, color).unwrap();
}

#[test]
fn exporter_defaults_are_opaque() {
    let (_, scene) = card(
        "defaults",
        "Ns 8\nNi 1\nd 1.000000\nTr 0.000000\nTf 1.000000 1.000000 1.000000\nillum 2\nKd 0.7 0.7 0.7",
        "",
    );
    assert_eq!(material(&scene, "card").class(), MaterialClass::Opaque);
    assert!(scene.warnings.is_empty(), "{:?}", scene.warnings);
    assert_shadow(&scene, Vec3::ZERO, "3ds Max defaults cast an opaque shadow");
}

#[test]
fn transmitting_illum_models_read_tf_as_transmission() {
    for illum in [4, 6, 7, 9] {
        let (_, scene) = card(
            &format!("illum{illum}"),
            &format!("Tf 0.2 0.6 0.9\nillum {illum}"),
            "",
        );
        assert_eq!(
            material(&scene, "card").transmission,
            Vec3::new(0.2, 0.6, 0.9)
        );
        if illum == 4 {
            assert_shadow(&scene, Vec3::new(0.2, 0.6, 0.9), "illum 4 glass");
        }
    }
}

#[test]
fn tf_without_an_illum_line_keeps_its_meaning() {
    let (_, scene) = card("no_illum", "Tf 0.2 0.6 0.9", "");
    assert!(scene.warnings.is_empty(), "{:?}", scene.warnings);
    assert_shadow(&scene, Vec3::new(0.2, 0.6, 0.9), "hand-written Tf");
}

#[test]
fn tf_under_a_non_transmitting_illum_is_opaque_with_a_warning() {
    let (_, scene) = card("ambiguous", "Tf 0.5 0.5 0.5\nillum 2", "");
    assert_eq!(scene.warnings.len(), 1, "{:?}", scene.warnings);
    assert!(
        scene.warnings[0].contains("\"card\"")
            && scene.warnings[0].contains("illum 2")
            && scene.warnings[0].contains("card.mtl:5"),
        "{}",
        scene.warnings[0]
    );
    assert_shadow(&scene, Vec3::ZERO, "Tf under illum 2");
}

#[test]
fn white_tf_with_no_illum_is_the_opaque_default_with_a_warning() {
    let (_, scene) = card("white_tf", "Tf 1 1 1", "");
    assert_eq!(scene.warnings.len(), 1, "{:?}", scene.warnings);
    assert!(scene.warnings[0].contains("\"card\""));
    assert_eq!(material(&scene, "card").class(), MaterialClass::Opaque);
}

#[test]
fn d_is_coverage_and_tr_its_complement() {
    let (_, scene) = card("d", "d 0.25", "");
    assert_shadow(&scene, Vec3::splat(0.75), "d 0.25");
    let (_, scene) = card("tr", "Tr 0.75", "");
    assert_eq!(material(&scene, "card").alpha, 0.25);
    assert_shadow(&scene, Vec3::splat(0.75), "Tr 0.75 without d");
}

#[test]
fn d_wins_over_a_disagreeing_tr_with_one_warning() {
    let (_, scene) = card("d_tr", "d 0.25\nTr 0.25", "");
    assert_eq!(material(&scene, "card").alpha, 0.25);
    assert_eq!(scene.warnings.len(), 1, "{:?}", scene.warnings);
    assert!(scene.warnings[0].contains("\"card\"") && scene.warnings[0].contains("disagree"));
}

#[test]
fn map_d_is_a_scalar_from_luminance_alpha_or_the_named_channel() {
    // (file, colour type, 2x2 texel bytes, expected coverage, -imfchan)
    let l = image::ColorType::L8;
    let la = image::ColorType::La8;
    let rgb = image::ColorType::Rgb8;
    let rgba = image::ColorType::Rgba8;
    let cases: Vec<(&str, image::ColorType, Vec<u8>, f32, &str)> = vec![
        ("grey.png", l, vec![64; 4], 64.0 / 255.0, ""),
        ("grey_alpha.png", la, [64, 200].repeat(4), 64.0 / 255.0, ""),
        ("rgb.png", rgb, [64, 64, 64].repeat(4), 64.0 / 255.0, ""),
        (
            "rgba_opaque.png",
            rgba,
            [64, 64, 64, 255].repeat(4),
            64.0 / 255.0,
            "",
        ),
        (
            "rgba_alpha.png",
            rgba,
            [[255, 255, 255, 0], [255, 255, 255, 255]]
                .concat()
                .repeat(2),
            0.5,
            "",
        ),
        ("green.png", rgb, [0, 255, 0].repeat(4), 1.0, "-imfchan g "),
        (
            "red_of_green.png",
            rgb,
            [0, 255, 0].repeat(4),
            0.0,
            "-imfchan r ",
        ),
    ];
    for (file, color, data, coverage, option) in cases {
        let d = dir(&format!("map_d_{file}"));
        png(&d, file, 2, 2, color, &data);
        let (_, scene) = card(
            &format!("map_d_{file}"),
            &format!("map_d {option}{file}"),
            "",
        );
        let map = material(&scene, "card").alpha_map.as_ref().unwrap();
        let mean = map.mean(map.levels.len() - 1, 0);
        assert!(
            (mean - coverage).abs() <= 1.0 / 255.0,
            "{file} {option}: coverage {mean}, expected {coverage}"
        );
    }
    // And it casts: 25% grey coverage lets 75% through.
    let (_, scene) = card("map_d_grey.png", "map_d grey.png", "");
    assert_shadow(
        &scene,
        Vec3::splat(1.0 - 64.0 / 255.0),
        "map_d luminance 64",
    );
}

#[test]
fn map_kd_alpha_is_coverage_only_when_it_varies_and_there_is_no_map_d() {
    let d = dir("kd_alpha");
    // Columns alternate alpha 0 and 255: half the card is cut out. 256 texels across the card's
    // 128 shadow-map texels, so the shadow pass reads the first mip, the columns' mean.
    let cut: Vec<u8> = (0..256 * 256)
        .flat_map(|i| [200, 30, 30, if i % 2 == 0 { 0 } else { 255 }])
        .collect();
    png(&d, "leaf.png", 256, 256, image::ColorType::Rgba8, &cut);
    png(
        &d,
        "solid.png",
        2,
        2,
        image::ColorType::Rgba8,
        &[200, 30, 30, 255].repeat(4),
    );
    // The columns are binary, a cut-out; finer than the map, their coverage is partial, which the
    // stochastic class keeps (a level-0 alpha test point-samples them: docs/materials.md).
    let stochastic = "[materials.card]\nclass = \"stochastic\"\n";
    let (_, scene) = card("kd_alpha", "map_Kd leaf.png", stochastic);
    let m = material(&scene, "card");
    assert_eq!(m.class(), MaterialClass::Coverage);
    assert!(m.albedo_map.is_some());
    // The shadow is the mean coverage, neutral (the threads are opaque: t = 0).
    assert_shadow(&scene, Vec3::splat(0.5), "map_Kd alpha cut-out");
    let (_, scene) = card("kd_alpha", "map_Kd solid.png", "");
    assert_eq!(material(&scene, "card").class(), MaterialClass::Opaque);
    // With a map_d, the albedo's alpha is not coverage.
    png(&d, "full.png", 2, 2, image::ColorType::L8, &[255; 4]);
    let (_, scene) = card("kd_alpha", "map_Kd leaf.png\nmap_d full.png", "");
    assert_shadow(&scene, Vec3::ZERO, "map_d overrides the albedo's alpha");
}

#[test]
fn jpeg_tga_and_bmp_textures_decode() {
    let d = dir("formats");
    let grey = image::RgbImage::from_pixel(8, 8, image::Rgb([128, 128, 128]));
    for file in ["mask.jpg", "mask.tga", "mask.bmp"] {
        grey.save(d.join(file)).unwrap();
        let (_, scene) = card("formats", &format!("map_d {file}"), "");
        let map = material(&scene, "card").alpha_map.as_ref().unwrap();
        // JPEG may move a flat grey by a step or two.
        assert!(
            (map.mean(0, 0) - 128.0 / 255.0).abs() < 3.0 / 255.0,
            "{file}"
        );
    }
}

#[test]
fn backslashes_spaces_and_options_in_texture_statements() {
    let d = dir("paths");
    std::fs::create_dir_all(d.join("sub dir")).unwrap();
    // Left half covered (u < 0.5), right half clear; 64 texels wide, so bilinear filtering
    // (and its wrap-around at u = 0) blurs only 1/64 of the card around each edge.
    let half: Vec<u8> = (0..64 * 4)
        .map(|i| if i % 64 < 32 { 255 } else { 0 })
        .collect();
    png(
        &d.join("sub dir"),
        "half mask.png",
        64,
        4,
        image::ColorType::L8,
        &half,
    );
    let (_, scene) = card("paths", "map_d -bm 1 -blendu on sub dir\\half mask.png", "");
    let r = probe_at(&scene, &[-1.5, 1.5]);
    assert_expected(&r, 0, Vec3::ZERO, "left half covered");
    assert_expected(&r, 1, Vec3::ONE, "right half clear");
    // -o 0.5 0 shifts u by half the texture (repeat): the halves swap.
    let (_, scene) = card("paths", "map_d -o 0.5 0 sub dir\\half mask.png", "");
    let r = probe_at(&scene, &[-1.5, 1.5]);
    assert_expected(&r, 0, Vec3::ONE, "-o 0.5: left half clear");
    assert_expected(&r, 1, Vec3::ZERO, "-o 0.5: right half covered");
    // -s 2 1 repeats the mask twice across the card.
    let (_, scene) = card("paths", "map_d -s 2 1 sub dir\\half mask.png", "");
    let r = probe_at(&scene, &[-1.5, -0.5]);
    assert_expected(&r, 0, Vec3::ZERO, "-s 2: first quarter covered");
    assert_expected(&r, 1, Vec3::ONE, "-s 2: second quarter clear");
    // -clamp on with -o 0.5: beyond u = 1 the edge (clear) repeats instead of the mask.
    let (_, scene) = card(
        "paths",
        "map_d -clamp on -o 0.5 0 sub dir\\half mask.png",
        "",
    );
    let r = probe_at(&scene, &[1.5]);
    assert_expected(&r, 0, Vec3::ONE, "-clamp on");
}

#[test]
fn unknown_texture_options_are_refused_with_the_line() {
    let d = dir("bad_option");
    png(&d, "m.png", 2, 2, image::ColorType::L8, &[255; 4]);
    std::fs::write(d.join("card.mtl"), "newmtl card\nmap_d -sharpen 2 m.png\n").unwrap();
    std::fs::write(
        d.join("card.obj"),
        "mtllib card.mtl\nusemtl card\nv 0 0 0\nv 1 0 0\nv 1 0 1\nf 1 2 3\n",
    )
    .unwrap();
    let e = format!(
        "{:#}",
        cssm::scene::config::load(&d.join("card.obj"))
            .err()
            .unwrap()
    );
    assert!(e.contains("card.mtl:2") && e.contains("-sharpen"), "{e}");
}

#[test]
fn coverage_mipmaps_keep_the_mean_so_distant_foliage_keeps_its_shadow() {
    // Sparse needles: one texel in four covered, in lines one texel wide.
    let (w, h) = (256u32, 256u32);
    let needles: Vec<u8> = (0..w * h)
        .map(|i| if (i % w) % 4 == 0 { 255 } else { 0 })
        .collect();
    let tex = cssm::scene::texture::coverage_texture(Path::new("needles"), (w, h), &needles);
    assert_eq!(tex.levels.len(), 9);
    for level in 0..tex.levels.len() {
        let mean = tex.mean(level, 0);
        assert!(
            (mean - 0.25).abs() <= 1.0 / 255.0,
            "level {level}: mean {mean}"
        );
    }
    // A fixed 0.5 alpha test of the same mips would lose the needles from level 2 on.
    assert!(tex.levels[2].chunks_exact(4).all(|p| p[0] < 128));
    // On the GPU: the card's 256^2 needles cover about 32 shadow-map texels per side, so the
    // shadow pass samples small mips, and the shadow is still the mean coverage.
    let d = dir("needles");
    png(&d, "needles.png", w, h, image::ColorType::L8, &needles);
    // Through the stochastic pass: the cut-out path's level-0 test would point-sample the lines.
    let (_, scene) = card(
        "needles",
        "map_d needles.png",
        "[materials.card]\nclass = \"stochastic\"\n",
    );
    assert_shadow(&scene, Vec3::splat(0.75), "minified needles");
}

#[test]
fn scene_files_override_materials_and_refuse_unknown_names() {
    let (_, scene) = card(
        "override",
        "Tf 0.5 0.5 0.5\nillum 2",
        "[materials.\"card\"]\ntransmission = [0.9, 0.1, 0.1]\nalpha = 1.0\n",
    );
    assert!(
        scene.warnings[0].contains("overridden by"),
        "{:?}",
        scene.warnings
    );
    assert_shadow(&scene, Vec3::new(0.9, 0.1, 0.1), "override to red glass");
    let (_, scene) = card(
        "override_opaque",
        "Tf 0.5 0.5 0.5\nillum 4",
        "[materials.\"card\"]\nopaque = true\n",
    );
    assert_eq!(material(&scene, "card").class(), MaterialClass::Opaque);
    let (_, scene) = card(
        "override_alpha",
        "Kd 1 1 1",
        "[materials.\"card\"]\nalpha = 0.5\n",
    );
    assert_shadow(&scene, Vec3::splat(0.5), "override alpha");
    let d = dir("override_unknown");
    let _ = card("override_unknown", "Kd 1 1 1", "");
    std::fs::write(
        d.join("bad.toml"),
        "obj = \"card.obj\"\n[materials.\"nope\"]\nopaque = true\n",
    )
    .unwrap();
    let e = format!(
        "{:#}",
        cssm::scene::config::load(&d.join("bad.toml"))
            .err()
            .unwrap()
    );
    assert!(
        e.contains("nope") && e.contains("card") && e.contains("bad.toml"),
        "{e}"
    );
}

#[test]
fn the_load_summary_counts_materials_by_class() {
    let (_, scene) = card("summary", "Tf 0.5 0.5 0.5\nd 0.5", "");
    let line = cssm::scene::materials::summary(&scene.materials);
    // floor, card, and the default material of faces without usemtl.
    assert_eq!(
        line,
        "3 materials: 2 opaque, 1 coverage + transmissive; casters: 2 opaque, 1 stochastic (card); 0 texture(s), 0.0 MiB with mips",
        "{line}"
    );
}

#[test]
fn a_texture_file_named_by_many_materials_is_decoded_and_built_once() {
    let d = dir("shared_atlas");
    // One 64x64 atlas, alpha in columns: three materials take its colour and its alpha as
    // coverage, a fourth takes its red channel as a map_d.
    let atlas: Vec<u8> = (0..64 * 64)
        .flat_map(|i| [200, 30, 30, if i % 2 == 0 { 0 } else { 255 }])
        .collect();
    png(&d, "atlas.png", 64, 64, image::ColorType::Rgba8, &atlas);
    std::fs::write(
        d.join("atlas.mtl"),
        "newmtl a\nmap_Kd atlas.png\n\nnewmtl b\nmap_Kd atlas.png\n\nnewmtl c\nmap_Kd atlas.png\n\n\
         newmtl red\nmap_d -imfchan r atlas.png\n",
    )
    .unwrap();
    std::fs::write(
        d.join("atlas.obj"),
        "mtllib atlas.mtl\nv 0 0 0\nv 1 0 0\nv 1 0 1\nvt 0 0\nvt 1 0\nvt 1 1\n\
         usemtl a\nf 1/1 2/2 3/3\nusemtl b\nf 1/1 2/2 3/3\nusemtl c\nf 1/1 2/2 3/3\nusemtl red\nf 1/1 2/2 3/3\n",
    )
    .unwrap();
    let scene = cssm::scene::config::load(&d.join("atlas.obj")).unwrap();
    let (a, b, c, red) = (
        material(&scene, "a"),
        material(&scene, "b"),
        material(&scene, "c"),
        material(&scene, "red"),
    );
    let ptr = |t: &Option<std::sync::Arc<cssm::scene::TextureImage>>| {
        std::sync::Arc::as_ptr(t.as_ref().expect("a texture"))
    };
    assert_eq!(ptr(&a.albedo_map), ptr(&b.albedo_map));
    assert_eq!(ptr(&a.albedo_map), ptr(&c.albedo_map));
    assert_eq!(
        ptr(&a.alpha_map),
        ptr(&c.alpha_map),
        "the albedo's alpha, once"
    );
    assert_ne!(
        ptr(&a.alpha_map),
        ptr(&red.alpha_map),
        "another use of the file"
    );
    // The red channel (200 everywhere) is not the alpha (0 and 255 in columns).
    assert_eq!(red.alpha_map.as_ref().unwrap().levels[0][0], 200);
    assert_eq!(a.alpha_map.as_ref().unwrap().levels[0][0], 0);
    let stage = scene
        .load_times
        .iter()
        .find(|(s, _)| s.starts_with("materials and textures"))
        .unwrap();
    assert!(
        stage.0.contains("1 files decoded, 3 textures built"),
        "{}",
        stage.0
    );
    let (count, bytes) = cssm::scene::materials::textures(&scene.materials);
    assert_eq!(count, 3);
    // 64x64 RGBA8 with its mips: 4 * (4096 + 1024 + ... + 1) bytes, each texture once.
    let with_mips: usize = (0..=6).map(|k| 4 * (64 >> k) * (64 >> k)).sum();
    assert_eq!(bytes, 3 * with_mips);
}
