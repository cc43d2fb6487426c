//! The second population of shading points: the camera's nearest translucent surfaces that face
//! the light. There the colour-only maps are wrong by construction (Gos04 and Fil09 tint a lit
//! pane by its own colour, the paper's Figure 1a/1b), and CSSM and the deep map are not; the
//! opaque population alone could not tell them apart (Fil09 beats CSSM2 there).

mod common;

use cssm::gpu::scene::GpuScene;
use cssm::reference::Reference;
use cssm::studies::accuracy::{self, AccuracyRecord, Populations};

fn records(algos: &[&str]) -> Vec<AccuracyRecord> {
    let ctx = common::context();
    let mut scene = common::load("scenes/analytic/analytic.toml");
    scene.image_size = (320, 180);
    let gpu_scene = GpuScene::upload(&ctx, &scene).unwrap();
    let points = Populations::find(&ctx, &scene, &gpu_scene, &Reference::new(&scene)).unwrap();
    let options = cssm::methods::MethodOptions {
        shadow_map_size: scene.shadow_map_size,
        ..Default::default()
    };
    algos
        .iter()
        .map(|algo| {
            let method = cssm::methods::create(algo, &ctx, &gpu_scene, &options).unwrap();
            accuracy::evaluate(&ctx, &scene, &gpu_scene, method.as_ref(), &points, 4).unwrap()
        })
        .collect()
}

#[test]
fn translucent_receivers_expose_the_colour_only_maps_lit_face_error() {
    let r = records(&["cssm2", "fil09", "gos04", "deep"]);
    let (cssm2, fil09, gos04, deep) = (&r[0], &r[1], &r[2], &r[3]);
    // The board's panes fill a good part of the view: thousands of translucent points.
    assert!(cssm2.translucent_points > 1000, "{cssm2:?}");
    let t = |r: &AccuracyRecord| r.rmse_translucent.expect("translucent points");
    // A lit pane tinted by itself is off by 1 - t in each channel: the green pane's
    // t = (0.1, 0.9, 0.1) alone gives an RMSE of about 0.73 where it covers the view. CSSM2's
    // error there is its noise and filter (4 seeds), the deep map's the map's resolution.
    for colour_only in [fil09, gos04] {
        assert!(
            t(colour_only) > 0.3 && t(colour_only) > 8.0 * t(cssm2),
            "{} on translucent receivers: {:.4}, cssm2 {:.4}",
            colour_only.algo,
            t(colour_only),
            t(cssm2)
        );
    }
    assert!(t(cssm2) < 0.06, "cssm2: {:.4}", t(cssm2));
    assert!(t(deep) < 0.01, "deep: {:.4}", t(deep));
    // On opaque receivers alone Fil09 is the better one; over both, CSSM2 is.
    assert!(fil09.rmse_opaque < cssm2.rmse_opaque);
    assert!(
        cssm2.rmse < fil09.rmse,
        "cssm2 {:.4}, fil09 {:.4}",
        cssm2.rmse,
        fil09.rmse
    );
    // The overall RMSE is the point-weighted root mean square of the two.
    for r in &r {
        let (no, nt) = (r.opaque_points as f64, r.translucent_points as f64);
        let expected = ((no * r.rmse_opaque.powi(2) + nt * t(r).powi(2)) / (no + nt)).sqrt();
        assert!((r.rmse - expected).abs() < 1e-9, "{r:?}");
    }
}
