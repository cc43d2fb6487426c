//! `cssm plot`: the diagnostic plots of noise and filters (docs/accuracy.md), all drawn with
//! `crate::plot`:
//! 1. noise against filter: the standard deviation over seeds of filters of the CSSM2 map
//!    (single and bilinear taps, 5 to 49 of them) at receivers of uniform exact visibility,
//!    against the binomial prediction sqrt(p (1 - p) sum w^2) for independent texels;
//! 2. the 13-tap pattern with eq. 4's jitter range at several screen footprints;
//! 3. per-method error heat maps (with a colour bar) and a histogram of the errors;
//! 4. noise and error against the shadow-map resolution;
//! 5. the radially averaged power spectrum of the stochastic map's noise (flat: white).
//!
//! Plots 1 and 5 filter the read-back map on the CPU, written from the paper's formulas (the
//! GPU lookup itself is plot 3's and 4's subject).

mod noise;
mod spectrum;

use std::path::{Path, PathBuf};

use anyhow::Result;
use glam::Vec3;

use crate::gpu::scene::GpuScene;
use crate::gpu::GpuContext;
use crate::methods::{self, MethodOptions};
use crate::plot::{heat_map, histogram, save, Axis, Chart, Series, Style, PALETTE};
use crate::receivers::shading_points::{self, BufferPipelines, ShadingPoints};
use crate::reference::Reference;
use crate::scene::Scene;
use crate::studies::accuracy;
use noise::{noise_against_filter, tap_pattern, uniform_partial_points};
use spectrum::spectrum;

/// Writes every plot for `scene` into `out`; returns the files.
pub fn plot_all(
    ctx: &GpuContext,
    scene: &Scene,
    out: &Path,
    algos: &[String],
    seeds: u32,
) -> Result<Vec<PathBuf>> {
    let mut written = Vec::new();
    let note = format!("cssm plot {}, {}", scene.source.display(), ctx.info.name);
    let gpu_scene = GpuScene::upload(ctx, scene)?;
    let reference = Reference::new(scene);
    let options = MethodOptions {
        shadow_map_size: scene.shadow_map_size,
        ..Default::default()
    };
    // The opaque population: the plots are of shadows on surfaces (docs/accuracy.md).
    let points = ShadingPoints::find(ctx, scene, &gpu_scene)?;
    let exact = shading_points::reference_visibility(&reference, &points);
    let populations = accuracy::Populations {
        opaque: (points, exact),
        translucent: None,
    };
    let (points, exact) = (&populations.opaque.0, &populations.opaque.1);

    let write = |chart: Chart, name: &str| -> Result<PathBuf> {
        let path = out.join(name);
        chart.write(&path)?;
        Ok(path)
    };
    let receivers = uniform_partial_points(scene, &reference, points, 24);
    if receivers.is_empty() {
        eprintln!("cssm: plot: no receiver of uniform partial visibility in view: no noise plot");
    } else {
        written.push(write(
            noise_against_filter(ctx, scene, &gpu_scene, &receivers, seeds, &note)?,
            "noise_against_filter.png",
        )?);
    }
    written.push(write(tap_pattern(&note), "tap_pattern.png")?);
    written.push(write(
        spectrum(ctx, scene, &gpu_scene, &note)?,
        "noise_spectrum.png",
    )?);

    // Plot 3: heat maps and histograms of the error of one seed.
    let measured = points.measured();
    let mut hist = Vec::new();
    for (k, algo) in algos.iter().enumerate() {
        let method = methods::create_for(algo, ctx, scene, &gpu_scene, &options)?;
        let pipelines = BufferPipelines::new(ctx, &gpu_scene, method.as_ref())?;
        let (v, _) = shading_points::method_visibility(
            ctx,
            scene,
            &gpu_scene,
            method.as_ref(),
            &pipelines,
            shading_points::Population::Opaque,
        )?;
        let mut map = vec![f32::NAN; v.len()];
        let mut signed = Vec::new();
        for &i in &measured {
            let e = v[i] - exact[i];
            map[i] = e.abs().dot(Vec3::ONE) / 3.0;
            signed.push(e.dot(Vec3::ONE) / 3.0);
        }
        let pixmap = heat_map(
            &format!("|error| of {algo}, one seed"),
            &map,
            points.width,
            points.height,
            0.5,
        )?;
        let path = out.join(format!("error_{algo}.png"));
        save(&pixmap, &path)?;
        written.push(path);
        let mut s = Series::new(
            algo,
            PALETTE[k % PALETTE.len()],
            Style::Line,
            histogram(&signed, -0.6, 0.6, 48),
        );
        s.points.retain(|p| p.1 > 0.0 || p.0.abs() < 0.6);
        hist.push(s);
    }
    written.push(write(
        Chart {
            title: "Error histogram, one seed, lit shading points".into(),
            note: note.clone(),
            x: Axis::linear("visibility error (method - reference), mean of the channels"),
            y: Axis::log("fraction of pixels"),
            series: hist,
        },
        "error_histogram.png",
    )?);

    // Plot 4: error and noise against the map's resolution.
    let mut rmse_series = Vec::new();
    let mut noise_series = Vec::new();
    for (k, algo) in algos.iter().enumerate() {
        let (mut rmse, mut noise) = (Vec::new(), Vec::new());
        for size in [256u32, 512, 1024, 2048] {
            let mut s = scene.clone();
            s.shadow_map_size = size;
            let options = MethodOptions {
                shadow_map_size: size,
                ..Default::default()
            };
            let method = methods::create_for(algo, ctx, scene, &gpu_scene, &options)?;
            let r = accuracy::evaluate(
                ctx,
                &s,
                &gpu_scene,
                method.as_ref(),
                &populations,
                seeds.min(8),
            )?;
            rmse.push((size as f64, r.rmse));
            noise.push((size as f64, r.noise.max(1e-5)));
        }
        let c = PALETTE[k % PALETTE.len()];
        rmse_series.push(Series::new(
            &format!("{algo}: RMSE"),
            c,
            Style::LineAndPoints,
            rmse,
        ));
        noise_series.push(Series::new(
            &format!("{algo}: noise"),
            c,
            Style::Dashed,
            noise,
        ));
    }
    rmse_series.extend(noise_series);
    written.push(write(
        Chart {
            title: "Error and noise against shadow-map resolution".into(),
            note,
            x: Axis::log("texels per side"),
            y: Axis::log("RMSE (solid), noise: std over seeds (dashed)"),
            series: rmse_series,
        },
        "resolution.png",
    )?);
    Ok(written)
}
