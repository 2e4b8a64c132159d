//! Minimal line and scatter plots to PNG with plotters, using a font shipped with the
//! examples (no system font libraries needed).

use plotters::coord::ranged1d::{AsRangedCoord, ValueFormatter};
use plotters::prelude::*;
use std::error::Error;
use std::path::Path;
use std::sync::Once;

static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

fn register_font() {
    REGISTER.call_once(|| {
        plotters::style::register_font("sans-serif", FontStyle::Normal, FONT)
            .map_err(|_| "invalid font")
            .expect("the shipped font is valid");
    });
}

/// A short tick label for a log axis: 3 significant digits, trailing zeros dropped,
/// scientific notation outside 1e-2 ..= 1e4.
pub fn log_tick_label(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return format!("{v}");
    }
    let a = v.abs();
    if (1e-2..1e4).contains(&a) {
        let decimals = (2 - a.log10().floor() as i32).max(0) as usize;
        let s = format!("{v:.decimals$}");
        if s.contains('.') {
            s.trim_end_matches('0').trim_end_matches('.').to_string()
        } else {
            s
        }
    } else {
        let s = format!("{v:.2e}");
        let (mantissa, exponent) = s.split_once('e').unwrap_or((&s, "0"));
        let mantissa = if mantissa.contains('.') {
            mantissa.trim_end_matches('0').trim_end_matches('.')
        } else {
            mantissa
        };
        format!("{mantissa}e{exponent}")
    }
}

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Mark {
    /// A polyline.
    Line,
    /// Circles at the points.
    Points,
    /// Both.
    LinePoints,
    /// A dashed polyline (for fits and references).
    Dashed,
    /// Open triangles at the points (a second point type).
    Triangles,
    /// Crosses at the points (a third point type).
    Crosses,
}

/// Where the legend box sits inside the plotting area.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Legend {
    /// Top right corner (the default).
    #[default]
    UpperRight,
    /// Top left corner.
    UpperLeft,
    /// Bottom right corner.
    LowerRight,
    /// Bottom left corner.
    LowerLeft,
}

/// One labelled data series.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// `(x, y)` points.
    pub points: Vec<(f64, f64)>,
    /// How it is drawn.
    pub mark: Mark,
    /// Colour `(r, g, b)`; `None` picks the palette colour of the series' index.
    pub color: Option<(u8, u8, u8)>,
}

impl Series {
    /// A series from a label, points and mark.
    pub fn new(label: impl Into<String>, points: Vec<(f64, f64)>, mark: Mark) -> Self {
        Self {
            label: label.into(),
            points,
            mark,
            color: None,
        }
    }

    /// Draws the series in the colour `(r, g, b)` (e.g. a fit in the colour of its data).
    pub fn with_color(mut self, color: (u8, u8, u8)) -> Self {
        self.color = Some(color);
        self
    }
}

/// A 2D plot: title, axis labels, log axes, series.
#[derive(Debug, Clone)]
pub struct Plot {
    /// Title at the top.
    pub title: String,
    /// Label of the x axis (with units).
    pub x_label: String,
    /// Label of the y axis (with units).
    pub y_label: String,
    /// Logarithmic x axis.
    pub log_x: bool,
    /// Logarithmic y axis.
    pub log_y: bool,
    /// The data.
    pub series: Vec<Series>,
    /// Optional fixed x range.
    pub x_range: Option<(f64, f64)>,
    /// Optional fixed y range.
    pub y_range: Option<(f64, f64)>,
    /// Where the legend goes.
    pub legend: Legend,
}

impl Plot {
    /// An empty plot with linear axes.
    pub fn new(
        title: impl Into<String>,
        x_label: impl Into<String>,
        y_label: impl Into<String>,
    ) -> Self {
        Self {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            log_x: false,
            log_y: false,
            series: Vec::new(),
            x_range: None,
            y_range: None,
            legend: Legend::UpperRight,
        }
    }

    /// Moves the legend.
    pub fn legend_at(mut self, legend: Legend) -> Self {
        self.legend = legend;
        self
    }

    /// Sets both log flags.
    pub fn log_log(mut self) -> Self {
        self.log_x = true;
        self.log_y = true;
        self
    }

    /// Logarithmic x axis only.
    pub fn log_x_only(mut self) -> Self {
        self.log_x = true;
        self
    }

    /// Adds a series.
    pub fn with(mut self, series: Series) -> Self {
        self.series.push(series);
        self
    }

    fn data_range(&self, pick: impl Fn(&(f64, f64)) -> f64, log: bool) -> (f64, f64) {
        let values = self
            .series
            .iter()
            .flat_map(|s| s.points.iter().map(&pick))
            .filter(|v| v.is_finite() && (!log || *v > 0.0));
        let (lo, hi) = values.fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        });
        if !lo.is_finite() {
            return if log { (0.1, 10.0) } else { (0.0, 1.0) };
        }
        if log {
            let (lo, hi) = if lo == hi {
                (lo / 2.0, hi * 2.0)
            } else {
                (lo, hi)
            };
            (lo / 1.25, hi * 1.25)
        } else {
            let pad = if hi > lo { 0.05 * (hi - lo) } else { 1.0 };
            (lo - pad, hi + pad)
        }
    }

    /// Renders the plot to a PNG file of `width` x `height` pixels.
    pub fn write_png(&self, path: &Path, width: u32, height: u32) -> Result<(), Box<dyn Error>> {
        register_font();
        let (x0, x1) = self
            .x_range
            .unwrap_or_else(|| self.data_range(|p| p.0, self.log_x));
        let (y0, y1) = self
            .y_range
            .unwrap_or_else(|| self.data_range(|p| p.1, self.log_y));
        match (self.log_x, self.log_y) {
            (false, false) => self.draw(path, width, height, x0..x1, y0..y1),
            (true, false) => self.draw(path, width, height, (x0..x1).log_scale(), y0..y1),
            (false, true) => self.draw(path, width, height, x0..x1, (y0..y1).log_scale()),
            (true, true) => self.draw(
                path,
                width,
                height,
                (x0..x1).log_scale(),
                (y0..y1).log_scale(),
            ),
        }
    }

    fn draw<X, Y>(
        &self,
        path: &Path,
        width: u32,
        height: u32,
        x: X,
        y: Y,
    ) -> Result<(), Box<dyn Error>>
    where
        X: AsRangedCoord<Value = f64>,
        Y: AsRangedCoord<Value = f64>,
        X::CoordDescType: ValueFormatter<f64>,
        Y::CoordDescType: ValueFormatter<f64>,
    {
        let root = BitMapBackend::new(path, (width, height)).into_drawing_area();
        root.fill(&WHITE)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(&self.title, ("sans-serif", 22))
            .margin(12)
            .x_label_area_size(48)
            .y_label_area_size(78)
            .build_cartesian_2d(x, y)?;
        let mut mesh = chart.configure_mesh();
        mesh.x_desc(&self.x_label)
            .y_desc(&self.y_label)
            .label_style(("sans-serif", 15))
            .axis_desc_style(("sans-serif", 17))
            .light_line_style(RGBColor(235, 235, 235));
        // Log axes get short labels (plotters prints them with float noise otherwise).
        let short = |v: &f64| log_tick_label(*v);
        if self.log_x {
            mesh.x_label_formatter(&short);
        }
        if self.log_y {
            mesh.y_label_formatter(&short);
        }
        mesh.draw()?;
        for (index, series) in self.series.iter().enumerate() {
            let color = match series.color {
                Some((r, g, b)) => RGBColor(r, g, b).to_rgba(),
                None => Palette99::pick(index).to_rgba(),
            };
            let points: Vec<(f64, f64)> = series
                .points
                .iter()
                .copied()
                .filter(|(a, b)| {
                    a.is_finite()
                        && b.is_finite()
                        && (!self.log_x || *a > 0.0)
                        && (!self.log_y || *b > 0.0)
                })
                .collect();
            let legend_color = color;
            match series.mark {
                Mark::Line | Mark::LinePoints => {
                    chart
                        .draw_series(LineSeries::new(points.clone(), color.stroke_width(2)))?
                        .label(&series.label)
                        .legend(move |(x, y)| {
                            PathElement::new(
                                vec![(x, y), (x + 20, y)],
                                legend_color.stroke_width(2),
                            )
                        });
                    if series.mark == Mark::LinePoints {
                        chart.draw_series(
                            points.iter().map(|p| Circle::new(*p, 3, color.filled())),
                        )?;
                    }
                }
                Mark::Dashed => {
                    chart
                        .draw_series(DashedLineSeries::new(
                            points.clone(),
                            8,
                            5,
                            color.stroke_width(2),
                        ))?
                        .label(&series.label)
                        .legend(move |(x, y)| {
                            PathElement::new(
                                vec![(x, y), (x + 20, y)],
                                legend_color.stroke_width(1),
                            )
                        });
                }
                Mark::Points => {
                    chart
                        .draw_series(points.iter().map(|p| Circle::new(*p, 3, color.filled())))?
                        .label(&series.label)
                        .legend(move |(x, y)| Circle::new((x + 10, y), 3, legend_color.filled()));
                }
                Mark::Triangles => {
                    let style = color.stroke_width(2);
                    chart
                        .draw_series(points.iter().map(|p| TriangleMarker::new(*p, 5, style)))?
                        .label(&series.label)
                        .legend(move |(x, y)| {
                            TriangleMarker::new((x + 10, y), 5, legend_color.stroke_width(2))
                        });
                }
                Mark::Crosses => {
                    let style = color.stroke_width(2);
                    chart
                        .draw_series(points.iter().map(|p| Cross::new(*p, 4, style)))?
                        .label(&series.label)
                        .legend(move |(x, y)| {
                            Cross::new((x + 10, y), 4, legend_color.stroke_width(2))
                        });
                }
            }
        }
        chart
            .configure_series_labels()
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font(("sans-serif", 15))
            .position(match self.legend {
                Legend::UpperRight => SeriesLabelPosition::UpperRight,
                Legend::UpperLeft => SeriesLabelPosition::UpperLeft,
                Legend::LowerRight => SeriesLabelPosition::LowerRight,
                Legend::LowerLeft => SeriesLabelPosition::LowerLeft,
            })
            .draw()?;
        root.present()?;
        Ok(())
    }
}

/// A scalar field on scattered points as a colour map: every point is a filled square
/// of side `cell` (data units) coloured on a blue-white-red scale symmetric about zero,
/// from `-scale` to `+scale`.
pub fn write_field_png(
    path: &Path,
    title: &str,
    points: &[(f64, f64, f64)],
    cell: f64,
    scale: f64,
    size: (u32, u32),
) -> Result<(), Box<dyn Error>> {
    write_field_png_with_line(path, title, points, cell, scale, size, None)
}

/// [`write_field_png`] with a horizontal black line at `y = line` (an interface).
pub fn write_field_png_with_line(
    path: &Path,
    title: &str,
    points: &[(f64, f64, f64)],
    cell: f64,
    scale: f64,
    (width, height): (u32, u32),
    line: Option<f64>,
) -> Result<(), Box<dyn Error>> {
    register_font();
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for &(x, y, _) in points {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    let half = 0.5 * cell;
    let root = BitMapBackend::new(path, (width, height)).into_drawing_area();
    root.fill(&WHITE)?;
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(44)
        .y_label_area_size(60)
        .build_cartesian_2d(x0 - half..x1 + half, y0 - half..y1 + half)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("x (m)")
        .y_desc("y (m)")
        .label_style(("sans-serif", 14))
        .draw()?;
    let colour = |v: f64| {
        let s = (v / scale).clamp(-1.0, 1.0);
        let fade = |c: f64| (255.0 * (1.0 - c.abs())) as u8;
        if s >= 0.0 {
            RGBColor(255, fade(s), fade(s))
        } else {
            RGBColor(fade(s), fade(s), 255)
        }
    };
    chart.draw_series(points.iter().map(|&(x, y, v)| {
        Rectangle::new(
            [(x - half, y - half), (x + half, y + half)],
            colour(v).filled(),
        )
    }))?;
    if let Some(y) = line {
        chart.draw_series(LineSeries::new(
            [(x0 - half, y), (x1 + half, y)],
            BLACK.stroke_width(2),
        ))?;
    }
    root.present()?;
    Ok(())
}
