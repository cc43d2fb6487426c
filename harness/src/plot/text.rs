//! Labels for pictures: DejaVu Sans (Bitstream Vera licence, assets/fonts/DejaVuSans-LICENSE.txt)
//! rasterised with ab_glyph onto premultiplied RGBA8 (tiny-skia's pixel layout).

use ab_glyph::{Font as _, FontRef, PxScale, ScaleFont as _};

static FONT_BYTES: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

/// Draws `text` with its baseline-left corner at (x, y + size), in `rgb`, onto `pixmap`.
pub fn draw_text(
    pixmap: &mut tiny_skia::Pixmap,
    x: f32,
    y: f32,
    size: f32,
    rgb: [u8; 3],
    text: &str,
) {
    let font = FontRef::try_from_slice(FONT_BYTES).expect("the embedded font parses");
    let scaled = font.as_scaled(PxScale::from(size));
    let (w, h) = (pixmap.width() as i32, pixmap.height() as i32);
    let data = pixmap.data_mut();
    let mut caret = x;
    let mut previous = None;
    for ch in text.chars() {
        let id = scaled.glyph_id(ch);
        if let Some(p) = previous {
            caret += scaled.kern(p, id);
        }
        let glyph = id.with_scale_and_position(
            PxScale::from(size),
            ab_glyph::point(caret, y + scaled.ascent()),
        );
        caret += scaled.h_advance(id);
        previous = Some(id);
        let Some(outline) = font.outline_glyph(glyph) else {
            continue;
        };
        let bounds = outline.px_bounds();
        outline.draw(|gx, gy, coverage| {
            let (px, py) = (
                bounds.min.x as i32 + gx as i32,
                bounds.min.y as i32 + gy as i32,
            );
            if px < 0 || py < 0 || px >= w || py >= h {
                return;
            }
            let i = ((py * w + px) * 4) as usize;
            let a = coverage.clamp(0.0, 1.0);
            for c in 0..3 {
                data[i + c] = (rgb[c] as f32 * a + data[i + c] as f32 * (1.0 - a)) as u8;
            }
            data[i + 3] = (255.0 * a + data[i + 3] as f32 * (1.0 - a)) as u8;
        });
    }
}

/// Width in pixels of `text` at `size`.
pub fn text_width(size: f32, text: &str) -> f32 {
    let font = FontRef::try_from_slice(FONT_BYTES).expect("the embedded font parses");
    let scaled = font.as_scaled(PxScale::from(size));
    let mut width = 0.0;
    let mut previous = None;
    for ch in text.chars() {
        let id = scaled.glyph_id(ch);
        if let Some(p) = previous {
            width += scaled.kern(p, id);
        }
        width += scaled.h_advance(id);
        previous = Some(id);
    }
    width
}
