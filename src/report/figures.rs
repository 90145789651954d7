//! Line charts with plotters, as SVG and PNG. Text needs a TrueType font: `RIDEMATCH_FONT`, else
//! DejaVu Sans or Liberation Sans from the usual system paths (Debian: `fonts-dejavu-core`).

use crate::Error;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// A chart: named series of `(x, y)` points drawn as lines, with optional per-series styles (colour,
/// dash, a shaded band such as a 95 % confidence band) and point sets drawn as markers only (with
/// optional error bars). The legend goes into a corner of the plot where it covers no line, band or
/// marker, or into room made above (or below) the data. Markers of different sets at the same place
/// are drawn side by side.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct LineChart {
    /// Title.
    pub title: String,
    /// X axis label.
    pub x_label: String,
    /// Y axis label.
    pub y_label: String,
    /// `(name, points)`; points with a non-finite or (on a log axis) non-positive y are left out.
    pub series: Vec<(String, Vec<(f64, f64)>)>,
    /// A logarithmic y axis.
    pub log_y: bool,
    /// Draw a marker at every point.
    pub markers: bool,
    /// How each series is drawn, by index into `series` (a missing entry: [`Style::default`]).
    pub styles: Vec<Style>,
    /// Point sets drawn as markers only, after the lines.
    pub points: Vec<PointSet>,
    /// The values y can take (e.g. `(0, 100)` for a percentage): the axis does not go beyond them,
    /// and bands and error bars are cut there.
    pub y_limits: Option<(f64, f64)>,
}

/// How a series of a [`LineChart`] is drawn.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Style {
    /// Palette colour (`None`: the series' own index), to draw a series in another one's colour.
    pub color: Option<usize>,
    /// A dashed line (e.g. a component drawn beside its total).
    pub dashed: bool,
    /// `(x, low, high)`: a band shaded in the series' colour under the lines.
    pub band: Vec<(f64, f64, f64)>,
}

/// Markers without a line, e.g. published values or single runs beside the lines.
#[derive(Clone, Debug, PartialEq)]
pub struct PointSet {
    /// Legend entry.
    pub name: String,
    /// `(x, y, half-width)`: a vertical error bar `y ± half-width` is drawn when it is positive.
    pub points: Vec<(f64, f64, f64)>,
    /// The marker's shape.
    pub marker: Marker,
    /// Palette colour.
    pub color: usize,
}

/// A marker's shape.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Marker {
    /// A filled circle.
    Circle,
    /// A filled square.
    Square,
    /// A filled triangle.
    Triangle,
    /// A diagonal cross (no fill), drawn large.
    Cross,
}

const FONT_PATHS: [&str; 5] = [
    "/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/TTF/DejaVuSans.ttf",
    "/usr/share/fonts/dejavu/DejaVuSans.ttf",
    "/usr/share/fonts/truetype/liberation/LiberationSans-Regular.ttf",
    "/System/Library/Fonts/Supplemental/Arial.ttf",
];

/// Registers the font once; the path used, or why there is none.
pub fn font() -> Result<&'static Path, String> {
    static FONT: OnceLock<Result<PathBuf, String>> = OnceLock::new();
    FONT.get_or_init(|| {
        let candidates: Vec<PathBuf> = std::env::var_os("RIDEMATCH_FONT")
            .map(PathBuf::from)
            .into_iter()
            .chain(FONT_PATHS.map(PathBuf::from))
            .collect();
        for p in &candidates {
            if let Ok(bytes) = std::fs::read(p) {
                let bytes: &'static [u8] = Box::leak(bytes.into_boxed_slice());
                if plotters::style::register_font("sans-serif", FontStyle::Normal, bytes).is_ok() {
                    return Ok(p.clone());
                }
            }
        }
        Err("no TrueType font found: set RIDEMATCH_FONT or install fonts-dejavu-core".to_string())
    })
    .as_ref()
    .map(PathBuf::as_path)
    .map_err(Clone::clone)
}

/// Writes `chart` to `stem.svg` and `stem.png`.
///
/// # Errors
/// No font, or a drawing or file error, naming the file.
pub fn write(chart: &LineChart, stem: &Path) -> Result<Vec<PathBuf>, Error> {
    font().map_err(|e| Error::invalid(stem.display().to_string(), e))?;
    let svg = stem.with_extension("svg");
    let png = stem.with_extension("png");
    let fail = |p: &Path, e: String| Error::invalid(p.display().to_string(), format!("cannot draw the figure: {e}"));
    let size = (900, 560);
    let mut text = String::new();
    draw(SVGBackend::with_string(&mut text, size).into_drawing_area(), chart).map_err(|e| fail(&svg, e))?;
    crate::io::write_atomic(&svg, text.as_bytes())?;
    // The PNG encoder writes to a path: draw beside the target, then rename (atomic on one file system).
    let tmp = stem.with_extension("partial.png");
    draw(BitMapBackend::new(&tmp, size).into_drawing_area(), chart).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        fail(&png, e)
    })?;
    std::fs::rename(&tmp, &png).map_err(|e| fail(&png, e.to_string()))?;
    Ok(vec![svg, png])
}

/// Writes every `(stem, chart)` into `dir` ([`write`]); on the first failure (no font, a drawing error)
/// removes the figures already written and returns, instead of the files, why none were drawn.
pub fn write_all(dir: &Path, charts: &[(String, LineChart)]) -> (Vec<PathBuf>, Option<String>) {
    let mut files = Vec::new();
    for (stem, chart) in charts {
        match write(chart, &dir.join(stem)) {
            Ok(f) => files.extend(f),
            Err(e) => {
                for f in files {
                    let _ = std::fs::remove_file(f);
                }
                return (Vec::new(), Some(e.to_string()));
            }
        }
    }
    (files, None)
}

fn bounds(points: impl Iterator<Item = (f64, f64)>) -> Option<(f64, f64, f64, f64)> {
    points.fold(None, |b, (x, y)| {
        Some(match b {
            None => (x, x, y, y),
            Some((x0, x1, y0, y1)) => (x0.min(x), x1.max(x), y0.min(y), y1.max(y)),
        })
    })
}

/// `(x, y)` points.
type Xy = Vec<(f64, f64)>;
/// `(x, y, half-width)` or `(x, low, high)` points.
type Xyz = Vec<(f64, f64, f64)>;

/// What is drawn, finite and (on a log axis) positive only.
struct Kept<'a> {
    lines: Vec<(&'a str, Xy, Style)>,
    points: Vec<(&'a PointSet, Xyz)>,
}

impl Kept<'_> {
    /// Every drawn coordinate (lines, band edges, error-bar ends); on a log axis the lines and
    /// markers only (a band or bar reaching towards 0 would stretch the axis over decades).
    fn extent(&self, log_y: bool) -> Vec<(f64, f64)> {
        if log_y {
            let lines = self.lines.iter().flat_map(|(_, p, _)| p.iter().copied());
            let points = self.points.iter().flat_map(|(_, p)| p.iter().map(|&(x, y, _)| (x, y)));
            return lines.chain(points).collect();
        }
        let lines = self.lines.iter().flat_map(|(_, p, st)| {
            p.iter().copied().chain(
                st.band.iter().flat_map(|&(x, lo, hi)| [(x, lo), (x, hi)]).filter(move |&(_, y)| !log_y || y > 0.0),
            )
        });
        let points = self.points.iter().flat_map(|(_, p)| p.iter().flat_map(|&(x, y, h)| [(x, y - h), (x, y + h)]));
        lines.chain(points).collect()
    }

    /// Points along every line (segments sampled), over every band and error bar, and every marker,
    /// to place the legend where it covers nothing.
    fn samples(&self) -> Vec<(f64, f64)> {
        let mut out = Vec::new();
        let lerp = |a: f64, b: f64, t: f64| a + t * (b - a);
        for (_, p, st) in &self.lines {
            for w in p.windows(2) {
                out.extend((0..16).map(|k| {
                    let t = f64::from(k) / 16.0;
                    (lerp(w[0].0, w[1].0, t), lerp(w[0].1, w[1].1, t))
                }));
            }
            out.extend(p.last().copied());
            for w in st.band.windows(2) {
                for k in 0..=16 {
                    let t = f64::from(k) / 16.0;
                    let (x, lo, hi) = (lerp(w[0].0, w[1].0, t), lerp(w[0].1, w[1].1, t), lerp(w[0].2, w[1].2, t));
                    out.extend((0..=8).map(|j| (x, lerp(lo, hi, f64::from(j) / 8.0))));
                }
            }
        }
        for (_, p) in &self.points {
            for &(x, y, h) in p {
                out.extend((-4..=4).map(|j| (x, y + f64::from(j) / 4.0 * h)));
            }
        }
        out
    }
}

fn keep(c: &LineChart) -> Kept<'_> {
    let ok = |x: f64, y: f64| x.is_finite() && y.is_finite() && (!c.log_y || y > 0.0);
    let lines = c
        .series
        .iter()
        .enumerate()
        .map(|(i, (n, p))| {
            let mut st = c.styles.get(i).cloned().unwrap_or_default();
            st.color = Some(st.color.unwrap_or(i));
            // On a log axis a band reaching 0 or below is kept, its low edge drawn at the axis' bottom.
            st.band.retain(|&(x, lo, hi)| ok(x, hi) && lo.is_finite());
            (n.as_str(), p.iter().copied().filter(|&(x, y)| ok(x, y)).collect(), st)
        })
        .collect();
    let points = c
        .points
        .iter()
        .map(|s| (s, s.points.iter().copied().filter(|&(x, y, h)| ok(x, y) && h.is_finite()).collect()))
        .collect();
    Kept { lines, points }
}

/// The plotting area's size in pixels, about (the figure less its margins, title and axis labels),
/// rounded down so that the legend's share is rather over- than underestimated.
const PLOT_PX: (f64, f64) = (790.0, 420.0);

/// The shares of the plot's width and height a legend of `names` takes: 12 px text (about 7 px a
/// character, 15 px a line), the 30 px symbol, the margins, the 5 px from the corner and a marker's
/// radius of room.
fn legend_box<'a>(names: impl Iterator<Item = &'a str>) -> (f64, f64) {
    let (mut rows, mut chars) = (0usize, 0usize);
    for n in names {
        rows += 1;
        chars = chars.max(n.chars().count());
    }
    let w = (7.0 * chars as f64 + 30.0 + 20.0 + 5.0 + 8.0) / PLOT_PX.0;
    let h = (15.0 * rows as f64 + 20.0 + 5.0 + 8.0) / PLOT_PX.1;
    (w.min(0.9), h.min(0.6))
}

/// Where the legend goes and whether the y range needs room for it: the first corner (upper left,
/// upper right, lower right, lower left) whose legend-sized box (`size`: shares of the width and the
/// height) holds none of `samples` (cut to the plotted range, as they are drawn); else the upper corner
/// holding fewer, with room to be made above the data.
fn legend_corner(
    samples: &[(f64, f64)],
    xr: (f64, f64),
    yr: (f64, f64),
    log_y: bool,
    size: (f64, f64),
) -> (SeriesLabelPosition, bool) {
    let scale = |y: f64| if log_y { y.max(f64::MIN_POSITIVE).ln() } else { y };
    let (ylo, yhi) = (scale(yr.0), scale(yr.1));
    let norm = |&(x, y): &(f64, f64)| {
        (((x - xr.0) / (xr.1 - xr.0)).clamp(0.0, 1.0), ((scale(y) - ylo) / (yhi - ylo)).clamp(0.0, 1.0))
    };
    let (w, share) = size;
    let count = |right: bool, upper: bool| {
        samples
            .iter()
            .map(norm)
            .filter(|&(u, v)| {
                (if right { u >= 1.0 - w } else { u <= w }) && (if upper { v >= 1.0 - share } else { v <= share })
            })
            .count()
    };
    let corners = [
        (SeriesLabelPosition::UpperLeft, false, true),
        (SeriesLabelPosition::UpperRight, true, true),
        (SeriesLabelPosition::LowerRight, true, false),
        (SeriesLabelPosition::LowerLeft, false, false),
    ];
    if let Some((pos, _, _)) = corners.iter().find(|&&(_, right, upper)| count(right, upper) == 0) {
        return (pos.clone(), false);
    }
    if count(true, true) < count(false, true) {
        (SeriesLabelPosition::UpperRight, true)
    } else {
        (SeriesLabelPosition::UpperLeft, true)
    }
}

/// The y range `(lo, hi)` (log values on a log axis) widened so that the top (`above`) or the bottom
/// `share` of the plot is free for the legend.
fn headroom((lo, hi): (f64, f64), share: f64, above: bool) -> (f64, f64) {
    let room = share / (1.0 - share) * (hi - lo);
    if above {
        (lo, hi + room)
    } else {
        (lo - room, hi)
    }
}

/// Ticks of a log axis over `[lo, hi]`: labelled ones at 1, 2 and 5 times the powers of ten (every
/// integer multiple when that gives fewer than three, the powers alone when more than twelve), and a
/// grid line at every integer multiple.
fn log_ticks(lo: f64, hi: f64) -> (Vec<f64>, Vec<f64>) {
    let (e0, e1) = (lo.log10().floor() as i32, hi.log10().ceil() as i32);
    let within = |v: &f64| *v >= lo * (1.0 - 1e-9) && *v <= hi * (1.0 + 1e-9);
    let at = |ms: &[f64]| -> Vec<f64> {
        (e0..=e1).flat_map(|e| ms.iter().map(move |m| m * 10f64.powi(e))).filter(within).collect()
    };
    let every: Vec<f64> = (1..=9).map(f64::from).collect();
    let light = at(&every);
    let mut bold = at(&[1.0, 2.0, 5.0]);
    if bold.len() < 3 {
        bold = light.clone();
    } else if bold.len() > 12 {
        bold = at(&[1.0]);
    }
    (bold, light)
}

fn draw<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, c: &LineChart) -> Result<(), String> {
    let kept = keep(c);
    let (x0, x1, y0, y1) = bounds(kept.extent(c.log_y).into_iter()).unwrap_or((0.0, 1.0, 0.0, 1.0));
    let pad = |a: f64, b: f64| if b > a { 0.05 * (b - a) } else { 0.5_f64.max(a.abs() * 0.1) };
    let xr = (x0 - pad(x0, x1))..(x1 + pad(x0, x1));
    // The y range: the data padded by 5 % (a factor 1.5 on a log axis), kept within the limits (with
    // half a percent of room, so that a marker on the limit shows whole).
    let (mut ylo, mut yhi) = if c.log_y { (y0 / 1.5, y1 * 1.5) } else { (y0 - pad(y0, y1), y1 + pad(y0, y1)) };
    let (mut capped_lo, mut capped_hi) = (false, false);
    if let Some((lo, hi)) = c.y_limits {
        let room = 0.005 * (y1 - y0).max(1e-9);
        if yhi > hi + room {
            (yhi, capped_hi) = (hi + room, true);
        }
        if ylo < lo - room && !(c.log_y && lo <= 0.0) {
            (ylo, capped_lo) = (lo - room, true);
        }
    }
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let mut builder = ChartBuilder::on(&root);
    builder.caption(&c.title, ("sans-serif", 22)).margin(12).x_label_area_size(45).y_label_area_size(70);
    let samples = kept.samples();
    let size =
        legend_box(kept.lines.iter().map(|(n, _, _)| *n).chain(kept.points.iter().map(|(s, _)| s.name.as_str())));
    let (corner, make) = legend_corner(&samples, (xr.start, xr.end), (ylo, yhi), c.log_y, size);
    // Room for the legend above the data, or below it when the top is at its limit.
    let above = !capped_hi || capped_lo;
    let corner = match (make, above, corner) {
        (true, false, SeriesLabelPosition::UpperLeft) => SeriesLabelPosition::LowerLeft,
        (true, false, SeriesLabelPosition::UpperRight) => SeriesLabelPosition::LowerRight,
        (_, _, corner) => corner,
    };
    let scale = |v: f64| if c.log_y { v.ln() } else { v };
    let unscale = |v: f64| if c.log_y { v.exp() } else { v };
    let (lo, hi) = if make { headroom((scale(ylo), scale(yhi)), size.1, above) } else { (scale(ylo), scale(yhi)) };
    let (lo, hi) = (unscale(lo), unscale(hi));
    if c.log_y {
        let (bold, light) = log_ticks(lo, hi);
        let y = (lo..hi).log_scale().with_key_points(bold).with_light_points(light);
        let mut chart = builder.build_cartesian_2d(xr, y).map_err(|e| e.to_string())?;
        mesh(&mut chart, c)?;
        plot(&mut chart, &kept, c, corner, (lo, hi))?;
    } else {
        let mut chart = builder.build_cartesian_2d(xr, lo..hi).map_err(|e| e.to_string())?;
        mesh(&mut chart, c)?;
        plot(&mut chart, &kept, c, corner, (lo, hi))?;
    }
    root.present().map_err(|e| e.to_string())
}

/// The axes with their labels; whole numbers on the x axis without decimals.
fn mesh<'a, DB: DrawingBackend + 'a, Y>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<plotters::coord::types::RangedCoordf64, Y>>,
    c: &LineChart,
) -> Result<(), String>
where
    Y: plotters::coord::ranged1d::Ranged<ValueType = f64> + plotters::coord::ranged1d::ValueFormatter<f64>,
{
    let x_tick = |v: &f64| if (v - v.round()).abs() < 1e-9 { format!("{v:.0}") } else { format!("{v}") };
    let mut mesh = chart.configure_mesh();
    mesh.x_desc(&c.x_label).y_desc(&c.y_label).x_label_formatter(&x_tick);
    if c.log_y {
        // Log ticks are powers of ten computed in floating point (9.999999999e-5): four significant digits.
        mesh.y_label_formatter(&log_tick);
    }
    mesh.draw().map_err(|e| e.to_string())
}

/// A log axis' tick with four significant digits, trailing zeros dropped: `0.0001`, `10`.
fn log_tick(v: &f64) -> String {
    if *v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let decimals = (3 - v.abs().log10().floor() as i32).max(0) as usize;
    let s = format!("{v:.decimals$}");
    if s.contains('.') {
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    } else {
        s
    }
}

/// The palette (Okabe & Ito's colour-blind-safe colours, then greys), by index, cycling.
fn color(i: usize) -> RGBAColor {
    const PALETTE: [(u8, u8, u8); 8] = [
        (0, 114, 178),
        (213, 94, 0),
        (0, 158, 115),
        (204, 121, 167),
        (230, 159, 0),
        (86, 180, 233),
        (0, 0, 0),
        (128, 128, 128),
    ];
    let (r, g, b) = PALETTE[i % PALETTE.len()];
    RGBColor(r, g, b).to_rgba()
}

/// Pixel offsets that spread markers of different point sets at the same place side by side: per
/// set, per point, the horizontal offset (0 for a marker alone). Two markers are at the same place
/// when their x are equal and their y within 1.5 % of the y range (`scale`d: log values on a log axis).
fn spread(sets: &[Xyz], y_span: f64, scale: impl Fn(f64) -> f64) -> Vec<Vec<i32>> {
    const STEP: f64 = 12.0;
    let tol = 0.015 * y_span.abs().max(f64::MIN_POSITIVE);
    // Places: (x, scaled y) and the (set, point) indices there, in drawing order.
    type Place = (f64, f64, Vec<(usize, usize)>);
    let mut places: Vec<Place> = Vec::new();
    for (i, pts) in sets.iter().enumerate() {
        for (j, &(x, y, _)) in pts.iter().enumerate() {
            let v = scale(y);
            match places
                .iter_mut()
                .find(|(px, py, _)| (px - x).abs() <= 1e-9 * x.abs().max(1.0) && (py - v).abs() <= tol)
            {
                Some((_, _, members)) => members.push((i, j)),
                None => places.push((x, v, vec![(i, j)])),
            }
        }
    }
    let mut out: Vec<Vec<i32>> = sets.iter().map(|p| vec![0; p.len()]).collect();
    for (_, _, members) in places {
        // Only markers of different sets are spread; one set's own repeated point stays put.
        let m = members.len();
        if m > 1 && members.iter().any(|&(i, _)| i != members[0].0) {
            for (k, &(i, j)) in members.iter().enumerate() {
                out[i][j] = ((k as f64 - (m - 1) as f64 / 2.0) * STEP).round() as i32;
            }
        }
    }
    out
}

fn plot<'a, DB: DrawingBackend + 'a, Y>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<plotters::coord::types::RangedCoordf64, Y>>,
    kept: &Kept<'_>,
    c: &LineChart,
    corner: SeriesLabelPosition,
    (y_lo, y_hi): (f64, f64),
) -> Result<(), String>
where
    Y: plotters::coord::ranged1d::Ranged<ValueType = f64>,
{
    let clip = |y: f64| y.clamp(y_lo, y_hi);
    let color_of = |st: &Style| color(st.color.unwrap_or(0));
    for (_, _, st) in &kept.lines {
        if st.band.len() >= 2 {
            let upper = st.band.iter().map(|&(x, _, hi)| (x, clip(hi)));
            let lower = st.band.iter().rev().map(|&(x, lo, _)| (x, clip(lo)));
            let color = color_of(st);
            chart
                .draw_series(std::iter::once(Polygon::new(
                    upper.chain(lower).collect::<Vec<_>>(),
                    color.mix(0.18).filled(),
                )))
                .map_err(|e| e.to_string())?;
        }
    }
    for (name, points, st) in &kept.lines {
        let color = color_of(st);
        let line = color.stroke_width(2);
        let drawn = if st.dashed {
            chart.draw_series(DashedLineSeries::new(points.iter().copied(), 8, 5, line)).map_err(|e| e.to_string())?
        } else {
            chart.draw_series(LineSeries::new(points.iter().copied(), line)).map_err(|e| e.to_string())?
        };
        // A dashed line's legend is two dashes, a solid one's two joined segments.
        let (a, b) = if st.dashed { (7, 13) } else { (10, 10) };
        drawn.label(*name).legend(move |(x, y)| {
            EmptyElement::at((x, y))
                + PathElement::new(vec![(0, 0), (a, 0)], line)
                + PathElement::new(vec![(b, 0), (20, 0)], line)
        });
        if c.markers {
            chart.draw_series(points.iter().map(|&p| Circle::new(p, 3, color.filled()))).map_err(|e| e.to_string())?;
        }
    }
    let sets: Vec<Xyz> = kept.points.iter().map(|(_, p)| p.clone()).collect();
    let scale = |y: f64| if c.log_y { y.max(f64::MIN_POSITIVE).ln() } else { y };
    let offsets = spread(&sets, scale(y_hi) - scale(y_lo), scale);
    for ((set, points), dx) in kept.points.iter().zip(&offsets) {
        let color = color(set.color);
        let bar = color.stroke_width(1);
        // Error bars in pixels from the marker, so that they move with it; cut to the plotted range.
        let mut bars = Vec::new();
        for (&(x, y, h), &dx) in points.iter().zip(dx) {
            if h > 0.0 {
                let py = chart.backend_coord(&(x, y)).1;
                let (top, bottom) =
                    (chart.backend_coord(&(x, clip(y + h))).1 - py, chart.backend_coord(&(x, clip(y - h))).1 - py);
                bars.push(
                    EmptyElement::at((x, y))
                        + PathElement::new(vec![(dx, top), (dx, bottom)], bar)
                        + PathElement::new(vec![(dx - 5, top), (dx + 5, top)], bar)
                        + PathElement::new(vec![(dx - 5, bottom), (dx + 5, bottom)], bar),
                );
            }
        }
        chart.draw_series(bars).map_err(|e| e.to_string())?;
        let name = set.name.as_str();
        let fill = color.filled();
        let marker = set.marker;
        let cross = color.stroke_width(3);
        let at: Vec<((f64, f64), i32)> = points.iter().map(|&(x, y, _)| (x, y)).zip(dx.iter().copied()).collect();
        let drawn = chart.draw_series(at.into_iter().map(|(p, dx)| {
            EmptyElement::at(p)
                + match marker {
                    Marker::Circle => Circle::new((dx, 0), 4, fill).into_dyn(),
                    Marker::Square => Rectangle::new([(dx - 4, -4), (dx + 4, 4)], fill).into_dyn(),
                    Marker::Triangle => TriangleMarker::new((dx, 0), 6, fill).into_dyn(),
                    Marker::Cross => Cross::new((dx, 0), 6, cross).into_dyn(),
                }
        }));
        drawn.map_err(|e| e.to_string())?.label(name).legend(move |(x, y)| match marker {
            Marker::Circle => Circle::new((x + 10, y), 4, fill).into_dyn(),
            Marker::Square => Rectangle::new([(x + 6, y - 4), (x + 14, y + 4)], fill).into_dyn(),
            Marker::Triangle => TriangleMarker::new((x + 10, y), 6, fill).into_dyn(),
            Marker::Cross => Cross::new((x + 10, y), 6, cross).into_dyn(),
        });
    }
    chart
        .configure_series_labels()
        .position(corner)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(|e| e.to_string())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn corner_name(p: &SeriesLabelPosition) -> &'static str {
        match p {
            SeriesLabelPosition::UpperLeft => "upper left",
            SeriesLabelPosition::UpperRight => "upper right",
            SeriesLabelPosition::LowerLeft => "lower left",
            SeriesLabelPosition::LowerRight => "lower right",
            _ => "other",
        }
    }

    #[test]
    fn the_legend_avoids_bands_not_only_lines() {
        // Two flat lines in the middle; the first one's band reaches the top on the left only, the
        // second one's the bottom on the right only: the free corner is the upper right.
        let chart = LineChart {
            series: vec![("a".into(), vec![(0.0, 5.0), (10.0, 5.0)]), ("b".into(), vec![(0.0, 4.0), (10.0, 4.0)])],
            styles: vec![
                Style { band: vec![(0.0, 1.0, 10.0), (4.0, 4.5, 5.5), (10.0, 4.5, 5.5)], ..Style::default() },
                Style { band: vec![(0.0, 3.5, 4.5), (6.0, 3.5, 4.5), (10.0, 0.0, 4.5)], ..Style::default() },
            ],
            ..LineChart::default()
        };
        let kept = keep(&chart);
        let size = legend_box(["a", "b"].into_iter());
        let (corner, make) = legend_corner(&kept.samples(), (0.0, 10.0), (0.0, 10.0), false, size);
        assert_eq!((corner_name(&corner), make), ("upper right", false));
        // The lines alone would have left the upper left free: that is where the band is.
        let lines: Vec<(f64, f64)> = kept.lines.iter().flat_map(|(_, p, _)| p.iter().copied()).collect();
        let (corner, _) = legend_corner(&lines, (0.0, 10.0), (0.0, 10.0), false, size);
        assert_eq!(corner_name(&corner), "upper left");
    }

    #[test]
    fn a_limited_axis_and_a_log_axis_from_the_data() {
        // Room is made below, not above, when the top is at the limit.
        assert_eq!(headroom((0.0, 100.0), 0.5, false), (-100.0, 100.0));
        assert_eq!(headroom((0.0, 100.0), 0.5, true), (0.0, 200.0));
        // A narrow log range gets labelled ticks at every multiple, a wide one at 1, 2, 5.
        let (bold, light) = log_ticks(0.0003, 0.0012);
        assert_eq!((bold.len(), light.len()), (8, 8), "{bold:?}");
        assert!(bold.iter().all(|&v| (0.0003 * 0.999_999..=0.0012 * 1.000_001).contains(&v)), "{bold:?}");
        let (bold, _) = log_ticks(0.002, 0.9);
        let want = [0.002, 0.005, 0.01, 0.02, 0.05, 0.1, 0.2, 0.5];
        assert_eq!(bold.len(), want.len(), "{bold:?}");
        assert!(bold.iter().zip(want).all(|(a, b)| (a - b).abs() < 1e-12), "{bold:?}");
        // The log axis spans the means only, not bands reaching towards 0.
        let chart = LineChart {
            series: vec![("t".into(), vec![(1.0, 0.01), (2.0, 0.02)])],
            styles: vec![Style { band: vec![(1.0, 1e-9, 0.02), (2.0, 1e-9, 0.03)], ..Style::default() }],
            log_y: true,
            ..LineChart::default()
        };
        let b = bounds(keep(&chart).extent(true).into_iter()).expect("points");
        assert!((b.2 - 0.01).abs() < 1e-12 && (b.3 - 0.02).abs() < 1e-12, "{b:?}");
    }

    #[test]
    fn markers_of_different_sets_at_one_place_are_spread() {
        let sets: Vec<Xyz> = vec![
            vec![(10.0, 100.0, 0.0), (4.0, 79.4, 0.0)],
            vec![(10.0, 100.0, 0.0), (4.0, 85.5, 0.0)],
            vec![(10.0, 99.9, 0.0)],
        ];
        let off = spread(&sets, 20.0, |y| y);
        assert_eq!(off, vec![vec![-12, 0], vec![0, 0], vec![12]]);
        // One set's own repeated point is not spread.
        assert_eq!(spread(&[vec![(1.0, 1.0, 0.0), (1.0, 1.0, 0.0)]], 1.0, |y| y), vec![vec![0, 0]]);
    }

    #[test]
    fn log_ticks_are_short() {
        let t = |v: f64| log_tick(&v);
        assert_eq!(
            (t(9.999999999e-5), t(1e-6), t(0.001), t(10.0), t(1234.6)),
            ("0.0001".to_string(), "0.000001".to_string(), "0.001".to_string(), "10".to_string(), "1235".to_string())
        );
    }
}
