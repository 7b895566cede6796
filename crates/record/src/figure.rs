//! A picture of a run: the paper's Fig. 9/10 panels (angle, air mass, torque, pressure) over
//! time, as a PNG. The font is bundled (Ubuntu Light, from `epaint_default_fonts`), so nothing
//! depends on the machine's fonts.

use std::path::Path;
use std::sync::Once;

use plotters::prelude::*;
use softleg_scenario::Series;

use crate::RecordError;

/// The font family the figures use, registered once from the bundled bytes.
const FONT: &str = "sans-serif";

fn register_font() -> Result<(), RecordError> {
    static ONCE: Once = Once::new();
    let mut result = Ok(());
    ONCE.call_once(|| {
        if plotters::style::register_font(
            FONT,
            FontStyle::Normal,
            epaint_default_fonts::UBUNTU_LIGHT,
        )
        .is_err()
        {
            result = Err(RecordError::Config("the bundled font did not load".into()));
        }
    });
    result
}

/// One line of a panel: a series column, its legend and style.
pub struct Line {
    /// Column name in the series.
    pub column: String,
    /// Legend text.
    pub label: String,
    /// Colour.
    pub color: RGBColor,
    /// Drawn thin (a command or other reference).
    pub thin: bool,
}

/// One panel: a title, the y axis's label with its unit, and its lines.
pub struct Panel {
    /// Title above the panel.
    pub title: String,
    /// Y-axis label, with the unit.
    pub y_label: String,
    /// The lines.
    pub lines: Vec<Line>,
}

const COLORS: [RGBColor; 4] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(214, 39, 40),
];

fn lighter(c: RGBColor) -> RGBColor {
    RGBColor(
        ((c.0 as u16 + 255) / 2) as u8,
        ((c.1 as u16 + 255) / 2) as u8,
        ((c.2 as u16 + 255) / 2) as u8,
    )
}

/// The paper's panels for these actuated joints: angle (command, true, estimated), air mass
/// (true, estimated), torque (applied, estimated), pressure.
pub fn run_panels(actuated: &[String]) -> Vec<Panel> {
    let line = |joint: &str, k: usize, quantity: &str, label: &str, estimate: bool| Line {
        column: format!("{joint}_{quantity}"),
        label: format!("{joint}: {label}"),
        color: if estimate {
            lighter(COLORS[k % COLORS.len()])
        } else {
            COLORS[k % COLORS.len()]
        },
        thin: false,
    };
    let per_joint = |f: &dyn Fn(&str, usize) -> Vec<Line>| -> Vec<Line> {
        actuated
            .iter()
            .enumerate()
            .flat_map(|(k, j)| f(j, k))
            .collect()
    };
    vec![
        Panel {
            title: "Bending angle".into(),
            y_label: "angle (deg)".into(),
            lines: per_joint(&|j, k| {
                vec![
                    Line {
                        thin: true,
                        color: RGBColor(130, 130, 130),
                        ..line(j, k, "command_deg", "command", false)
                    },
                    line(j, k, "angle_deg", "true", false),
                    line(j, k, "estimate_deg", "estimated", true),
                ]
            }),
        },
        Panel {
            title: "Air mass".into(),
            y_label: "mass (g)".into(),
            lines: per_joint(&|j, k| {
                vec![
                    line(j, k, "mass_g", "true", false),
                    line(j, k, "mass_estimate_g", "estimated", true),
                ]
            }),
        },
        Panel {
            title: "Torque".into(),
            y_label: "torque (N m)".into(),
            lines: per_joint(&|j, k| {
                vec![
                    line(j, k, "torque_nm", "actuator", false),
                    line(j, k, "torque_estimate_nm", "estimated", true),
                ]
            }),
        },
        Panel {
            title: "Gauge pressure".into(),
            y_label: "pressure (kPa)".into(),
            lines: per_joint(&|j, k| vec![line(j, k, "pressure_kpa", "pressure", false)]),
        },
    ]
}

fn draw_error(e: impl std::fmt::Display) -> RecordError {
    RecordError::Config(format!("drawing the figure: {e}"))
}

/// Draws stacked panels of a series against its `time_s` column and writes a PNG.
pub fn write_panels_png(
    path: &Path,
    title: &str,
    series: &Series,
    panels: &[Panel],
    size: (u32, u32),
) -> Result<(), RecordError> {
    register_font()?;
    let time = series
        .column("time_s")
        .ok_or_else(|| RecordError::Config("the series has no time_s column".into()))?;
    let t_end = time.last().copied().unwrap_or(1.0).max(1e-6);
    let (w, h) = size;
    let mut buffer = vec![255u8; (w as usize) * (h as usize) * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buffer, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_error)?;
        let (head, body) = root.split_vertically(40);
        head.draw_text(
            title,
            &TextStyle::from((FONT, 22).into_font()).color(&BLACK),
            (12, 10),
        )
        .map_err(draw_error)?;
        let areas = body.split_evenly((panels.len().max(1), 1));
        for (area, panel) in areas.iter().zip(panels) {
            let lines: Vec<(&Line, Vec<f64>)> = panel
                .lines
                .iter()
                .filter_map(|l| series.column(&l.column).map(|c| (l, c)))
                .collect();
            let finite = lines
                .iter()
                .flat_map(|(_, c)| c.iter().copied())
                .filter(|v| v.is_finite());
            let (lo, hi) = finite.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
                (a.min(v), b.max(v))
            });
            let (lo, hi) = if lo.is_finite() && hi > lo {
                let pad = 0.05 * (hi - lo);
                (lo - pad, hi + pad)
            } else if lo.is_finite() {
                (lo - 1.0, lo + 1.0)
            } else {
                (0.0, 1.0)
            };
            let mut chart = ChartBuilder::on(area)
                .margin(8)
                .caption(&panel.title, (FONT, 16))
                .x_label_area_size(32)
                .y_label_area_size(64)
                .build_cartesian_2d(0.0..t_end, lo..hi)
                .map_err(draw_error)?;
            chart
                .configure_mesh()
                .x_desc("time (s)")
                .y_desc(panel.y_label.as_str())
                .label_style((FONT, 12))
                .axis_desc_style((FONT, 13))
                .draw()
                .map_err(draw_error)?;
            for (line, values) in &lines {
                let color = line.color;
                let width = if line.thin { 1 } else { 2 };
                let points = time
                    .iter()
                    .zip(values)
                    .filter(|(_, v)| v.is_finite())
                    .map(|(t, v)| (*t, *v));
                chart
                    .draw_series(LineSeries::new(points, color.stroke_width(width)))
                    .map_err(draw_error)?
                    .label(line.label.as_str())
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 18, y)], color.stroke_width(2))
                    });
            }
            chart
                .configure_series_labels()
                .position(SeriesLabelPosition::UpperRight)
                .background_style(WHITE.mix(0.85))
                .border_style(RGBColor(180, 180, 180))
                .label_font((FONT, 12))
                .draw()
                .map_err(draw_error)?;
        }
        root.present().map_err(draw_error)?;
    }
    let file = std::fs::File::create(path).map_err(|e| RecordError::Rerun {
        path: path.display().to_string(),
        message: e.to_string(),
    })?;
    let mut encoder = png::Encoder::new(std::io::BufWriter::new(file), w, h);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    let io = |e: png::EncodingError| RecordError::Rerun {
        path: path.display().to_string(),
        message: e.to_string(),
    };
    let mut writer = encoder.write_header().map_err(io)?;
    writer.write_image_data(&buffer).map_err(io)?;
    writer.finish().map_err(io)
}

/// The run's figure: the paper's panels for its actuators, 1200 x 1100 pixels.
pub fn write_run_png(
    path: &Path,
    title: &str,
    series: &Series,
    actuated: &[String],
) -> Result<(), RecordError> {
    write_panels_png(path, title, series, &run_panels(actuated), (1200, 1100))
}
