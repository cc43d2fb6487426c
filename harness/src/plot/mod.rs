//! Diagnostic plots drawn with tiny-skia: line and scatter charts with axes, ticks, labels and a
//! legend (linear or logarithmic axes), heat maps with a colour bar, and histograms. Every plot of
//! `cssm plot` and `cssm bench --plot` is built from these pieces; text through the shipped font.

pub mod image_io;
pub mod text;

use std::path::Path;

use anyhow::{Context as _, Result};
use tiny_skia::{Color, FillRule, Paint, PathBuilder, Pixmap, Rect, Stroke, Transform};

/// A colour of the charts' palette (colour-blind safe, Okabe and Ito).
pub const PALETTE: [[u8; 3]; 8] = [
    [0, 114, 178],
    [230, 159, 0],
    [0, 158, 115],
    [204, 121, 167],
    [86, 180, 233],
    [213, 94, 0],
    [240, 228, 66],
    [0, 0, 0],
];

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Style {
    Line,
    Points,
    LineAndPoints,
    /// A dashed line (predictions, models).
    Dashed,
}

#[derive(Clone, Debug)]
pub struct Series {
    pub label: String,
    pub color: [u8; 3],
    pub style: Style,
    pub points: Vec<(f64, f64)>,
    /// Text beside each point (empty: none).
    pub point_labels: Vec<String>,
}

impl Series {
    pub fn new(label: &str, color: [u8; 3], style: Style, points: Vec<(f64, f64)>) -> Self {
        Self {
            label: label.into(),
            color,
            style,
            points,
            point_labels: Vec::new(),
        }
    }
}

#[derive(Clone, Debug)]
pub struct Axis {
    pub label: String,
    pub log: bool,
    /// None: fitted to the data.
    pub range: Option<(f64, f64)>,
}

impl Axis {
    pub fn linear(label: &str) -> Self {
        Self {
            label: label.into(),
            log: false,
            range: None,
        }
    }
    pub fn log(label: &str) -> Self {
        Self {
            label: label.into(),
            log: true,
            range: None,
        }
    }
}

#[derive(Clone, Debug)]
pub struct Chart {
    pub title: String,
    pub x: Axis,
    pub y: Axis,
    pub series: Vec<Series>,
    /// Text under the title (the command that made it, the device).
    pub note: String,
}

const WIDTH: u32 = 900;
const HEIGHT: u32 = 560;
const LEFT: f32 = 90.0;
const RIGHT: f32 = 30.0;
const TOP: f32 = 70.0;
const BOTTOM: f32 = 70.0;

fn paint(rgb: [u8; 3]) -> Paint<'static> {
    let mut p = Paint::default();
    p.set_color_rgba8(rgb[0], rgb[1], rgb[2], 255);
    p.anti_alias = true;
    p
}

fn line(pixmap: &mut Pixmap, points: &[(f32, f32)], rgb: [u8; 3], width: f32, dash: bool) {
    let mut pb = PathBuilder::new();
    for (i, &(x, y)) in points.iter().enumerate() {
        if i == 0 {
            pb.move_to(x, y);
        } else {
            pb.line_to(x, y);
        }
    }
    if let Some(path) = pb.finish() {
        let stroke = Stroke {
            width,
            dash: if dash {
                tiny_skia::StrokeDash::new(vec![8.0, 6.0], 0.0)
            } else {
                None
            },
            ..Default::default()
        };
        pixmap.stroke_path(&path, &paint(rgb), &stroke, Transform::identity(), None);
    }
}

fn dot(pixmap: &mut Pixmap, x: f32, y: f32, r: f32, rgb: [u8; 3]) {
    if let Some(c) = PathBuilder::from_circle(x, y, r) {
        pixmap.fill_path(
            &c,
            &paint(rgb),
            FillRule::Winding,
            Transform::identity(),
            None,
        );
    }
}

/// "Nice" tick values over [lo, hi]: steps of 1, 2 or 5 times a power of ten.
pub fn ticks(lo: f64, hi: f64, wanted: usize) -> Vec<f64> {
    // Also catches NaN bounds.
    if hi.partial_cmp(&lo) != Some(std::cmp::Ordering::Greater) {
        return vec![lo];
    }
    let raw = (hi - lo) / wanted.max(1) as f64;
    let exponent = raw.log10().floor() as i32;
    let magnitude = 10f64.powi(exponent);
    let m = [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .find(|m| m * magnitude >= raw)
        .unwrap_or(10.0);
    let step = m * magnitude;
    // Each tick as (integer x m) scaled by an exact power of ten, so 3 x 0.2 prints as 0.6.
    let value = |i: f64| {
        if exponent >= 0 {
            i * m * magnitude
        } else {
            i * m / 10f64.powi(-exponent)
        }
    };
    let (first, last) = ((lo / step - 1e-9).ceil(), (hi / step + 1e-9).floor());
    let mut out = Vec::new();
    let mut i = first;
    while i <= last {
        out.push(if i == 0.0 { 0.0 } else { value(i) });
        i += 1.0;
    }
    out
}

fn label(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 {
        "0".into()
    } else if !(1e-3..1e5).contains(&a) {
        format!("{v:.0e}")
    } else if a >= 100.0 {
        format!("{v:.0}")
    } else if a >= 1.0 {
        format!("{v:.1}").trim_end_matches(".0").to_string()
    } else {
        let s = format!("{v:.4}");
        s.trim_end_matches('0').to_string()
    }
}

fn range(values: impl Iterator<Item = f64>, log: bool) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite() && (!log || *v > 0.0)) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    if log {
        (
            10f64.powf(lo.log10().floor()),
            10f64.powf(hi.log10().ceil()),
        )
    } else {
        let pad = ((hi - lo) * 0.05).max(hi.abs() * 1e-3).max(1e-12);
        (
            (lo - pad).min(if lo >= 0.0 { 0.0 } else { lo - pad }),
            hi + pad,
        )
    }
}

impl Chart {
    /// Draws the chart.
    pub fn render(&self) -> Result<Pixmap> {
        let mut pixmap = Pixmap::new(WIDTH, HEIGHT).context("a chart pixmap")?;
        pixmap.fill(Color::WHITE);
        let (x0, x1) = self.x.range.unwrap_or_else(|| {
            range(
                self.series
                    .iter()
                    .flat_map(|s| s.points.iter().map(|p| p.0)),
                self.x.log,
            )
        });
        let (y0, y1) = self.y.range.unwrap_or_else(|| {
            range(
                self.series
                    .iter()
                    .flat_map(|s| s.points.iter().map(|p| p.1)),
                self.y.log,
            )
        });
        let (w, h) = (WIDTH as f32 - LEFT - RIGHT, HEIGHT as f32 - TOP - BOTTOM);
        let map = |v: f64, lo: f64, hi: f64, log: bool| -> f32 {
            let t = if log {
                (v.max(1e-300).log10() - lo.log10()) / (hi.log10() - lo.log10())
            } else {
                (v - lo) / (hi - lo)
            };
            t as f32
        };
        let px = |x: f64| LEFT + w * map(x, x0, x1, self.x.log);
        let py = |y: f64| TOP + h * (1.0 - map(y, y0, y1, self.y.log));
        let grey = [190, 190, 190];
        let dark = [40, 40, 40];
        // Ticks and grid.
        let x_ticks = if self.x.log {
            log_ticks(x0, x1)
        } else {
            ticks(x0, x1, 8)
        };
        let y_ticks = if self.y.log {
            log_ticks(y0, y1)
        } else {
            ticks(y0, y1, 6)
        };
        // A light grey grid line at each tick.
        let grid = |pixmap: &mut Pixmap, a, b| line(pixmap, &[a, b], [230, 230, 230], 1.0, false);
        for &t in &x_ticks {
            let x = px(t);
            grid(&mut pixmap, (x, TOP), (x, TOP + h));
            let s = label(t);
            text::draw_text(
                &mut pixmap,
                x - text::text_width(14.0, &s) / 2.0,
                TOP + h + 6.0,
                14.0,
                dark,
                &s,
            );
        }
        for &t in &y_ticks {
            let y = py(t);
            grid(&mut pixmap, (LEFT, y), (LEFT + w, y));
            let s = label(t);
            text::draw_text(
                &mut pixmap,
                LEFT - 8.0 - text::text_width(14.0, &s),
                y - 9.0,
                14.0,
                dark,
                &s,
            );
        }
        line(
            &mut pixmap,
            &[(LEFT, TOP), (LEFT, TOP + h), (LEFT + w, TOP + h)],
            grey,
            1.5,
            false,
        );
        // Series.
        for s in &self.series {
            // Non-finite points break a line into segments.
            let segments: Vec<Vec<(f32, f32)>> = s
                .points
                .split(|p| !(p.0.is_finite() && p.1.is_finite()))
                .map(|seg| seg.iter().map(|&(x, y)| (px(x), py(y))).collect())
                .collect();
            let pts: Vec<(f32, f32)> = segments.concat();
            for (p, l) in pts.iter().zip(&s.point_labels) {
                // Right of the point, or left of it where the text would leave the image.
                let tw = text::text_width(12.0, l);
                let lx = if p.0 + 7.0 + tw > WIDTH as f32 - 4.0 {
                    p.0 - 7.0 - tw
                } else {
                    p.0 + 7.0
                };
                text::draw_text(&mut pixmap, lx, p.1 - 18.0, 12.0, [70, 70, 70], l);
            }
            for seg in &segments {
                match s.style {
                    Style::Line => line(&mut pixmap, seg, s.color, 2.5, false),
                    Style::Dashed => line(&mut pixmap, seg, s.color, 2.0, true),
                    Style::Points => seg
                        .iter()
                        .for_each(|&(x, y)| dot(&mut pixmap, x, y, 5.0, s.color)),
                    Style::LineAndPoints => {
                        line(&mut pixmap, seg, s.color, 2.0, false);
                        seg.iter()
                            .for_each(|&(x, y)| dot(&mut pixmap, x, y, 4.0, s.color));
                    }
                }
            }
        }
        // Labels, title, legend.
        text::draw_text(&mut pixmap, LEFT, 10.0, 20.0, dark, &self.title);
        text::draw_text(&mut pixmap, LEFT, 36.0, 13.0, [110, 110, 110], &self.note);
        let xl = &self.x.label;
        text::draw_text(
            &mut pixmap,
            LEFT + w / 2.0 - text::text_width(15.0, xl) / 2.0,
            HEIGHT as f32 - 30.0,
            15.0,
            dark,
            xl,
        );
        text::draw_text(&mut pixmap, 8.0, TOP - 22.0, 15.0, dark, &self.y.label);
        // The legend, top right, on a white box as wide as its longest label.
        let widest = self
            .series
            .iter()
            .map(|s| text::text_width(14.0, &s.label))
            .fold(0.0f32, f32::max);
        let lx = LEFT + w - widest - 44.0;
        if let Some(rect) = tiny_skia::Rect::from_xywh(
            lx - 6.0,
            TOP + 2.0,
            widest + 48.0,
            20.0 * self.series.len() as f32 + 10.0,
        ) {
            pixmap.fill_rect(rect, &paint([255, 255, 255]), Transform::identity(), None);
        }
        let mut ly = TOP + 8.0;
        for s in &self.series {
            match s.style {
                Style::Points => dot(&mut pixmap, lx + 12.0, ly + 8.0, 5.0, s.color),
                _ => line(
                    &mut pixmap,
                    &[(lx, ly + 8.0), (lx + 24.0, ly + 8.0)],
                    s.color,
                    2.5,
                    s.style == Style::Dashed,
                ),
            }
            text::draw_text(&mut pixmap, lx + 32.0, ly, 14.0, dark, &s.label);
            ly += 20.0;
        }
        Ok(pixmap)
    }

    pub fn write(&self, path: &Path) -> Result<()> {
        save(&self.render()?, path)
    }
}

fn log_ticks(lo: f64, hi: f64) -> Vec<f64> {
    let mut out = Vec::new();
    let mut e = lo.log10().floor() as i32;
    while 10f64.powi(e) <= hi * 1.0001 {
        out.push(10f64.powi(e));
        e += 1;
    }
    out
}

/// Writes a pixmap as PNG (tiny-skia's premultiplied pixels are opaque here).
pub fn save(pixmap: &Pixmap, path: &Path) -> Result<()> {
    if let Some(dir) = path.parent() {
        std::fs::create_dir_all(dir).with_context(|| format!("cannot create {}", dir.display()))?;
    }
    pixmap
        .save_png(path)
        .with_context(|| format!("cannot write {}", path.display()))
}

/// The "magma"-like ramp of heat maps: black, purple, orange, pale yellow.
pub fn ramp(t: f32) -> [u8; 3] {
    let stops = [
        (0.0, [0.0, 0.0, 0.02]),
        (0.3, [0.35, 0.07, 0.5]),
        (0.6, [0.85, 0.25, 0.3]),
        (0.85, [0.99, 0.6, 0.3]),
        (1.0, [0.99, 0.99, 0.75]),
    ];
    let t = t.clamp(0.0, 1.0);
    let k = stops
        .iter()
        .position(|s| s.0 >= t)
        .unwrap_or(stops.len() - 1)
        .max(1);
    let (a, b) = (stops[k - 1], stops[k]);
    let f = (t - a.0) / (b.0 - a.0).max(1e-6);
    [0, 1, 2].map(|c| ((a.1[c] + (b.1[c] - a.1[c]) * f) * 255.0) as u8)
}

/// A heat map of `values` (w x h, row-major; NaN = no data, drawn grey) over [0, max] with a
/// colour bar and a title.
pub fn heat_map(title: &str, values: &[f32], w: u32, h: u32, max: f32) -> Result<Pixmap> {
    let bar = 90;
    let mut pixmap = Pixmap::new(w + bar, h + 40).context("a heat map pixmap")?;
    pixmap.fill(Color::WHITE);
    {
        let data = pixmap.data_mut();
        let stride = (w + bar) as usize;
        for y in 0..h as usize {
            for x in 0..w as usize {
                let v = values[y * w as usize + x];
                let rgb = if v.is_nan() {
                    [128, 128, 128]
                } else {
                    ramp(v / max.max(1e-12))
                };
                let i = ((y + 40) * stride + x) * 4;
                data[i..i + 4].copy_from_slice(&[rgb[0], rgb[1], rgb[2], 255]);
            }
        }
    }
    // Colour bar with its ends labelled.
    for k in 0..h {
        let rgb = ramp(1.0 - k as f32 / h as f32);
        let r = Rect::from_xywh((w + 12) as f32, (40 + k) as f32, 18.0, 1.0).unwrap();
        pixmap.fill_rect(r, &paint(rgb), Transform::identity(), None);
    }
    let dark = [40, 40, 40];
    text::draw_text(
        &mut pixmap,
        (w + 34) as f32,
        38.0,
        12.0,
        dark,
        &label(max as f64),
    );
    text::draw_text(
        &mut pixmap,
        (w + 34) as f32,
        (h + 24) as f32,
        12.0,
        dark,
        "0",
    );
    text::draw_text(&mut pixmap, 6.0, 10.0, 16.0, dark, title);
    Ok(pixmap)
}

/// Histogram series: counts of `values` in `bins` equal bins over [lo, hi], as step points.
pub fn histogram(values: &[f32], lo: f32, hi: f32, bins: usize) -> Vec<(f64, f64)> {
    let mut counts = vec![0usize; bins];
    for &v in values.iter().filter(|v| v.is_finite()) {
        let b = (((v - lo) / (hi - lo)) * bins as f32).floor();
        if b >= 0.0 {
            counts[(b as usize).min(bins - 1)] += 1;
        }
    }
    let total = values.len().max(1) as f64;
    let width = (hi - lo) as f64 / bins as f64;
    let mut out = Vec::new();
    for (k, c) in counts.iter().enumerate() {
        let (a, b) = (
            lo as f64 + k as f64 * width,
            lo as f64 + (k + 1) as f64 * width,
        );
        let f = *c as f64 / total;
        out.push((a, f));
        out.push((b, f));
    }
    out
}
