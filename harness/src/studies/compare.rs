//! `cssm compare`: the methods side by side on one scene (like the paper's Figure 4 a/b/c), one
//! labelled PNG, and a table of each method's mean visibility at the scene's marked points.

use anyhow::{bail, Result};
use glam::Vec3;

use crate::gpu::scene::GpuScene;
use crate::gpu::GpuContext;
use crate::methods::{self, MethodOptions};
use crate::plot::text;
use crate::receivers::camera;
use crate::receivers::probe::{self, ProbeOptions, ProbePoint};
use crate::scene::{Mark, Scene};

/// Panels per row of the comparison picture.
const COLUMNS: usize = 4;
/// Height of the label strip above each panel, in pixels.
const LABEL: u32 = 40;

pub struct Comparison {
    pub width: u32,
    pub height: u32,
    /// sRGB RGBA8.
    pub image: Vec<u8>,
    /// Markdown table: marks x methods, mean I / L over the seeds.
    pub table: String,
}

pub fn compare(
    ctx: &GpuContext,
    scene: &Scene,
    algos: &[String],
    options: &MethodOptions,
    seeds: u32,
) -> Result<Comparison> {
    if algos.is_empty() {
        bail!("compare: no methods given");
    }
    let gpu_scene = GpuScene::upload(ctx, scene)?;
    let (w, h) = scene.image_size;
    let columns = algos.len().min(COLUMNS);
    let rows = algos.len().div_ceil(COLUMNS);
    let (total_w, total_h) = (w * columns as u32, (h + LABEL) * rows as u32);
    let mut canvas = tiny_skia::Pixmap::new(total_w, total_h)
        .ok_or_else(|| anyhow::anyhow!("compare: a {total_w}x{total_h} picture is too large"))?;
    canvas.fill(tiny_skia::Color::from_rgba8(20, 20, 24, 255));
    let marks = &scene.marks;
    let clip_from_world = scene.clip_from_world();
    let points: Vec<ProbePoint> = marks
        .iter()
        .map(|m| ProbePoint {
            position: m.point,
            normal: m.normal,
        })
        .collect();
    let mut columns_of_table: Vec<Vec<Vec3>> = Vec::new();
    for (k, algo) in algos.iter().enumerate() {
        eprintln!("cssm: compare: rendering {algo}");
        let method = methods::create_for(algo, ctx, scene, &gpu_scene, options)?;
        let output = camera::render(ctx, scene, &gpu_scene, method.as_ref())?;
        let (x0, y0) = ((k % COLUMNS) as u32 * w, (k / COLUMNS) as u32 * (h + LABEL));
        let mut panel = tiny_skia::Pixmap::new(w, h).expect("non-empty panel");
        panel.data_mut().copy_from_slice(&output.image);
        canvas.draw_pixmap(
            x0 as i32,
            (y0 + LABEL) as i32,
            panel.as_ref(),
            &Default::default(),
            tiny_skia::Transform::identity(),
            None,
        );
        text::draw_text(
            &mut canvas,
            x0 as f32 + 10.0,
            y0 as f32 + 6.0,
            // About 60 characters across the panel.
            (w as f32 / 34.0).clamp(10.0, 26.0),
            [235, 235, 235],
            &format!("{algo}: {}", methods::spec(algo)?.label),
        );
        for (i, m) in marks.iter().enumerate() {
            draw_mark(
                &mut canvas,
                clip_from_world,
                m,
                i + 1,
                (x0, y0 + LABEL),
                (w, h),
            );
        }
        if !points.is_empty() {
            let result = probe::probe(
                ctx,
                scene,
                &gpu_scene,
                method.as_ref(),
                &points,
                &ProbeOptions {
                    seeds,
                    ..Default::default()
                },
            )?;
            columns_of_table.push(result.mean);
        }
    }
    let mut table = format!("Mean visibility I / L (r, g, b) over {seeds} seed(s) at the scene's marks\n\n| # | mark | point |");
    for a in algos {
        table.push_str(&format!(" {a} |"));
    }
    table.push_str("\n|---|---|---|");
    table.push_str(&"---|".repeat(algos.len()));
    table.push('\n');
    for (i, m) in marks.iter().enumerate() {
        table.push_str(&format!(
            "| {} | {} | {}, {}, {} |",
            i + 1,
            m.name,
            m.point.x,
            m.point.y,
            m.point.z
        ));
        for col in &columns_of_table {
            let v = col[i];
            table.push_str(&format!(" {:.3}, {:.3}, {:.3} |", v.x, v.y, v.z));
        }
        table.push('\n');
    }
    if marks.is_empty() {
        table.push_str("\n(The scene file has no `[[marks]]`: nothing to tabulate.)\n");
    }
    // tiny-skia stores premultiplied RGBA; every pixel here is opaque, so it is plain RGBA.
    Ok(Comparison {
        width: total_w,
        height: total_h,
        image: canvas.take(),
        table,
    })
}

/// A numbered ring where the mark projects into the panel.
fn draw_mark(
    canvas: &mut tiny_skia::Pixmap,
    clip_from_world: glam::Mat4,
    mark: &Mark,
    number: usize,
    origin: (u32, u32),
    size: (u32, u32),
) {
    let clip = clip_from_world * mark.point.extend(1.0);
    if clip.w <= 0.0 {
        return;
    }
    let ndc = clip.truncate() / clip.w;
    if ndc.x.abs() > 1.0 || ndc.y.abs() > 1.0 {
        return;
    }
    let x = origin.0 as f32 + (ndc.x * 0.5 + 0.5) * size.0 as f32;
    let y = origin.1 as f32 + (0.5 - ndc.y * 0.5) * size.1 as f32;
    if let Some(circle) = tiny_skia::PathBuilder::from_circle(x, y, 9.0) {
        let mut paint = tiny_skia::Paint::default();
        paint.set_color_rgba8(255, 210, 40, 255);
        paint.anti_alias = true;
        let stroke = tiny_skia::Stroke {
            width: 2.5,
            ..Default::default()
        };
        canvas.stroke_path(
            &circle,
            &paint,
            &stroke,
            tiny_skia::Transform::identity(),
            None,
        );
    }
    let label = number.to_string();
    text::draw_text(canvas, x + 11.0, y - 22.0, 16.0, [255, 210, 40], &label);
}
