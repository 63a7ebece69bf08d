//! An RGB8 pixel buffer with clipped drawing primitives, and its PNG encoding.

use super::{Rect, Rgb, SnapshotError, WHITE};
/// RGB8 pixel buffer with clipped drawing primitives.
pub(super) struct Canvas {
    pub(super) w: i64,
    pub(super) h: i64,
    pub(super) buf: Vec<u8>,
}

impl Canvas {
    pub(super) fn new(w: i64, h: i64) -> Self {
        Canvas {
            w,
            h,
            buf: WHITE.repeat((w * h) as usize),
        }
    }

    /// Fill `[x0, x1) × [y0, y1)`, clipped to the image.
    pub(super) fn fill(&mut self, x0: i64, y0: i64, x1: i64, y1: i64, c: Rgb) {
        let (x0, x1) = (x0.max(0), x1.min(self.w));
        let (y0, y1) = (y0.max(0), y1.min(self.h));
        for y in y0..y1 {
            let row = (y * self.w) as usize * 3;
            for px in
                self.buf[row + x0 as usize * 3..row + x1.max(x0) as usize * 3].chunks_exact_mut(3)
            {
                px.copy_from_slice(&c);
            }
        }
    }

    /// Frame of thickness `t` drawn just outside `r`, so `r` stays untouched.
    pub(super) fn frame(&mut self, r: &Rect, t: i64, c: Rgb) {
        let (x0, y0, x1, y1) = (r.x - t, r.y - t, r.x + r.w + t, r.y + r.h + t);
        self.fill(x0, y0, x1, r.y, c);
        self.fill(x0, r.y + r.h, x1, y1, c);
        self.fill(x0, r.y, r.x, r.y + r.h, c);
        self.fill(r.x + r.w, r.y, x1, r.y + r.h, c);
    }
}

pub(super) fn encode(c: &Canvas) -> Result<Vec<u8>, SnapshotError> {
    let mut out = Vec::new();
    let mut enc = png::Encoder::new(&mut out, c.w as u32, c.h as u32);
    enc.set_color(png::ColorType::Rgb);
    enc.set_depth(png::BitDepth::Eight);
    let mut w = enc.write_header()?;
    w.write_image_data(&c.buf)?;
    w.finish()?;
    Ok(out)
}
