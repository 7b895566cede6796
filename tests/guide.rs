//! The documentation runs: `README.md`, `ARCHITECTURE.md` and every page of `docs/`, checked as
//! a reader uses them.
//!
//! - Every link into the repository resolves, and every `#anchor` names a heading of the page it
//!   points into (GitHub's rule for heading anchors).
//! - Every fenced block says what it is, by the first words of its info string:
//!   - `rust`: a doctest of `softleg-scenario`, whose `lib.rs` includes every page with one;
//!   - `sh`: run here, in the page's order, in a scratch folder holding copies of `scenarios/`
//!     and `assets/`; `softleg` (and `softleg-fuzz`) is the binary under test, and `cargo run
//!     --release --` and `cargo run --release --example NAME --` stand for the binaries the test
//!     build made; the block must exit with status 0;
//!   - `sh ci`: too long for a test (a clean build, the whole suite, the shipped sweeps): every
//!     command in it is one that `.ci/run` or a script in `scripts/` runs, verbatim once
//!     `./target/release/softleg` is read as `softleg` and `"$out_dir/` as `out/`;
//!   - `sh manual`: needs what CI does not have (a screen and a viewer window, a Slurm cluster of
//!     your own): checked by `bash -n` and for every repository path it names, not run;
//!   - `toml file=NAME`: written to the scratch folder before the commands after it run;
//!   - `toml`: a scenario fragment, parsed by the scenario parser (with `duration_s` and
//!     `payload_kg` put in front where it has none);
//!   - `text`: formulas and printed output; `text output` is output of the `sh` block before it,
//!     and each of its lines must be a line that block printed (on stdout or stderr), in order.
//! - The README stays at most 200 lines.
#![allow(clippy::unwrap_used, clippy::expect_used)]

mod common;

use common::markdown::{Block, blocks};

use std::path::{Path, PathBuf};
use std::process::Command;

fn repo(path: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join(path)
}

/// The pages: the README, ARCHITECTURE.md and every Markdown file under `docs/`.
fn pages() -> Vec<PathBuf> {
    let mut pages = vec![repo("README.md"), repo("ARCHITECTURE.md")];
    let mut docs: Vec<PathBuf> = std::fs::read_dir(repo("docs"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "md"))
        .collect();
    docs.sort();
    pages.extend(docs);
    pages
}

fn read(path: &Path) -> String {
    std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn name(path: &Path) -> String {
    path.strip_prefix(env!("CARGO_MANIFEST_DIR"))
        .unwrap_or(path)
        .display()
        .to_string()
}

/// GitHub's anchor of a heading: lower case, punctuation dropped, spaces to hyphens.
fn slug(heading: &str) -> String {
    heading
        .trim()
        .to_lowercase()
        .chars()
        .filter(|c| c.is_alphanumeric() || *c == ' ' || *c == '-' || *c == '_')
        .map(|c| if c == ' ' { '-' } else { c })
        .collect()
}

/// The anchors of a page's headings, with GitHub's `-1`, `-2` for repeats.
fn anchors(text: &str) -> Vec<String> {
    let (_, prose) = blocks(text);
    let mut seen: Vec<String> = Vec::new();
    for line in prose.lines() {
        let Some(heading) = line
            .strip_prefix('#')
            .map(|h| h.trim_start_matches('#'))
            .filter(|h| h.starts_with(' '))
        else {
            continue;
        };
        let base = slug(heading);
        let repeats = seen
            .iter()
            .filter(|s| {
                **s == base
                    || s.strip_prefix(&format!("{base}-"))
                        .is_some_and(|n| n.parse::<u32>().is_ok())
            })
            .count();
        seen.push(if repeats == 0 {
            base
        } else {
            format!("{base}-{repeats}")
        });
    }
    seen
}

/// The targets of the Markdown links (and images) in a page's text outside code blocks and
/// inline code.
fn links(prose: &str) -> Vec<String> {
    let mut targets = Vec::new();
    for line in prose.lines() {
        // Inline code is not a link.
        let plain: String = line
            .split('`')
            .enumerate()
            .filter(|(i, _)| i % 2 == 0)
            .map(|(_, s)| s)
            .collect::<Vec<_>>()
            .join(" ");
        let mut rest = plain.as_str();
        while let Some(at) = rest.find("](") {
            let after = &rest[at + 2..];
            let end = after.find(')').unwrap_or(after.len());
            targets.push(after[..end].trim().to_string());
            rest = &after[end..];
        }
    }
    targets
}

#[test]
fn every_link_into_the_repository_resolves() {
    let mut broken = Vec::new();
    let mut checked = 0;
    for page in pages() {
        let (_, prose) = blocks(&read(&page));
        for target in links(&prose) {
            if target.starts_with("http://")
                || target.starts_with("https://")
                || target.starts_with("mailto:")
            {
                continue;
            }
            checked += 1;
            let (path, anchor) = match target.split_once('#') {
                Some((p, a)) => (p, Some(a)),
                None => (target.as_str(), None),
            };
            let file = if path.is_empty() {
                page.clone()
            } else {
                page.parent().unwrap().join(path)
            };
            if !file.exists() {
                broken.push(format!("{}: {target}: no such file", name(&page)));
                continue;
            }
            if let Some(anchor) = anchor
                && !anchors(&read(&file)).iter().any(|a| a == anchor)
            {
                broken.push(format!(
                    "{}: {target}: no heading with that anchor",
                    name(&page)
                ));
            }
        }
    }
    assert!(
        checked > 50,
        "only {checked} links found: is the parser right?"
    );
    assert!(broken.is_empty(), "broken links:\n{}", broken.join("\n"));
}

#[test]
fn the_link_checker_finds_a_broken_anchor_and_a_missing_file() {
    let text = "# A page\n\n## Second `part`, here\n\nsee [x](#second-part-here) and [y](#nope)\n\n```sh\n[z](in-code.md)\n```\n";
    assert_eq!(anchors(text), ["a-page", "second-part-here"]);
    assert_eq!(links(&blocks(text).1), ["#second-part-here", "#nope"]);
    assert_eq!(
        slug("7. The device: its `controllers`!"),
        "7-the-device-its-controllers"
    );
}

#[test]
fn every_block_says_what_it_is() {
    let mut wrong = Vec::new();
    for page in pages() {
        let (found, _) = blocks(&read(&page));
        for b in &found {
            let known = match b.kind() {
                "rust" => true,
                "sh" => b.info.len() == 1 || b.has("ci") || b.has("manual"),
                "toml" => b.info.len() == 1 || b.file().is_some(),
                "text" => b.info.len() == 1 || b.has("output"),
                _ => false,
            };
            if !known {
                wrong.push(format!(
                    "{} line {}: ```{}",
                    name(&page),
                    b.line,
                    b.info.join(" ")
                ));
            }
        }
    }
    assert!(
        wrong.is_empty(),
        "blocks the guide's test cannot run or check:\n{}",
        wrong.join("\n")
    );
}

#[test]
fn every_page_with_rust_is_a_doctest() {
    let lib = read(&repo("crates/scenario/src/lib.rs"));
    for page in pages() {
        let (found, _) = blocks(&read(&page));
        if found.iter().any(|b| b.kind() == "rust") {
            let include = format!("include_str!(\"../../../{}\")", name(&page));
            assert!(
                lib.contains(&include),
                "{}: has Rust blocks but crates/scenario/src/lib.rs does not include it ({include})",
                name(&page)
            );
        }
    }
}

#[test]
fn the_readme_is_at_most_200_lines() {
    let lines = read(&repo("README.md")).lines().count();
    assert!(lines <= 200, "README.md has {lines} lines");
}

/// The recording's entity table (chapter 10) names every series a run records, as
/// `ACTUATOR_SERIES` declares it (`plots/JOINT/PATH`; `{a,b}` in the table stands for each).
#[test]
fn the_recording_chapter_names_every_recorded_series() {
    let text = read(&repo("docs/10-recordings.md"));
    let mut paths: Vec<String> = Vec::new();
    for row in text.lines().filter(|l| l.starts_with("| `plots/JOINT/")) {
        let cell = row.split('`').nth(1).unwrap();
        match (cell.find('{'), cell.find('}')) {
            (Some(open), Some(close)) => {
                for choice in cell[open + 1..close].split(',') {
                    paths.push(format!("{}{choice}{}", &cell[..open], &cell[close + 1..]));
                }
            }
            _ => paths.push(cell.to_string()),
        }
    }
    let mut recorded = 0;
    for q in softleg_scenario::series::ACTUATOR_SERIES {
        if let Some(r) = &q.recorded {
            let path = format!("plots/JOINT/{}", r.path);
            assert!(
                paths.contains(&path),
                "docs/10-recordings.md: the entity table has no row for {path} ({})",
                q.name
            );
            recorded += 1;
        }
    }
    assert!(recorded >= 10, "{recorded}");
}

/// The README shows the main job's output; the first chapter shows it as `text output`, which
/// its test checks against the binary: every line the README shows must be one of those.
#[test]
fn the_readme_s_output_is_the_first_chapter_s_checked_output() {
    let (readme, _) = blocks(&read(&repo("README.md")));
    let (chapter, _) = blocks(&read(&repo("docs/01-first-run.md")));
    let checked: Vec<&str> = chapter
        .iter()
        .filter(|b| b.kind() == "text" && b.has("output"))
        .flat_map(|b| b.body.lines())
        .collect();
    let shown: Vec<&str> = readme
        .iter()
        .filter(|b| b.kind() == "text")
        .flat_map(|b| b.body.lines())
        .collect();
    assert!(shown.len() > 10, "{shown:?}");
    for line in shown {
        assert!(
            checked.contains(&line),
            "README.md shows a line docs/01-first-run.md does not check:\n{line}"
        );
    }
}

#[test]
fn every_scenario_fragment_parses() {
    let mut parsed = 0;
    for page in pages() {
        let (found, _) = blocks(&read(&page));
        for b in found
            .iter()
            .filter(|b| b.kind() == "toml" && b.file().is_none())
        {
            let text = common::scenario_from_fragment(&b.body);
            let source = format!("{} line {}", name(&page), b.line);
            if let Err(e) = softleg_scenario::file::ScenarioFile::parse(&text, &source) {
                panic!("{source}: the fragment does not parse as a scenario: {e}\n{text}");
            }
            parsed += 1;
        }
    }
    assert!(parsed >= 5, "{parsed}");
}

/// The commands of a block, a line each, with `\` continuations joined and comments dropped.
fn commands(body: &str) -> Vec<String> {
    let mut out = Vec::new();
    let mut current = String::new();
    for line in body.lines() {
        let line = line.trim();
        if line.starts_with('#') || (line.is_empty() && current.is_empty()) {
            continue;
        }
        if let Some(head) = line.strip_suffix('\\') {
            current.push_str(head);
            continue;
        }
        current.push_str(line);
        // A trailing `# comment` is not part of the command.
        let command = match current.find(" #") {
            Some(at) => current[..at].trim_end().to_string(),
            None => current.trim_end().to_string(),
        };
        out.push(command);
        current.clear();
    }
    out
}

#[test]
fn every_ci_command_is_one_ci_runs() {
    let normal = |text: String| {
        text.replace("./target/release/softleg", "softleg")
            .replace("\"$out_dir/", "out/")
            .replace("\"$out_dir\"", "out")
            .replace('"', "")
    };
    let ci = normal(read(&repo(".ci/run")));
    let scripts: String = normal(
        std::fs::read_dir(repo("scripts"))
            .unwrap()
            .map(|e| read(&e.unwrap().path()))
            .collect(),
    );
    let mut missing = Vec::new();
    for page in pages() {
        let (found, _) = blocks(&read(&page));
        for b in found.iter().filter(|b| b.kind() == "sh" && b.has("ci")) {
            for c in commands(&b.body) {
                let c = c.replace('"', "");
                if !ci.contains(&c) && !scripts.contains(&c) {
                    missing.push(format!("{} line {}: {c}", name(&page), b.line));
                }
            }
        }
    }
    assert!(
        missing.is_empty(),
        "commands marked `ci` that neither .ci/run nor scripts/ run:\n{}",
        missing.join("\n")
    );
}

#[test]
fn every_manual_block_is_shell_and_names_files_that_exist() {
    let mut wrong = Vec::new();
    for page in pages() {
        let (found, _) = blocks(&read(&page));
        for b in found.iter().filter(|b| b.kind() == "sh" && b.has("manual")) {
            let syntax = Command::new("bash")
                .args(["-n", "-c", &b.body])
                .output()
                .unwrap();
            if !syntax.status.success() {
                wrong.push(format!(
                    "{} line {}: {}",
                    name(&page),
                    b.line,
                    String::from_utf8_lossy(&syntax.stderr)
                ));
            }
            for word in b.body.split_whitespace() {
                let word = word.trim_matches(|c| c == '"' || c == '\'');
                let in_repo = ["scripts/", "scenarios/", "assets/", "crates/"]
                    .iter()
                    .any(|d| word.starts_with(d));
                if in_repo && !repo(word).exists() {
                    wrong.push(format!(
                        "{} line {}: {word}: no such file",
                        name(&page),
                        b.line
                    ));
                }
            }
        }
    }
    assert!(wrong.is_empty(), "{}", wrong.join("\n"));
}

/// A scratch folder with copies of the shipped scenarios and assets, as a clone has them.
fn workspace(page: &str) -> PathBuf {
    let dir = common::scratch(&format!("guide-{}", page.replace(['/', '.'], "-")));
    for sub in ["scenarios", "assets"] {
        copy_dir(&repo(sub), &dir.join(sub));
    }
    dir
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let p = e.unwrap().path();
        let target = to.join(p.file_name().unwrap());
        if p.is_dir() {
            copy_dir(&p, &target);
        } else {
            std::fs::copy(&p, &target).unwrap();
        }
    }
}

/// The script a shell block runs: `cargo run` forms replaced by the binaries the test build made.
fn script(body: &str) -> String {
    let bin = Path::new(env!("CARGO_BIN_EXE_softleg"))
        .parent()
        .unwrap()
        .to_path_buf();
    let mut text = body.replace("cargo run --release -p softleg-fuzz --", "softleg-fuzz");
    while let Some(at) = text.find("cargo run --release --example ") {
        let rest = &text[at + "cargo run --release --example ".len()..];
        let example = rest.split_whitespace().next().unwrap().to_string();
        let end = at + "cargo run --release --example ".len() + example.len();
        let tail = text[end..]
            .trim_start()
            .strip_prefix("--")
            .unwrap_or(&text[end..])
            .to_string();
        let path = bin.join("examples").join(&example);
        text = format!("{}{}{}", &text[..at], path.display(), tail);
    }
    text.replace("cargo run --release --", "softleg")
}

/// Runs a page's shell blocks in order and checks the printed lines shown after them.
fn run_page(page: &str) {
    let path = repo(page);
    let (found, _) = blocks(&read(&path));
    let dir = workspace(page);
    let bin = Path::new(env!("CARGO_BIN_EXE_softleg"))
        .parent()
        .unwrap()
        .to_path_buf();
    let path_var = format!(
        "{}:{}",
        bin.display(),
        std::env::var("PATH").unwrap_or_default()
    );
    let mut last: Option<(String, String, usize)> = None;
    let mut ran = 0;
    for b in &found {
        match b.kind() {
            "toml" => {
                if let Some(file) = b.file() {
                    std::fs::write(dir.join(file), &b.body).unwrap();
                }
            }
            "sh" if b.info.len() == 1 => {
                let out = Command::new("bash")
                    .args(["-euo", "pipefail", "-c", &script(&b.body)])
                    .current_dir(&dir)
                    .env("PATH", &path_var)
                    .output()
                    .unwrap();
                let stdout = String::from_utf8_lossy(&out.stdout).to_string();
                let stderr = String::from_utf8_lossy(&out.stderr).to_string();
                assert!(
                    out.status.success(),
                    "{page} line {}: the block failed ({}):\n{}\nstdout:\n{stdout}\nstderr:\n{stderr}",
                    b.line,
                    out.status,
                    b.body
                );
                last = Some((stdout, stderr, b.line));
                ran += 1;
            }
            "text" if b.has("output") => {
                let (stdout, stderr, at) = last.as_ref().unwrap_or_else(|| {
                    panic!("{page} line {}: output with no command before it", b.line)
                });
                check_output(page, b, stdout, stderr, *at);
            }
            _ => {}
        }
    }
    assert!(ran > 0, "{page}: no shell block ran");
}

/// Each line of an output block is a line the command printed; lines of one stream in order.
fn check_output(page: &str, b: &Block, stdout: &str, stderr: &str, at: usize) {
    let mut next = [0usize, 0usize];
    let streams = [
        stdout.lines().collect::<Vec<_>>(),
        stderr.lines().collect::<Vec<_>>(),
    ];
    for want in b.body.lines().filter(|l| !l.trim().is_empty()) {
        let found = (0..2).find_map(|s| {
            streams[s][next[s]..]
                .iter()
                .position(|l| l.trim_end() == want.trim_end())
                .map(|i| (s, next[s] + i))
        });
        match found {
            Some((s, i)) => next[s] = i + 1,
            None => panic!(
                "{page} line {}: the command at line {at} did not print (in this order):\n{want}\nstdout:\n{stdout}\nstderr:\n{stderr}",
                b.line
            ),
        }
    }
}

/// One test per page with shell blocks, so that pages run in parallel.
macro_rules! page_runs {
    ($($test:ident: $page:literal,)*) => {
        $(#[test] fn $test() { run_page($page); })*

        #[test]
        fn every_page_with_shell_blocks_is_run() {
            let run: Vec<&str> = vec![$($page),*];
            for page in pages() {
                let (found, _) = blocks(&read(&page));
                if found.iter().any(|b| b.kind() == "sh" && b.info.len() == 1) {
                    let page = name(&page);
                    assert!(run.contains(&page.as_str()), "{page} has shell blocks but no test runs them: add it to page_runs!");
                }
            }
        }
    };
}

page_runs! {
    the_first_run_chapter_runs: "docs/01-first-run.md",
    the_bench_chapter_runs: "docs/03-bench.md",
    the_nets_chapter_runs: "docs/04-nets.md",
    the_wearer_chapter_runs: "docs/06-wearer.md",
    the_controllers_chapter_runs: "docs/07-controllers.md",
    the_faults_chapter_runs: "docs/08-faults.md",
    the_contributing_chapter_runs: "docs/13-contributing.md",
}
