//! Payload x pressure sweeps of softleg scenarios.
//!
//! A sweep file (`scenarios/sweep_payload_pressure.toml`) names a base scenario and its axes;
//! [`Sweep`] expands the grid (every point validated before anything runs), [`run_sweep`] runs
//! the points of one shard on every core, appending each finished run as a whole line to
//! `DIR/results.csv`, skipping the runs already there, and sorts the table into grid order once
//! the shard is complete. [`merge`] joins shard outputs, checking every point is there once.
#![warn(missing_docs)]

mod error;
mod grid;
mod layout;
mod table;

use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::sync::Mutex;
use std::sync::atomic::{AtomicUsize, Ordering};

use rayon::prelude::*;

use error::io;

pub use error::SweepError;
pub use grid::{AxisSpec, Baseline, CAP_AXIS, Point, Sweep, SweepFile, describe, device_only};
pub use layout::LAYOUT_AXIS;
pub use table::{
    BaselineResult, CapNeed, CapSummary, FULL_REDUCTION_POINTS, Heaviest, OUTSIDE_BOX, Outcome,
    Row, Table, WEARER_JOINTS, cap_summaries, largest_payloads, lowest_caps, protocol_columns,
    run_baseline, summaries_by,
};

/// Which slice of the grid this process runs: points with `index % count == shard`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// This slice, from 0.
    pub index: usize,
    /// How many slices.
    pub count: usize,
}

impl Shard {
    /// The whole grid.
    pub const ALL: Shard = Shard { index: 0, count: 1 };

    /// Parses `I/N`.
    pub fn parse(text: &str) -> Result<Shard, String> {
        let (i, n) = text
            .split_once('/')
            .ok_or_else(|| format!("a shard is I/N, got '{text}'"))?;
        let (index, count): (usize, usize) = (
            i.trim()
                .parse()
                .map_err(|_| format!("shard index '{i}' is not a number"))?,
            n.trim()
                .parse()
                .map_err(|_| format!("shard count '{n}' is not a number"))?,
        );
        if count == 0 || index >= count {
            return Err(format!("a shard I/N needs 0 <= I < N, got {index}/{count}"));
        }
        Ok(Shard { index, count })
    }

    /// Whether a grid point belongs to this shard.
    pub fn has(&self, index: usize) -> bool {
        index % self.count == self.index
    }
}

/// What a sweep directory records about the results in it: runs from a different sweep file or
/// model never mix.
#[derive(Debug, Clone, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct Key {
    /// SHA-256 of the sweep file.
    pub sweep_sha256: String,
    /// softleg's version.
    pub softleg_version: String,
    /// SHA-256 of the base scenario, the URDF and each net.
    pub model_sha256: Vec<(String, String)>,
    /// Grid size.
    pub points: usize,
    /// Axis names.
    pub axes: Vec<String>,
    /// The sweep file's heat maps, so that a merge draws them all. A record written before
    /// they were kept reads as the default (`["completed"]`). Implied by the sweep file's hash,
    /// so [`Key::same_sweep`] leaves it out.
    #[serde(default = "grid::default_heatmaps")]
    pub heatmaps: Vec<String>,
    /// The sweep file's `heatmap_rows` (absent in older records). Implied by the hash.
    #[serde(default)]
    pub heatmap_rows: Option<String>,
}

impl Key {
    /// The key of a sweep.
    pub fn of(sweep: &Sweep) -> Result<Key, SweepError> {
        let assets = sweep.base.assets()?;
        let mut model = vec![
            ("scenario".to_string(), sweep.base.source_sha256.clone()),
            ("urdf".to_string(), assets.urdf_sha256.clone()),
        ];
        model.extend(
            assets
                .nets()
                .iter()
                .map(|n| (n.file.clone(), n.sha256.clone())),
        );
        Ok(Key {
            sweep_sha256: sweep.sha256.clone(),
            softleg_version: env!("CARGO_PKG_VERSION").to_string(),
            model_sha256: model,
            points: sweep.points.len(),
            axes: sweep.axes.clone(),
            heatmaps: sweep.file.heatmaps.clone(),
            heatmap_rows: sweep.file.heatmap_rows.clone(),
        })
    }

    /// Reads `DIR/sweep.json`.
    pub fn read(dir: &Path) -> Result<Key, SweepError> {
        let path = dir.join("sweep.json");
        let text = std::fs::read_to_string(&path).map_err(|e| io(&path, e))?;
        Key::parse(&text, &path)
    }

    fn parse(text: &str, path: &Path) -> Result<Key, SweepError> {
        serde_json::from_str(text).map_err(|source| SweepError::NotARecord {
            path: path.display().to_string(),
            source,
        })
    }

    /// Whether two records are of the same sweep and model. The heat maps are left out: the
    /// sweep file's hash covers them, and a record from before they were kept has the default.
    pub fn same_sweep(&self, other: &Key) -> bool {
        let Key {
            sweep_sha256,
            softleg_version,
            model_sha256,
            points,
            axes,
            heatmaps: _,
            heatmap_rows: _,
        } = self;
        sweep_sha256 == &other.sweep_sha256
            && softleg_version == &other.softleg_version
            && model_sha256 == &other.model_sha256
            && points == &other.points
            && axes == &other.axes
    }
}

/// Checks (or writes) `DIR/sweep.json`: a directory serves one sweep, one model.
pub fn claim_dir(dir: &Path, key: &Key) -> Result<(), SweepError> {
    std::fs::create_dir_all(dir).map_err(|e| io(dir, e))?;
    let path = dir.join("sweep.json");
    match std::fs::read_to_string(&path) {
        Ok(text) => {
            let old = Key::parse(&text, &path)?;
            if !old.same_sweep(key) {
                return Err(SweepError::Mismatch(format!(
                    "{} holds results of another sweep or model (sweep file {} against {}); \
                     use another --out",
                    dir.display(),
                    &old.sweep_sha256[..12],
                    &key.sweep_sha256[..12]
                )));
            }
            Ok(())
        }
        Err(_) => {
            let text = serde_json::to_string_pretty(key).map_err(SweepError::Json)?;
            std::fs::write(&path, text).map_err(|e| io(&path, e))
        }
    }
}

/// How a sweep went.
#[derive(Debug, Clone, PartialEq)]
pub struct Report {
    /// Runs made now.
    pub ran: usize,
    /// Runs skipped because their rows were already there.
    pub skipped: usize,
    /// No-exo baseline runs made now (a protocol sweep): one per combination of the axes that
    /// are not device-only among the points run now, whatever the number of caps.
    pub baselines_ran: usize,
    /// Wall time of the runs made now, s.
    pub wall_s: f64,
    /// The shard's table, in grid order.
    pub table: Table,
}

/// Runs one shard of a sweep into `dir`, on `threads` threads (0: all cores). `progress` is
/// called after each run with (done, total). In a protocol sweep the no-exo baselines that
/// the shard's remaining points need run first, each once (they are not stored: a resumed or
/// sharded sweep runs again those its points need).
pub fn run_sweep(
    sweep: &Sweep,
    dir: &Path,
    shard: Shard,
    threads: usize,
    rrd: bool,
    progress: &(dyn Fn(usize, usize) + Sync),
) -> Result<Report, SweepError> {
    let key = Key::of(sweep)?;
    claim_dir(dir, &key)?;
    let results = dir.join("results.csv");
    let columns = Table::columns(sweep);
    let existing = Table::read(&results, &columns).unwrap_or_else(|_| Table::empty(&columns));
    let done: std::collections::BTreeSet<usize> = existing.rows.iter().map(|r| r.index).collect();
    let todo: Vec<&Point> = sweep
        .points
        .iter()
        .filter(|p| shard.has(p.index) && !done.contains(&p.index))
        .collect();
    let needed: Vec<usize> = todo
        .iter()
        .filter_map(|p| p.baseline)
        .collect::<std::collections::BTreeSet<usize>>()
        .into_iter()
        .collect();
    let total = todo.len() + needed.len();
    // Rewrite what is there (complete lines only), then append each run as it finishes.
    existing.write(&results)?;
    let file = std::fs::OpenOptions::new()
        .append(true)
        .open(&results)
        .map_err(|e| io(&results, e))?;
    let file = Mutex::new(file);
    let finished = AtomicUsize::new(0);
    let clock = std::time::Instant::now();
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(threads)
        .build()?;
    let baselines: Vec<(usize, BaselineResult)> = pool.install(|| {
        needed
            .par_iter()
            .map(|&b| {
                let result = run_baseline(&sweep.baselines[b]);
                progress(finished.fetch_add(1, Ordering::Relaxed) + 1, total);
                (b, result)
            })
            .collect()
    });
    let baseline_of = |point: &Point| {
        let b = point.baseline?;
        baselines.iter().find(|(k, _)| *k == b).map(|(_, r)| r)
    };
    let cache = softleg_scenario::practice::PracticeCache::new();
    let outcome: Result<(), SweepError> = pool.install(|| {
        todo.par_iter().try_for_each(|point| {
            let row = Row::run(point, baseline_of(point), (dir, rrd), &columns, &cache);
            let line = row.to_line(&columns);
            {
                let mut f = file.lock().map_err(|_| SweepError::Poisoned {
                    path: results.display().to_string(),
                })?;
                // One write of a whole line, flushed: a kill leaves no half row.
                f.write_all(line.as_bytes()).map_err(|e| io(&results, e))?;
                f.flush().map_err(|e| io(&results, e))?;
            }
            progress(finished.fetch_add(1, Ordering::Relaxed) + 1, total);
            Ok(())
        })
    });
    outcome?;
    let wall_s = clock.elapsed().as_secs_f64();
    let table = Table::read(&results, &columns)?;
    table.write(&results)?;
    Ok(Report {
        ran: todo.len(),
        skipped: done.len(),
        baselines_ran: needed.len(),
        wall_s,
        table,
    })
}

/// Merges shard directories into `out`: they must hold the same sweep and model, and together
/// every grid point exactly once. The merged record (`out/sweep.json`, see [`Key::read`]) names
/// the sweep file's heat maps.
pub fn merge(dirs: &[PathBuf], out: &Path) -> Result<Table, SweepError> {
    let mut key: Option<Key> = None;
    let mut rows: Vec<Row> = Vec::new();
    let mut columns: Vec<String> = Vec::new();
    for dir in dirs {
        let k = Key::read(dir)?;
        if let Some(first) = &key
            && !first.same_sweep(&k)
        {
            return Err(SweepError::Mismatch(format!(
                "{} holds another sweep or model than {}",
                dir.display(),
                dirs[0].display()
            )));
        }
        let results = dir.join("results.csv");
        let header = Table::header(&results)?;
        if !columns.is_empty() && header != columns {
            return Err(SweepError::Mismatch(format!(
                "{}: columns differ from {}",
                results.display(),
                dirs[0].display()
            )));
        }
        columns = header;
        rows.extend(Table::read(&results, &columns)?.rows);
        key = Some(k);
    }
    let Some(key) = key else {
        return Err(SweepError::Mismatch("no directories to merge".into()));
    };
    rows.sort_by_key(|r| r.index);
    for (expected, row) in rows.iter().enumerate() {
        if row.index != expected {
            let what = if row.index < expected {
                format!("point {} is there twice", row.index)
            } else {
                format!("point {expected} is missing")
            };
            return Err(SweepError::Mismatch(what));
        }
    }
    if rows.len() != key.points {
        return Err(SweepError::Mismatch(format!(
            "{} of {} points are there; points {}.. are missing",
            rows.len(),
            key.points,
            rows.len()
        )));
    }
    claim_dir(out, &key)?;
    let table = Table { columns, rows };
    table.write(&out.join("results.csv"))?;
    Ok(table)
}
