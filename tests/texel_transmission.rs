//! Per-texel t (paper sec. 3.1: "transmission t and coverage alpha can vary across a texture
//! map"): a glTF `BLEND` pane whose base colour texture has two colours casts each of them where
//! its texels lie, t = factor x texel and alpha = factor x texel alpha (the mapping's `BLEND` row,
//! docs/materials.md), through caster_mesh.wgsl's transmission map. The expected colours are
//! computed here from the bytes the test writes, with its own sRGB decode; a material that cast
//! one mean colour fails both points. The map's mips are coverage-weighted means of t
//! (`transmission_texture`), checked on texels chosen by hand. A thin transmission pane with a
//! `transmissionTexture` and no base colour texture casts f x texel x base per texel (the
//! transmission row; the map's grid is that texture's).

mod common;

use std::path::{Path, PathBuf};

use common::*;
use cssm::reference::Reference;
use cssm::scene::texture::transmission_texture;
use glam::Vec3;

const SEEDS: u32 = 16;
/// The texture: 16 x 16, rows 0-7 (v < 0.5, the pane's z < 0) one colour, rows 8-15 the other.
const SIDE: u32 = 16;
const NEAR_ROWS: [u8; 4] = [230, 60, 40, 200];
const FAR_ROWS: [u8; 4] = [40, 110, 230, 120];
/// baseColorFactor: the texture's colour and alpha are multiplied by it.
const FACTOR: [f32; 4] = [0.9, 0.95, 1.0, 0.8];

/// IEC 61966-2-1's decode, written out here rather than taken from the harness.
fn srgb(byte: u8) -> f32 {
    let s = byte as f32 / 255.0;
    if s <= 0.04045 {
        s / 12.92
    } else {
        ((s + 0.055) / 1.055).powf(2.4)
    }
}

/// 1 - alpha (1 - t) under one texel colour of the pane (eq. 1).
fn under(texel: [u8; 4]) -> Vec3 {
    let t = Vec3::new(
        FACTOR[0] * srgb(texel[0]),
        FACTOR[1] * srgb(texel[1]),
        FACTOR[2] * srgb(texel[2]),
    );
    let alpha = FACTOR[3] * texel[3] as f32 / 255.0;
    Vec3::ONE - alpha * (Vec3::ONE - t)
}

/// A 16 x 16 texture: `near` in rows 0-7, `far` in rows 8-15.
fn two_rows(near: [u8; 4], far: [u8; 4]) -> image::RgbaImage {
    image::RgbaImage::from_fn(SIDE, SIDE, |_, y| {
        image::Rgba(if y < SIDE / 2 { near } else { far })
    })
}

/// scenes/gltf_panes in `folder` with `image` as a texture clamped at its edges, given by
/// `attach(material, texture index)` to the material `name`.
fn scene_with_texture(
    folder: &str,
    name: &str,
    image: image::RgbaImage,
    attach: impl Fn(&mut serde_json::Value, usize),
) -> PathBuf {
    let src = repo().join("scenes/gltf_panes");
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR")).join(folder);
    std::fs::create_dir_all(&dir).unwrap();
    for f in ["gltf_panes.bin", "fence_checker.png", "gltf_panes.toml"] {
        std::fs::copy(src.join(f), dir.join(f)).unwrap();
    }
    let mut json: serde_json::Value =
        serde_json::from_slice(&std::fs::read(src.join("gltf_panes.gltf")).unwrap()).unwrap();
    image.save(dir.join("texture.png")).unwrap();
    let push = |json: &mut serde_json::Value, key: &str, v: serde_json::Value| {
        let list = json[key].as_array_mut().unwrap();
        list.push(v);
        list.len() - 1
    };
    let img = push(
        &mut json,
        "images",
        serde_json::json!({ "uri": "texture.png", "mimeType": "image/png" }),
    );
    let sampler = push(
        &mut json,
        "samplers",
        serde_json::json!({ "magFilter": 9729, "minFilter": 9987, "wrapS": 33071, "wrapT": 33071 }),
    );
    let texture = push(
        &mut json,
        "textures",
        serde_json::json!({ "sampler": sampler, "source": img }),
    );
    let material = json["materials"]
        .as_array_mut()
        .unwrap()
        .iter_mut()
        .find(|m| m["name"] == name)
        .unwrap();
    attach(material, texture);
    std::fs::write(
        dir.join("gltf_panes.gltf"),
        serde_json::to_vec_pretty(&json).unwrap(),
    )
    .unwrap();
    dir.join("gltf_panes.toml")
}

/// The `BlueBlend` pane (2 m square at y = 2 over x, z in [-1, 1], uv = ((x + 1) / 2,
/// (z + 1) / 2)) given the two-colour base colour texture.
fn two_colour_scene() -> PathBuf {
    scene_with_texture(
        "texel_blend",
        "BlueBlend",
        two_rows(NEAR_ROWS, FAR_ROWS),
        |m, texture| {
            m["pbrMetallicRoughness"]["baseColorFactor"] = serde_json::json!(FACTOR);
            m["pbrMetallicRoughness"]["baseColorTexture"] = serde_json::json!({ "index": texture });
        },
    )
}

/// Floor points under each half of the pane, clear of the green pane (x >= 0) and of the
/// texels' boundary (z = 0) by more than CSSM2's filter footprint.
fn cases() -> Vec<(&'static str, Vec3, Vec3)> {
    vec![
        (
            "under the texture's near rows",
            Vec3::new(-0.5, 0.0, -0.6),
            under(NEAR_ROWS),
        ),
        (
            "under the texture's far rows",
            Vec3::new(-0.5, 0.0, 0.6),
            under(FAR_ROWS),
        ),
    ]
}

#[test]
fn a_two_colour_blend_texture_casts_each_colour_where_its_texels_lie() {
    let scene = cssm::scene::config::load(&two_colour_scene()).unwrap_or_else(|e| panic!("{e:#}"));
    let blue = material(&scene, "BlueBlend");
    assert!(blue.transmission_map.is_some(), "t comes from the texture");
    let cases = cases();
    // The two halves differ by far more than any bound below: one mean colour fails both.
    assert!((cases[0].2 - cases[1].2).abs().max_element() > 0.3);
    let reference = Reference::new(&scene);
    for (what, p, expected) in &cases {
        let v = reference.visibility(*p);
        assert!(
            (v - *expected).abs().max_element() < 1e-4,
            "{what}: reference {v}, expected {expected}"
        );
    }
    let ctx = context();
    let points: Vec<Vec3> = cases.iter().map(|c| c.1).collect();
    let cssm2 = probe_up(&ctx, &scene, "cssm2", &points, SEEDS);
    // The deep map has no noise; 2e-3 allows the GPU's filtering of 8-bit sRGB texels against
    // the reference's f32 decode (measured 6e-4 on lavapipe), far below the halves' difference.
    let deep = probe_up(&ctx, &scene, "deep", &points, 1);
    for (i, (what, _, expected)) in cases.iter().enumerate() {
        assert_expected(&cssm2, i, *expected, what);
        assert_within(&deep, i, *expected, 2e-3, what);
    }
}

#[test]
fn transmission_mips_weigh_each_texel_by_its_coverage() {
    // A 2 x 1 texture: a clear texel (t = 1) with coverage 0.5 beside a black one (t = 0) with
    // coverage 0.25. Level 1's t is (0.5 x 1 + 0.25 x 0) / 0.75 = 2/3: alpha 0.375 x (1 - 2/3) =
    // 0.125, the mean of the texels' rho (0 and 0.25). A plain mean (t = 0.5) would give 0.1875.
    let map = transmission_texture(
        Path::new("two texels"),
        (2, 1),
        &[[255; 3], [0; 3]],
        &[0.5, 0.25],
    );
    assert_eq!(map.levels.len(), 2);
    assert_eq!(&map.levels[0], &[255, 255, 255, 255, 0, 0, 0, 255]);
    let t = srgb(map.levels[1][0]);
    assert!((t - 2.0 / 3.0).abs() < 3e-3, "level 1 t {t}");
    // No coverage at all: the plain mean (every texel lets all light through anyway).
    let bare = transmission_texture(Path::new("bare"), (2, 1), &[[255; 3], [0; 3]], &[0.0, 0.0]);
    let t = srgb(bare.levels[1][0]);
    assert!((t - 0.5).abs() < 3e-3, "level 1 t {t}");
}

/// The red transmission pane (centred at x = -4, uv = ((x + 5) / 2, (z + 1) / 2); base colour
/// factor (0.9, 0.3, 0.2), transmissionFactor 1, no base colour texture) given a
/// `transmissionTexture` whose red channel is 255 in the near rows and 64 in the far ones.
#[test]
fn a_transmission_texture_casts_its_texels_without_a_base_colour_texture() {
    let (near, far) = ([255, 0, 0, 255], [64, 0, 0, 255]);
    let path = scene_with_texture(
        "texel_transmission_texture",
        "RedGlass",
        two_rows(near, far),
        |m, texture| {
            m["extensions"]["KHR_materials_transmission"]["transmissionTexture"] =
                serde_json::json!({ "index": texture });
        },
    );
    let scene = cssm::scene::config::load(&path).unwrap_or_else(|e| panic!("{e:#}"));
    let red = material(&scene, "RedGlass");
    let map = red
        .transmission_map
        .as_ref()
        .expect("t comes from the texture");
    assert!(red.clamp, "the transmission texture's sampler clamps");
    // Thin transmission, OPAQUE: alpha 1, t = f x texture red (data, linear) x base.
    let base = Vec3::new(0.9, 0.3, 0.2);
    let expect = |r: u8| base * (r as f32 / 255.0);
    assert!((red.mean_transmission() - base * map.mean).length() < 1e-6);
    let cases = [
        (
            "under the near rows",
            Vec3::new(-4.5, 0.0, -0.6),
            expect(near[0]),
        ),
        (
            "under the far rows",
            Vec3::new(-4.5, 0.0, 0.6),
            expect(far[0]),
        ),
    ];
    let reference = Reference::new(&scene);
    // The map stores t / base as sRGB bytes: 64 / 255 comes back within an 8-bit step.
    for (what, p, expected) in &cases {
        let v = reference.visibility(*p);
        assert!(
            (v - *expected).abs().max_element() < 2e-3,
            "{what}: reference {v}, expected {expected}"
        );
    }
    let ctx = context();
    let points: Vec<Vec3> = cases.iter().map(|c| c.1).collect();
    let deep = probe_up(&ctx, &scene, "deep", &points, 1);
    for (i, (what, _, expected)) in cases.iter().enumerate() {
        assert_within(&deep, i, *expected, 3e-3, what);
    }
}

/// Where the map is coarser than the texture the caster pass reads a mip, and there the map's
/// coverage weighting decides: a 512 x 512 checker of covered green-glass texels (t = GLASS)
/// and holes (alpha 0, rgb black) on the `BlueBlend` pane, about 6 texels per shadow-map texel
/// (2 m over 512 texels against the 2048^2 map's 2.4 cm), casts its area mean
/// 1 - 0.5 (1 - GLASS) (eq. 1 averaged over the texels). Mips that averaged t plainly would mix
/// the holes' black in (t = GLASS / 2 at alpha 0.5: 0.35 less in green), far outside the bounds.
#[test]
fn a_texture_finer_than_the_map_casts_its_area_mean_through_the_weighted_mips() {
    const GLASS: [u8; 4] = [60, 230, 90, 255];
    let checker = image::RgbaImage::from_fn(512, 512, |x, y| {
        image::Rgba(if (x + y) % 2 == 0 { GLASS } else { [0; 4] })
    });
    let path = scene_with_texture("texel_mips", "BlueBlend", checker, |m, texture| {
        m["pbrMetallicRoughness"]["baseColorFactor"] = serde_json::json!([1.0, 1.0, 1.0, 1.0]);
        m["pbrMetallicRoughness"]["baseColorTexture"] = serde_json::json!({ "index": texture });
    });
    let scene = cssm::scene::config::load(&path).unwrap_or_else(|e| panic!("{e:#}"));
    let t = Vec3::new(srgb(GLASS[0]), srgb(GLASS[1]), srgb(GLASS[2]));
    let expected = Vec3::ONE - 0.5 * (Vec3::ONE - t);
    let points = [Vec3::new(-0.5, 0.0, -0.5), Vec3::new(-0.5, 0.0, 0.5)];
    let ctx = context();
    let cssm2 = probe_up(&ctx, &scene, "cssm2", &points, SEEDS);
    // Deterministic; 0.01 allows the 8-bit mips and trilinear filtering of two textures.
    let deep = probe_up(&ctx, &scene, "deep", &points, 1);
    for i in 0..points.len() {
        assert_expected(&cssm2, i, expected, "CSSM2 under the checker");
        assert_within(&deep, i, expected, 0.01, "deep under the checker");
    }
}
