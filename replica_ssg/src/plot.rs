//! Charts for the commands that report numbers as pictures (`stats`, `sweep`, `slam error`): line
//! charts and bar charts, each written as a PNG and an SVG of the same drawing.
//!
//! Drawing goes through `plotters`; text uses the Hack face that egui ships
//! (`epaint_default_fonts`), registered once with plotters' `ab_glyph` backend, so no system font
//! (fontconfig, freetype) is needed. Hack is monospaced: that backend does no kerning, which
//! leaves a proportional face unevenly spaced. PNGs are encoded with `image`, the crate every other PNG of
//! the toolkit goes through, and written atomically.

use std::path::{Path, PathBuf};
use std::sync::OnceLock;

use anyhow::{Context as _, anyhow, bail};
use plotters::coord::Shift;
use plotters::prelude::*;

/// Size of every chart in pixels (PNG) and user units (SVG); bar charts grow taller with their
/// number of bars.
pub const CHART_SIZE: (u32, u32) = (960, 600);

/// The font family name the charts use, registered with plotters by [`ensure_font`].
pub const FONT_FAMILY: &str = "sans-serif";

/// The bytes of the font every chart and figure of the toolkit draws text with.
pub const FONT_BYTES: &[u8] = epaint_default_fonts::HACK_REGULAR;

/// One line of a [`LineChart`].
#[derive(Clone, Debug, PartialEq)]
pub struct Series {
    /// Legend text.
    pub label: String,
    /// `(x, y)` points, drawn in the given order.
    pub points: Vec<(f64, f64)>,
}

/// A chart of one or more lines against a shared x axis.
#[derive(Clone, Copy, Debug)]
pub struct LineChart<'a> {
    /// Title above the plot.
    pub title: &'a str,
    /// Label of the x axis.
    pub x_label: &'a str,
    /// Label of the y axis.
    pub y_label: &'a str,
    /// The lines, one colour each, in legend order.
    pub series: &'a [Series],
    /// Same scale on both axes (trajectories seen from above).
    pub equal_aspect: bool,
    /// Fixed y range; `None` fits the data.
    pub y_range: Option<(f64, f64)>,
}

/// A chart of labelled bars.
#[derive(Clone, Copy, Debug)]
pub struct BarChart<'a> {
    /// Title above the plot.
    pub title: &'a str,
    /// Label of the category axis (drawn on the left: bars run horizontally).
    pub x_label: &'a str,
    /// Label of the value axis (drawn at the bottom).
    pub y_label: &'a str,
    /// `(category, value)`, drawn from the top down.
    pub bars: &'a [(String, f64)],
    /// Logarithmic value axis (zero bars are left out).
    pub log_y: bool,
}

/// Registers [`FONT_BYTES`] as [`FONT_FAMILY`] with plotters, once per process.
///
/// # Errors
/// The embedded font cannot be parsed (never for the shipped bytes).
pub fn ensure_font() -> anyhow::Result<()> {
    static REGISTERED: OnceLock<bool> = OnceLock::new();
    let ok = *REGISTERED.get_or_init(|| {
        plotters::style::register_font(FONT_FAMILY, FontStyle::Normal, FONT_BYTES).is_ok()
    });
    if ok {
        Ok(())
    } else {
        Err(anyhow!("the embedded chart font could not be loaded"))
    }
}

/// Writes `chart` as `<out_stem>.png` and `<out_stem>.svg` and returns both paths.
///
/// # Errors
/// A series with a non-finite point, no points at all, or a file that cannot be written.
pub fn line_chart(chart: &LineChart<'_>, out_stem: &Path) -> anyhow::Result<Vec<PathBuf>> {
    let points = chart.series.iter().flat_map(|s| s.points.iter());
    let mut x = Range::EMPTY;
    let mut y = Range::EMPTY;
    for &(px, py) in points {
        if !px.is_finite() || !py.is_finite() {
            bail!(
                "chart '{}': a point is not finite ({px}, {py})",
                chart.title
            );
        }
        x.add(px);
        y.add(py);
    }
    if x.is_empty() {
        bail!("chart '{}' has no points", chart.title);
    }
    if let Some((lo, hi)) = chart.y_range {
        y = Range { lo, hi };
    }
    let (mut x, mut y) = (x.padded(), y.padded());
    if chart.equal_aspect {
        equalise(&mut x, &mut y);
    }
    write_both(out_stem, &Drawing::Lines { chart, x, y })
}

/// Writes `chart` as `<out_stem>.png` and `<out_stem>.svg` and returns both paths.
///
/// # Errors
/// No bars, a non-finite or negative value, or a file that cannot be written.
pub fn bar_chart(chart: &BarChart<'_>, out_stem: &Path) -> anyhow::Result<Vec<PathBuf>> {
    if chart.bars.is_empty() {
        bail!("chart '{}' has no bars", chart.title);
    }
    if let Some((name, value)) = chart.bars.iter().find(|(_, v)| !v.is_finite() || *v < 0.0) {
        bail!(
            "chart '{}': bar '{name}' has value {value}, expected a finite value >= 0",
            chart.title
        );
    }
    write_both(out_stem, &Drawing::Bars(chart))
}

/// A closed interval of data values.
#[derive(Clone, Copy, Debug)]
struct Range {
    lo: f64,
    hi: f64,
}

impl Range {
    const EMPTY: Self = Self {
        lo: f64::INFINITY,
        hi: f64::NEG_INFINITY,
    };

    fn add(&mut self, v: f64) {
        self.lo = self.lo.min(v);
        self.hi = self.hi.max(v);
    }

    fn is_empty(self) -> bool {
        self.lo > self.hi
    }

    /// 5% margin on each side; a single value gets a unit-wide window.
    fn padded(self) -> Self {
        let span = self.hi - self.lo;
        if span <= f64::EPSILON * self.hi.abs().max(1.0) {
            return Self {
                lo: self.lo - 0.5,
                hi: self.hi + 0.5,
            };
        }
        Self {
            lo: self.lo - 0.05 * span,
            hi: self.hi + 0.05 * span,
        }
    }

    fn span(self) -> f64 {
        self.hi - self.lo
    }
}

/// Widens the shorter range so one data unit is as long on both axes of the plot area.
fn equalise(x: &mut Range, y: &mut Range) {
    // Plot area aspect, about the chart's less margins and label areas.
    let aspect = f64::from(CHART_SIZE.0 - 120) / f64::from(CHART_SIZE.1 - 110);
    let want_x = y.span() * aspect;
    if want_x > x.span() {
        let grow = (want_x - x.span()) / 2.0;
        *x = Range {
            lo: x.lo - grow,
            hi: x.hi + grow,
        };
    } else {
        let grow = (x.span() / aspect - y.span()) / 2.0;
        *y = Range {
            lo: y.lo - grow,
            hi: y.hi + grow,
        };
    }
}

/// What to draw, in the same way on every backend.
enum Drawing<'c, 'a> {
    Lines {
        chart: &'c LineChart<'a>,
        x: Range,
        y: Range,
    },
    Bars(&'c BarChart<'a>),
}

type DrawResult = Result<(), String>;

/// The line colours, in series order (colour-blind-safe Okabe-Ito palette).
const PALETTE: [RGBColor; 8] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(0, 0, 0),
    RGBColor(240, 228, 66),
];

impl Drawing<'_, '_> {
    /// Pixel size of the drawing.
    fn size(&self) -> (u32, u32) {
        match self {
            Self::Lines { .. } => CHART_SIZE,
            Self::Bars(chart) => (CHART_SIZE.0, bar_chart_height(chart.bars.len())),
        }
    }

    fn title(&self) -> &str {
        match self {
            Self::Lines { chart, .. } => chart.title,
            Self::Bars(chart) => chart.title,
        }
    }

    fn draw<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> DrawResult {
        area.fill(&WHITE).map_err(|e| e.to_string())?;
        match self {
            Self::Lines { chart, x, y } => draw_lines(area, chart, *x, *y),
            Self::Bars(chart) => draw_bars(area, chart),
        }
    }
}

fn draw_lines<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    chart: &LineChart<'_>,
    x: Range,
    y: Range,
) -> DrawResult {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let mut ctx = ChartBuilder::on(area)
        .caption(chart.title, (FONT_FAMILY, 26))
        .margin(16)
        .x_label_area_size(48)
        .y_label_area_size(72)
        .build_cartesian_2d(x.lo..x.hi, y.lo..y.hi)
        .map_err(err)?;
    ctx.configure_mesh()
        .x_desc(chart.x_label)
        .y_desc(chart.y_label)
        .label_style((FONT_FAMILY, 15))
        .axis_desc_style((FONT_FAMILY, 18))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(err)?;
    for (i, series) in chart.series.iter().enumerate() {
        let colour = PALETTE[i % PALETTE.len()];
        let style = colour.stroke_width(2);
        ctx.draw_series(LineSeries::new(series.points.iter().copied(), style))
            .map_err(err)?
            .label(series.label.as_str())
            .legend(move |(lx, ly)| PathElement::new(vec![(lx, ly), (lx + 20, ly)], style));
        if series.points.len() <= 40 {
            ctx.draw_series(
                series
                    .points
                    .iter()
                    .map(|&p| Circle::new(p, 3, colour.filled())),
            )
            .map_err(err)?;
        }
    }
    if chart.series.len() > 1 || chart.series.iter().any(|s| !s.label.is_empty()) {
        ctx.configure_series_labels()
            .label_font((FONT_FAMILY, 15))
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .position(SeriesLabelPosition::LowerRight)
            .draw()
            .map_err(err)?;
    }
    Ok(())
}

/// Height of a bar chart: [`CHART_SIZE`]'s, or more so that every bar keeps 22 pixels.
fn bar_chart_height(num_bars: usize) -> u32 {
    let wanted = u32::try_from(num_bars)
        .unwrap_or(u32::MAX)
        .saturating_mul(22)
        .saturating_add(140);
    wanted.clamp(CHART_SIZE.1, 8000)
}

/// Bars run horizontally, one row per category with its name on the left, so long class names
/// stay readable at any count (plotters' rotated tick labels are clipped on the bitmap backend).
fn draw_bars<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    chart: &BarChart<'_>,
) -> DrawResult {
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    let n = chart.bars.len();
    let n_i32 = i32::try_from(n).map_err(|e| e.to_string())?;
    let max = chart.bars.iter().map(|(_, v)| *v).fold(0.0_f64, f64::max);
    let names: Vec<&str> = chart.bars.iter().map(|(name, _)| name.as_str()).collect();
    let longest = names.iter().map(|n| n.chars().count()).max().unwrap_or(0);
    let name_area = u32::try_from(longest.clamp(4, 40) * 8 + 24).unwrap_or(344);
    // Row `i` of the chart (counted from the bottom) holds bar `n - 1 - i`: the first bar on top.
    let bar_at = move |row: i32| usize::try_from(n_i32 - 1 - row).ok();
    let y_fmt = |v: &SegmentValue<i32>| match v {
        SegmentValue::CenterOf(row) => bar_at(*row)
            .and_then(|i| names.get(i))
            .map_or_else(String::new, |s| (*s).to_owned()),
        _ => String::new(),
    };
    let rows = chart.bars.iter().enumerate().filter_map(|(i, (_, v))| {
        let row = n_i32 - 1 - i32::try_from(i).ok()?;
        Some((row, *v))
    });
    let mut builder = ChartBuilder::on(area);
    builder
        .caption(chart.title, (FONT_FAMILY, 26))
        .margin(16)
        .x_label_area_size(48)
        .y_label_area_size(name_area);
    let bar = |row: i32, from: f64, to: f64| {
        let mut r = Rectangle::new(
            [
                (from, SegmentValue::Exact(row)),
                (to, SegmentValue::Exact(row + 1)),
            ],
            PALETTE[0].filled(),
        );
        r.set_margin(3, 3, 0, 0);
        r
    };
    if chart.log_y {
        let lo = chart
            .bars
            .iter()
            .map(|(_, v)| *v)
            .filter(|v| *v > 0.0)
            .fold(f64::INFINITY, f64::min);
        let (lo, hi) = if lo.is_finite() {
            (lo / 2.0, max * 2.0)
        } else {
            (0.5, 2.0)
        };
        let mut ctx = builder
            .build_cartesian_2d((lo..hi).log_scale(), (0..n_i32).into_segmented())
            .map_err(err)?;
        ctx.configure_mesh()
            .x_desc(chart.y_label)
            .y_desc(chart.x_label)
            .y_labels(n)
            .y_label_formatter(&y_fmt)
            .label_style((FONT_FAMILY, 14))
            .axis_desc_style((FONT_FAMILY, 18))
            .disable_y_mesh()
            .draw()
            .map_err(err)?;
        ctx.draw_series(
            rows.filter(|(_, v)| *v > 0.0)
                .map(|(row, v)| bar(row, lo, v)),
        )
        .map_err(err)?;
    } else {
        let hi = if max > 0.0 { max * 1.08 } else { 1.0 };
        let mut ctx = builder
            .build_cartesian_2d(0.0..hi, (0..n_i32).into_segmented())
            .map_err(err)?;
        ctx.configure_mesh()
            .x_desc(chart.y_label)
            .y_desc(chart.x_label)
            .y_labels(n)
            .y_label_formatter(&y_fmt)
            .label_style((FONT_FAMILY, 14))
            .axis_desc_style((FONT_FAMILY, 18))
            .disable_y_mesh()
            .draw()
            .map_err(err)?;
        ctx.draw_series(rows.map(|(row, v)| bar(row, 0.0, v)))
            .map_err(err)?;
    }
    Ok(())
}

/// Draws `drawing` into an SVG string and an RGB buffer, then writes `<stem>.svg` and `<stem>.png`.
fn write_both(out_stem: &Path, drawing: &Drawing<'_, '_>) -> anyhow::Result<Vec<PathBuf>> {
    ensure_font()?;
    let title = drawing.title();
    let (w, h) = drawing.size();
    let mut svg = String::new();
    {
        let area = SVGBackend::with_string(&mut svg, (w, h)).into_drawing_area();
        drawing
            .draw(&area)
            .map_err(|e| anyhow!("drawing chart '{title}': {e}"))?;
        area.present()
            .map_err(|e| anyhow!("drawing chart '{title}': {e}"))?;
    }
    let mut rgb = vec![0_u8; (w as usize) * (h as usize) * 3];
    {
        let area = BitMapBackend::with_buffer(&mut rgb, (w, h)).into_drawing_area();
        drawing
            .draw(&area)
            .map_err(|e| anyhow!("drawing chart '{title}': {e}"))?;
        area.present()
            .map_err(|e| anyhow!("drawing chart '{title}': {e}"))?;
    }
    let png_path = out_stem.with_extension("png");
    let svg_path = out_stem.with_extension("svg");
    let image = image::RgbImage::from_raw(w, h, rgb)
        .ok_or_else(|| anyhow!("chart '{title}': pixel buffer of the wrong size"))?;
    let mut png = Vec::new();
    image
        .write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .with_context(|| format!("encoding {}", png_path.display()))?;
    schema::io::write_atomic(&png_path, &png)?;
    schema::io::write_atomic(&svg_path, svg.as_bytes())?;
    Ok(vec![png_path, svg_path])
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pixel(path: &Path, x: u32, y: u32) -> [u8; 3] {
        image::open(path)
            .expect("chart PNG reads back")
            .to_rgb8()
            .get_pixel(x, y)
            .0
    }

    #[test]
    fn line_chart_writes_png_and_svg_with_the_labels() {
        let dir = tempfile::tempdir().expect("temp dir");
        let series = [
            Series {
                label: "Rel.".into(),
                points: vec![(0.5, 40.0), (0.7, 55.0), (0.9, 50.0)],
            },
            Series {
                label: "Obj.".into(),
                points: vec![(0.5, 70.0), (0.7, 75.0), (0.9, 80.0)],
            },
        ];
        let chart = LineChart {
            title: "Recall against the Hellinger threshold",
            x_label: "threshold",
            y_label: "recall (%)",
            series: &series,
            equal_aspect: false,
            y_range: Some((0.0, 100.0)),
        };
        let files = line_chart(&chart, &dir.path().join("sweep")).expect("chart written");
        assert_eq!(
            files,
            vec![dir.path().join("sweep.png"), dir.path().join("sweep.svg")]
        );
        let svg = std::fs::read_to_string(&files[1]).expect("svg");
        for text in [
            "Recall against the Hellinger threshold",
            "threshold",
            "Rel.",
            "Obj.",
        ] {
            assert!(svg.contains(text), "svg lacks {text}");
        }
        let png = image::open(&files[0]).expect("png").to_rgb8();
        assert_eq!(png.dimensions(), CHART_SIZE);
        // The corner is background; somewhere the first series' colour is drawn.
        assert_eq!(pixel(&files[0], 2, 2), [255, 255, 255]);
        assert!(
            png.pixels().any(|p| p.0 == [0, 114, 178]),
            "no pixel of the first line's colour"
        );
    }

    #[test]
    fn bar_chart_log_scale_with_many_categories() {
        let dir = tempfile::tempdir().expect("temp dir");
        let bars: Vec<(String, f64)> = (0..20)
            .map(|i| (format!("class_{i}"), f64::from(i * i)))
            .collect();
        let chart = BarChart {
            title: "Objects per class",
            x_label: "class",
            y_label: "objects",
            bars: &bars,
            log_y: true,
        };
        let files = bar_chart(&chart, &dir.path().join("classes")).expect("chart written");
        let svg = std::fs::read_to_string(&files[1]).expect("svg");
        assert!(svg.contains("class_19"));
    }

    #[test]
    fn bad_data_is_an_error_naming_the_chart() {
        let dir = tempfile::tempdir().expect("temp dir");
        let series = [Series {
            label: String::new(),
            points: vec![(0.0, f64::NAN)],
        }];
        let chart = LineChart {
            title: "broken",
            x_label: "x",
            y_label: "y",
            series: &series,
            equal_aspect: true,
            y_range: None,
        };
        let err = line_chart(&chart, &dir.path().join("b")).expect_err("NaN refused");
        assert!(err.to_string().contains("broken"), "{err}");
        let empty: [Series; 0] = [];
        let chart = LineChart {
            series: &empty,
            ..chart
        };
        assert!(line_chart(&chart, &dir.path().join("b")).is_err());
        let bars = [("a".to_owned(), -1.0)];
        let chart = BarChart {
            title: "neg",
            x_label: "",
            y_label: "",
            bars: &bars,
            log_y: false,
        };
        assert!(bar_chart(&chart, &dir.path().join("c")).is_err());
        assert!(!dir.path().join("b.png").exists() && !dir.path().join("c.png").exists());
    }
}
