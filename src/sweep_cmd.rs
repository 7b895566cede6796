//! `softleg sweep` and `softleg sweep-merge`: grids of runs, on every core or in shards.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use clap::Args;
use softleg_sweep::{
    FULL_REDUCTION_POINTS, Heaviest, Key, OUTSIDE_BOX, Shard, Sweep, Table, cap_summaries,
    largest_payloads, lowest_caps,
};
use softleg_units::format::{plain, plain_cell};

#[derive(Debug, Args)]
pub struct SweepArgs {
    /// Sweep file (TOML): a base scenario and its axes.
    sweep: PathBuf,
    /// Output directory: results.csv, sweep.json, heat maps.
    #[arg(long)]
    out: PathBuf,
    /// Run only slice I of N (I from 0), e.g. --shard $SLURM_ARRAY_TASK_ID/8.
    #[arg(long)]
    shard: Option<String>,
    /// Threads (default: every core).
    #[arg(long, default_value_t = 0)]
    threads: usize,
    /// Also write each run's Rerun recording (DIR/run_NNNNN.rrd).
    #[arg(long)]
    rrd: bool,
}

#[derive(Debug, Args)]
pub struct MergeArgs {
    /// Shard output directories.
    #[arg(required = true)]
    dirs: Vec<PathBuf>,
    /// Where the merged table, heat maps and record go.
    #[arg(long)]
    out: PathBuf,
}

pub fn sweep(args: SweepArgs) -> Result<()> {
    let sweep = Sweep::from_path(&args.sweep)?;
    for c in &sweep.cautions {
        eprintln!("warning: {c}");
    }
    let shard = match &args.shard {
        Some(s) => match Shard::parse(s) {
            Ok(shard) => shard,
            Err(e) => usage!("--shard: {e}"),
        },
        None => Shard::ALL,
    };
    let mine = sweep.points.iter().filter(|p| shard.has(p.index)).count();
    let bar = indicatif::ProgressBar::new(mine as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} runs, {per_sec}, ETA {eta}")
            .context("progress bar")?,
    );
    let report = softleg_sweep::run_sweep(
        &sweep,
        &args.out,
        shard,
        args.threads,
        args.rrd,
        &|done, total| {
            bar.set_length(total as u64);
            bar.set_position(done as u64);
        },
    )?;
    bar.finish_and_clear();
    let rate = if report.wall_s > 0.0 {
        report.ran as f64 / report.wall_s
    } else {
        0.0
    };
    // Draw before printing: a closed stdout stops the command at its first line.
    let complete = report.table.rows.len() == sweep.points.len();
    let drawn = if complete {
        let layout = Layout::of(&sweep.axes, sweep.file.heatmap_rows.as_deref());
        draw_heatmaps(&report.table, &sweep.file.heatmaps, &layout, &args.out)?
    } else {
        Vec::new()
    };
    let baselines = if sweep.protocol.is_some() {
        format!(" and {} no-exo baselines", report.baselines_ran)
    } else {
        String::new()
    };
    outln!(
        "{}: {} points{}; ran {}{baselines} in {} s ({} points/s), {} already done; wrote {}",
        args.sweep.display(),
        sweep.points.len(),
        if shard.count > 1 {
            format!(", shard {}/{} has {mine}", shard.index, shard.count)
        } else {
            String::new()
        },
        report.ran,
        plain(report.wall_s, 2),
        plain(rate, 1),
        report.skipped,
        args.out.join("results.csv").display()
    )?;
    if complete {
        print_summary(&report.table, &drawn)?;
    }
    Ok(())
}

pub fn merge(args: MergeArgs) -> Result<()> {
    let table = softleg_sweep::merge(&args.dirs, &args.out)?;
    // The shards' record names the sweep file's heat maps (the default for an older record).
    let (heatmaps, layout) = match args.dirs.first() {
        Some(dir) => {
            let key = Key::read(dir)?;
            let layout = Layout::of(&key.axes, key.heatmap_rows.as_deref());
            (key.heatmaps, layout)
        }
        None => (Vec::new(), Layout::of(&[], None)),
    };
    let drawn = draw_heatmaps(&table, &heatmaps, &layout, &args.out)?;
    outln!(
        "merged {} shard directories: {} points into {}",
        args.dirs.len(),
        table.rows.len(),
        args.out.join("results.csv").display()
    )?;
    print_summary(&table, &drawn)
}

/// The most rows or columns a heat map is drawn with.
const MAX_HEATMAP_SIDE: usize = 200;

/// Which axes a heat map's rows and columns are.
struct Layout {
    /// The axis of the rows.
    rows: String,
    /// The axes whose combinations are the columns.
    columns: Vec<String>,
    /// The axis labels.
    labels: (String, String),
}

impl Layout {
    /// Rows by `rows` and columns by every combination of the other axes; without `rows`, the
    /// two main axes (payload rows, pressure-cap columns).
    fn of(axes: &[String], rows: Option<&str>) -> Layout {
        match rows {
            Some(r) => {
                let columns: Vec<String> = axes.iter().filter(|a| *a != r).cloned().collect();
                Layout {
                    rows: r.to_string(),
                    labels: (columns.join(" / "), r.to_string()),
                    columns,
                }
            }
            None => Layout {
                rows: "payload_kg".into(),
                columns: vec![softleg_sweep::CAP_AXIS.into()],
                labels: (
                    "pressure cap (kPa)".into(),
                    "payload on one leg (kg)".into(),
                ),
            },
        }
    }

    /// Whether the table has every axis the layout names.
    fn fits(&self, columns: &[String]) -> bool {
        std::iter::once(&self.rows)
            .chain(&self.columns)
            .all(|a| columns.iter().any(|c| c == a))
    }
}

/// Draws the heat maps of a complete table over its layout's axes (none when it lacks one);
/// returns their paths.
fn draw_heatmaps(
    table: &Table,
    heatmaps: &[String],
    layout: &Layout,
    out: &Path,
) -> Result<Vec<PathBuf>> {
    if !layout.fits(&table.columns) {
        return Ok(Vec::new());
    }
    // A heat map of more cells than a screen shows is no figure (and its bitmap could exhaust
    // the memory): the table has them.
    let distinct = |axes: &[String]| {
        let mut seen: Vec<Vec<&str>> = Vec::new();
        for r in &table.rows {
            let key: Vec<&str> = axes
                .iter()
                .map(|a| r.get(&table.columns, a).unwrap_or_default())
                .collect();
            if !seen.contains(&key) {
                seen.push(key);
            }
        }
        seen.len()
    };
    let (rows, cols) = (
        distinct(std::slice::from_ref(&layout.rows)),
        distinct(&layout.columns),
    );
    if rows > MAX_HEATMAP_SIDE || cols > MAX_HEATMAP_SIDE {
        eprintln!(
            "heat maps skipped: {rows} rows x {cols} columns, over {MAX_HEATMAP_SIDE} a side (the table has every value)"
        );
        return Ok(Vec::new());
    }
    let mut drawn = Vec::new();
    for metric in heatmaps {
        let path = out.join(format!("heatmap_{metric}.png"));
        draw_heatmap(table, metric, layout, &path)?;
        drawn.push(path);
    }
    Ok(drawn)
}

/// The printed summary of a complete table, and the heat maps drawn.
fn print_summary(table: &Table, drawn: &[PathBuf]) -> Result<()> {
    let c = &table.columns;
    let starts = |outcome: &str| {
        table
            .rows
            .iter()
            .filter(|r| {
                r.get(c, "outcome").is_some_and(|o| {
                    o == outcome || o.starts_with(&format!("{outcome}{OUTSIDE_BOX}"))
                })
            })
            .count()
    };
    let outside = table
        .rows
        .iter()
        .filter(|r| r.get(c, "outcome").is_some_and(|o| o.contains(OUTSIDE_BOX)))
        .count();
    outln!(
        "{} runs: {} completed, {} not completed, {} errors; {outside} with some net outside its \
         confidence box (the outcome column names which)",
        table.rows.len(),
        starts("completed"),
        starts("not completed"),
        starts("error"),
    )?;
    let per_cap = cap_summaries(table);
    let caps = largest_payloads(table);
    let per_layout = softleg_sweep::summaries_by(table, softleg_sweep::LAYOUT_AXIS);
    let say = |h: &Heaviest| {
        let payload = h
            .payload_kg
            .map_or("none".to_string(), |p| format!("{} kg", plain(p, 6)));
        let weakest = h
            .limiting_joint
            .as_ref()
            .map_or(String::new(), |j| format!("; weakest joint there: {j}"));
        match (h.first_failed_kg, h.all_completed) {
            (_, true) => format!("{payload} (every payload completed)"),
            (Some(f), false) => format!("{payload} (fails from {} kg{weakest})", plain(f, 6)),
            (None, false) => payload,
        }
    };
    if !per_layout.is_empty() {
        outln!("heaviest payload the wearer stands up with, per layout of the bags:")?;
        for l in &per_layout {
            outln!(
                "  {}: with the device {}; without it {}",
                l.cap_kpa,
                say(&l.with_device),
                say(&l.without_device)
            )?;
        }
    }
    if !per_cap.is_empty() {
        outln!("heaviest payload the wearer stands up with, at each pressure cap:")?;
        for c in &per_cap {
            let naive = c.naive.as_ref().map_or(String::new(), |n| {
                format!("; on the first assisted trial {}", say(n))
            });
            outln!(
                "  cap {} kPa: with the device {}{naive}; without it {}",
                plain_cell(&c.cap_kpa),
                say(&c.with_device),
                say(&c.without_device)
            )?;
        }
        print_cap_needs(table)?;
    } else if !caps.is_empty() {
        outln!("largest payload lifted (completed) at each pressure cap:")?;
        for (cap, best) in &caps {
            outln!(
                "  cap {} kPa: {}",
                plain_cell(cap),
                best.map_or("none".to_string(), |p| format!("{} kg", plain(p, 6)))
            )?;
        }
    }
    for path in drawn {
        outln!("heat map: {}", path.display())?;
    }
    Ok(())
}

/// Per payload, what the cap buys each bagged joint: the lowest cap with the full reduction
/// of its peak moment, the reduction at every cap, and where the nets' top binds first.
fn print_cap_needs(table: &Table) -> Result<()> {
    let joints: Vec<String> = table
        .columns
        .iter()
        .filter_map(|c| c.strip_suffix("_at_nets_top_s"))
        .map(String::from)
        .collect();
    let needs = lowest_caps(table, &joints);
    if needs.is_empty() {
        return Ok(());
    }
    outln!(
        "what the cap buys, per payload: the lowest cap within {} points of the best reduction of the person's peak moment (against no-exo)",
        plain(FULL_REDUCTION_POINTS, 3)
    )?;
    for n in &needs {
        let lowest = n.lowest_full.0.parse::<f64>().unwrap_or(f64::NEG_INFINITY);
        let below: Vec<String> = n
            .by_cap
            .iter()
            .filter(|(cap, _)| cap.parse::<f64>().is_ok_and(|c| c < lowest))
            .map(|(cap, pct)| format!("{} kPa {pct:.1} %", plain_cell(cap)))
            .collect();
        let below = if below.is_empty() {
            " (the sweep's lowest cap)".to_string()
        } else {
            format!(" (below it: {})", below.join(", "))
        };
        let top = n.nets_top_from.as_ref().map_or(String::new(), |(cap, t)| {
            format!(
                "; from {} kPa the nets' top holds the inflow back before the cap ({t:.2} s there)",
                plain_cell(cap)
            )
        });
        let others = if n.others.is_empty() {
            String::new()
        } else {
            let pairs: Vec<String> = n
                .others
                .iter()
                .map(|(a, v)| format!("{a} = {}", plain_cell(v)))
                .collect();
            format!(" ({})", pairs.join(", "))
        };
        outln!(
            "  {} kg{others} {}: {:.1} % from {} kPa{below}{top}",
            plain_cell(&n.payload_kg),
            n.joint,
            n.lowest_full.1,
            plain_cell(&n.lowest_full.0),
        )?;
    }
    Ok(())
}

fn draw_heatmap(table: &Table, metric: &str, layout: &Layout, path: &Path) -> Result<()> {
    let c = &table.columns;
    let column = if c.iter().any(|x| x == metric) {
        metric.to_string()
    } else {
        match c.iter().find(|x| x.ends_with(&format!("_{metric}"))) {
            Some(found) => found.clone(),
            None => bail!("heat map metric '{metric}' is not a column of the results"),
        }
    };
    // A row's key and its column's key (the column axes' cells joined), in table order.
    let keys = |r: &softleg_sweep::Row| -> Option<(String, String)> {
        let row = r.get(c, &layout.rows)?.to_string();
        let col: Option<Vec<String>> = layout
            .columns
            .iter()
            .map(|a| r.get(c, a).map(plain_cell))
            .collect();
        Some((row, col?.join(" ")))
    };
    let mut rows: Vec<String> = Vec::new();
    let mut cols: Vec<String> = Vec::new();
    for (row, col) in table.rows.iter().filter_map(keys) {
        if !rows.contains(&row) {
            rows.push(row);
        }
        if !cols.contains(&col) {
            cols.push(col);
        }
    }
    let mut cells = vec![vec![None; cols.len()]; rows.len()];
    for r in &table.rows {
        let (Some((row, col)), Some(v)) = (keys(r), r.get(c, &column)) else {
            continue;
        };
        let value = match v {
            "true" => Some(1.0),
            "false" => Some(0.0),
            other => other.parse::<f64>().ok(),
        };
        if let (Some(i), Some(j)) = (
            rows.iter().position(|x| *x == row),
            cols.iter().position(|x| *x == col),
        ) {
            cells[i][j] = value;
        }
    }
    let width = (1000).max(320 + 120 * cols.len() as u32);
    let height = (800).max(160 + 40 * rows.len() as u32);
    softleg_record::figure::write_heatmap_png(
        path,
        &format!("{column} over {} and {}", layout.labels.1, layout.labels.0),
        &layout.labels.0,
        &cols,
        &layout.labels.1,
        &rows.iter().map(|r| plain_cell(r)).collect::<Vec<_>>(),
        &cells,
        (width, height),
    )?;
    Ok(())
}
