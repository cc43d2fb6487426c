//! `cssm compare` renders every method's camera pass (each lit pass module, each lookup) and
//! tabulates the marks; the table agrees with the analytic board where the methods are exact.

mod common;

use common::*;
use cssm::methods::{self, MethodOptions};

#[test]
fn compare_renders_every_method_and_tabulates_the_marks() {
    let ctx = context();
    let mut scene = load("scenes/analytic/analytic.toml");
    scene.image_size = (160, 90);
    let all = methods::names();
    let mut algos: Vec<String> = all
        .iter()
        .filter(|a| runnable(&ctx, a))
        .map(|s| s.to_string())
        .collect();
    // Two full rows of four panels on every backend (the GL fallback has no cssm2-msaa).
    if algos.len() < all.len() {
        algos.push("cssm2".into());
    }
    let options = MethodOptions {
        shadow_map_size: 512,
        ..Default::default()
    };
    let c = cssm::studies::compare::compare(&ctx, &scene, &algos, &options, 4).expect("compare");
    // 8 methods: two rows of four 160x90 panels with 40-pixel label strips.
    assert_eq!((c.width, c.height), (4 * 160, 2 * (90 + 40)));
    assert_eq!(c.image.len(), (c.width * c.height * 4) as usize);
    // One table row per mark, one column per method.
    let rows: Vec<&str> = c
        .table
        .lines()
        .filter(|l| l.starts_with("| ") && !l.starts_with("| #"))
        .collect();
    assert_eq!(rows.len(), scene.marks.len());
    for row in &rows {
        assert_eq!(row.matches('|').count(), 3 + algos.len() + 1, "{row}");
    }
    // Each panel shows the scene (not the clear colour): its centre pixel is the lit floor.
    for (k, algo) in algos.iter().enumerate() {
        let (x, y) = ((k % 4) as u32 * 160 + 80, (k / 4) as u32 * 130 + 40 + 80);
        let i = ((y * c.width + x) * 4) as usize;
        assert!(
            c.image[i] > 60,
            "panel {k} ({algo}) looks empty at its centre: {:?}",
            &c.image[i..i + 4]
        );
    }
    // The box-top mark: exact methods give 1, Gos04 tints it (sec. 2).
    let box_row = rows
        .iter()
        .find(|r| r.contains("box top"))
        .expect("box-top mark");
    let cells: Vec<&str> = box_row.split('|').map(str::trim).collect();
    let gos = cells[4 + algos.iter().position(|a| a == "gos04").unwrap()];
    let cssm2 = cells[4 + algos.iter().position(|a| a == "cssm2").unwrap()];
    assert_eq!(cssm2, "1.000, 1.000, 1.000");
    assert!(gos.starts_with("0.2"), "gos04 at the box top: {gos}");
}
