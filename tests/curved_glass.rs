//! Curved glass receives its own shadow correctly (the paper's Figure 1a and 1c), against a closed
//! form: a thin glass cylinder (64 facets, one surface, t = (0.8, 0.4, 0.2)) under a horizontal
//! directional light. A point on the lit half sees nothing between it and the light (1); a point
//! on the far half sees the light through the near wall once (t). Checked at facet centres with
//! the facet's normal, away from the terminator (|N.L| >= 0.2, where one texel spans the wall's
//! depth and no shadow map can separate the wall from itself): the CPU reference and the exact
//! deep map to 1e-3, CSSM2 within K_SIGMA standard errors over seeds (binomial floor, 13 taps).
//! docs/results.md ("Accuracy against the exact reference") has what remains at the terminator.

mod common;

use std::path::Path;

use common::*;
use cssm::receivers::probe::ProbePoint;
use cssm::reference::Reference;
use glam::Vec3;

const FACETS: usize = 64;
const T: [f32; 3] = [0.8, 0.4, 0.2];

/// The cylinder in its own folder per test (tests run in parallel).
fn cylinder_scene(test: &str) -> cssm::scene::Scene {
    let dir = Path::new(env!("CARGO_TARGET_TMPDIR"))
        .join("curved_glass")
        .join(test);
    std::fs::create_dir_all(&dir).unwrap();
    let mut obj = String::from("mtllib glass.mtl\no cylinder\nusemtl glass\n");
    for i in 0..FACETS {
        let a = std::f32::consts::TAU * i as f32 / FACETS as f32;
        obj.push_str(&format!(
            "v {} 0 {}\nv {} 2 {}\n",
            a.cos(),
            a.sin(),
            a.cos(),
            a.sin()
        ));
    }
    for i in 0..FACETS {
        let j = (i + 1) % FACETS;
        let (a, b, c, d) = (2 * i + 1, 2 * j + 1, 2 * j + 2, 2 * i + 2);
        obj.push_str(&format!("f {a} {b} {c}\nf {a} {c} {d}\n"));
    }
    std::fs::write(dir.join("cylinder.obj"), obj).unwrap();
    std::fs::write(
        dir.join("glass.mtl"),
        format!(
            "newmtl glass\nKd 0.5 0.5 0.5\nTf {} {} {}\nillum 4\n",
            T[0], T[1], T[2]
        ),
    )
    .unwrap();
    std::fs::write(
        dir.join("cylinder.toml"),
        "obj = \"cylinder.obj\"\nshadow_map_size = 1024\n[light]\ntype = \"directional\"\ndirection = [-1.0, 0.0, 0.0]\n",
    )
    .unwrap();
    cssm::scene::config::load(&dir.join("cylinder.toml")).unwrap()
}

/// Facet centres at mid-height with their outward normals and the closed form there, where
/// |N.L| >= `min_cos` (the light travels along -x: L = +x).
fn facet_points(min_cos: f32) -> Vec<(ProbePoint, Vec3)> {
    let half = std::f32::consts::PI / FACETS as f32;
    (0..FACETS)
        .filter_map(|i| {
            let c = 2.0 * half * i as f32 + half;
            let n = Vec3::new(c.cos(), 0.0, c.sin());
            (n.x.abs() >= min_cos).then(|| {
                let expected = if n.x > 0.0 { Vec3::ONE } else { Vec3::from(T) };
                let position = Vec3::new(half.cos() * c.cos(), 1.0, half.cos() * c.sin());
                (
                    ProbePoint {
                        position,
                        normal: Some(n),
                    },
                    expected,
                )
            })
        })
        .collect()
}

/// `algo` at the cases' points (with their normals) over `seeds` seeds, at the scene's map size.
fn probe_facets(
    ctx: &cssm::gpu::GpuContext,
    scene: &cssm::scene::Scene,
    algo: &str,
    cases: &[(ProbePoint, Vec3)],
    seeds: u32,
) -> cssm::receivers::probe::ProbeResult {
    let points: Vec<ProbePoint> = cases.iter().map(|c| c.0).collect();
    let options = cssm::methods::MethodOptions {
        shadow_map_size: scene.shadow_map_size,
        ..Default::default()
    };
    probe_points(ctx, scene, algo, &options, &points, seeds)
}

#[test]
fn the_reference_and_the_deep_map_give_the_closed_form_on_both_halves() {
    let scene = cylinder_scene("deep");
    let reference = Reference::new(&scene);
    let cases = facet_points(0.2);
    assert!(cases.len() > 40);
    for (p, expected) in &cases {
        let v = reference.visibility(p.position);
        assert!(
            (v - *expected).abs().max_element() < 1e-3,
            "reference at {:?}: {v} against {expected}",
            p.position
        );
    }
    let ctx = context();
    let r = probe_facets(&ctx, &scene, "deep", &cases, 1);
    for (i, (p, expected)) in cases.iter().enumerate() {
        let v = r.mean[i];
        assert!(
            (v - *expected).abs().max_element() < 1e-3,
            "deep at {:?} (normal {:?}): {v} against {expected}",
            p.position,
            p.normal
        );
    }
}

#[test]
fn cssm2_gives_the_closed_form_on_both_halves_within_its_noise() {
    let scene = cylinder_scene("cssm2");
    let ctx = context();
    // CSSM2's 13 taps reach 7 texels (1.4 cm here): farther from the terminator than the deep map.
    let cases = facet_points(0.4);
    let r = probe_facets(&ctx, &scene, "cssm2", &cases, 16);
    for (i, (_, expected)) in cases.iter().enumerate() {
        assert_expected_binomial(&r, i, *expected, 13.0, "a facet of the glass cylinder");
    }
}
