//! Small SVG plotting helpers over `plotters`, for the paper's figures.
//!
//! Three chart builders and a multi-panel figure, all by value (`builder.method(..)` returns
//! the builder), with no plotters types in the API:
//!
//! * [`LinePlot`] — lines ([`LinePlot::series`]), staircases ([`LinePlot::step_series`], e.g. a
//!   set-point held between heel strikes), markers ([`LinePlot::points`], e.g. contact instants),
//!   a shaded band around the last series ([`LinePlot::band`], e.g. a confidence interval),
//!   reference lines ([`LinePlot::hline`], [`LinePlot::vline`]). Non-finite values (NaN) break a
//!   line, so one series can hold several segments (e.g. the steps between impacts).
//!   Per-series modifiers act on the series added last: [`LinePlot::style`] (solid, dashed,
//!   dotted), [`LinePlot::colour`], [`LinePlot::width`]; colours otherwise follow a fixed palette.
//! * [`HeatMap`] — values on a rectilinear grid (e.g. a stability region coloured by the largest
//!   Floquet modulus), missing cells blank, a colour bar, labelled markers.
//! * [`Figure`] — panels in a rows × columns grid saved as one SVG.
//!
//! ```no_run
//! use biped_cli::plot::{Figure, LinePlot, LineStyle, Marker};
//! # fn main() -> Result<(), biped_cli::plot::PlotError> {
//! let trials: Vec<f64> = (1..=20).map(f64::from).collect();
//! let (mean, lo, hi) = (vec![0.0; 20], vec![-1.0; 20], vec![1.0; 20]);
//! let fig8 = LinePlot::new("Fig. 8: 36 mm step-down", "trial", "performance P")
//!     .series("mean of 20 experiments", &trials, &mean)
//!     .band(&lo, &hi)
//!     .hline(0.0);
//! fig8.save_svg("out/fig8.svg")?;
//! let (t, phi_d) = (vec![0.0, 2.0, 4.0], vec![0.5, 0.9, 0.5]);
//! let fig12 = LinePlot::new("Fig. 12: set-point", "t [s]", "φ_d [rad]")
//!     .step_series("φ_d + φ_act", &t, &phi_d)
//!     .points("heel strikes", &t, &phi_d, Marker::Asterisk)
//!     .style(LineStyle::Dashed);
//! Figure::grid(1, 2).panel(fig8).panel(fig12).save_svg("out/fig8_12.svg")?;
//! # Ok(()) }
//! ```
//!
//! Text is written as SVG `<text>` (sans-serif), so Greek letters and subscripts render in
//! any browser; no font files are needed.

use plotters::coord::types::RangedCoordf64;
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use thiserror::Error;

/// Why a plot could not be made.
#[derive(Debug, Error)]
pub enum PlotError {
    /// The data given to a builder were inconsistent (e.g. lengths differ).
    #[error("bad plot data: {0}")]
    Data(String),
    /// plotters failed while drawing.
    #[error("drawing failed: {0}")]
    Draw(String),
    /// The SVG file could not be written.
    #[error("cannot write `{}`: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
}

/// Result of the plotting functions.
pub type PlotResult<T> = Result<T, PlotError>;

/// An sRGB colour.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Colour(pub u8, pub u8, pub u8);

impl Colour {
    /// Black.
    pub const BLACK: Self = Self(0, 0, 0);
    /// Mid grey (reference lines).
    pub const GREY: Self = Self(128, 128, 128);
    /// Light grey (missing heat-map cells).
    pub const LIGHT_GREY: Self = Self(235, 235, 235);
    /// Red (highlights).
    pub const RED: Self = Self(214, 39, 40);

    /// The `i`-th colour of the series palette (Tableau 10, repeating).
    pub fn palette(i: usize) -> Self {
        const P: [Colour; 10] = [
            Colour(31, 119, 180),
            Colour(255, 127, 14),
            Colour(44, 160, 44),
            Colour(214, 39, 40),
            Colour(148, 103, 189),
            Colour(140, 86, 75),
            Colour(227, 119, 194),
            Colour(127, 127, 127),
            Colour(188, 189, 34),
            Colour(23, 190, 207),
        ];
        P[i % P.len()]
    }

    /// A perceptually ordered colour (viridis) for `t` in [0, 1] (clamped).
    pub fn viridis(t: f64) -> Self {
        const STOPS: [(f64, [f64; 3]); 5] = [
            (0.0, [68.0, 1.0, 84.0]),
            (0.25, [59.0, 82.0, 139.0]),
            (0.5, [33.0, 145.0, 140.0]),
            (0.75, [94.0, 201.0, 98.0]),
            (1.0, [253.0, 231.0, 37.0]),
        ];
        let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
        let i = STOPS.iter().rposition(|(s, _)| *s <= t).unwrap_or(0).min(STOPS.len() - 2);
        let (t0, a) = STOPS[i];
        let (t1, b) = STOPS[i + 1];
        let f = (t - t0) / (t1 - t0);
        let mix = |k: usize| (a[k] + f * (b[k] - a[k])).round().clamp(0.0, 255.0) as u8;
        Self(mix(0), mix(1), mix(2))
    }

    fn rgb(self) -> RGBColor {
        RGBColor(self.0, self.1, self.2)
    }
}

/// How a line is drawn.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LineStyle {
    /// Continuous.
    #[default]
    Solid,
    /// Long dashes.
    Dashed,
    /// Short dashes (dots).
    Dotted,
}

/// A point marker.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Marker {
    /// Open circle (the paper's contact instants).
    #[default]
    Circle,
    /// Filled circle.
    Dot,
    /// Diagonal cross.
    Cross,
    /// Six-armed asterisk (the paper's `*` markers).
    Asterisk,
    /// Open square.
    Square,
}

/// Where the legend goes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LegendPosition {
    /// Top right inside the plot.
    #[default]
    UpperRight,
    /// Top left inside the plot.
    UpperLeft,
    /// Bottom right inside the plot.
    LowerRight,
    /// Bottom left inside the plot.
    LowerLeft,
    /// No legend.
    Hidden,
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    Line,
    Step,
    Points(Marker),
}

#[derive(Debug, Clone, PartialEq)]
struct Series {
    name: String,
    kind: Kind,
    points: Vec<(f64, f64)>,
    band: Option<Vec<(f64, f64, f64)>>,
    style: LineStyle,
    colour: Colour,
    width: u32,
}

/// A 2-D chart of lines, staircases, markers and bands (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct LinePlot {
    title: String,
    x_label: String,
    y_label: String,
    series: Vec<Series>,
    hlines: Vec<f64>,
    vlines: Vec<f64>,
    x_range: Option<(f64, f64)>,
    y_range: Option<(f64, f64)>,
    size: (u32, u32),
    legend: LegendPosition,
    errors: Vec<String>,
}

fn zip(name: &str, xs: &[f64], ys: &[f64], errors: &mut Vec<String>) -> Vec<(f64, f64)> {
    if xs.len() != ys.len() {
        errors.push(format!("series `{name}`: {} x values but {} y values", xs.len(), ys.len()));
    }
    xs.iter().copied().zip(ys.iter().copied()).collect()
}

impl LinePlot {
    /// An empty chart with a title and axis labels (640 × 480 px).
    pub fn new(title: impl Into<String>, x_label: impl Into<String>, y_label: impl Into<String>) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            series: Vec::new(),
            hlines: Vec::new(),
            vlines: Vec::new(),
            x_range: None,
            y_range: None,
            size: (640, 480),
            legend: LegendPosition::default(),
            errors: Vec::new(),
        }
    }

    fn push(mut self, name: &str, kind: Kind, xs: &[f64], ys: &[f64]) -> Self {
        let points = zip(name, xs, ys, &mut self.errors);
        let colour = Colour::palette(self.series.len());
        self.series.push(Series {
            name: name.to_string(),
            kind,
            points,
            band: None,
            style: LineStyle::Solid,
            colour,
            width: 2,
        });
        self
    }

    /// Adds a line through the points (`xs[i]`, `ys[i]`); NaN values break it. An empty name has no legend entry.
    pub fn series(self, name: &str, xs: &[f64], ys: &[f64]) -> Self {
        self.push(name, Kind::Line, xs, ys)
    }

    /// Adds a staircase: `ys[i]` holds from `xs[i]` until `xs[i + 1]` (the last value is drawn as a
    /// point).
    pub fn step_series(self, name: &str, xs: &[f64], ys: &[f64]) -> Self {
        self.push(name, Kind::Step, xs, ys)
    }

    /// Adds markers at (`xs[i]`, `ys[i]`).
    pub fn points(self, name: &str, xs: &[f64], ys: &[f64], marker: Marker) -> Self {
        self.push(name, Kind::Points(marker), xs, ys)
    }

    /// Shades the band between `lo` and `hi` (one value per x of the last series) in its colour.
    pub fn band(mut self, lo: &[f64], hi: &[f64]) -> Self {
        let Some(s) = self.series.last_mut() else {
            self.errors.push("band() needs a series first".into());
            return self;
        };
        if lo.len() != s.points.len() || hi.len() != s.points.len() {
            self.errors.push(format!(
                "band of `{}`: {} lower and {} upper values for {} points",
                s.name,
                lo.len(),
                hi.len(),
                s.points.len()
            ));
        }
        s.band = Some(s.points.iter().zip(lo.iter().zip(hi)).map(|((x, _), (l, h))| (*x, *l, *h)).collect());
        self
    }

    /// Sets the line style of the last series.
    pub fn style(mut self, style: LineStyle) -> Self {
        if let Some(s) = self.series.last_mut() {
            s.style = style;
        }
        self
    }

    /// Sets the colour of the last series.
    pub fn colour(mut self, colour: Colour) -> Self {
        if let Some(s) = self.series.last_mut() {
            s.colour = colour;
        }
        self
    }

    /// Sets the line width (px) of the last series.
    pub fn width(mut self, px: u32) -> Self {
        if let Some(s) = self.series.last_mut() {
            s.width = px.max(1);
        }
        self
    }

    /// Adds a horizontal reference line (grey, dashed) at `y`.
    pub fn hline(mut self, y: f64) -> Self {
        self.hlines.push(y);
        self
    }

    /// Adds a vertical reference line (grey, dashed) at `x`.
    pub fn vline(mut self, x: f64) -> Self {
        self.vlines.push(x);
        self
    }

    /// Fixes the x axis range (otherwise it fits the data with a 4 % margin).
    pub fn x_range(mut self, lo: f64, hi: f64) -> Self {
        self.x_range = Some((lo, hi));
        self
    }

    /// Fixes the y axis range (otherwise it fits the data with a 4 % margin).
    pub fn y_range(mut self, lo: f64, hi: f64) -> Self {
        self.y_range = Some((lo, hi));
        self
    }

    /// Sets the size in pixels when saved alone (default 640 × 480).
    pub fn size(mut self, width: u32, height: u32) -> Self {
        self.size = (width.max(100), height.max(100));
        self
    }

    /// Places (or hides) the legend.
    pub fn legend(mut self, position: LegendPosition) -> Self {
        self.legend = position;
        self
    }

    /// The chart as an SVG document.
    pub fn to_svg_string(&self) -> PlotResult<String> {
        render_svg(self.size, |area| self.draw_on(area))
    }

    /// Writes the chart as an SVG file (creating its directory).
    pub fn save_svg(&self, path: impl AsRef<Path>) -> PlotResult<()> {
        write_svg(path.as_ref(), &self.to_svg_string()?)
    }

    fn ranges(&self) -> ((f64, f64), (f64, f64)) {
        let mut xs = Vec::new();
        let mut ys = Vec::new();
        for s in &self.series {
            for (x, y) in &s.points {
                xs.push(*x);
                ys.push(*y);
            }
            for (x, l, h) in s.band.iter().flatten() {
                xs.push(*x);
                ys.push(*l);
                ys.push(*h);
            }
        }
        ys.extend(&self.hlines);
        xs.extend(&self.vlines);
        (self.x_range.unwrap_or_else(|| fit(&xs)), self.y_range.unwrap_or_else(|| fit(&ys)))
    }

    /// Draws the chart into a plotters drawing area (used by [`Figure`]).
    pub fn draw_on<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> PlotResult<()> {
        if let Some(e) = self.errors.first() {
            return Err(PlotError::Data(e.clone()));
        }
        let ((x0, x1), (y0, y1)) = self.ranges();
        let mut chart = titled_chart(area, &self.title, (x0, x1), (y0, y1))?;
        let (fx, fy) = (tick_formatter(x0, x1), tick_formatter(y0, y1));
        chart
            .configure_mesh()
            .x_desc(self.x_label.as_str())
            .y_desc(self.y_label.as_str())
            .x_label_formatter(&fx)
            .y_label_formatter(&fy)
            .light_line_style(TRANSPARENT)
            .bold_line_style(RGBColor(225, 225, 225))
            .label_style(("sans-serif", 12))
            .axis_desc_style(("sans-serif", 14))
            .draw()
            .map_err(draw_err)?;
        for s in &self.series {
            if let Some(band) = &s.band {
                for seg in split_finite(band.iter().map(|(x, l, h)| ((*x, *l), *h))) {
                    let mut poly: Vec<(f64, f64)> = seg.iter().map(|(p, _)| *p).collect();
                    poly.extend(seg.iter().rev().map(|((x, _), h)| (*x, *h)));
                    chart
                        .draw_series(std::iter::once(Polygon::new(poly, s.colour.rgb().mix(0.2).filled())))
                        .map_err(draw_err)?;
                }
            }
        }
        let grey = ShapeStyle { color: Colour::GREY.rgb().to_rgba(), filled: false, stroke_width: 1 };
        for y in &self.hlines {
            chart.draw_series(DashedLineSeries::new(vec![(x0, *y), (x1, *y)], 6, 4, grey)).map_err(draw_err)?;
        }
        for x in &self.vlines {
            chart.draw_series(DashedLineSeries::new(vec![(*x, y0), (*x, y1)], 6, 4, grey)).map_err(draw_err)?;
        }
        let mut labelled = false;
        for s in &self.series {
            labelled |= !s.name.is_empty();
            draw_series(&mut chart, s)?;
        }
        if labelled && self.legend != LegendPosition::Hidden {
            let pos = match self.legend {
                LegendPosition::UpperLeft => SeriesLabelPosition::UpperLeft,
                LegendPosition::LowerRight => SeriesLabelPosition::LowerRight,
                LegendPosition::LowerLeft => SeriesLabelPosition::LowerLeft,
                _ => SeriesLabelPosition::UpperRight,
            };
            chart
                .configure_series_labels()
                .position(pos)
                .background_style(WHITE.mix(0.85))
                .border_style(RGBColor(180, 180, 180))
                .label_font(("sans-serif", 12))
                .draw()
                .map_err(draw_err)?;
        }
        Ok(())
    }
}

type Chart2d<'a, DB> =
    ChartContext<'a, DB, Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>>;

fn draw_series<DB: DrawingBackend>(chart: &mut Chart2d<'_, DB>, s: &Series) -> PlotResult<()> {
    let style = ShapeStyle { color: s.colour.rgb().to_rgba(), filled: false, stroke_width: s.width };
    let legend_line = move |(x, y): (i32, i32)| PathElement::new(vec![(x, y), (x + 22, y)], style);
    match s.kind {
        Kind::Line | Kind::Step => {
            let pts = if s.kind == Kind::Step { staircase(&s.points) } else { s.points.clone() };
            for (i, seg) in split_finite(pts.iter().map(|p| (*p, ()))).into_iter().enumerate() {
                let seg: Vec<(f64, f64)> = seg.into_iter().map(|(p, ())| p).collect();
                let anno = match s.style {
                    LineStyle::Solid => chart.draw_series(LineSeries::new(seg, style)),
                    LineStyle::Dashed => chart.draw_series(DashedLineSeries::new(seg, 9, 5, style)),
                    LineStyle::Dotted => chart.draw_series(DashedLineSeries::new(seg, 2, 4, style)),
                }
                .map_err(draw_err)?;
                if i == 0 && !s.name.is_empty() {
                    anno.label(s.name.as_str()).legend(legend_line);
                }
            }
        }
        Kind::Points(marker) => {
            let pts: Vec<(f64, f64)> =
                s.points.iter().copied().filter(|(x, y)| x.is_finite() && y.is_finite()).collect();
            let thin = ShapeStyle { stroke_width: s.width.min(2), ..style };
            let anno = match marker {
                Marker::Circle => chart.draw_series(pts.iter().map(|p| Circle::new(*p, 4, thin))),
                Marker::Dot => chart.draw_series(pts.iter().map(|p| Circle::new(*p, 3, thin.filled()))),
                Marker::Cross => chart.draw_series(pts.iter().map(|p| Cross::new(*p, 4, thin))),
                Marker::Square => chart
                    .draw_series(pts.iter().map(|p| EmptyElement::at(*p) + Rectangle::new([(-4, -4), (4, 4)], thin))),
                Marker::Asterisk => chart.draw_series(pts.iter().map(|p| {
                    EmptyElement::at(*p)
                        + PathElement::new(vec![(-5, 0), (5, 0)], thin)
                        + PathElement::new(vec![(-3, -4), (3, 4)], thin)
                        + PathElement::new(vec![(-3, 4), (3, -4)], thin)
                })),
            }
            .map_err(draw_err)?;
            if !s.name.is_empty() {
                anno.label(s.name.as_str()).legend(move |(x, y)| Circle::new((x + 11, y), 4, thin));
            }
        }
    }
    Ok(())
}

/// Points of a staircase through `pts`: each value held until the next x.
fn staircase(pts: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(2 * pts.len());
    for (i, p) in pts.iter().enumerate() {
        if i > 0 {
            out.push((p.0, pts[i - 1].1));
        }
        out.push(*p);
    }
    out
}

/// Splits a sequence into runs of finite points (anything non-finite breaks a run).
fn split_finite<T: Copy>(items: impl Iterator<Item = ((f64, f64), T)>) -> Vec<Vec<((f64, f64), T)>> {
    let mut out = Vec::new();
    let mut cur: Vec<((f64, f64), T)> = Vec::new();
    for it in items {
        if it.0 .0.is_finite() && it.0 .1.is_finite() {
            cur.push(it);
        } else if !cur.is_empty() {
            out.push(std::mem::take(&mut cur));
        }
    }
    if !cur.is_empty() {
        out.push(cur);
    }
    out
}

/// Tick labels for an axis from `lo` to `hi`: enough decimals for ticks 1/20 of the span apart, no `-0`.
fn tick_formatter(lo: f64, hi: f64) -> impl Fn(&f64) -> String {
    let span = (hi - lo).abs();
    let decimals =
        if span > 0.0 && span.is_finite() { (-(span / 20.0).log10()).ceil().clamp(0.0, 8.0) as usize } else { 2 };
    move |v: &f64| {
        let s = format!("{v:.decimals$}");
        if s.trim_start_matches('-').chars().all(|c| c == '0' || c == '.') {
            "0".to_string()
        } else {
            s
        }
    }
}

/// A range covering the finite values with a 4 % margin (a unit range around a constant).
fn fit(values: &[f64]) -> (f64, f64) {
    let (lo, hi) = values
        .iter()
        .filter(|v| v.is_finite())
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(*v), hi.max(*v)));
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let span = hi - lo;
    if span <= 1e-12 * lo.abs().max(1.0) {
        let pad = (0.1 * lo.abs()).max(0.5);
        return (lo - pad, hi + pad);
    }
    (lo - 0.04 * span, hi + 0.04 * span)
}

/// Values on a rectilinear grid drawn as coloured cells (see the module docs).
#[derive(Debug, Clone, PartialEq)]
pub struct HeatMap {
    title: String,
    x_label: String,
    y_label: String,
    xs: Vec<f64>,
    ys: Vec<f64>,
    values: Vec<Option<f64>>,
    range: Option<(f64, f64)>,
    colour_label: String,
    missing: Colour,
    markers: Vec<(f64, f64, String)>,
    size: (u32, u32),
    errors: Vec<String>,
}

impl HeatMap {
    /// An empty map with a title and axis labels (640 × 480 px).
    pub fn new(title: impl Into<String>, x_label: impl Into<String>, y_label: impl Into<String>) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            xs: Vec::new(),
            ys: Vec::new(),
            values: Vec::new(),
            range: None,
            colour_label: String::new(),
            missing: Colour::LIGHT_GREY,
            markers: Vec::new(),
            size: (640, 480),
            errors: Vec::new(),
        }
    }

    /// The cells: ascending grid values `xs`, `ys`, and `values[i * ys.len() + j]` for
    /// (`xs[i]`, `ys[j]`) — x-major order; `None` (or NaN) cells are drawn in the missing colour.
    pub fn cells(mut self, xs: &[f64], ys: &[f64], values: &[Option<f64>]) -> Self {
        if values.len() != xs.len() * ys.len() {
            self.errors.push(format!("heat map: {} values for a {}×{} grid", values.len(), xs.len(), ys.len()));
        }
        if xs.is_empty() || ys.is_empty() {
            self.errors.push("heat map: empty grid".into());
        }
        self.xs = xs.to_vec();
        self.ys = ys.to_vec();
        self.values = values.to_vec();
        self
    }

    /// Fixes the colour scale (otherwise it spans the finite values).
    pub fn value_range(mut self, lo: f64, hi: f64) -> Self {
        self.range = Some((lo, hi));
        self
    }

    /// Shows a colour bar with this label.
    pub fn colour_bar(mut self, label: impl Into<String>) -> Self {
        self.colour_label = label.into();
        self
    }

    /// The colour of missing cells (default light grey).
    pub fn missing_colour(mut self, colour: Colour) -> Self {
        self.missing = colour;
        self
    }

    /// Marks (x, y) with a red asterisk and a label.
    pub fn marker(mut self, x: f64, y: f64, label: impl Into<String>) -> Self {
        self.markers.push((x, y, label.into()));
        self
    }

    /// Sets the size in pixels when saved alone (default 640 × 480).
    pub fn size(mut self, width: u32, height: u32) -> Self {
        self.size = (width.max(100), height.max(100));
        self
    }

    /// The map as an SVG document.
    pub fn to_svg_string(&self) -> PlotResult<String> {
        render_svg(self.size, |area| self.draw_on(area))
    }

    /// Writes the map as an SVG file (creating its directory).
    pub fn save_svg(&self, path: impl AsRef<Path>) -> PlotResult<()> {
        write_svg(path.as_ref(), &self.to_svg_string()?)
    }

    fn value_span(&self) -> (f64, f64) {
        let finite: Vec<f64> = self.values.iter().flatten().copied().filter(|v| v.is_finite()).collect();
        let (lo, hi) = self.range.unwrap_or_else(|| {
            finite.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| (lo.min(*v), hi.max(*v)))
        });
        if !(lo.is_finite() && hi.is_finite()) {
            (0.0, 1.0)
        } else if hi - lo <= 1e-12 {
            (lo - 0.5, hi + 0.5)
        } else {
            (lo, hi)
        }
    }

    /// Draws the map into a plotters drawing area (used by [`Figure`]).
    pub fn draw_on<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> PlotResult<()> {
        if let Some(e) = self.errors.first() {
            return Err(PlotError::Data(e.clone()));
        }
        let (vlo, vhi) = self.value_span();
        let (w, _) = area.dim_in_pixel();
        let bar_width = if self.colour_label.is_empty() { 0 } else { 78.min(w / 4) };
        let (main, bar) = area.split_horizontally(w - bar_width);
        let xe = edges(&self.xs);
        let ye = edges(&self.ys);
        let (x0, x1) = (xe[0], xe[xe.len() - 1]);
        let (y0, y1) = (ye[0], ye[ye.len() - 1]);
        let mut chart = titled_chart(&main, &self.title, (x0, x1), (y0, y1))?;
        let (fx, fy) = (tick_formatter(x0, x1), tick_formatter(y0, y1));
        chart
            .configure_mesh()
            .disable_mesh()
            .x_label_formatter(&fx)
            .y_label_formatter(&fy)
            .x_desc(self.x_label.as_str())
            .y_desc(self.y_label.as_str())
            .label_style(("sans-serif", 12))
            .axis_desc_style(("sans-serif", 14))
            .draw()
            .map_err(draw_err)?;
        let ny = self.ys.len();
        let cells = (0..self.xs.len()).flat_map(|i| (0..ny).map(move |j| (i, j))).map(|(i, j)| {
            let v = self.values.get(i * ny + j).copied().flatten().filter(|v| v.is_finite());
            let c = v.map_or(self.missing, |v| Colour::viridis((v - vlo) / (vhi - vlo)));
            Rectangle::new([(xe[i], ye[j]), (xe[i + 1], ye[j + 1])], c.rgb().filled())
        });
        chart.draw_series(cells).map_err(draw_err)?;
        let red = ShapeStyle { color: Colour::RED.rgb().to_rgba(), filled: false, stroke_width: 2 };
        for (x, y, label) in &self.markers {
            let text_style = ("sans-serif", 12).into_font().color(&BLACK);
            let el = EmptyElement::at((*x, *y))
                + PathElement::new(vec![(-7, 0), (7, 0)], red)
                + PathElement::new(vec![(-4, -6), (4, 6)], red)
                + PathElement::new(vec![(-4, 6), (4, -6)], red)
                + Text::new(label.clone(), (9, -14), text_style);
            chart.draw_series(std::iter::once(el)).map_err(draw_err)?;
        }
        if bar_width > 0 {
            let mut cb = ChartBuilder::on(&bar)
                .margin_top(44)
                .margin_bottom(54)
                .margin_right(6)
                .y_label_area_size(0)
                .set_label_area_size(LabelAreaPosition::Right, 52)
                .build_cartesian_2d(0.0..1.0, vlo..vhi)
                .map_err(draw_err)?;
            let fv = tick_formatter(vlo, vhi);
            cb.configure_mesh()
                .disable_mesh()
                .y_label_formatter(&fv)
                .disable_x_axis()
                .y_desc(self.colour_label.as_str())
                .label_style(("sans-serif", 11))
                .axis_desc_style(("sans-serif", 13))
                .draw()
                .map_err(draw_err)?;
            let n = 64;
            let step = (vhi - vlo) / f64::from(n);
            cb.draw_series((0..n).map(|k| {
                let a = vlo + step * f64::from(k);
                let c = Colour::viridis((f64::from(k) + 0.5) / f64::from(n));
                Rectangle::new([(0.0, a), (1.0, a + step)], c.rgb().filled())
            }))
            .map_err(draw_err)?;
        }
        Ok(())
    }
}

/// Cell edges around ascending grid values (midpoints; half a spacing beyond the ends).
fn edges(v: &[f64]) -> Vec<f64> {
    match v.len() {
        0 => vec![0.0, 1.0],
        1 => {
            let pad = (0.1 * v[0].abs()).max(0.5);
            vec![v[0] - pad, v[0] + pad]
        }
        n => {
            let mut e = Vec::with_capacity(n + 1);
            e.push(v[0] - 0.5 * (v[1] - v[0]));
            e.extend(v.windows(2).map(|w| 0.5 * (w[0] + w[1])));
            e.push(v[n - 1] + 0.5 * (v[n - 1] - v[n - 2]));
            e
        }
    }
}

/// One panel of a [`Figure`].
#[derive(Debug, Clone, PartialEq)]
pub enum Panel {
    /// A line chart.
    Line(LinePlot),
    /// A heat map.
    Heat(HeatMap),
}

impl From<LinePlot> for Panel {
    fn from(p: LinePlot) -> Self {
        Self::Line(p)
    }
}

impl From<HeatMap> for Panel {
    fn from(p: HeatMap) -> Self {
        Self::Heat(p)
    }
}

impl Panel {
    fn draw_on<DB: DrawingBackend>(&self, area: &DrawingArea<DB, Shift>) -> PlotResult<()> {
        match self {
            Self::Line(p) => p.draw_on(area),
            Self::Heat(p) => p.draw_on(area),
        }
    }
}

/// Panels in a grid, filled row by row, saved as one SVG.
#[derive(Debug, Clone, PartialEq)]
pub struct Figure {
    rows: usize,
    cols: usize,
    panels: Vec<Panel>,
    panel_size: (u32, u32),
    title: Option<String>,
}

impl Figure {
    /// A figure of `rows` × `cols` panels (each 560 × 420 px by default).
    pub fn grid(rows: usize, cols: usize) -> Self {
        Self { rows: rows.max(1), cols: cols.max(1), panels: Vec::new(), panel_size: (560, 420), title: None }
    }

    /// A title above all panels.
    pub fn title(mut self, title: impl Into<String>) -> Self {
        self.title = Some(title.into());
        self
    }

    /// The size of one panel, px.
    pub fn panel_size(mut self, width: u32, height: u32) -> Self {
        self.panel_size = (width.max(100), height.max(100));
        self
    }

    /// Adds the next panel (row by row).
    pub fn panel(mut self, panel: impl Into<Panel>) -> Self {
        self.panels.push(panel.into());
        self
    }

    /// The figure as an SVG document.
    pub fn to_svg_string(&self) -> PlotResult<String> {
        if self.panels.len() > self.rows * self.cols {
            return Err(PlotError::Data(format!(
                "{} panels do not fit a {}×{} figure",
                self.panels.len(),
                self.rows,
                self.cols
            )));
        }
        let title_h = if self.title.is_some() { 36 } else { 0 };
        let size = (self.panel_size.0 * self.cols as u32, self.panel_size.1 * self.rows as u32 + title_h);
        render_svg(size, |root| {
            let area = match &self.title {
                Some(t) => root.titled(t, ("sans-serif", 20)).map_err(draw_err)?,
                None => root.clone(),
            };
            for (panel, cell) in self.panels.iter().zip(area.split_evenly((self.rows, self.cols))) {
                panel.draw_on(&cell)?;
            }
            Ok(())
        })
    }

    /// Writes the figure as an SVG file (creating its directory).
    pub fn save_svg(&self, path: impl AsRef<Path>) -> PlotResult<()> {
        write_svg(path.as_ref(), &self.to_svg_string()?)
    }
}

/// A chart with the figures' title font, margins and label areas on `x` × `y`.
fn titled_chart<'a, DB: DrawingBackend>(
    area: &'a DrawingArea<DB, Shift>,
    title: &str,
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
) -> PlotResult<ChartContext<'a, DB, Cartesian2d<RangedCoordf64, RangedCoordf64>>> {
    ChartBuilder::on(area)
        .caption(title, ("sans-serif", 17))
        .margin(12)
        .x_label_area_size(42)
        .y_label_area_size(58)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(draw_err)
}

fn draw_err<E: std::fmt::Display>(e: E) -> PlotError {
    PlotError::Draw(e.to_string())
}

fn render_svg(
    size: (u32, u32),
    draw: impl FnOnce(&DrawingArea<SVGBackend<'_>, Shift>) -> PlotResult<()>,
) -> PlotResult<String> {
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        draw(&root)?;
        root.present().map_err(draw_err)?;
    }
    Ok(svg)
}

fn write_svg(path: &Path, svg: &str) -> PlotResult<()> {
    let io = |source| PlotError::Io { path: path.to_path_buf(), source };
    if let Some(parent) = path.parent().filter(|p| !p.as_os_str().is_empty()) {
        std::fs::create_dir_all(parent).map_err(io)?;
    }
    std::fs::write(path, svg).map_err(io)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn line_plot_with_band_steps_and_markers_renders() {
        let xs = [0.0, 1.0, 2.0, 3.0];
        let svg = LinePlot::new("t", "x", "y")
            .series("a", &xs, &[0.0, 1.0, f64::NAN, 2.0])
            .band(&[-1.0; 4], &[1.0; 4])
            .step_series("b", &xs, &[1.0, 0.0, 1.0, 0.0])
            .style(LineStyle::Dashed)
            .points("c", &xs, &xs, Marker::Asterisk)
            .hline(0.5)
            .to_svg_string()
            .unwrap();
        assert!(svg.starts_with("<svg") && svg.contains("polyline") && svg.contains("\na\n"));
    }

    #[test]
    fn mismatched_data_is_an_error_not_a_panic() {
        let e = LinePlot::new("t", "x", "y").series("a", &[1.0, 2.0], &[1.0]).to_svg_string().unwrap_err();
        assert!(matches!(e, PlotError::Data(_)));
        let e = HeatMap::new("t", "x", "y").cells(&[1.0], &[1.0, 2.0], &[None]).to_svg_string().unwrap_err();
        assert!(matches!(e, PlotError::Data(_)));
    }

    #[test]
    fn heat_map_and_figure_render() {
        let h = HeatMap::new("h", "kp", "kd")
            .cells(&[1.0, 2.0], &[0.1, 0.2, 0.3], &[Some(0.1), None, Some(0.5), Some(0.9), Some(f64::NAN), None])
            .colour_bar("max |λ|")
            .marker(1.0, 0.2, "default");
        let svg = Figure::grid(1, 2).title("fig").panel(h).panel(LinePlot::new("l", "x", "y")).to_svg_string().unwrap();
        assert!(svg.contains("default") && svg.contains("max |λ|"));
    }

    #[test]
    fn helpers() {
        assert_eq!(staircase(&[(0.0, 1.0), (1.0, 2.0)]), vec![(0.0, 1.0), (1.0, 1.0), (1.0, 2.0)]);
        assert_eq!(edges(&[1.0, 2.0, 4.0]), vec![0.5, 1.5, 3.0, 5.0]);
        assert_eq!(Colour::viridis(0.0), Colour(68, 1, 84));
        let f = tick_formatter(-0.5, 0.5);
        assert_eq!((f(&-1e-17), f(&0.25), f(&-0.3)), ("0".to_string(), "0.25".to_string(), "-0.30".to_string()));
        assert_eq!(Colour::viridis(1.0), Colour(253, 231, 37));
        let (lo, hi) = fit(&[1.0, 1.0]);
        assert!(lo < 1.0 && hi > 1.0);
    }
}
