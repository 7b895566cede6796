//! A picture of a run: the paper's Fig. 9/10 panels (angle, air mass, torque, pressure) over
//! time, as a PNG. The font is bundled (Ubuntu Light, from `epaint_default_fonts`), so nothing
//! depends on the machine's fonts.

use std::path::Path;
use std::sync::Once;

use plotters::prelude::*;
use softleg_scenario::Series;
use softleg_scenario::series::{ACTUATOR_SERIES, Panel as SeriesPanel, Role};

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
            result = Err(RecordError::Font);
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

/// The run figure's panels for these actuated joints: every quantity of
/// [`ACTUATOR_SERIES`] that is `figured`, grouped by panel (the paper's angle, air mass, torque
/// and pressure), one colour per joint, the estimates lighter, commands thin and grey.
pub fn run_panels(actuated: &[String]) -> Vec<Panel> {
    let mut panels = Vec::new();
    for panel in SeriesPanel::ALL {
        let mut lines = Vec::new();
        for (k, joint) in actuated.iter().enumerate() {
            let joint_color = COLORS[k % COLORS.len()];
            for q in ACTUATOR_SERIES.iter().filter(|q| q.panel == panel) {
                let Some(fig) = q.figured else { continue };
                let (color, thin) = match fig.role {
                    Role::Command => (RGBColor(130, 130, 130), true),
                    Role::Truth => (joint_color, false),
                    Role::Estimate => (lighter(joint_color), false),
                };
                lines.push(Line {
                    column: format!("{joint}_{}", q.name),
                    label: format!("{joint}: {}", fig.legend),
                    color,
                    thin,
                });
            }
        }
        if !lines.is_empty() {
            panels.push(Panel {
                title: panel.title().into(),
                y_label: panel.axis_label().into(),
                lines,
            });
        }
    }
    panels
}

fn draw_error(e: impl std::error::Error + Send + Sync + 'static) -> RecordError {
    RecordError::Draw(Box::new(e))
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
        .ok_or(RecordError::MissingColumn { column: "time_s" })?;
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
    write_png(path, &buffer, w, h)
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

/// The protocol's conditions side by side: one series with the main run's columns plus each
/// condition's wearer torques (`KEY_JOINT_wearer_torque_nm`), and one panel per joint with a
/// line per condition. All the runs share the main run's time column (same duration and
/// period).
pub fn with_conditions(
    main: &Series,
    conditions: &[(&str, &Series)],
    joints: &[String],
) -> (Series, Vec<Panel>) {
    let mut columns = main.columns().to_vec();
    let mut picked = Vec::new();
    for (key, s) in conditions {
        for joint in joints {
            let name = format!("{joint}_wearer_torque_nm");
            if let Some(values) = s.column(&name) {
                columns.push(format!("{key}_{name}"));
                picked.push(values);
            }
        }
    }
    let mut merged = Series::new(columns);
    for (k, row) in main.rows().iter().enumerate() {
        let mut r = row.clone();
        r.extend(picked.iter().map(|c| c.get(k).copied().unwrap_or(f64::NAN)));
        // The row is built from the columns just declared: its length matches.
        let _ = merged.push(&r);
    }
    let panels = joints
        .iter()
        .map(|joint| Panel {
            title: format!("Wearer torque at the {joint}, by condition"),
            y_label: "torque (N m)".into(),
            lines: conditions
                .iter()
                .enumerate()
                .map(|(k, (key, _))| Line {
                    column: format!("{key}_{joint}_wearer_torque_nm"),
                    label: key.replace('_', "-"),
                    color: COLORS[k % COLORS.len()],
                    thin: false,
                })
                .collect(),
        })
        .collect();
    (merged, panels)
}

/// The run's figure with the protocol's conditions: the paper's panels for its actuators, then
/// the wearer's torque at each joint in each condition.
pub fn write_run_png_with_conditions(
    path: &Path,
    title: &str,
    main: &Series,
    actuated: &[String],
    conditions: &[(&str, &Series)],
    joints: &[String],
) -> Result<(), RecordError> {
    let (series, extra) = with_conditions(main, conditions, joints);
    let mut panels = run_panels(actuated);
    panels.extend(extra);
    let height = 1100 + 220 * joints.len() as u32;
    write_panels_png(path, title, &series, &panels, (1200, height))
}

/// A heat map: `cells[row][column]` over `x_values` (columns) and `y_values` (rows); a `None`
/// cell is drawn grey. Each cell carries its value as text.
#[allow(clippy::too_many_arguments)]
pub fn write_heatmap_png(
    path: &Path,
    title: &str,
    x_label: &str,
    x_values: &[String],
    y_label: &str,
    y_values: &[String],
    cells: &[Vec<Option<f64>>],
    size: (u32, u32),
) -> Result<(), RecordError> {
    register_font()?;
    let (w, h) = size;
    let (nx, ny) = (x_values.len().max(1), y_values.len().max(1));
    let finite = cells.iter().flatten().flatten().copied();
    let (lo, hi) = finite.fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), v| {
        (a.min(v), b.max(v))
    });
    let color = |v: f64| -> RGBColor {
        let s = if hi > lo { (v - lo) / (hi - lo) } else { 0.5 };
        // From dark blue through teal to yellow.
        let s = s.clamp(0.0, 1.0);
        RGBColor(
            (68.0 + s * (253.0 - 68.0)) as u8,
            (1.0 + s * (231.0 - 1.0)) as u8,
            (84.0 + (1.0 - (2.0 * s - 1.0).abs()) * 80.0 - s * 50.0).clamp(0.0, 255.0) as u8,
        )
    };
    let mut buffer = vec![255u8; (w as usize) * (h as usize) * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buffer, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_error)?;
        let x_ticks = x_values.to_vec();
        let y_ticks = y_values.to_vec();
        let mut chart = ChartBuilder::on(&root)
            .margin(16)
            .caption(title, (FONT, 20))
            .x_label_area_size(48)
            // Room for the longest row label (a fault kind is longer than a payload).
            .y_label_area_size(
                72.max(
                    24 + 8 * y_values
                        .iter()
                        .map(|v| v.chars().count())
                        .max()
                        .unwrap_or(0) as u32,
                ),
            )
            .build_cartesian_2d(0.0..nx as f64, 0.0..ny as f64)
            .map_err(draw_error)?;
        chart
            .configure_mesh()
            .disable_mesh()
            .x_labels(nx * 2 + 1)
            .y_labels(ny * 2 + 1)
            .x_label_formatter(&|x| {
                let k = x.floor() as usize;
                if (x - k as f64 - 0.5).abs() < 0.01 {
                    x_ticks.get(k).cloned().unwrap_or_default()
                } else {
                    String::new()
                }
            })
            .y_label_formatter(&|y| {
                let k = y.floor() as usize;
                if (y - k as f64 - 0.5).abs() < 0.01 {
                    y_ticks.get(k).cloned().unwrap_or_default()
                } else {
                    String::new()
                }
            })
            .x_desc(x_label)
            .y_desc(y_label)
            .label_style((FONT, 13))
            .axis_desc_style((FONT, 14))
            .draw()
            .map_err(draw_error)?;
        for (r, row) in cells.iter().enumerate() {
            for (c, cell) in row.iter().enumerate() {
                let fill = cell.map_or(RGBColor(200, 200, 200), color);
                let (x0, y0) = (c as f64, r as f64);
                chart
                    .draw_series(std::iter::once(Rectangle::new(
                        [(x0, y0), (x0 + 1.0, y0 + 1.0)],
                        fill.filled(),
                    )))
                    .map_err(draw_error)?;
                let text = cell.map_or("-".to_string(), |v| {
                    if v.abs() >= 100.0 {
                        format!("{v:.0}")
                    } else {
                        format!("{v:.2}")
                    }
                });
                let ink = if cell.is_some_and(|v| hi > lo && (v - lo) / (hi - lo) > 0.6) {
                    BLACK
                } else {
                    WHITE
                };
                chart
                    .draw_series(std::iter::once(Text::new(
                        text,
                        (x0 + 0.3, y0 + 0.6),
                        TextStyle::from((FONT, 13).into_font()).color(&ink),
                    )))
                    .map_err(draw_error)?;
            }
        }
        root.present().map_err(draw_error)?;
    }
    write_png(path, &buffer, w, h)
}

fn write_png(path: &Path, buffer: &[u8], w: u32, h: u32) -> Result<(), RecordError> {
    let file = std::fs::File::create(path).map_err(|e| RecordError::Io {
        path: path.display().to_string(),
        source: Box::new(e),
    })?;
    let mut encoder = png::Encoder::new(std::io::BufWriter::new(file), w, h);
    encoder.set_color(png::ColorType::Rgb);
    encoder.set_depth(png::BitDepth::Eight);
    let io = |e: png::EncodingError| RecordError::Io {
        path: path.display().to_string(),
        source: Box::new(e),
    };
    let mut writer = encoder.write_header().map_err(io)?;
    writer.write_image_data(buffer).map_err(io)?;
    writer.finish().map_err(io)
}
