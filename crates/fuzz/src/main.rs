//! `softleg-fuzz`: fuzzes every reader for a time budget and keeps any crash.
//!
//! ```text
//! cargo run --release -p softleg-fuzz -- [--seconds-per-target S] [--seed N] [TARGET...]
//! ```
//!
//! Each target runs in a child process, so that an input which aborts it (memory exhausted) or
//! hangs it (over 20 s) is caught as well as a panic: the child is then replayed with the same
//! seed, writing each input down before it feeds it, up to the one that ends it. A crash's
//! input is kept under `crates/fuzz/regressions/TARGET/` (replayed by this crate's tests); the
//! command prints the executions per target and exits 1 on any crash.

use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

use anyhow::{Context, Result, bail};

/// Seconds an input may take before the run counts as hung.
const HANG_S: u64 = 20;

struct Args {
    seconds: f64,
    seed: u64,
    wanted: Vec<String>,
    child: Option<String>,
    replay: Option<u64>,
}

fn parse_args() -> Result<Args> {
    let mut a = Args {
        seconds: 10.0,
        seed: 1,
        wanted: Vec::new(),
        child: None,
        replay: None,
    };
    let mut args = std::env::args().skip(1);
    let value = |name: &str, args: &mut dyn Iterator<Item = String>| {
        args.next().with_context(|| format!("{name} needs a value"))
    };
    while let Some(x) = args.next() {
        match x.as_str() {
            "--seconds-per-target" => {
                a.seconds = value(&x, &mut args)?
                    .parse()
                    .context("--seconds-per-target")?;
            }
            "--seed" => a.seed = value(&x, &mut args)?.parse().context("--seed")?,
            "--child" => a.child = Some(value(&x, &mut args)?),
            "--replay" => a.replay = Some(value(&x, &mut args)?.parse().context("--replay")?),
            "-h" | "--help" => {
                println!(
                    "softleg-fuzz [--seconds-per-target S] [--seed N] [TARGET...]: mutation fuzzing of every input softleg reads"
                );
                std::process::exit(0);
            }
            other if other.starts_with('-') => bail!("unknown option '{other}'"),
            other => a.wanted.push(other.to_string()),
        }
    }
    Ok(a)
}

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn main() -> Result<()> {
    let args = parse_args()?;
    let targets = softleg_fuzz::targets(&root());
    if let Some(name) = &args.child {
        let t = targets
            .iter()
            .find(|t| t.name == name)
            .with_context(|| format!("no target '{name}'"))?;
        return child(t, &args);
    }
    for w in &args.wanted {
        if !targets.iter().any(|t| t.name == w) {
            let names: Vec<&str> = targets.iter().map(|t| t.name).collect();
            bail!("no target '{w}' (there are: {})", names.join(", "));
        }
    }
    let mut total = 0u64;
    let mut crashed = Vec::new();
    for t in targets
        .iter()
        .filter(|t| args.wanted.is_empty() || args.wanted.iter().any(|w| w == t.name))
    {
        match parent(t.name, &args)? {
            Ok(n) => total += n,
            Err(what) => crashed.push(what),
        }
    }
    if !crashed.is_empty() {
        bail!(
            "{} target(s) crashed:\n{}",
            crashed.len(),
            crashed.join("\n")
        );
    }
    println!("{total} executions in all, no crash");
    Ok(())
}

/// Runs one target in a child; on an abnormal end, replays it to find and keep the input.
/// `Ok(executions)` or `Err(what crashed)`.
fn parent(name: &str, args: &Args) -> Result<std::result::Result<u64, String>> {
    let exe = std::env::current_exe().context("the fuzzer's own path")?;
    let mut cmd = Command::new(&exe);
    cmd.args(["--child", name, "--seed", &args.seed.to_string()])
        .args(["--seconds-per-target", &args.seconds.to_string()])
        .stdout(Stdio::piped());
    let mut child = cmd.spawn().context("starting a fuzzing child")?;
    let mut done = 0u64;
    let mut last = String::new();
    if let Some(out) = child.stdout.take() {
        for line in BufReader::new(out)
            .lines()
            .map_while(std::result::Result::ok)
        {
            if let Some(n) = line.strip_prefix("progress ") {
                done = n.parse().unwrap_or(done);
            } else {
                println!("{line}");
                last = line;
            }
        }
    }
    let status = child.wait().context("waiting for a fuzzing child")?;
    if status.success() {
        let n = last
            .split_whitespace()
            .nth(1)
            .and_then(|n| n.parse().ok())
            .unwrap_or(done);
        return Ok(Ok(n));
    }
    if status.code() == Some(1) {
        return Ok(Err(format!("{name}: {last}")));
    }
    // Aborted or hung: replay up to where it ended, writing each input down first.
    let record = record_path(name);
    let replay = Command::new(&exe)
        .args(["--child", name, "--seed", &args.seed.to_string()])
        .args(["--replay", &(done + 2000).to_string()])
        .stdout(Stdio::null())
        .status()
        .context("replaying a fuzzing child")?;
    let input = std::fs::read_to_string(&record).unwrap_or_default();
    let kept = keep(name, &input)?;
    Ok(Err(format!(
        "{name}: the child ended abnormally ({status}; replay {replay}); its last input kept in {}",
        kept.display()
    )))
}

fn record_path(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("softleg-fuzz-{name}-last-input.txt"))
}

/// The child: one target's session; a watchdog ends it (exit 2) on a hang.
fn child(t: &softleg_fuzz::Target, args: &Args) -> Result<()> {
    static STARTED_MS: AtomicU64 = AtomicU64::new(0);
    let clock = Instant::now();
    std::thread::spawn(move || {
        loop {
            std::thread::sleep(Duration::from_millis(500));
            let started = STARTED_MS.load(Ordering::Relaxed);
            let now = clock.elapsed().as_millis() as u64;
            if started > 0 && now.saturating_sub(started) > HANG_S * 1000 {
                eprintln!("softleg-fuzz: an input has run for over {HANG_S} s: a hang");
                std::process::exit(2);
            }
        }
    });
    std::panic::set_hook(Box::new(|_| {}));
    let record = record_path(t.name);
    let replaying = args.replay.is_some();
    let before = |k: u64, input: &str| {
        STARTED_MS.store(clock.elapsed().as_millis().max(1) as u64, Ordering::Relaxed);
        if replaying {
            // Best effort: a replay that cannot write keeps nothing, and says so by its file.
            let _ = std::fs::write(&record, input);
        } else if k.is_multiple_of(1000) {
            println!("progress {k}");
        }
    };
    let session = softleg_fuzz::Session {
        budget: if replaying {
            Duration::from_secs(3600)
        } else {
            Duration::from_secs_f64(args.seconds)
        },
        max_executions: args.replay.unwrap_or(u64::MAX),
        before: &before,
    };
    match softleg_fuzz::fuzz_session(t, &session, args.seed) {
        Ok(s) => {
            println!(
                "{:<15} {:>8} executions in {} s, slowest input {:.3} s, no crash",
                s.target, s.executions, args.seconds, s.slowest_s
            );
            Ok(())
        }
        Err(crash) => {
            let path = keep(crash.target, &crash.input)?;
            println!(
                "{} panicked: {} (input kept in {})",
                crash.target,
                crash.message,
                path.display()
            );
            std::process::exit(1);
        }
    }
}

/// Writes a crash's input to the target's regressions folder, named by its hash.
fn keep(target: &str, input: &str) -> Result<PathBuf> {
    let dir = root().join("crates/fuzz/regressions").join(target);
    std::fs::create_dir_all(&dir).with_context(|| format!("cannot create {}", dir.display()))?;
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for b in input.bytes() {
        h = (h ^ u64::from(b)).wrapping_mul(0x0100_0000_01b3);
    }
    let path: PathBuf = Path::new(&dir).join(format!("crash-{h:016x}.txt"));
    std::fs::write(&path, input).with_context(|| format!("cannot write {}", path.display()))?;
    Ok(path)
}
