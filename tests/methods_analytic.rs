//! The paper's whole family on the analytic board: each method gives the value its paper
//! predicts, its known errors included (sec. 2 and 4, Figure 4), and the stochastic methods agree
//! with each other in expectation.

mod common;

use common::board::{all_points, Region, REGIONS};
use common::*;
use cssm::methods::MethodOptions;
use glam::Vec3;

const SEEDS: u32 = 64;

fn options() -> MethodOptions {
    MethodOptions {
        shadow_map_size: 512,
        ..Default::default()
    }
}

/// The Gos04 / Fil09 colour map is Rgba8Unorm (the paper's 8 bits per channel): each product is
/// stored rounded to 1/255, and each further layer's blend rounds again, so two layers are off by
/// at most about 1.5/255. 2/255 is that bound with a margin; the depth part is exact here.
const RGBA8_TOLERANCE: f32 = 2.0 / 255.0;

fn check_stochastic(algo: &str, options: &MethodOptions, seeds: u32) {
    let ctx = context();
    if !runnable(&ctx, algo) {
        return;
    }
    let scene = load("scenes/analytic/analytic.toml");
    let (points, regions) = all_points();
    let result = probe_scene(&ctx, &scene, algo, options, &points, seeds);
    for (i, r) in regions.iter().enumerate() {
        assert_expected(&result, i, r.exact(), &format!("{algo}: {}", r.describe()));
    }
}

#[test]
fn cssm1_with_three_wavelengths_matches_the_analytic_visibility() {
    check_stochastic("cssm1", &options(), SEEDS);
}

#[test]
fn cssm1_with_eight_wavelengths_matches_the_analytic_visibility() {
    // RGB materials are upsampled by the box rule, so any count has the RGB expectation.
    check_stochastic(
        "cssm1",
        &MethodOptions {
            wavelengths: 8,
            ..options()
        },
        SEEDS,
    );
}

#[test]
fn cssm2_msaa_matches_the_analytic_visibility() {
    check_stochastic("cssm2-msaa", &options(), SEEDS);
}

/// The colour formats this adapter can min-blend. Without FLOAT32_BLENDABLE (wgpu's GL backend on
/// llvmpipe) Rgba32Float must be refused with an error that names the feature, and is left out.
fn blendable_formats() -> Vec<wgpu::TextureFormat> {
    let ctx = context();
    let mut formats = vec![wgpu::TextureFormat::Rgb10a2Unorm];
    if ctx.has_feature(wgpu::Features::FLOAT32_BLENDABLE) {
        formats.push(wgpu::TextureFormat::Rgba32Float);
    } else {
        let scene =
            cssm::gpu::scene::GpuScene::upload(&ctx, &load("scenes/analytic/analytic.toml"))
                .unwrap();
        let options = MethodOptions {
            color_format: wgpu::TextureFormat::Rgba32Float,
            ..options()
        };
        let e = format!(
            "{:#}",
            cssm::methods::create("cssm2", &ctx, &scene, &options)
                .err()
                .expect("refused")
        );
        assert!(
            e.contains("FLOAT32_BLENDABLE") && e.contains("Rgba16Float"),
            "{e}"
        );
        cssm::testing::note(&format!(
            "Rgba32Float on {} (no FLOAT32_BLENDABLE; refused as expected)",
            ctx.adapter_summary()
        ));
    }
    formats
}

#[test]
fn cssm2_colour_formats_match_the_analytic_visibility() {
    for format in blendable_formats() {
        check_stochastic(
            "cssm2",
            &MethodOptions {
                color_format: format,
                ..options()
            },
            SEEDS,
        );
    }
}

#[test]
fn cssm2_colour_formats_agree_with_rgba16float_seed_for_seed() {
    // Same seeds, same positions: the same stochastic decisions. The formats differ only in depth
    // precision (Rgb10a2: 1/1023 truncated; Rgba16Float: 2^-11 near 1), far below the gaps between
    // the board's casters and receivers and below the depth bias, so the results are identical.
    let ctx = context();
    let scene = load("scenes/analytic/analytic.toml");
    let (points, _) = all_points();
    let reference = probe_scene(&ctx, &scene, "cssm2", &options(), &points, 8);
    for format in blendable_formats() {
        let other = probe_scene(
            &ctx,
            &scene,
            "cssm2",
            &MethodOptions {
                color_format: format,
                ..options()
            },
            &points,
            8,
        );
        assert_eq!(reference.mean, other.mean, "{format:?} vs Rgba16Float");
    }
}

#[test]
fn cssm1_and_cssm2_agree_in_expectation() {
    let ctx = context();
    let scene = load("scenes/analytic/analytic.toml");
    let (points, regions) = all_points();
    let a = probe_scene(&ctx, &scene, "cssm1", &options(), &points, SEEDS);
    let b = probe_scene(&ctx, &scene, "cssm2", &options(), &points, SEEDS);
    let c = runnable(&ctx, "cssm2-msaa")
        .then(|| probe_scene(&ctx, &scene, "cssm2-msaa", &options(), &points, SEEDS));
    for (i, r) in regions.iter().enumerate() {
        assert_agree(&a, &b, i, &format!("cssm1 vs cssm2: {}", r.describe()));
        if let Some(c) = &c {
            assert_agree(c, &b, i, &format!("cssm2-msaa vs cssm2: {}", r.describe()));
        }
    }
}

#[test]
fn wil78_casts_black_shadows_under_glass_or_none_when_told_to_ignore_it() {
    let ctx = context();
    let scene = load("scenes/analytic/analytic.toml");
    let (points, regions) = all_points();
    for ignore in [false, true] {
        let options = MethodOptions {
            wil78_ignore_translucent: ignore,
            ..options()
        };
        let result = probe_scene(&ctx, &scene, "wil78", &options, &points, 1);
        for (i, r) in regions.iter().enumerate() {
            assert_within(
                &result,
                i,
                r.wil78(ignore),
                DETERMINISTIC_EPS,
                &format!("wil78 (ignore translucent: {ignore}): {}", r.describe()),
            );
        }
    }
}

#[test]
fn end10_is_colourless_with_the_mean_transmission() {
    let ctx = context();
    let scene = load("scenes/analytic/analytic.toml");
    let (points, regions) = all_points();
    let result = probe_scene(&ctx, &scene, "end10", &options(), &points, SEEDS);
    for (i, r) in regions.iter().enumerate() {
        let m = result.mean[i];
        assert!(
            m.x == m.y && m.y == m.z,
            "end10 must be colourless: {m:?} at {:?}",
            result.points[i]
        );
        assert_expected(&result, i, r.end10(), &format!("end10: {}", r.describe()));
    }
}

#[test]
fn gos04_tints_everything_along_the_ray_and_fil09_everything_above_the_opaque_depth() {
    let ctx = context();
    let scene = load("scenes/analytic/analytic.toml");
    let (points, regions) = all_points();
    let gos = probe_scene(&ctx, &scene, "gos04", &options(), &points, 1);
    let fil = probe_scene(&ctx, &scene, "fil09", &options(), &points, 1);
    for (i, r) in regions.iter().enumerate() {
        assert_within(
            &gos,
            i,
            r.gos04(),
            RGBA8_TOLERANCE,
            &format!("gos04: {}", r.describe()),
        );
        assert_within(
            &fil,
            i,
            r.fil09(),
            RGBA8_TOLERANCE,
            &format!("fil09: {}", r.describe()),
        );
    }
    // The known errors, named: Gos04 tints a point in front of a transmitter (the box top, over
    // the hidden blue pane); Fil09 tints a translucent receiver under another transmitter by its
    // own colour too.
    let at = |r: Region| regions.iter().position(|x| *x == r).unwrap();
    assert!(
        (gos.mean[at(Region::BoxTop)] - Region::BoxTop.exact())
            .abs()
            .max_element()
            > 0.5
    );
    assert!(
        (fil.mean[at(Region::LowerPaneUnderUpper)] - Region::LowerPaneUnderUpper.exact())
            .abs()
            .max_element()
            > 0.5
    );
    let _ = REGIONS;
}

#[test]
fn cssm1_follows_a_spectral_material_at_eight_wavelengths() {
    // A pane whose t is given per wavelength (6 samples over 400-700 nm): CSSM1 at 8 wavelengths
    // interpolates them linearly at its own wavelengths and reports each RGB band's mean.
    let samples = [0.9f32, 0.8, 0.2, 0.1, 0.1, 0.6];
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("spectral");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        dir.join("s.mtl"),
        format!(
            "newmtl floor\nKd 0.8 0.8 0.8\nnewmtl gel\nTf_spectral {}\nd 1\n",
            samples.map(|v| v.to_string()).join(" ")
        ),
    )
    .unwrap();
    std::fs::write(
        dir.join("s.obj"),
        "mtllib s.mtl\no floor\nusemtl floor\nv -5 0 -5\nv 5 0 -5\nv 5 0 5\nv -5 0 5\nf 4 3 2 1\n\
         o gel\nusemtl gel\nv -3 2 -3\nv 3 2 -3\nv 3 2 3\nv -3 2 3\nf 8 7 6 5\n",
    )
    .unwrap();
    let scene = cssm::scene::config::load(&dir.join("s.obj")).unwrap();
    // The expectation, from the documented rule written out independently of the harness:
    // wavelengths 400 + 300 (i + 0.5) / 8; sample j of 6 sits at 400 + 300 (j + 0.5) / 6.
    let interp = |nm: f32| {
        let x = ((nm - 400.0) / 300.0 * 6.0 - 0.5).clamp(0.0, 5.0);
        let j = (x.floor() as usize).min(4);
        samples[j] + (samples[j + 1] - samples[j]) * (x - j as f32)
    };
    let mut sum = Vec3::ZERO;
    let mut n = Vec3::ZERO;
    for i in 0..8 {
        let nm = 400.0 + 300.0 * (i as f32 + 0.5) / 8.0;
        let band = if nm < 500.0 {
            2
        } else if nm < 600.0 {
            1
        } else {
            0
        };
        sum[band] += interp(nm);
        n[band] += 1.0;
    }
    let expected = sum / n;
    let ctx = context();
    let points = common::board::region(-3.0, 3.0, 0.0, -3.0, 3.0);
    let options = MethodOptions {
        wavelengths: 8,
        shadow_map_size: 512,
        ..Default::default()
    };
    let result = probe_scene(&ctx, &scene, "cssm1", &options, &points, SEEDS);
    for i in 0..points.len() {
        assert_expected(&result, i, expected, "cssm1, 8 wavelengths, spectral gel");
    }
}

/// The shared xi (the kit's default, CSSM2_XI = 1) nests the channels' decisions: under one
/// green pane (t = 0.1, 0.9, 0.1) every tap that passes red or blue passes green, so each seed's
/// green is at least its red and blue, and red equals blue. With the paper's xi per channel
/// (CSSM2_XI = 0) some seed breaks that, so the pipeline constant provably reaches the pass.
#[test]
fn a_shared_xi_nests_the_channels_and_the_papers_does_not() {
    let ctx = context();
    let scene = load("scenes/analytic/analytic.toml");
    let points: Vec<Vec3> = (0..8)
        .map(|k| Vec3::new(-7.5 + 0.15 * k as f32, 0.0, -0.5))
        .collect();
    let per_seed = |xi: cssm::methods::XiMode| -> Vec<Vec3> {
        let mut out = Vec::new();
        for seed in 1..=8 {
            let mut s = scene.clone();
            s.seed = seed;
            let o = MethodOptions { xi, ..options() };
            out.extend(probe_scene(&ctx, &s, "cssm2", &o, &points, 1).mean);
        }
        out
    };
    for v in per_seed(cssm::methods::XiMode::Shared) {
        assert!(v.y >= v.x && v.y >= v.z && v.x == v.z, "shared xi: {v}");
    }
    let independent = per_seed(cssm::methods::XiMode::Independent);
    assert!(
        independent.iter().any(|v| v.x != v.z || v.y < v.x),
        "independent xi never broke the nesting in {} lookups",
        independent.len()
    );
}

/// The bilinear filter (CSSM2_FILTER = 1) reads other texels than the paper's single taps, so
/// some lookup of the same map differs; both are unbiased (tests/unbiased.rs).
#[test]
fn the_bilinear_filter_reaches_the_lookup() {
    let ctx = context();
    let scene = load("scenes/analytic/analytic.toml");
    let (points, _) = all_points();
    let single = probe_scene(&ctx, &scene, "cssm2", &options(), &points, 1);
    let bilinear = MethodOptions {
        filter: cssm::methods::Cssm2Filter::Bilinear,
        ..options()
    };
    let bilinear = probe_scene(&ctx, &scene, "cssm2", &bilinear, &points, 1);
    assert!(
        single.mean.iter().zip(&bilinear.mean).any(|(a, b)| a != b),
        "bilinear and single-tap lookups are identical at every point"
    );
}

/// The deep shadow map is exact: every region's analytic value, noise-free, translucent
/// receivers included (where Gos04 and Fil09 fail), with one seed.
#[test]
fn deep_gives_every_analytic_value_exactly() {
    let ctx = context();
    let scene = load("scenes/analytic/analytic.toml");
    let (points, regions) = all_points();
    let result = probe_scene(&ctx, &scene, "deep", &options(), &points, 1);
    for (i, r) in regions.iter().enumerate() {
        assert_within(
            &result,
            i,
            r.exact(),
            DETERMINISTIC_EPS,
            &format!("deep: {}", r.describe()),
        );
    }
}
