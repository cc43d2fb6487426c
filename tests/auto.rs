//! `--algo auto`'s rules (harness/src/methods/auto.rs) on scenes whose answer follows from how
//! they are made: no translucent caster, a few thin panes, a deep stack of sheets, a budget
//! too small; and the same choice on every run.

mod common;

use cssm::gpu::scene::GpuScene;
use cssm::methods::auto;
use cssm::methods::shadow_method::Choice;
use cssm::methods::MethodOptions;
use cssm::scene::Scene;

fn choose(scene: &Scene, memory_budget: Option<u64>) -> Choice {
    let ctx = common::context();
    let gpu_scene = GpuScene::upload(&ctx, scene).unwrap();
    let options = MethodOptions {
        shadow_map_size: scene.shadow_map_size,
        memory_budget,
        ..Default::default()
    };
    auto::choose(&ctx, scene, &gpu_scene, &options).unwrap()
}

#[test]
fn a_scene_without_translucent_casters_gets_williams() {
    let c = choose(&common::load("scenes/bottles_opaque.toml"), None);
    assert_eq!(c.chosen, "wil78", "{c:?}");
}

#[test]
fn thin_panes_get_the_exact_deep_map_unless_the_budget_is_too_small() {
    // The analytic board: a few panes, one or two layers over any texel.
    let scene = common::load("scenes/analytic/analytic.toml");
    let c = choose(&scene, None);
    assert_eq!(c.chosen, "deep", "{c:?}");
    assert_eq!(choose(&scene, None), c, "the same choice on every run");
    // Its heads alone (4 bytes a texel) are over a 64 KiB budget.
    let c = choose(&scene, Some(64 * 1024));
    assert_eq!(c.chosen, "cssm2", "{c:?}");
    assert!(c.reason.contains("memory budget"), "{}", c.reason);
}

#[test]
fn a_deep_stack_of_sheets_gets_cssm2_for_its_long_lists() {
    // 16 sheets over the whole floor: 16 nodes in every covered texel's list, over the 13 / 4
    // a 4-texel lookup can walk before it reads more than CSSM2's 13 taps.
    let dir = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("auto_stack");
    std::fs::create_dir_all(&dir).unwrap();
    let cell = cssm::studies::stress::cell::Cell {
        sheets: 16,
        map: 512,
        ..Default::default()
    };
    cssm::studies::stress::cell::write_scene(&cell, &dir).unwrap();
    let scene = cssm::scene::config::load(&dir.join("stress.toml")).unwrap();
    let c = choose(&scene, None);
    assert_eq!(c.chosen, "cssm2", "{c:?}");
    assert!(c.reason.contains("per covered texel"), "{}", c.reason);
}

/// Cut-outs are opaque casters under the per-material plan: a scene of opaque and cut-out
/// casters only needs no stochastic map, and the atlas's leaves stay out of the deep map's lists.
#[test]
fn cut_outs_alone_get_williams_and_do_not_count_as_fragments() {
    let mut scene = common::load("scenes/atlas/atlas.toml");
    let c = choose(&scene, None);
    assert_eq!(c.chosen, "deep", "{c:?}");
    // Without its water and glass, the atlas has only opaque and cut-out casters.
    let stochastic: Vec<usize> = (0..scene.materials.len())
        .filter(|&i| {
            scene.materials[i].caster_class() == cssm::scene::caster_class::CasterClass::Stochastic
        })
        .collect();
    scene.meshes.retain(|m| !stochastic.contains(&m.material));
    let c = choose(&scene, None);
    assert_eq!(c.chosen, "wil78", "{c:?}");
    assert!(c.reason.contains("cut-out"), "{}", c.reason);
}

/// Auto's choice on every committed sample scene, as docs/results.md's Table 1 reports it.
#[test]
fn auto_chooses_as_documented_on_every_sample_scene() {
    for (path, expected) in [
        ("scenes/analytic/analytic.toml", "deep"),
        ("scenes/atlas/atlas.toml", "deep"),
        ("scenes/bottles/bottles.toml", "deep"),
        ("scenes/bottles_opaque.toml", "wil78"),
        ("scenes/building/building.toml", "deep"),
        ("scenes/hall/hall.toml", "deep"),
        ("scenes/scarf_gel/scarf_gel.toml", "deep"),
        ("scenes/smoke_pipes/smoke_pipes.toml", "cssm2"),
    ] {
        let c = choose(&common::load(path), None);
        assert_eq!(c.chosen, expected, "{path}: {c:?}");
    }
}
