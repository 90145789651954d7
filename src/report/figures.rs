//! Line charts with plotters, as SVG and PNG. Text needs a TrueType font: `RIDEMATCH_FONT`, else
//! DejaVu Sans or Liberation Sans from the usual system paths (Debian: `fonts-dejavu-core`).

use crate::Error;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// A chart: named series of `(x, y)` points drawn as lines, with optional per-series styles (colour,
/// dash, a shaded band such as a 95 % confidence band) and point sets drawn as markers only (with
/// optional error bars). The legend goes into the corner of the plot with the fewest points.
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
    /// Every drawn coordinate (lines, band edges, error-bar ends).
    fn extent(&self, log_y: bool) -> Vec<(f64, f64)> {
        let lines = self.lines.iter().flat_map(|(_, p, st)| {
            p.iter().copied().chain(
                st.band.iter().flat_map(|&(x, lo, hi)| [(x, lo), (x, hi)]).filter(move |&(_, y)| !log_y || y > 0.0),
            )
        });
        let points = self.points.iter().flat_map(|(_, p)| p.iter().flat_map(|&(x, y, h)| [(x, y - h), (x, y + h)]));
        lines.chain(points).collect()
    }

    /// Points along every line (segments sampled) and every marker, to place the legend.
    fn samples(&self) -> Vec<(f64, f64)> {
        let mut out = Vec::new();
        for (_, p, _) in &self.lines {
            for w in p.windows(2) {
                out.extend((0..8).map(|k| {
                    let t = f64::from(k) / 8.0;
                    (w[0].0 + t * (w[1].0 - w[0].0), w[0].1 + t * (w[1].1 - w[0].1))
                }));
            }
            out.extend(p.last().copied());
        }
        out.extend(self.points.iter().flat_map(|(_, p)| p.iter().map(|&(x, y, _)| (x, y))));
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

/// The share of the plot's height a legend of `rows` entries takes (about 5 % each).
fn legend_share(rows: usize) -> f64 {
    (0.05 * rows as f64 + 0.03).min(0.6)
}

/// Where the legend goes and whether the y range needs room for it: the first corner (upper left,
/// upper right, lower right, lower left) whose legend-sized box (a third of the width, `share` of the
/// height) holds none of `samples`; else the upper corner holding fewer, with room made above the data.
fn legend_corner(
    samples: &[(f64, f64)],
    xr: (f64, f64),
    yr: (f64, f64),
    log_y: bool,
    share: f64,
) -> (SeriesLabelPosition, bool) {
    let scale = |y: f64| if log_y { y.max(f64::MIN_POSITIVE).ln() } else { y };
    let (ylo, yhi) = (scale(yr.0), scale(yr.1));
    let norm = |&(x, y): &(f64, f64)| ((x - xr.0) / (xr.1 - xr.0), (scale(y) - ylo) / (yhi - ylo));
    let count = |right: bool, upper: bool| {
        let w = 0.36;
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

/// The y range `(lo, hi)` (log values on a log axis) raised so that the top `share` of the plot is
/// free for the legend.
fn headroom((lo, hi): (f64, f64), share: f64) -> (f64, f64) {
    (lo, hi + share / (1.0 - share) * (hi - lo))
}

fn draw<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, c: &LineChart) -> Result<(), String> {
    let kept = keep(c);
    let (x0, x1, y0, y1) = bounds(kept.extent(c.log_y).into_iter()).unwrap_or((0.0, 1.0, 0.0, 1.0));
    let pad = |a: f64, b: f64| if b > a { 0.05 * (b - a) } else { 0.5_f64.max(a.abs() * 0.1) };
    let (xr, yr) = ((x0 - pad(x0, x1))..(x1 + pad(x0, x1)), (y0 - pad(y0, y1))..(y1 + pad(y0, y1)));
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let mut builder = ChartBuilder::on(&root);
    builder.caption(&c.title, ("sans-serif", 22)).margin(12).x_label_area_size(45).y_label_area_size(70);
    let samples = kept.samples();
    let share = legend_share(kept.lines.len() + kept.points.len());
    let room = |(lo, hi): (f64, f64), make: bool| if make { headroom((lo, hi), share) } else { (lo, hi) };
    if c.log_y {
        let yr = (y0 / 1.5, y1 * 1.5);
        let (corner, make) = legend_corner(&samples, (xr.start, xr.end), yr, true, share);
        let (lo, hi) = room((yr.0.ln(), yr.1.ln()), make);
        let mut chart = builder.build_cartesian_2d(xr, (lo.exp()..hi.exp()).log_scale()).map_err(|e| e.to_string())?;
        mesh(&mut chart, c)?;
        plot(&mut chart, &kept, c.markers, corner, lo.exp())?;
    } else {
        let (corner, make) = legend_corner(&samples, (xr.start, xr.end), (yr.start, yr.end), false, share);
        let (lo, hi) = room((yr.start, yr.end), make);
        let mut chart = builder.build_cartesian_2d(xr, lo..hi).map_err(|e| e.to_string())?;
        mesh(&mut chart, c)?;
        plot(&mut chart, &kept, c.markers, corner, lo)?;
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

fn plot<'a, DB: DrawingBackend + 'a, Y>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<plotters::coord::types::RangedCoordf64, Y>>,
    kept: &Kept<'_>,
    markers: bool,
    corner: SeriesLabelPosition,
    y_floor: f64,
) -> Result<(), String>
where
    Y: plotters::coord::ranged1d::Ranged<ValueType = f64>,
{
    let color_of = |st: &Style| color(st.color.unwrap_or(0));
    for (_, _, st) in &kept.lines {
        if st.band.len() >= 2 {
            let upper = st.band.iter().map(|&(x, _, hi)| (x, hi));
            let lower = st.band.iter().rev().map(|&(x, lo, _)| (x, lo.max(y_floor)));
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
        if markers {
            chart.draw_series(points.iter().map(|&p| Circle::new(p, 3, color.filled()))).map_err(|e| e.to_string())?;
        }
    }
    for (set, points) in &kept.points {
        let color = color(set.color);
        let bar = color.stroke_width(1);
        let bars: Vec<&(f64, f64, f64)> = points.iter().filter(|&&(_, _, h)| h > 0.0).collect();
        chart
            .draw_series(bars.iter().map(|&&(x, y, h)| PathElement::new(vec![(x, y - h), (x, y + h)], bar)))
            .map_err(|e| e.to_string())?;
        for sign in [-1.0, 1.0] {
            chart
                .draw_series(bars.iter().map(|&&(x, y, h)| {
                    EmptyElement::at((x, y + sign * h)) + PathElement::new(vec![(-5, 0), (5, 0)], bar)
                }))
                .map_err(|e| e.to_string())?;
        }
        let at = points.iter().map(|&(x, y, _)| (x, y));
        let name = set.name.as_str();
        let fill = color.filled();
        let marker = set.marker;
        let drawn = match marker {
            Marker::Circle => chart.draw_series(at.map(|p| Circle::new(p, 4, fill))),
            Marker::Square => {
                chart.draw_series(at.map(|p| EmptyElement::at(p) + Rectangle::new([(-4, -4), (4, 4)], fill)))
            }
            Marker::Triangle => chart.draw_series(at.map(|p| TriangleMarker::new(p, 6, fill))),
            Marker::Cross => chart.draw_series(at.map(|p| Cross::new(p, 6, color.stroke_width(3)))),
        };
        drawn.map_err(|e| e.to_string())?.label(name).legend(move |(x, y)| match marker {
            Marker::Circle => Circle::new((x + 10, y), 4, fill).into_dyn(),
            Marker::Square => Rectangle::new([(x + 6, y - 4), (x + 14, y + 4)], fill).into_dyn(),
            Marker::Triangle => TriangleMarker::new((x + 10, y), 6, fill).into_dyn(),
            Marker::Cross => Cross::new((x + 10, y), 6, color.stroke_width(3)).into_dyn(),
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
    use super::log_tick;

    #[test]
    fn log_ticks_are_short() {
        let t = |v: f64| log_tick(&v);
        assert_eq!(
            (t(9.999999999e-5), t(1e-6), t(0.001), t(10.0), t(1234.6)),
            ("0.0001".to_string(), "0.000001".to_string(), "0.001".to_string(), "10".to_string(), "1235".to_string())
        );
    }
}
