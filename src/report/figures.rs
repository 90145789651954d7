//! Line charts with plotters, as SVG and PNG. Text needs a TrueType font: `RIDEMATCH_FONT`, else
//! DejaVu Sans or Liberation Sans from the usual system paths (Debian: `fonts-dejavu-core`).

use crate::Error;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// A chart: named series of `(x, y)` points.
#[derive(Clone, Debug, PartialEq)]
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

fn bounds(points: impl Iterator<Item = (f64, f64)>) -> Option<(f64, f64, f64, f64)> {
    points.fold(None, |b, (x, y)| {
        Some(match b {
            None => (x, x, y, y),
            Some((x0, x1, y0, y1)) => (x0.min(x), x1.max(x), y0.min(y), y1.max(y)),
        })
    })
}

fn draw<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, c: &LineChart) -> Result<(), String> {
    let keep = |&(x, y): &(f64, f64)| x.is_finite() && y.is_finite() && (!c.log_y || y > 0.0);
    let series: Vec<(&String, Vec<(f64, f64)>)> =
        c.series.iter().map(|(n, p)| (n, p.iter().copied().filter(keep).collect())).collect();
    let (x0, x1, y0, y1) = bounds(series.iter().flat_map(|(_, p)| p.iter().copied())).unwrap_or((0.0, 1.0, 0.0, 1.0));
    let pad = |a: f64, b: f64| if b > a { 0.05 * (b - a) } else { 0.5_f64.max(a.abs() * 0.1) };
    let (xr, yr) = ((x0 - pad(x0, x1))..(x1 + pad(x0, x1)), (y0 - pad(y0, y1))..(y1 + pad(y0, y1)));
    root.fill(&WHITE).map_err(|e| e.to_string())?;
    let mut builder = ChartBuilder::on(&root);
    builder.caption(&c.title, ("sans-serif", 22)).margin(12).x_label_area_size(45).y_label_area_size(70);
    if c.log_y {
        let yr = (y0 / 1.5)..(y1 * 1.5);
        let mut chart = builder.build_cartesian_2d(xr, yr.log_scale()).map_err(|e| e.to_string())?;
        chart.configure_mesh().x_desc(&c.x_label).y_desc(&c.y_label).draw().map_err(|e| e.to_string())?;
        plot(&mut chart, &series, c.markers)?;
    } else {
        let mut chart = builder.build_cartesian_2d(xr, yr).map_err(|e| e.to_string())?;
        chart.configure_mesh().x_desc(&c.x_label).y_desc(&c.y_label).draw().map_err(|e| e.to_string())?;
        plot(&mut chart, &series, c.markers)?;
    }
    root.present().map_err(|e| e.to_string())
}

fn plot<'a, DB: DrawingBackend + 'a, Y>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<plotters::coord::types::RangedCoordf64, Y>>,
    series: &[(&String, Vec<(f64, f64)>)],
    markers: bool,
) -> Result<(), String>
where
    Y: plotters::coord::ranged1d::Ranged<ValueType = f64>,
{
    for (i, (name, points)) in series.iter().enumerate() {
        let color = Palette99::pick(i).to_rgba();
        chart
            .draw_series(LineSeries::new(points.iter().copied(), color.stroke_width(2)))
            .map_err(|e| e.to_string())?
            .label(name.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(2)));
        if markers {
            chart.draw_series(points.iter().map(|&p| Circle::new(p, 3, color.filled()))).map_err(|e| e.to_string())?;
        }
    }
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(|e| e.to_string())
}
