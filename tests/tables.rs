//! The tables are the lists: every receiver module of the kit is a row of `RECEIVERS`, and the
//! CLI's method values are exactly the rows of `METHODS` (plus `auto`, which picks one of them,
//! and `reference` where a command runs the CPU ray cast), so no second list can drift from them.

mod common;

use clap::CommandFactory as _;

#[test]
fn every_module_that_composes_with_a_visibility_module_is_a_receiver_row() {
    let headers = cssm::kit::all_headers().unwrap();
    let receivers: Vec<&str> = headers
        .values()
        .filter(|h| h.composes_with.iter().any(|p| p == "visibility_*.wgsl"))
        .map(|h| h.name.as_str())
        .collect();
    assert!(receivers.len() >= 5, "{receivers:?}");
    let rows: Vec<&str> = cssm::receivers::RECEIVERS
        .iter()
        .flat_map(|r| r.modules.iter().copied())
        .collect();
    let mut a = receivers.clone();
    let mut b = rows.clone();
    a.sort();
    b.sort();
    assert_eq!(
        a, b,
        "receiver modules (headers composing with visibility_*.wgsl) against RECEIVERS rows"
    );
}

fn values(subcommand: &str, arg: &str) -> Vec<String> {
    let cli = cssm::cli::Cli::command();
    let sub = cli
        .find_subcommand(subcommand)
        .unwrap_or_else(|| panic!("no subcommand {subcommand}"));
    let arg = sub
        .get_arguments()
        .find(|a| a.get_id() == arg)
        .unwrap_or_else(|| panic!("{subcommand} has no --{arg}"));
    arg.get_possible_values()
        .iter()
        .map(|v| v.get_name().to_string())
        .collect()
}

#[test]
fn the_clis_method_values_are_the_method_table() {
    let mut table: Vec<String> = cssm::methods::METHODS
        .iter()
        .map(|m| m.name.to_string())
        .collect();
    table.push(cssm::methods::auto::AUTO.into());
    let mut with_reference = table.clone();
    with_reference.push("reference".into());
    assert_eq!(values("render", "algo"), with_reference);
    assert_eq!(values("probe", "algo"), with_reference);
    for sub in ["accuracy", "compare", "bench", "plot"] {
        assert_eq!(values(sub, "algos"), table, "{sub} --algos");
    }
}

#[test]
fn unknown_option_values_are_clap_errors_not_fallbacks() {
    for args in [
        &["cssm", "measure", "fogg", "scene.toml"][..],
        &["cssm", "render", "s.toml", "--xi", "shard"],
        &["cssm", "render", "s.toml", "--format", "rgba8unorm"],
        &["cssm", "render", "s.toml", "--fog-clip", "maybe"],
        &["cssm", "accuracy", "s.toml", "--algos", "cssm2,cssm3"],
        &["cssm", "generate", "castle"],
        &["cssm", "plot", "s.toml", "--seeds", "1"],
    ] {
        let e = match cssm::cli::Cli::command().try_get_matches_from(args) {
            Ok(_) => panic!("{args:?} parsed"),
            Err(e) => e,
        };
        assert!(
            matches!(
                e.kind(),
                clap::error::ErrorKind::InvalidValue | clap::error::ErrorKind::ValueValidation
            ),
            "{args:?}: {:?}: {e}",
            e.kind()
        );
    }
}

#[test]
fn every_method_is_named_as_its_table_row() {
    // The rows name the methods and their descriptors name them again for reports: one name.
    let ctx = common::context();
    let scene = common::load("scenes/analytic/analytic.toml");
    let gpu_scene = cssm::gpu::scene::GpuScene::upload(&ctx, &scene).unwrap();
    let options = cssm::methods::MethodOptions {
        shadow_map_size: 128,
        ..Default::default()
    };
    for row in cssm::methods::METHODS {
        if !common::runnable(&ctx, row.name) {
            continue;
        }
        let method = cssm::methods::create(row.name, &ctx, &gpu_scene, &options).unwrap();
        assert_eq!(method.name(), row.name);
        assert!(
            method.plan().summary.starts_with(row.name),
            "{}",
            method.plan().summary
        );
    }
}
