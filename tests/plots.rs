//! The plotting module draws what it is given where the axes say (plot.rs), and `cssm plot`
//! writes every diagnostic plot of docs/accuracy.md as a decodable PNG.

mod common;

use common::*;
use cssm::plot::{ticks, Axis, Chart, Series, Style};

/// The plot area: 90 px from the left, 30 from the right, 70 from the top and the bottom of
/// the 900 x 560 chart (plot.rs).
fn to_pixel(x: f64, y: f64) -> (u32, u32) {
    ((90.0 + 780.0 * x) as u32, (70.0 + 420.0 * (1.0 - y)) as u32)
}

fn has_colour_near(p: &tiny_skia::Pixmap, (x, y): (u32, u32), rgb: [u8; 3]) -> bool {
    (x - 3..=x + 3).any(|i| {
        (y - 3..=y + 3).any(|j| {
            let c = p.pixel(i, j).unwrap().demultiply();
            (c.red() as i32 - rgb[0] as i32).abs() < 40
                && (c.green() as i32 - rgb[1] as i32).abs() < 40
                && (c.blue() as i32 - rgb[2] as i32).abs() < 40
        })
    })
}

#[test]
fn a_line_lands_where_its_axes_put_it_and_nan_breaks_it() {
    let red = [220, 20, 20];
    let axis = |label: &str| Axis {
        range: Some((0.0, 1.0)),
        ..Axis::linear(label)
    };
    let chart = Chart {
        title: "test".into(),
        note: String::new(),
        x: axis("x"),
        y: axis("y"),
        // Two segments: (0.1, 0.1)-(0.4, 0.4) and (0.6, 0.2)-(0.9, 0.2).
        series: vec![Series::new(
            "",
            red,
            Style::Line,
            vec![
                (0.1, 0.1),
                (0.4, 0.4),
                (f64::NAN, f64::NAN),
                (0.6, 0.2),
                (0.9, 0.2),
            ],
        )],
    };
    let p = chart.render().unwrap();
    assert!(
        has_colour_near(&p, to_pixel(0.25, 0.25), red),
        "first segment"
    );
    assert!(
        has_colour_near(&p, to_pixel(0.75, 0.2), red),
        "second segment"
    );
    // No join from (0.4, 0.4) to (0.6, 0.2): its midpoint is blank.
    assert!(
        !has_colour_near(&p, to_pixel(0.5, 0.3), red),
        "segments joined across NaN"
    );
    assert!(
        !has_colour_near(&p, to_pixel(0.25, 0.75), red),
        "line where none is"
    );
}

#[test]
fn ticks_are_one_two_or_five_times_a_power_of_ten() {
    assert_eq!(ticks(0.0, 1.0, 5), vec![0.0, 0.2, 0.4, 0.6, 0.8, 1.0]);
    assert_eq!(
        ticks(-17.6, 17.6, 8),
        vec![-15.0, -10.0, -5.0, 0.0, 5.0, 10.0, 15.0]
    );
    assert_eq!(ticks(1.0, 1.0, 5), vec![1.0]);
    assert_eq!(ticks(f64::NAN, 1.0, 5).len(), 1);
}

#[test]
fn cssm_plot_writes_every_diagnostic_plot() {
    let ctx = context();
    let mut scene = load("scenes/bottles/bottles.toml");
    scene.image_size = (160, 90);
    scene.shadow_map_size = 512;
    let out = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("plots");
    std::fs::create_dir_all(&out).unwrap();
    let algos = vec!["cssm2".to_string(), "wil78".to_string()];
    let written = cssm::studies::diagnostics::plot_all(&ctx, &scene, &out, &algos, 2).unwrap();
    let names: Vec<String> = written
        .iter()
        .map(|p| p.file_name().unwrap().to_string_lossy().into_owned())
        .collect();
    for want in [
        "tap_pattern.png",
        "noise_spectrum.png",
        "error_cssm2.png",
        "error_wil78.png",
        "error_histogram.png",
        "resolution.png",
    ] {
        assert!(
            names.iter().any(|n| n == want),
            "{want} missing from {names:?}"
        );
    }
    for path in &written {
        let image = image::open(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        assert!(
            image.width() >= 160 && image.height() >= 90,
            "{}",
            path.display()
        );
    }
}
