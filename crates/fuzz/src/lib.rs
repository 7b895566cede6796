//! Mutation fuzzing of every input softleg reads.
//!
//! Each [`Target`] is one reader (a scenario file, a sweep file, a bench protocol, a bench log,
//! a run's CSV, a net file, a sensors file, a URDF, a sweep's record and its results), seeded
//! with the shipped files. [`fuzz`] mutates the seeds (bytes flipped, inserted, cut and
//! repeated; lines dropped, repeated and swapped; numbers and strings replaced by the values
//! parsers get wrong: NaN, infinities, huge and negative numbers, empty and very long strings;
//! two seeds spliced) and feeds each input to its reader: any result or error is fine, a panic
//! is a crash. The stable toolchain has no coverage-guided fuzzer (`cargo fuzz` needs nightly),
//! hence a mutation loop; the crashes it finds are kept under `crates/fuzz/regressions/` and
//! replayed by this crate's tests.
#![warn(missing_docs)]

use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use softleg_bench::rng::SeededRng;

/// The largest input a mutation may grow to, bytes: a file of a few hundred kB is no test of a
/// parser the fuzzer could not reach by a smaller one, and it keeps executions fast.
const MAX_INPUT: usize = 256 * 1024;

/// One reader under test.
pub struct Target {
    /// Its name (the folder of its regressions).
    pub name: &'static str,
    /// The shipped inputs it starts from.
    pub seeds: Vec<String>,
    /// Reads one input; it must return (with any result), never panic.
    pub run: Box<dyn Fn(&str) + Sync>,
}

/// What a fuzzing session of one target did.
#[derive(Debug, Clone, PartialEq)]
pub struct Stats {
    /// The target.
    pub target: &'static str,
    /// Inputs fed.
    pub executions: u64,
    /// The slowest input, s.
    pub slowest_s: f64,
}

/// An input that made a reader panic.
#[derive(Debug, Clone, PartialEq)]
pub struct Crash {
    /// The target.
    pub target: &'static str,
    /// The input.
    pub input: String,
    /// The panic's message.
    pub message: String,
}

fn read_seed(root: &Path, rel: &str) -> Option<String> {
    std::fs::read_to_string(root.join(rel)).ok()
}

/// Every target, seeded from the repository at `root`.
pub fn targets(root: &Path) -> Vec<Target> {
    let seeds = |files: &[&str]| -> Vec<String> {
        files.iter().filter_map(|f| read_seed(root, f)).collect()
    };
    let scenarios = shipped_tomls(root);
    let (sweeps, plain): (Vec<String>, Vec<String>) =
        scenarios.into_iter().partition(|t| t.contains("[axes]"));
    let assets = root.join("scenarios");
    let sweep_dir = assets.clone();
    vec![
        Target {
            name: "scenario",
            seeds: plain,
            run: Box::new(move |text| {
                let Ok(s) = softleg_scenario::Scenario::from_text(
                    text,
                    "fuzz",
                    Some(assets.clone()),
                    "fuzz",
                ) else {
                    return;
                };
                // Set-up reads every field (the leg, the nets, the channels, the wearer) but
                // runs no step.
                if let Ok(a) = s.assets() {
                    let _ = softleg_scenario::Simulation::new(&s, &a);
                }
            }),
        },
        Target {
            name: "sweep",
            seeds: sweeps,
            run: Box::new(move |text| {
                let _ = softleg_sweep::Sweep::from_text(text, Some(&sweep_dir), "fuzz");
            }),
        },
        Target {
            name: "bench-protocol",
            seeds: vec![
                "samples = 64\nseed = 3\n".into(),
                "samples = 200\nsample_period_s = 0.05\nhold_angles_deg = [40.0, 90.0, 157.1]\n\
                 ambient_temp_c = 21.0\n[sensors]\nerror_scale = 1.0\n"
                    .into(),
            ],
            run: Box::new(|text| {
                let _ = softleg_bench::BenchConfig::from_toml(text, "fuzz");
            }),
        },
        Target {
            name: "bench-log",
            seeds: seeds(&["assets/bench/bench.csv"])
                .into_iter()
                .map(|t| t.lines().take(60).collect::<Vec<_>>().join("\n") + "\n")
                .collect(),
            run: Box::new(|text| {
                let _ = softleg_bench::BenchLog::parse_csv(text, "fuzz");
            }),
        },
        Target {
            name: "run-csv",
            seeds: vec![
                "time_s,knee_angle_deg,knee_pressure_kpa\n0.0,40.0,1.2\n0.05,40.5,3.0\n".into(),
            ],
            run: Box::new(|text| {
                let _ = softleg_scenario::Series::parse_csv(text, "fuzz");
            }),
        },
        Target {
            name: "net",
            seeds: seeds(&["assets/nets/net_b.json", "assets/nets/net_c.json"]),
            run: Box::new(|text| {
                let _ = softleg_nets::NetFile::parse(text, "fuzz");
            }),
        },
        Target {
            name: "sensors",
            seeds: seeds(&[
                "assets/nets/sensors.json",
                "assets/bench/bench.sensors.json",
            ]),
            run: Box::new(|text| {
                let _ = softleg_bench::sensors::SessionSensors::parse(text, "fuzz");
            }),
        },
        Target {
            name: "urdf",
            seeds: seeds(&["assets/leg.urdf"]),
            run: Box::new(|text| {
                if let Ok(d) = softleg_leg::parse_urdf(text, "fuzz") {
                    let _ = softleg_leg::Leg::new(d, &softleg_leg::LegConfig::default());
                }
            }),
        },
        results_target(),
    ]
}

/// Every TOML file under `scenarios/` (scenarios and sweeps), in name order.
fn shipped_tomls(root: &Path) -> Vec<String> {
    std::fs::read_dir(root.join("scenarios"))
        .map(|d| {
            let mut v: Vec<PathBuf> = d.filter_map(|e| e.ok().map(|e| e.path())).collect();
            v.sort();
            v
        })
        .unwrap_or_default()
        .into_iter()
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .filter_map(|p| std::fs::read_to_string(p).ok())
        .collect()
}

/// The target of a sweep's record (`sweep.json`, which merge reads) and results
/// (`results.csv`, which resume reads), both read from a directory.
fn results_target() -> Target {
    let results_dir = std::env::temp_dir().join(format!("softleg-fuzz-{}", std::process::id()));
    let sweep_columns: Vec<String> = ["index", "payload_kg", "outcome", "wall_s"]
        .map(String::from)
        .to_vec();
    Target {
            name: "sweep-results",
            seeds: vec![
                "index,payload_kg,outcome,wall_s\n0,0,completed,0.1\n1,7.5,not completed,0.2\n"
                    .into(),
                "{\"sweep_sha256\":\"ab\",\"softleg_version\":\"0.1.0\",\"model_sha256\":[[\"urdf\",\"cd\"]],\"points\":2,\"axes\":[\"payload_kg\"],\"heatmaps\":[\"completed\"]}"
                    .into(),
            ],
            run: Box::new(move |text| {
                // Resume reads results.csv; merge reads sweep.json: both from a directory.
                let dir = results_dir.join(format!("{:?}", std::thread::current().id()));
                if std::fs::create_dir_all(&dir).is_err() {
                    return;
                }
                let _ = std::fs::write(dir.join("results.csv"), text);
                let _ = std::fs::write(dir.join("sweep.json"), text);
                let _ = softleg_sweep::Table::read(&dir.join("results.csv"), &sweep_columns);
                let _ = softleg_sweep::Key::read(&dir);
            }),
        }
}

/// Values parsers get wrong, for numbers and strings.
const NUMBERS: &[&str] = &[
    "0",
    "-0",
    "-1",
    "1e308",
    "-1e308",
    "1e-320",
    "nan",
    "inf",
    "-inf",
    "18446744073709551616",
    "9007199254740993",
    "4294967296",
    "1e9",
    "0.0",
    "-0.0",
    "1e400",
    "999999999999",
];
const STRINGS: &[&str] = &[
    "\"\"",
    "\"x\"",
    "\"../../../etc\"",
    "\"\u{1F600}\"",
    "[]",
    "{}",
];

fn pick<'a>(rng: &mut SeededRng, items: &'a [&'a str]) -> &'a str {
    items[(rng.uniform() * items.len() as f64) as usize % items.len()]
}

fn index(rng: &mut SeededRng, n: usize) -> usize {
    if n == 0 {
        0
    } else {
        ((rng.uniform() * n as f64) as usize).min(n - 1)
    }
}

/// One mutation of `input` (a seed or an earlier mutant), sometimes spliced with `other`.
pub fn mutate(rng: &mut SeededRng, input: &str, other: &str) -> String {
    let mut bytes = input.as_bytes().to_vec();
    let rounds = 1 + index(rng, 4);
    for _ in 0..rounds {
        let n = bytes.len();
        match index(rng, 10) {
            0 if n > 0 => {
                let i = index(rng, n);
                bytes[i] ^= 1 << index(rng, 8);
            }
            1 => {
                let i = index(rng, n + 1);
                bytes.insert(i, (rng.uniform() * 256.0) as u8);
            }
            2 if n > 0 => {
                let i = index(rng, n);
                let len = 1 + index(rng, 32.min(n - i));
                bytes.drain(i..(i + len).min(n));
            }
            3 if n > 0 => {
                let i = index(rng, n);
                let len = 1 + index(rng, 64.min(n - i));
                let chunk: Vec<u8> = bytes[i..(i + len).min(n)].to_vec();
                let at = index(rng, n + 1);
                bytes.splice(at..at, chunk);
            }
            4 | 5 => bytes = replace_token(rng, &bytes, true),
            6 => bytes = replace_token(rng, &bytes, false),
            7 => bytes = lines(rng, &bytes),
            8 => {
                let o = other.as_bytes();
                let (a, b) = (index(rng, n + 1), index(rng, o.len() + 1));
                bytes.truncate(a);
                bytes.extend_from_slice(&o[b..]);
            }
            _ => {}
        }
    }
    bytes.truncate(MAX_INPUT);
    String::from_utf8_lossy(&bytes).into_owned()
}

/// Replaces one number (or one quoted string) of the text by an awkward value.
fn replace_token(rng: &mut SeededRng, bytes: &[u8], number: bool) -> Vec<u8> {
    let text = String::from_utf8_lossy(bytes);
    let starts: Vec<usize> = text
        .char_indices()
        .filter(|(i, c)| {
            let before = text[..*i].chars().last();
            if number {
                c.is_ascii_digit() && !before.is_some_and(|b| b.is_ascii_alphanumeric() || b == '.')
            } else {
                *c == '"'
            }
        })
        .map(|(i, _)| i)
        .collect();
    if starts.is_empty() {
        return bytes.to_vec();
    }
    let start = starts[index(rng, starts.len())];
    let rest = &text[start..];
    let len = if number {
        rest.find(|c: char| !(c.is_ascii_alphanumeric() || matches!(c, '.' | '-' | '+' | '_')))
            .unwrap_or(rest.len())
    } else {
        rest[1..].find('"').map_or(rest.len(), |e| e + 2)
    };
    let with = if number {
        pick(rng, NUMBERS).to_string()
    } else if rng.uniform() < 0.2 {
        format!("\"{}\"", "x".repeat(10_000))
    } else {
        pick(rng, STRINGS).to_string()
    };
    let mut out = text[..start].to_string();
    out.push_str(&with);
    out.push_str(&text[start + len..]);
    out.into_bytes()
}

/// Drops, repeats or swaps lines.
fn lines(rng: &mut SeededRng, bytes: &[u8]) -> Vec<u8> {
    let text = String::from_utf8_lossy(bytes);
    let mut l: Vec<&str> = text.lines().collect();
    if l.is_empty() {
        return bytes.to_vec();
    }
    let (i, j) = (index(rng, l.len()), index(rng, l.len()));
    match index(rng, 3) {
        0 => {
            l.remove(i);
        }
        1 => l.insert(j, l[i]),
        _ => l.swap(i, j),
    }
    let mut out = l.join("\n");
    out.push('\n');
    out.into_bytes()
}

/// Feeds one input to a target: `Err` with the panic's message if it panicked.
pub fn feed(target: &Target, input: &str) -> Result<(), String> {
    catch_unwind(AssertUnwindSafe(|| (target.run)(input))).map_err(|e| {
        e.downcast_ref::<String>()
            .cloned()
            .or_else(|| e.downcast_ref::<&str>().map(|s| (*s).to_string()))
            .unwrap_or_else(|| "a panic without a message".into())
    })
}

/// How long a session runs, and what it does before each input.
pub struct Session<'a> {
    /// Stop after this long.
    pub budget: Duration,
    /// Stop after this many inputs (a replay).
    pub max_executions: u64,
    /// Called with each input before it is fed (a replay writes it down, so that an input
    /// that aborts the process, such as one exhausting the memory, is kept).
    pub before: &'a dyn Fn(u64, &str),
}

/// Fuzzes `target` for `budget` from `seed`: the seeds first, then mutants of the seeds and of
/// accepted mutants. Stops at the first crash.
pub fn fuzz(target: &Target, budget: Duration, seed: u64) -> Result<Stats, Crash> {
    fuzz_session(
        target,
        &Session {
            budget,
            max_executions: u64::MAX,
            before: &|_, _| {},
        },
        seed,
    )
}

/// [`fuzz`] under a [`Session`]'s limits. The inputs depend on `seed` alone, never on time: a
/// session of the same seed and target feeds the same inputs in the same order.
pub fn fuzz_session(target: &Target, session: &Session, seed: u64) -> Result<Stats, Crash> {
    let budget = session.budget;
    let mut rng = SeededRng::new(seed);
    let mut pool: Vec<String> = target.seeds.clone();
    if pool.is_empty() {
        pool.push(String::new());
    }
    let mut stats = Stats {
        target: target.name,
        executions: 0,
        slowest_s: 0.0,
    };
    let clock = Instant::now();
    let mut k = 0usize;
    while clock.elapsed() < budget && stats.executions < session.max_executions {
        let input = if k < target.seeds.len() {
            target.seeds[k].clone()
        } else {
            let a = &pool[index(&mut rng, pool.len())];
            let b = &pool[index(&mut rng, pool.len())];
            mutate(&mut rng, a, b)
        };
        k += 1;
        (session.before)(stats.executions, &input);
        let started = Instant::now();
        let outcome = feed(target, &input);
        stats.slowest_s = stats.slowest_s.max(started.elapsed().as_secs_f64());
        stats.executions += 1;
        if let Err(message) = outcome {
            return Err(Crash {
                target: target.name,
                input,
                message,
            });
        }
        // Keep a few mutants as new parents, so that mutations pile up.
        if pool.len() < 64 && rng.uniform() < 0.05 {
            pool.push(input);
        }
    }
    Ok(stats)
}
