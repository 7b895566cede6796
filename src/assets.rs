//! The leg and the nets a command runs on: the files given with `--urdf` and `--nets`, or the
//! ones built into the binary (byte for byte `assets/`), so that every command works from any
//! folder.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use softleg_bench::BenchLog;
use softleg_leg::LegDescription;
use softleg_nets::{Net, NetFile};
use softleg_scenario::shipped;

/// The leg: `--urdf FILE`, or the built-in `assets/leg.urdf`.
pub fn leg(urdf: Option<&Path>) -> Result<LegDescription> {
    Ok(match urdf {
        Some(path) => softleg_leg::read_urdf(path)?,
        None => softleg_leg::parse_urdf(shipped::LEG_URDF, "built-in assets/leg.urdf")?,
    })
}

/// How the leg is named in messages: the path, or the built-in copy.
pub fn urdf_name(urdf: Option<&Path>) -> String {
    urdf.map_or("the built-in assets/leg.urdf".to_string(), |p| {
        p.display().to_string()
    })
}

/// A net by file name (`net_b.json`): from `--nets DIR`, or built in.
pub fn net(dir: Option<&Path>, file: &str) -> Result<(NetFile, Net)> {
    match dir {
        Some(dir) => Ok(NetFile::load(&dir.join(file))?),
        None => {
            let text = shipped::NETS
                .iter()
                .find(|(n, _)| *n == file)
                .map(|(_, t)| *t)
                .with_context(|| format!("no built-in net {file}"))?;
            Ok(NetFile::parse(
                text,
                &format!("built-in assets/nets/{file}"),
            )?)
        }
    }
}

/// Where a net comes from, as printed: the path, or the built-in copy.
pub fn net_source(dir: Option<&Path>, file: &str) -> String {
    dir.map_or_else(
        || format!("built-in assets/nets/{file}"),
        |d| d.join(file).display().to_string(),
    )
}

/// A bench log: `--data FILE`, or the built-in session the shipped nets were fitted to.
pub fn bench_log(data: Option<&Path>) -> Result<(BenchLog, String)> {
    Ok(match data {
        Some(path) => (BenchLog::read_csv(path)?, path.display().to_string()),
        None => {
            let name = "built-in assets/bench/bench.csv";
            (
                BenchLog::parse_csv(shipped::BENCH_CSV, name)?,
                name.to_string(),
            )
        }
    })
}

/// A path given on the command line, made absolute so that a scenario does not read it
/// relative to its own folder.
pub fn absolute(path: &Path) -> Result<PathBuf> {
    std::path::absolute(path).with_context(|| format!("cannot resolve {}", path.display()))
}
