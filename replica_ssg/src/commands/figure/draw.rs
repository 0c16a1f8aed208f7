//! A figure as a list of shapes over a background image, rasterised into an RGB image (PNG) or
//! written as SVG with the same geometry. Pure: no GPU, no files.

use std::fmt::Write as _;

use ab_glyph::{Font as _, FontRef, PxScale, ScaleFont as _};
use glam::DVec2;
use image::RgbImage;

/// How a label sits at its anchor.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Align {
    /// The label's box is centred on the anchor.
    Center,
    /// The anchor is the box's top-left corner.
    TopLeft,
}

/// One thing to draw. Colours are RGB; `alpha` in 0..=1.
#[derive(Clone, Debug, PartialEq)]
pub enum Shape {
    /// A polyline, closed or open.
    Polyline {
        /// Its points, pixels.
        points: Vec<DVec2>,
        /// Whether the last point joins the first.
        closed: bool,
        /// Colour.
        color: [u8; 3],
        /// Line width, pixels.
        width: f64,
        /// Opacity.
        alpha: f64,
    },
    /// An axis-aligned rectangle outline.
    Rect {
        /// Top-left corner.
        min: DVec2,
        /// Bottom-right corner.
        max: DVec2,
        /// Colour.
        color: [u8; 3],
        /// Line width.
        width: f64,
    },
    /// A polyline ending in an arrow head at its last point.
    Arrow {
        /// The curve, pixels.
        points: Vec<DVec2>,
        /// Colour.
        color: [u8; 3],
        /// Line width.
        width: f64,
        /// Head length, pixels.
        head: f64,
    },
    /// A filled disc.
    Dot {
        /// Centre.
        center: DVec2,
        /// Radius.
        radius: f64,
        /// Colour.
        color: [u8; 3],
    },
    /// Text in a filled box.
    Label {
        /// Where it sits.
        anchor: DVec2,
        /// How it sits there.
        align: Align,
        /// The text.
        text: String,
        /// Box colour.
        background: [u8; 3],
        /// Text colour.
        color: [u8; 3],
        /// Font size, pixels.
        size: f64,
    },
}

/// A figure: its size and shapes, drawn in order.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Figure {
    /// Width, pixels.
    pub width: u32,
    /// Height, pixels.
    pub height: u32,
    /// The shapes, back to front.
    pub shapes: Vec<Shape>,
}

/// The font every figure uses: [`crate::plot::FONT_BYTES`], the charts' embedded font (Hack,
/// as egui ships it; no system font needed).
pub fn font() -> anyhow::Result<FontRef<'static>> {
    FontRef::try_from_slice(crate::plot::FONT_BYTES)
        .map_err(|e| anyhow::anyhow!("the embedded figure font does not load: {e}"))
}

/// Width and height (ascent + descent) of `text` at `size` pixels.
pub fn text_size(font: &FontRef<'_>, text: &str, size: f64) -> DVec2 {
    let scaled = font.as_scaled(PxScale::from(size as f32));
    let mut width = 0.0_f32;
    let mut previous = None;
    for c in text.chars() {
        let id = scaled.glyph_id(c);
        if let Some(p) = previous {
            width += scaled.kern(p, id);
        }
        width += scaled.h_advance(id);
        previous = Some(id);
    }
    DVec2::new(
        f64::from(width),
        f64::from(scaled.ascent() - scaled.descent()),
    )
}

/// Padding around label text, as a fraction of the font size.
const LABEL_PADDING: f64 = 0.3;

/// The box of a label: top-left corner and size.
pub fn label_box(
    font: &FontRef<'_>,
    anchor: DVec2,
    align: Align,
    text: &str,
    size: f64,
) -> (DVec2, DVec2) {
    let pad = size * LABEL_PADDING;
    let extent = text_size(font, text, size) + DVec2::splat(2.0 * pad);
    let min = match align {
        Align::Center => anchor - extent * 0.5,
        Align::TopLeft => anchor,
    };
    (min, extent)
}

/// The two sides of an arrow head at `tip` coming from `from`.
fn arrow_head(from: DVec2, tip: DVec2, head: f64) -> [DVec2; 3] {
    let d = (tip - from).try_normalize().unwrap_or(DVec2::X);
    let back = tip - d * head;
    let side = d.perp() * head * 0.45;
    [back + side, tip, back - side]
}

/// An arrow along `points` as drawn: its line, stopping where the head begins, and its head
/// (left, tip, right); `None` for fewer than two points.
fn arrow_parts(points: &[DVec2], head: f64) -> Option<(Vec<DVec2>, [DVec2; 3])> {
    let n = points.len();
    if n < 2 {
        return None;
    }
    let [left, tip, right] = arrow_head(points[n - 2], points[n - 1], head);
    let mut line = points.to_vec();
    line[n - 1] = (left + right) * 0.5;
    Some((line, [left, tip, right]))
}

struct Canvas<'a> {
    image: &'a mut RgbImage,
}

impl Canvas<'_> {
    fn blend(&mut self, x: i64, y: i64, color: [u8; 3], alpha: f64) {
        if x < 0 || y < 0 || alpha <= 0.0 {
            return;
        }
        let (Ok(x), Ok(y)) = (u32::try_from(x), u32::try_from(y)) else {
            return;
        };
        if x >= self.image.width() || y >= self.image.height() {
            return;
        }
        let a = alpha.min(1.0);
        let pixel = self.image.get_pixel_mut(x, y);
        for (channel, &c) in pixel.0.iter_mut().zip(&color) {
            *channel = (f64::from(*channel) * (1.0 - a) + f64::from(c) * a).round() as u8;
        }
    }

    /// An anti-aliased segment of width `width`: pixel coverage from the distance of its centre.
    fn segment(&mut self, a: DVec2, b: DVec2, color: [u8; 3], width: f64, alpha: f64) {
        // Long segments in short pieces so that each bounding box stays small; a pixel belongs
        // to the piece its projection onto the segment falls in, so none is blended twice.
        let ab = b - a;
        let length_squared = ab.length_squared();
        let pieces = (length_squared.sqrt() / 16.0).ceil().max(1.0) as usize;
        let half = width * 0.5;
        for i in 0..pieces {
            let p = a + ab * (i as f64 / pieces as f64);
            let q = a + ab * ((i + 1) as f64 / pieces as f64);
            let lo = p.min(q) - DVec2::splat(half + 1.0);
            let hi = p.max(q) + DVec2::splat(half + 1.0);
            let (x0, y0) = (lo.x.floor().max(-1.0) as i64, lo.y.floor().max(-1.0) as i64);
            let x1 = hi.x.ceil().min(f64::from(self.image.width())) as i64;
            let y1 = hi.y.ceil().min(f64::from(self.image.height())) as i64;
            for y in y0..y1 {
                for x in x0..x1 {
                    let c = DVec2::new(x as f64 + 0.5, y as f64 + 0.5);
                    let t = if length_squared > 0.0 {
                        ((c - a).dot(ab) / length_squared).clamp(0.0, 1.0)
                    } else {
                        0.0
                    };
                    let owner = ((t * pieces as f64).floor() as usize).min(pieces - 1);
                    if owner != i {
                        continue;
                    }
                    let d = (c - (a + ab * t)).length();
                    let coverage = (half + 0.5 - d).clamp(0.0, 1.0);
                    self.blend(x, y, color, coverage * alpha);
                }
            }
        }
    }

    fn polyline(&mut self, points: &[DVec2], closed: bool, color: [u8; 3], width: f64, alpha: f64) {
        for pair in points.windows(2) {
            self.segment(pair[0], pair[1], color, width, alpha);
        }
        if closed && points.len() > 2 {
            self.segment(points[points.len() - 1], points[0], color, width, alpha);
        }
    }

    fn fill_rect(&mut self, min: DVec2, size: DVec2, color: [u8; 3]) {
        let x0 = min.x.round() as i64;
        let y0 = min.y.round() as i64;
        let x1 = (min.x + size.x).round() as i64;
        let y1 = (min.y + size.y).round() as i64;
        for y in y0.max(0)..y1.min(i64::from(self.image.height())) {
            for x in x0.max(0)..x1.min(i64::from(self.image.width())) {
                self.blend(x, y, color, 1.0);
            }
        }
    }

    fn fill_triangle(&mut self, [a, b, c]: [DVec2; 3], color: [u8; 3]) {
        let lo = a.min(b).min(c).floor();
        let hi = a.max(b).max(c).ceil();
        let edge = |p: DVec2, q: DVec2, r: DVec2| (q - p).perp_dot(r - p);
        let area = edge(a, b, c);
        if area.abs() < 1e-9 {
            return;
        }
        for y in lo.y as i64..hi.y as i64 {
            for x in lo.x as i64..hi.x as i64 {
                // 4 x 4 samples for the coverage.
                let mut inside = 0;
                for s in 0..16 {
                    let p = DVec2::new(
                        x as f64 + (f64::from(s % 4) + 0.5) / 4.0,
                        y as f64 + (f64::from(s / 4) + 0.5) / 4.0,
                    );
                    let w = [edge(b, c, p), edge(c, a, p), edge(a, b, p)];
                    if w.iter().all(|w| w * area >= 0.0) {
                        inside += 1;
                    }
                }
                self.blend(x, y, color, f64::from(inside) / 16.0);
            }
        }
    }

    fn text(&mut self, font: &FontRef<'_>, origin: DVec2, text: &str, size: f64, color: [u8; 3]) {
        let scaled = font.as_scaled(PxScale::from(size as f32));
        let mut caret = ab_glyph::point(origin.x as f32, origin.y as f32 + scaled.ascent());
        let mut previous = None;
        for c in text.chars() {
            let id = scaled.glyph_id(c);
            if let Some(p) = previous {
                caret.x += scaled.kern(p, id);
            }
            let glyph = id.with_scale_and_position(scaled.scale(), caret);
            caret.x += scaled.h_advance(id);
            previous = Some(id);
            if let Some(outline) = font.outline_glyph(glyph) {
                let bounds = outline.px_bounds();
                outline.draw(|x, y, coverage| {
                    self.blend(
                        i64::from(x) + bounds.min.x as i64,
                        i64::from(y) + bounds.min.y as i64,
                        color,
                        f64::from(coverage),
                    );
                });
            }
        }
    }
}

/// A drawing target of a figure's shapes, in pixels: the raster canvas or the SVG text. A shape
/// is taken apart once, in [`paint`]; each target draws the parts.
trait Painter {
    /// A polyline (closed: the last point joins the first).
    fn polyline(&mut self, points: &[DVec2], closed: bool, color: [u8; 3], width: f64, alpha: f64);
    /// An axis-aligned rectangle outline.
    fn rect(&mut self, min: DVec2, max: DVec2, color: [u8; 3], width: f64);
    /// An arrow: its line (ending where the head begins) and its filled head.
    fn arrow(&mut self, line: &[DVec2], head: [DVec2; 3], color: [u8; 3], width: f64);
    /// A filled disc.
    fn dot(&mut self, center: DVec2, radius: f64, color: [u8; 3]);
    /// Text in a filled box at `min` of size `extent` (from [`label_box`]).
    fn label(&mut self, min: DVec2, extent: DVec2, label: &LabelStyle<'_>);
}

/// What a label draws besides its box.
struct LabelStyle<'a> {
    text: &'a str,
    background: [u8; 3],
    color: [u8; 3],
    size: f64,
}

/// Draws every shape of `figure` on `painter`, in order.
fn paint(figure: &Figure, font: &FontRef<'_>, painter: &mut impl Painter) {
    for shape in &figure.shapes {
        match shape {
            Shape::Polyline {
                points,
                closed,
                color,
                width,
                alpha,
            } => painter.polyline(points, *closed, *color, *width, *alpha),
            Shape::Rect {
                min,
                max,
                color,
                width,
            } => painter.rect(*min, *max, *color, *width),
            Shape::Arrow {
                points,
                color,
                width,
                head,
            } => {
                if let Some((line, head)) = arrow_parts(points, *head) {
                    painter.arrow(&line, head, *color, *width);
                }
            }
            Shape::Dot {
                center,
                radius,
                color,
            } => painter.dot(*center, *radius, *color),
            Shape::Label {
                anchor,
                align,
                text,
                background,
                color,
                size,
            } => {
                let (min, extent) = label_box(font, *anchor, *align, text, *size);
                let style = LabelStyle {
                    text,
                    background: *background,
                    color: *color,
                    size: *size,
                };
                painter.label(min, extent, &style);
            }
        }
    }
}

/// The raster target: a canvas and the font its labels are set in.
struct RasterPainter<'a, 'f> {
    canvas: Canvas<'a>,
    font: &'f FontRef<'f>,
}

impl Painter for RasterPainter<'_, '_> {
    fn polyline(&mut self, points: &[DVec2], closed: bool, color: [u8; 3], width: f64, alpha: f64) {
        self.canvas.polyline(points, closed, color, width, alpha);
    }

    fn rect(&mut self, min: DVec2, max: DVec2, color: [u8; 3], width: f64) {
        let corners = [min, DVec2::new(max.x, min.y), max, DVec2::new(min.x, max.y)];
        self.canvas.polyline(&corners, true, color, width, 1.0);
    }

    fn arrow(&mut self, line: &[DVec2], head: [DVec2; 3], color: [u8; 3], width: f64) {
        self.canvas.polyline(line, false, color, width, 1.0);
        self.canvas.fill_triangle(head, color);
    }

    fn dot(&mut self, center: DVec2, r: f64, color: [u8; 3]) {
        for y in (center.y - r - 1.0).floor() as i64..(center.y + r + 1.0).ceil() as i64 {
            for x in (center.x - r - 1.0).floor() as i64..(center.x + r + 1.0).ceil() as i64 {
                let d = (DVec2::new(x as f64 + 0.5, y as f64 + 0.5) - center).length();
                self.canvas
                    .blend(x, y, color, (r + 0.5 - d).clamp(0.0, 1.0));
            }
        }
    }

    fn label(&mut self, min: DVec2, extent: DVec2, label: &LabelStyle<'_>) {
        self.canvas.fill_rect(min, extent, label.background);
        let pad = label.size * LABEL_PADDING;
        self.canvas.text(
            self.font,
            min + DVec2::splat(pad),
            label.text,
            label.size,
            label.color,
        );
    }
}

/// Draws the figure over `image` (which must be `figure.width x figure.height`).
pub fn rasterize(figure: &Figure, image: &mut RgbImage, font: &FontRef<'_>) {
    let mut painter = RasterPainter {
        canvas: Canvas { image },
        font,
    };
    paint(figure, font, &mut painter);
}

fn hex([r, g, b]: [u8; 3]) -> String {
    format!("#{r:02x}{g:02x}{b:02x}")
}

fn xml_escape(text: &str) -> String {
    text.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

fn points_attr(points: &[DVec2]) -> String {
    let mut out = String::new();
    for p in points {
        let _ = write!(out, "{:.2},{:.2} ", p.x, p.y);
    }
    out.trim_end().to_owned()
}

/// The SVG target: the document text so far.
struct SvgPainter {
    out: String,
}

impl Painter for SvgPainter {
    fn polyline(&mut self, points: &[DVec2], closed: bool, color: [u8; 3], width: f64, alpha: f64) {
        let _ = writeln!(
            self.out,
            "<{} points=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"{width:.2}\" \
             stroke-opacity=\"{alpha:.2}\"/>",
            if closed { "polygon" } else { "polyline" },
            points_attr(points),
            hex(color)
        );
    }

    fn rect(&mut self, min: DVec2, max: DVec2, color: [u8; 3], width: f64) {
        let _ = writeln!(
            self.out,
            "<rect x=\"{:.2}\" y=\"{:.2}\" width=\"{:.2}\" height=\"{:.2}\" fill=\"none\" \
             stroke=\"{}\" stroke-width=\"{width:.2}\"/>",
            min.x,
            min.y,
            max.x - min.x,
            max.y - min.y,
            hex(color)
        );
    }

    fn arrow(&mut self, line: &[DVec2], head: [DVec2; 3], color: [u8; 3], width: f64) {
        let _ = writeln!(
            self.out,
            "<polyline points=\"{}\" fill=\"none\" stroke=\"{c}\" \
             stroke-width=\"{width:.2}\"/>\n<polygon points=\"{}\" fill=\"{c}\"/>",
            points_attr(line),
            points_attr(&head),
            c = hex(color)
        );
    }

    fn dot(&mut self, center: DVec2, radius: f64, color: [u8; 3]) {
        let _ = writeln!(
            self.out,
            "<circle cx=\"{:.2}\" cy=\"{:.2}\" r=\"{radius:.2}\" fill=\"{}\"/>",
            center.x,
            center.y,
            hex(color)
        );
    }

    fn label(&mut self, min: DVec2, extent: DVec2, label: &LabelStyle<'_>) {
        let _ = writeln!(
            self.out,
            "<rect x=\"{:.2}\" y=\"{:.2}\" width=\"{:.2}\" height=\"{:.2}\" rx=\"2\" \
             fill=\"{}\"/>\n<text x=\"{:.2}\" y=\"{:.2}\" font-family=\"Hack, \
             monospace\" font-size=\"{:.1}\" text-anchor=\"middle\" \
             dominant-baseline=\"central\" fill=\"{}\">{}</text>",
            min.x,
            min.y,
            extent.x,
            extent.y,
            hex(label.background),
            min.x + extent.x * 0.5,
            min.y + extent.y * 0.5,
            label.size,
            hex(label.color),
            xml_escape(label.text)
        );
    }
}

/// The figure as SVG over a background image given as a data URI (or a relative file name); text
/// stays text (sans-serif), label boxes are sized with the raster font's metrics.
pub fn to_svg(figure: &Figure, background_href: &str, font: &FontRef<'_>) -> String {
    let (w, h) = (figure.width, figure.height);
    let mut painter = SvgPainter {
        out: format!(
            "<svg xmlns=\"http://www.w3.org/2000/svg\" xmlns:xlink=\"http://www.w3.org/1999/xlink\" \
             width=\"{w}\" height=\"{h}\" viewBox=\"0 0 {w} {h}\">\n\
             <image x=\"0\" y=\"0\" width=\"{w}\" height=\"{h}\" xlink:href=\"{}\"/>\n",
            xml_escape(background_href)
        ),
    };
    paint(figure, font, &mut painter);
    painter.out.push_str("</svg>\n");
    painter.out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shapes_land_on_their_pixels() {
        let font = font().expect("font");
        let mut image = RgbImage::new(40, 30);
        let figure = Figure {
            width: 40,
            height: 30,
            shapes: vec![
                Shape::Dot {
                    center: DVec2::new(10.5, 20.5),
                    radius: 2.0,
                    color: [255, 0, 0],
                },
                Shape::Polyline {
                    points: vec![DVec2::new(0.0, 5.5), DVec2::new(40.0, 5.5)],
                    closed: false,
                    color: [0, 255, 0],
                    width: 1.0,
                    alpha: 1.0,
                },
            ],
        };
        rasterize(&figure, &mut image, &font);
        // The dot's centre pixel (10, 20) is pure red, a pixel 4 away untouched.
        assert_eq!(image.get_pixel(10, 20).0, [255, 0, 0]);
        assert_eq!(image.get_pixel(14, 20).0, [0, 0, 0]);
        // The 1-pixel line through row centres 5.5 covers row 5 fully, rows 3 and 7 not at all.
        assert_eq!(image.get_pixel(20, 5).0, [0, 255, 0]);
        assert_eq!(image.get_pixel(20, 3).0, [0, 0, 0]);
        assert_eq!(image.get_pixel(20, 7).0, [0, 0, 0]);
        let svg = to_svg(&figure, "bg.jpg", &font);
        assert!(svg.contains("<circle cx=\"10.50\" cy=\"20.50\" r=\"2.00\" fill=\"#ff0000\"/>"));
    }

    #[test]
    fn labels_draw_text_inside_their_box() {
        let font = font().expect("font");
        let size = text_size(&font, "chair", 14.0);
        assert!(size.x > 20.0 && size.x < 60.0, "{size}");
        let mut image = RgbImage::new(100, 40);
        let figure = Figure {
            width: 100,
            height: 40,
            shapes: vec![Shape::Label {
                anchor: DVec2::new(50.0, 20.0),
                align: Align::Center,
                text: "chair".into(),
                background: [255, 255, 255],
                color: [0, 0, 0],
                size: 14.0,
            }],
        };
        rasterize(&figure, &mut image, &font);
        let (min, extent) = label_box(&font, DVec2::new(50.0, 20.0), Align::Center, "chair", 14.0);
        // Inside the box: white background and some dark text pixels; outside: untouched.
        let mut dark = 0;
        for y in min.y.ceil() as u32..(min.y + extent.y).floor() as u32 {
            for x in min.x.ceil() as u32..(min.x + extent.x).floor() as u32 {
                if image.get_pixel(x, y).0[0] < 100 {
                    dark += 1;
                }
            }
        }
        assert!(dark > 20, "{dark} dark pixels");
        assert_eq!(image.get_pixel(1, 1).0, [0, 0, 0]);
        assert_eq!(
            image.get_pixel(min.x.ceil() as u32, min.y.ceil() as u32).0,
            [255, 255, 255]
        );
    }
}
