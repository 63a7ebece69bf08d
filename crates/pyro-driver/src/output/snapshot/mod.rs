//! Render 2D particle snapshots to PNG, in the style of SPH paper figures.
//!
//! Each particle is a filled disc coloured by a scalar field; a colour bar with
//! tick labels and a title are drawn with a built-in bitmap font, because the
//! machines this runs on have no system fonts.

use std::ffi::OsString;
use std::fmt;
use std::fs;
use std::io::{self, Write};
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicU64, Ordering};

mod canvas;
mod colour;
mod font;
mod layout;

use canvas::{Canvas, encode};
pub use colour::Colormap;
#[cfg(test)]
use font::FONT;
use font::{GLYPH_ROWS, draw_text};
#[cfg(test)]
use layout::format_ticks;
use layout::{Layout, Rect, layout};

type Rgb = [u8; 3];

const WHITE: Rgb = [255, 255, 255];
const INK: Rgb = [30, 30, 30];
/// Colour of particles whose value is NaN ("no value").
const NAN_GREY: Rgb = [160, 160, 160];
/// Largest plot side in pixels; keeps memory bounded (8192² RGB ≈ 200 MB).
const MAX_DIM: i64 = 8192;
/// Ticks per axis.
const N_TICKS: usize = 5;

/// A disc drawn over the particles (a bubble at its radius): filled with
/// `fill`, outlined in ink.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Disc {
    /// Centre in world units (m), projected like `Snapshot::points`.
    pub centre: [f64; 2],
    /// Radius, m.
    pub radius: f64,
    /// Fill colour.
    pub fill: [u8; 3],
    /// Ringed in ink (a bubble); a dot (a fine) is all fill.
    pub outline: bool,
}

/// Fill of a submerged bubble's disc.
pub const SUBMERGED_FILL: [u8; 3] = [245, 245, 245];
/// Fill of a foam bubble's disc.
pub const FOAM_FILL: [u8; 3] = [250, 200, 40];
/// Fill of a free fine's dot.
pub const FINE_FILL: [u8; 3] = [70, 70, 70];
/// Fill of a fine riding a bubble.
pub const RIDING_FINE_FILL: [u8; 3] = [220, 30, 30];

/// Everything needed to render one snapshot image.
#[derive(Debug, Clone, Copy)]
pub struct Snapshot<'a> {
    /// Particle centres in world units (m), already projected to 2D
    /// (x horizontal, y vertical, y up). Non-finite positions are skipped.
    pub points: &'a [[f64; 2]],
    /// One value per point (same units as `range`); NaN means "no value" and
    /// is drawn in a neutral grey.
    pub values: &'a [f64],
    /// Optional draw order (indices into `points`), drawn first to last;
    /// `None` draws in the given order. Out-of-bounds indices are skipped.
    pub order: Option<&'a [usize]>,
    /// Lower-left corner of the world-space box to show (m).
    pub lo: [f64; 2],
    /// Upper-right corner of the world-space box to show (m).
    pub hi: [f64; 2],
    /// Particle diameter in world units (m); drawn at least 1 px.
    pub particle_size: f64,
    /// Colour-scale range (min, max) in the units of `values`; values outside
    /// are clamped. `min == max` is widened to a tiny range around it.
    pub range: (f64, f64),
    /// Colour map for `values`.
    pub colormap: Colormap,
    /// Title drawn above the image, e.g. "temperature (K)  t = 0.500 s".
    pub title: &'a str,
    /// Colour bar label, drawn above the bar, e.g. "temperature (K)".
    pub label: &'a str,
    /// Discs drawn over the particles (bubbles); empty for none.
    pub discs: &'a [Disc],
    /// Width of the plot area in pixels (1..=8192). The image is wider
    /// (colour bar and margins); the plot height follows the box aspect ratio.
    pub width_px: u32,
}

/// Errors from [`render`], [`write_png`] and parsing a [`Colormap`].
#[derive(Debug)]
pub enum SnapshotError {
    /// `points` and `values` have different lengths.
    LengthMismatch {
        /// Number of points.
        points: usize,
        /// Number of values.
        values: usize,
    },
    /// The box is empty, inverted or non-finite along `axis` (0 = x, 1 = y).
    InvalidBox {
        /// The axis (0 = x, 1 = y).
        axis: usize,
        /// The box's lower bound on it, m.
        lo: f64,
        /// The box's upper bound on it, m.
        hi: f64,
    },
    /// A colour range bound (or their difference) is not finite.
    RangeNotFinite {
        /// Lower bound, in the field's unit.
        min: f64,
        /// Upper bound, in the field's unit.
        max: f64,
    },
    /// Colour range has `min > max`.
    RangeInverted {
        /// Lower bound, in the field's unit.
        min: f64,
        /// Upper bound, in the field's unit.
        max: f64,
    },
    /// Plot width is 0 or larger than 8192 px.
    InvalidWidth(u32),
    /// Particle size is negative or not finite.
    InvalidParticleSize(f64),
    /// Colour map name not recognised.
    UnknownColormap(String),
    /// Writing the output file failed.
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: io::Error,
    },
    /// The PNG encoder failed.
    Encode(png::EncodingError),
}

impl fmt::Display for SnapshotError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        use SnapshotError::*;
        match self {
            LengthMismatch { points, values } => write!(
                f,
                "snapshot has {points} points but {values} values; they must match"
            ),
            InvalidBox { axis, lo, hi } => {
                let ax = if *axis == 0 { 'x' } else { 'y' };
                write!(
                    f,
                    "plot box is empty, inverted or not finite along {ax}: lo = {lo}, hi = {hi}"
                )
            }
            RangeNotFinite { min, max } => {
                let which = if !min.is_finite() {
                    "min is not finite"
                } else if !max.is_finite() {
                    "max is not finite"
                } else {
                    "max - min overflows"
                };
                write!(f, "colour range {which}: min = {min}, max = {max}")
            }
            RangeInverted { min, max } => {
                write!(f, "colour range is inverted: min = {min} > max = {max}")
            }
            InvalidWidth(w) => write!(f, "plot width {w} px is invalid; must be 1..={MAX_DIM}"),
            InvalidParticleSize(d) => {
                write!(f, "particle size {d} m is invalid; must be finite and >= 0")
            }
            UnknownColormap(name) => write!(
                f,
                "unknown colormap '{name}'; valid names: {}",
                Colormap::NAMES
            ),
            Io { path, source } => write!(f, "cannot write '{}': {source}", path.display()),
            Encode(e) => write!(f, "PNG encoding failed: {e}"),
        }
    }
}

impl std::error::Error for SnapshotError {
    fn source(&self) -> Option<&(dyn std::error::Error + 'static)> {
        match self {
            SnapshotError::Io { source, .. } => Some(source),
            SnapshotError::Encode(e) => Some(e),
            _ => None,
        }
    }
}

impl From<png::EncodingError> for SnapshotError {
    fn from(e: png::EncodingError) -> Self {
        SnapshotError::Encode(e)
    }
}

/// Render the snapshot and return the bytes of an RGB8 PNG file.
pub fn render(s: &Snapshot) -> Result<Vec<u8>, SnapshotError> {
    let (vmin, vmax, degenerate) = validate(s)?;
    let lay = layout(s, vmin, vmax, degenerate);
    let mut c = Canvas::new(lay.img_w, lay.img_h);
    draw_particles(&mut c, s, &lay.plot, vmin, vmax);
    draw_discs(&mut c, s, &lay.plot);
    c.frame(&lay.plot, lay.scale, INK);
    draw_colour_bar(&mut c, &lay, s.colormap);
    draw_text(&mut c, s.title, lay.title_pos, lay.scale, INK);
    draw_text(&mut c, s.label, lay.label_pos, lay.scale, INK);
    encode(&c)
}

/// Render the snapshot and write it to `path` atomically: the PNG goes to a
/// temporary file in the same directory first and is then renamed over
/// `path`, so readers never see a half-written image.
pub fn write_png(path: &Path, s: &Snapshot) -> Result<(), SnapshotError> {
    static COUNTER: AtomicU64 = AtomicU64::new(0);
    let bytes = render(s)?;
    let io_err = |source| SnapshotError::Io {
        path: path.to_path_buf(),
        source,
    };
    let name = path.file_name().ok_or_else(|| {
        io_err(io::Error::new(
            io::ErrorKind::InvalidInput,
            "path has no file name",
        ))
    })?;
    // Unique per process and call so concurrent writers never share a temp file.
    let mut tmp_name = OsString::from(".");
    tmp_name.push(name);
    tmp_name.push(format!(
        ".{}.{}.tmp",
        std::process::id(),
        COUNTER.fetch_add(1, Ordering::Relaxed)
    ));
    let tmp = path.with_file_name(tmp_name);
    let result = (|| {
        let mut f = fs::File::create(&tmp)?;
        f.write_all(&bytes)?;
        f.sync_all()?;
        fs::rename(&tmp, path)
    })();
    result.map_err(|e| {
        let _ = fs::remove_file(&tmp);
        io_err(e)
    })
}

/// Checks the inputs; returns the effective colour range and whether it was
/// widened from `min == max`.
fn validate(s: &Snapshot) -> Result<(f64, f64, bool), SnapshotError> {
    if s.points.len() != s.values.len() {
        return Err(SnapshotError::LengthMismatch {
            points: s.points.len(),
            values: s.values.len(),
        });
    }
    for axis in 0..2 {
        let (lo, hi) = (s.lo[axis], s.hi[axis]);
        let size = hi - lo;
        // Written positively so NaN fails every comparison and is rejected.
        let ok = lo.is_finite() && hi.is_finite() && size > 0.0 && size.is_finite();
        if !ok {
            return Err(SnapshotError::InvalidBox { axis, lo, hi });
        }
    }
    if s.width_px == 0 || i64::from(s.width_px) > MAX_DIM {
        return Err(SnapshotError::InvalidWidth(s.width_px));
    }
    if !s.particle_size.is_finite() || s.particle_size < 0.0 {
        return Err(SnapshotError::InvalidParticleSize(s.particle_size));
    }
    let (min, max) = s.range;
    if !min.is_finite() || !max.is_finite() || !(max - min).is_finite() {
        return Err(SnapshotError::RangeNotFinite { min, max });
    }
    if min > max {
        return Err(SnapshotError::RangeInverted { min, max });
    }
    if min == max {
        let h = if min == 0.0 { 1e-9 } else { min.abs() * 1e-9 };
        return Ok((min - h, max + h, true));
    }
    Ok((min, max, false))
}

fn draw_particles(c: &mut Canvas, s: &Snapshot, plot: &Rect, vmin: f64, vmax: f64) {
    let sx = plot.w as f64 / (s.hi[0] - s.lo[0]);
    let sy = plot.h as f64 / (s.hi[1] - s.lo[1]);
    // Aspect is preserved up to rounding, so one radius serves both axes.
    let r = 0.5 * s.particle_size * sx;
    let r2 = r * r;
    let span = vmax - vmin;
    let (px0, py0, px1, py1) = (plot.x, plot.y, plot.x + plot.w, plot.y + plot.h);
    let mut draw = |i: usize| {
        let (Some(p), Some(&v)) = (s.points.get(i), s.values.get(i)) else {
            return;
        };
        let cx = plot.x as f64 + (p[0] - s.lo[0]) * sx;
        let cy = plot.y as f64 + (s.hi[1] - p[1]) * sy;
        if !cx.is_finite() || !cy.is_finite() {
            return;
        }
        let col = s.colormap.colour((v - vmin) / span);
        // `as` saturates, so far-away points just end up with empty ranges.
        let x0 = ((cx - r).floor() as i64).max(px0);
        let x1 = ((cx + r).ceil() as i64).min(px1);
        let y0 = ((cy - r).floor() as i64).max(py0);
        let y1 = ((cy + r).ceil() as i64).min(py1);
        for y in y0..y1 {
            let dy = y as f64 + 0.5 - cy;
            let row = (y * c.w) as usize;
            for x in x0..x1 {
                let dx = x as f64 + 0.5 - cx;
                if dx * dx + dy * dy <= r2 {
                    let k = (row + x as usize) * 3;
                    c.buf[k..k + 3].copy_from_slice(&col);
                }
            }
        }
        // Guarantees the promised minimum of one pixel for tiny particles.
        let (ix, iy) = (cx.floor() as i64, cy.floor() as i64);
        if (px0..px1).contains(&ix) && (py0..py1).contains(&iy) {
            let k = ((iy * c.w + ix) * 3) as usize;
            c.buf[k..k + 3].copy_from_slice(&col);
        }
    };
    match s.order {
        Some(order) => order.iter().for_each(|&i| draw(i)),
        None => (0..s.points.len()).for_each(draw),
    }
}

fn draw_discs(c: &mut Canvas, s: &Snapshot, plot: &Rect) {
    let sx = plot.w as f64 / (s.hi[0] - s.lo[0]);
    let sy = plot.h as f64 / (s.hi[1] - s.lo[1]);
    let (px0, py0, px1, py1) = (plot.x, plot.y, plot.x + plot.w, plot.y + plot.h);
    for d in s.discs {
        let cx = plot.x as f64 + (d.centre[0] - s.lo[0]) * sx;
        let cy = plot.y as f64 + (s.hi[1] - d.centre[1]) * sy;
        let r = (d.radius * sx).max(1.5);
        if !(cx.is_finite() && cy.is_finite() && r.is_finite()) {
            continue;
        }
        // A ring of ~1.5 px in ink around the fill; a dot is all fill (a
        // ring would leave a 2-3 px dot all ink).
        let outer2 = r * r;
        let inner2 = if d.outline {
            (r - 1.5).max(0.0).powi(2)
        } else {
            f64::INFINITY
        };
        let x0 = ((cx - r).floor() as i64).max(px0);
        let x1 = ((cx + r).ceil() as i64).min(px1);
        let y0 = ((cy - r).floor() as i64).max(py0);
        let y1 = ((cy + r).ceil() as i64).min(py1);
        for y in y0..y1 {
            let dy = y as f64 + 0.5 - cy;
            for x in x0..x1 {
                let dx = x as f64 + 0.5 - cx;
                let q = dx * dx + dy * dy;
                if q <= outer2 {
                    let k = ((y * c.w + x) * 3) as usize;
                    let col = if q >= inner2 { INK } else { d.fill };
                    c.buf[k..k + 3].copy_from_slice(&col);
                }
            }
        }
    }
}

fn draw_colour_bar(c: &mut Canvas, lay: &Layout, cmap: Colormap) {
    let b = &lay.bar;
    // Bottom row is exactly the min colour and top row exactly the max.
    let denom = (b.h - 1).max(1) as f64;
    for j in 0..b.h {
        let col = cmap.colour((b.h - 1 - j) as f64 / denom);
        c.fill(b.x, b.y + j, b.x + b.w, b.y + j + 1, col);
    }
    c.frame(b, lay.scale, INK);
    let s = lay.scale;
    let cap = GLYPH_ROWS as i64 * s;
    for (y, label) in &lay.ticks {
        let x0 = b.x + b.w + s;
        c.fill(x0, y - s / 2, x0 + 4 * s, y - s / 2 + s, INK);
        draw_text(c, label, (lay.tick_x, y - cap / 2), s, INK);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn snap<'a>(points: &'a [[f64; 2]], values: &'a [f64]) -> Snapshot<'a> {
        Snapshot {
            points,
            values,
            order: None,
            lo: [0.0, 0.0],
            hi: [0.3, 0.2],
            particle_size: 0.01,
            range: (0.0, 1.0),
            colormap: Colormap::BlueRed,
            title: "test",
            label: "value",
            width_px: 300,
            discs: &[],
        }
    }

    #[test]
    fn a_disc_is_filled_and_outlined_over_the_particles() {
        let pts = [[0.15, 0.1]];
        let vals = [0.0];
        let discs = [Disc {
            centre: [0.15, 0.1],
            radius: 0.02,
            fill: FOAM_FILL,
            outline: true,
        }];
        let s = Snapshot {
            discs: &discs,
            ..snap(&pts, &vals)
        };
        let img = decode(&render(&s).expect("render"));
        let lay = layout_of(&s);
        let (cx, cy) = (lay.plot.x + lay.plot.w / 2, lay.plot.y + lay.plot.h / 2);
        assert_eq!(pixel(&img, cx, cy), FOAM_FILL);
        // 0.02 m is 20 px at 1000 px/m: the ring is ink, outside is white.
        assert_eq!(pixel(&img, cx + 19, cy), INK);
        assert_eq!(pixel(&img, cx + 23, cy), WHITE);
    }

    /// Decoded image: width, height, RGB bytes.
    fn decode(bytes: &[u8]) -> (i64, i64, Vec<u8>) {
        let dec = png::Decoder::new(std::io::Cursor::new(bytes));
        let mut reader = dec.read_info().expect("valid png header");
        let mut buf = vec![0; reader.output_buffer_size().expect("buffer size")];
        let info = reader.next_frame(&mut buf).expect("valid png frame");
        assert_eq!(info.color_type, png::ColorType::Rgb);
        assert_eq!(info.bit_depth, png::BitDepth::Eight);
        buf.truncate(info.buffer_size());
        (i64::from(info.width), i64::from(info.height), buf)
    }

    fn pixel(img: &(i64, i64, Vec<u8>), x: i64, y: i64) -> Rgb {
        let k = ((y * img.0 + x) * 3) as usize;
        [img.2[k], img.2[k + 1], img.2[k + 2]]
    }

    fn layout_of(s: &Snapshot) -> Layout {
        let (a, b, d) = validate(s).expect("valid snapshot");
        layout(s, a, b, d)
    }

    fn centre_pixel(value: f64) -> Rgb {
        let (p, v) = ([[0.15, 0.1]], [value]);
        let s = snap(&p, &v);
        let lay = layout_of(&s);
        let img = decode(&render(&s).expect("render"));
        pixel(
            &img,
            lay.plot.x + lay.plot.w / 2,
            lay.plot.y + lay.plot.h / 2,
        )
    }

    #[test]
    fn dimensions_match_layout() {
        for (w, hi) in [(300, [0.3, 0.2]), (1000, [0.3, 0.2]), (1000, [0.01, 1.0])] {
            let mut s = snap(&[], &[]);
            s.width_px = w;
            s.hi = hi;
            let lay = layout_of(&s);
            let img = decode(&render(&s).expect("render"));
            assert_eq!((img.0, img.1), (lay.img_w, lay.img_h));
            let aspect = hi[1] / hi[0];
            if f64::from(w) * aspect <= MAX_DIM as f64 {
                assert_eq!(lay.plot.w, i64::from(w));
                assert_eq!(lay.plot.h, (f64::from(w) * aspect).round() as i64);
            } else {
                assert_eq!(lay.plot.h, MAX_DIM);
                assert_eq!(lay.plot.w, (MAX_DIM as f64 / aspect).round() as i64);
            }
            assert!(lay.bar.x > lay.plot.x + lay.plot.w);
            assert!(lay.img_w > lay.bar.x + lay.bar.w);
            assert_eq!(lay.scale, if w >= 600 { 2 } else { 1 });
        }
    }

    #[test]
    fn max_is_red_min_is_blue() {
        let [r, g, b] = centre_pixel(1.0);
        assert!(r > 120 && g < 60 && b < 60, "max colour {r},{g},{b}");
        let [r, g, b] = centre_pixel(0.0);
        assert!(b > 120 && r < 60 && g < 60, "min colour {r},{g},{b}");
        // Clamping: far outside the range gives the end colours.
        assert_eq!(centre_pixel(1e9), centre_pixel(1.0));
        assert_eq!(centre_pixel(-1e9), centre_pixel(0.0));
    }

    #[test]
    fn nan_value_is_grey() {
        assert_eq!(centre_pixel(f64::NAN), NAN_GREY);
    }

    #[test]
    fn colour_bar_ends() {
        for cmap in [Colormap::BlueRed, Colormap::Inferno] {
            let mut s = snap(&[], &[]);
            s.colormap = cmap;
            let lay = layout_of(&s);
            let img = decode(&render(&s).expect("render"));
            let x = lay.bar.x + lay.bar.w / 2;
            assert_eq!(pixel(&img, x, lay.bar.y + lay.bar.h - 1), cmap.colour(0.0));
            assert_eq!(pixel(&img, x, lay.bar.y), cmap.colour(1.0));
        }
    }

    #[test]
    fn glyphs_complete_non_empty_and_distinct() {
        let required =
            "0123456789ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz.,-+_=()/:%[]^ ";
        for ch in required.chars() {
            assert!(FONT.iter().any(|(c, _)| *c == ch), "missing glyph {ch:?}");
        }
        for (i, (c, g)) in FONT.iter().enumerate() {
            assert!(g.iter().all(|row| row & !0b11111 == 0), "{c:?} too wide");
            if *c != ' ' {
                assert!(g.iter().any(|&row| row != 0), "{c:?} is empty");
            }
            for (c2, g2) in &FONT[i + 1..] {
                assert_ne!(c, c2, "duplicate entry");
                assert_ne!(g, g2, "{c:?} and {c2:?} look the same");
            }
        }
    }

    #[test]
    fn invalid_inputs_are_errors() {
        let (p, v) = ([[0.1, 0.1]; 2], [0.5; 3]);
        let e = render(&snap(&p, &v)).unwrap_err();
        assert!(matches!(
            e,
            SnapshotError::LengthMismatch {
                points: 2,
                values: 3
            }
        ));
        assert!(e.to_string().contains('2') && e.to_string().contains('3'));

        let mut s = snap(&[], &[]);
        s.range = (1.0, 0.0);
        assert!(matches!(
            render(&s),
            Err(SnapshotError::RangeInverted { .. })
        ));
        s.range = (0.0, f64::INFINITY);
        let e = render(&s).unwrap_err();
        assert!(e.to_string().contains("max is not finite"), "{e}");
        s.range = (0.0, 1.0);

        for w in [0, 8193] {
            s.width_px = w;
            assert!(matches!(render(&s), Err(SnapshotError::InvalidWidth(_))));
        }
        s.width_px = 300;
        s.hi = [0.0, 0.2];
        assert!(matches!(
            render(&s),
            Err(SnapshotError::InvalidBox { axis: 0, .. })
        ));
        s.hi = [0.3, f64::NAN];
        assert!(matches!(
            render(&s),
            Err(SnapshotError::InvalidBox { axis: 1, .. })
        ));
        s.hi = [0.3, 0.2];
        s.particle_size = f64::NAN;
        assert!(matches!(
            render(&s),
            Err(SnapshotError::InvalidParticleSize(_))
        ));
    }

    #[test]
    fn hostile_points_do_not_panic() {
        let p = [
            [f64::NAN, 0.1],
            [0.1, f64::INFINITY],
            [-1e300, 1e300],
            [5.0, -5.0],
            [0.299_999, 0.0],
            [0.15, 0.1],
        ];
        let v = [0.5, 0.5, 0.5, 0.5, f64::NEG_INFINITY, f64::NAN];
        let mut s = snap(&p, &v);
        s.order = Some(&[5, 4, 99, 0, 1, 2, 3, usize::MAX]);
        assert!(render(&s).is_ok());
        s.range = (2.0, 2.0);
        s.particle_size = 0.0;
        assert!(render(&s).is_ok());
        s.width_px = 1;
        assert!(render(&s).is_ok());
        // A NaN point must not leave a mark anywhere in the plot.
        let (p, v) = ([[f64::NAN, f64::NAN]], [1.0]);
        let s = snap(&p, &v);
        let lay = layout_of(&s);
        let img = decode(&render(&s).expect("render"));
        for y in lay.plot.y..lay.plot.y + lay.plot.h {
            for x in lay.plot.x..lay.plot.x + lay.plot.w {
                assert_eq!(pixel(&img, x, y), WHITE);
            }
        }
    }

    #[test]
    fn tick_formats() {
        let labels = |lo: f64, hi: f64| {
            let vals: Vec<f64> = (0..5).map(|k| lo + (hi - lo) * k as f64 / 4.0).collect();
            format_ticks(&vals, (hi - lo) / 4.0)
        };
        assert_eq!(
            labels(298.0, 1773.0),
            ["298", "667", "1036", "1404", "1773"]
        );
        assert_eq!(labels(0.0, 1.0), ["0.00", "0.25", "0.50", "0.75", "1.00"]);
        assert_eq!(labels(0.0, 10.0), ["0.0", "2.5", "5.0", "7.5", "10.0"]);
        assert_eq!(labels(0.0, 1.5e-3)[4], "1.50e-3");
        assert_eq!(labels(0.0, 2e6), ["0", "5.0e5", "1.0e6", "1.5e6", "2.0e6"]);
        assert_eq!(labels(-1.0, 1.0), ["-1.0", "-0.5", "0.0", "0.5", "1.0"]);
    }

    #[test]
    fn colormap_names() {
        assert_eq!("blue_red".parse::<Colormap>().ok(), Some(Colormap::BlueRed));
        assert_eq!("Inferno".parse::<Colormap>().ok(), Some(Colormap::Inferno));
        let e = "viridis".parse::<Colormap>().unwrap_err().to_string();
        assert!(e.contains("blue_red") && e.contains("inferno"), "{e}");
        for c in [Colormap::BlueRed, Colormap::Inferno] {
            assert_eq!(c.to_string().parse::<Colormap>().ok(), Some(c));
        }
    }

    /// Smooth test field on a jittered lattice filling a 0.3 × 0.2 m box.
    fn test_field(n: usize) -> (Vec<[f64; 2]>, Vec<f64>, f64) {
        let dx = (0.3 * 0.2 / n as f64).sqrt();
        let (nx, ny) = ((0.3 / dx) as usize, (0.2 / dx) as usize);
        let mut seed = 12345u64;
        let mut jitter = || {
            seed = seed
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((seed >> 11) as f64 / (1u64 << 53) as f64 - 0.5) * 0.3 * dx
        };
        let mut pts = Vec::with_capacity(nx * ny);
        let mut vals = Vec::with_capacity(nx * ny);
        for j in 0..ny {
            for i in 0..nx {
                let x = (i as f64 + 0.5) * dx + jitter();
                let y = (j as f64 + 0.5) * dx + jitter();
                let hot = (-((x - 0.1).powi(2) + (y - 0.08).powi(2)) / 0.002).exp();
                let wave = 0.15 * (x * 40.0).sin() * (y * 25.0).cos();
                pts.push([x, y]);
                vals.push(298.0 + 1475.0 * (0.85 * hot + 0.15 + wave).clamp(0.0, 1.0));
            }
        }
        (pts, vals, dx)
    }

    #[test]
    fn write_example_png() {
        let (pts, vals, dx) = test_field(20_000);
        let mut order: Vec<usize> = (0..pts.len()).collect();
        order.sort_by(|&a, &b| vals[a].total_cmp(&vals[b]));
        let s = Snapshot {
            order: Some(&order),
            // Slight overlap hides the lattice gaps, as SPH figures usually do.
            particle_size: 1.25 * dx,
            range: (298.0, 1773.0),
            title: "temperature (K)  t = 1.250 s",
            label: "temperature (K)",
            width_px: 900,
            ..snap(&pts, &vals)
        };
        let dir = std::env::temp_dir().join(format!("pyro-snapshot-{}", std::process::id()));
        fs::create_dir_all(&dir).expect("temp dir");
        let path = dir.join("example.png");
        write_png(&path, &s).expect("write example");
        let bytes = fs::read(&path).expect("read back");
        let lay = layout_of(&s);
        let img = decode(&bytes);
        assert_eq!((img.0, img.1), (lay.img_w, lay.img_h));
        // No temp files left beside the output.
        let dir = fs::read_dir(&dir).expect("list dir");
        assert!(
            dir.flatten()
                .all(|e| !e.file_name().to_string_lossy().ends_with(".tmp"))
        );
        let e = write_png(Path::new("/nonexistent-dir/x.png"), &s).unwrap_err();
        assert!(e.to_string().contains("/nonexistent-dir/x.png"), "{e}");
    }

    /// All glyphs at 4x, for eyeballing the font: writes glyphs.png.
    #[test]
    fn write_glyph_sheet() {
        let lines = [
            "0123456789 .,-+_=()/:%[]^?",
            "ABCDEFGHIJKLMNOPQRSTUVWXYZ",
            "abcdefghijklmnopqrstuvwxyz",
            "jumping quickly, 1.5e-3 [Pa] = 42%",
        ];
        let mut c = Canvas::new(900, 260);
        for (i, l) in lines.iter().enumerate() {
            draw_text(&mut c, l, (10, 10 + 60 * i as i64), 4, INK);
        }
        let path = std::env::temp_dir().join(format!("pyro-glyphs-{}.png", std::process::id()));
        fs::write(path, encode(&c).expect("encode")).expect("write glyphs");
    }

    /// Run with `cargo test --release -- --ignored --nocapture render_speed`.
    #[test]
    #[ignore]
    fn render_speed() {
        let (pts, vals, dx) = test_field(100_000);
        let s = Snapshot {
            particle_size: dx,
            range: (298.0, 1773.0),
            width_px: 1200,
            ..snap(&pts, &vals)
        };
        let t = std::time::Instant::now();
        let n = 5;
        for _ in 0..n {
            render(&s).expect("render");
        }
        println!("{} points: {:?} per render", pts.len(), t.elapsed() / n);
    }
}
