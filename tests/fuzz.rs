//! Offline fuzzing of the command line: mutated scenario files, g2o files and NMEA logs go through
//! `dgpmp2 plan`, `plan --colregs`, `sim`, `sim --ais`, `ais` and `g2o` exactly as a user runs them, each
//! in its own process under a memory limit and a time limit. Every run must end, in time, with
//! either a named error (exit 1, `error: …` on stderr) or an answer (exit 0, or 3 for an honest but
//! unsafe answer) whose JSON numbers are all finite. A panic (101), an abort (134, an allocation
//! over the limit), a kill by the timeout or a NaN is a failure, and the mutant is saved under
//! `target/fuzz-failures/` to reproduce it.
//!
//! The mutants come from proptest with a fixed seed (so a run is repeatable): 1–4 edits of a seed
//! file (a number replaced by a hostile one, a line deleted, duplicated or swapped, the text cut,
//! a byte changed). The test command runs `FUZZ_CASES` (default 150) of them; the long run is
//!
//! ```text
//! FUZZ_CASES=20000 cargo test --release --test fuzz -- --nocapture
//! ```
//!
//! (`FUZZ_SEED` picks another sequence of mutants).

use std::io::Read as _;
use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestCaseError, TestRng, TestRunner};

/// Each run's wall-clock limit.
const TIME_LIMIT: Duration = Duration::from_secs(30);
/// Each run's address-space limit (through `prlimit`, where it exists), bytes.
const MEMORY_LIMIT: u64 = 3 << 30;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

#[derive(Debug, Clone, Copy, PartialEq)]
enum Kind {
    Scenario,
    G2o,
    Nmea,
}

struct SeedFile {
    kind: Kind,
    name: String,
    text: String,
}

/// The seed files: every shipped scenario (map images made absolute), small pose graphs and the
/// AIS samples and logs.
fn seeds() -> Vec<SeedFile> {
    let mut out = Vec::new();
    let mut stack = vec![root().join("scenarios")];
    let mut scenarios = Vec::new();
    while let Some(dir) = stack.pop() {
        for e in std::fs::read_dir(&dir).unwrap().flatten() {
            let p = e.path();
            if p.is_dir() {
                stack.push(p);
            } else if p.extension().is_some_and(|x| x == "toml") {
                scenarios.push(p);
            }
        }
    }
    scenarios.sort();
    for p in scenarios {
        let dir = p.parent().unwrap().to_path_buf();
        let text: String = std::fs::read_to_string(&p)
            .unwrap()
            .lines()
            .map(|l| match l.trim_start().strip_prefix("image = \"").and_then(|r| r.split_once('"')) {
                Some((img, rest)) => format!("image = \"{}\"{rest}", dir.join(img).display()),
                None => l.to_string(),
            })
            .collect::<Vec<_>>()
            .join("\n");
        out.push(SeedFile { kind: Kind::Scenario, name: p.display().to_string(), text });
    }
    // a 20-pose piece of M3500 with the edges among its poses, and the hostile g2o files
    let m3500 = std::fs::read_to_string(root().join("data/posegraph/M3500.g2o")).unwrap();
    let small: Vec<&str> = m3500
        .lines()
        .filter(|l| {
            let f: Vec<&str> = l.split_whitespace().collect();
            match f.first() {
                Some(&"VERTEX_SE2") => f[1].parse::<u64>().is_ok_and(|i| i < 20),
                Some(&"EDGE_SE2") => {
                    f[1].parse::<u64>().is_ok_and(|i| i < 20) && f[2].parse::<u64>().is_ok_and(|i| i < 20)
                }
                _ => false,
            }
        })
        .collect();
    out.push(SeedFile { kind: Kind::G2o, name: "M3500[..20]".into(), text: small.join("\n") + "\n" });
    let samples: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(root().join("data/ais/samples.json")).unwrap()).unwrap();
    let mut sentences = Vec::new();
    for s in samples["samples"].as_array().unwrap() {
        for line in s["sentences"].as_array().unwrap() {
            sentences.push(line.as_str().unwrap().to_string());
        }
    }
    out.push(SeedFile { kind: Kind::Nmea, name: "ais samples".into(), text: sentences.join("\n") + "\n" });
    for e in std::fs::read_dir(root().join("data/robustness")).unwrap().flatten() {
        let p = e.path();
        let kind = match p.extension().and_then(|x| x.to_str()) {
            Some("g2o") => Kind::G2o,
            Some("nmea") => Kind::Nmea,
            _ => continue,
        };
        out.push(SeedFile { kind, name: p.display().to_string(), text: std::fs::read_to_string(&p).unwrap() });
    }
    out
}

/// Numbers a careless or hostile user might type.
const HOSTILE: &[&str] = &[
    "0",
    "-0",
    "-1",
    "1e-300",
    "1e300",
    "-1e300",
    "nan",
    "inf",
    "-inf",
    "NaN",
    "1e9",
    "1e20",
    "18446744073709551615",
    "9223372036854775807",
    "-9223372036854775808",
    "4294967296",
    "0.5",
    "1e-9",
    "3",
    "1e6",
    "4097",
    "100000",
    "2.5e-7",
    "72057594037927936",
    "360",
    "-720",
    "91",
    "181",
];

/// Plausible changes of a number (valid inputs far from the tested ones).
const SCALES: &[f64] = &[0.5, 2.0, -1.0, 10.0, 0.1, 1.01, 0.0, 3.0];

#[derive(Debug, Clone)]
enum Edit {
    Number { which: usize, value: usize },
    Scale { which: usize, factor: usize },
    DeleteLine(usize),
    DuplicateLine(usize),
    SwapLines(usize, usize),
    Cut(usize),
    Byte { at: usize, byte: u8 },
}

fn edit() -> impl Strategy<Value = Edit> {
    prop_oneof![
        4 => (any::<usize>(), 0..HOSTILE.len()).prop_map(|(which, value)| Edit::Number { which, value }),
        4 => (any::<usize>(), 0..SCALES.len()).prop_map(|(which, factor)| Edit::Scale { which, factor }),
        1 => any::<usize>().prop_map(Edit::DeleteLine),
        1 => any::<usize>().prop_map(Edit::DuplicateLine),
        1 => (any::<usize>(), any::<usize>()).prop_map(|(a, b)| Edit::SwapLines(a, b)),
        1 => any::<usize>().prop_map(Edit::Cut),
        1 => (any::<usize>(), prop_oneof![Just(b'-'), Just(b'.'), Just(b'e'), Just(b'"'), Just(b'['), Just(b'\n'), Just(b'9'), Just(b','), Just(b'*'), Just(b'\\')])
            .prop_map(|(at, byte)| Edit::Byte { at, byte }),
    ]
}

/// Byte ranges of the number tokens of `text`.
fn numbers(text: &str) -> Vec<(usize, usize)> {
    let b = text.as_bytes();
    let mut out = Vec::new();
    let mut i = 0;
    while i < b.len() {
        let starts = b[i].is_ascii_digit() || (b[i] == b'-' && b.get(i + 1).is_some_and(|c| c.is_ascii_digit()));
        let after_word = i > 0 && (b[i - 1].is_ascii_alphabetic() || b[i - 1] == b'_');
        if starts && !after_word {
            let s = i;
            i += 1;
            while i < b.len()
                && (b[i].is_ascii_digit()
                    || b"._eE".contains(&b[i])
                    || (b"+-".contains(&b[i]) && b"eE".contains(&b[i - 1])))
            {
                i += 1;
            }
            out.push((s, i));
        } else {
            i += 1;
        }
    }
    out
}

fn apply(text: &str, edits: &[Edit]) -> String {
    let mut t = text.to_string();
    for e in edits {
        match *e {
            Edit::Number { which, value } => {
                let n = numbers(&t);
                if let Some(&(a, b)) = n.get(which % n.len().max(1)) {
                    t.replace_range(a..b, HOSTILE[value]);
                }
            }
            Edit::Scale { which, factor } => {
                let n = numbers(&t);
                if let Some(&(a, b)) = n.get(which % n.len().max(1)) {
                    let old = &t[a..b];
                    // an integer stays an integer (a count), a float stays a float
                    let new = match old.parse::<i64>() {
                        Ok(i) => format!("{}", (i as f64 * SCALES[factor]).round() as i64),
                        Err(_) => format!("{:?}", old.parse::<f64>().unwrap_or(1.0) * SCALES[factor]),
                    };
                    t.replace_range(a..b, &new);
                }
            }
            Edit::DeleteLine(k) | Edit::DuplicateLine(k) => {
                let mut lines: Vec<&str> = t.lines().collect();
                if !lines.is_empty() {
                    let k = k % lines.len();
                    if matches!(e, Edit::DeleteLine(_)) {
                        lines.remove(k);
                    } else {
                        lines.insert(k, lines[k]);
                    }
                }
                t = lines.join("\n") + "\n";
            }
            Edit::SwapLines(a, b) => {
                let mut lines: Vec<&str> = t.lines().collect();
                if !lines.is_empty() {
                    let n = lines.len();
                    lines.swap(a % n, b % n);
                }
                t = lines.join("\n") + "\n";
            }
            Edit::Cut(at) => {
                let mut at = at % (t.len() + 1);
                while !t.is_char_boundary(at) {
                    at -= 1;
                }
                t.truncate(at);
            }
            Edit::Byte { at, byte } => {
                let mut at = at % (t.len() + 1);
                while !t.is_char_boundary(at) {
                    at -= 1;
                }
                t.insert(at, byte as char);
            }
        }
    }
    t
}

/// How one run ended.
struct Run {
    code: Option<i32>,
    stdout: String,
    stderr: String,
    elapsed: Duration,
    timed_out: bool,
}

fn run(bin: &Path, args: &[&str]) -> Run {
    let limited = Path::new("/usr/bin/prlimit").exists();
    let mut cmd = if limited {
        let mut c = Command::new("/usr/bin/prlimit");
        c.arg(format!("--as={MEMORY_LIMIT}")).arg("--").arg(bin);
        c
    } else {
        Command::new(bin)
    };
    let mut child = cmd
        .args(args)
        .current_dir(root())
        .stdin(Stdio::null())
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .expect("dgpmp2 starts");
    // read both pipes on threads (a full pipe would block the child), wait with a deadline
    let mut out_pipe = child.stdout.take().unwrap();
    let mut err_pipe = child.stderr.take().unwrap();
    let out_thread = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = out_pipe.read_to_string(&mut s);
        s
    });
    let err_thread = std::thread::spawn(move || {
        let mut s = String::new();
        let _ = err_pipe.read_to_string(&mut s);
        s
    });
    let start = Instant::now();
    let (code, timed_out) = loop {
        if let Some(status) = child.try_wait().unwrap() {
            break (status.code(), false);
        }
        if start.elapsed() > TIME_LIMIT {
            let _ = child.kill();
            let _ = child.wait();
            break (None, true);
        }
        std::thread::sleep(Duration::from_millis(2));
    };
    Run {
        code,
        stdout: out_thread.join().unwrap_or_default(),
        stderr: err_thread.join().unwrap_or_default(),
        elapsed: start.elapsed(),
        timed_out,
    }
}

/// Numbers of an answer that must be present and finite (serde_json writes NaN and ∞ as null).
const FINITE: &[&str] = &[
    "path_length_m",
    "min_clearance_m",
    "final_error",
    "initial_error",
    "iterations",
    "mission_time_s",
    "min_separation_m",
    "time_of_min_s",
    "safe_radius_m",
    "cpa_m",
];

fn check_finite(v: &serde_json::Value, path: &str, no_targets: bool) -> Result<(), String> {
    match v {
        serde_json::Value::Object(m) => {
            for (k, x) in m {
                // with no target there is no separation to measure: null means "none", not NaN
                let optional = no_targets && (k == "min_separation_m" || k == "min_separation_over_r");
                if FINITE.contains(&k.as_str()) && !optional && !x.is_number() {
                    return Err(format!("{path}.{k} is {x} (not a finite number)"));
                }
                check_finite(x, &format!("{path}.{k}"), no_targets)?;
            }
            Ok(())
        }
        serde_json::Value::Array(a) => {
            a.iter().enumerate().try_for_each(|(i, x)| check_finite(x, &format!("{path}[{i}]"), no_targets))
        }
        _ => Ok(()),
    }
}

/// What is wrong with a run, if anything.
fn judge(r: &Run) -> Result<(), String> {
    if r.timed_out {
        return Err(format!("no answer within {TIME_LIMIT:?} (a hang)"));
    }
    match r.code {
        Some(1) => {
            let named = r.stderr.lines().any(|l| l.starts_with("error: ") && l.len() >= 12);
            if !named {
                return Err(format!("exit 1 without a named error: {:?}", r.stderr));
            }
            if r.stderr.contains("panicked") {
                return Err(format!("a panic: {}", r.stderr));
            }
            Ok(())
        }
        Some(0) | Some(3) => {
            let v: serde_json::Value = serde_json::from_str(r.stdout.trim())
                .map_err(|e| format!("answer is not JSON ({e}): {:?}", r.stdout))?;
            let no_targets = v.get("targets").and_then(|t| t.as_array()).is_some_and(|t| t.is_empty())
                || v.get("min_separation_m").is_some_and(|x| x.is_null());
            check_finite(&v, "", no_targets)?;
            if r.code == Some(3) && !r.stderr.contains("unsafe: ") {
                return Err(format!("exit 3 without saying why: {:?}", r.stderr));
            }
            Ok(())
        }
        Some(101) => Err(format!("a panic: {}", r.stderr)),
        Some(134) | None => Err(format!("an abort or a signal (exit {:?}): {}", r.code, r.stderr)),
        Some(c) => Err(format!("unexpected exit {c}: {}", r.stderr)),
    }
}

/// The commands a mutant goes through (`case` picks the heavier ones for some mutants).
fn commands(kind: Kind, file: &str, case: u64) -> Vec<Vec<String>> {
    let v = |a: &[&str]| a.iter().map(|s| s.to_string()).collect::<Vec<_>>();
    match kind {
        Kind::Scenario => {
            let mut c = vec![v(&["plan", file, "--json"])];
            if case.is_multiple_of(4) {
                c.push(v(&["plan", file, "--json", "--colregs", "--seeds", "2"]));
            }
            if case % 8 == 1 {
                c.push(v(&["sim", file, "--json", "--max-time", "30", "--replan-hz", "2"]));
            }
            c
        }
        Kind::G2o => {
            let mut c = vec![v(&["g2o", file, "--json"])];
            if case.is_multiple_of(2) {
                c.push(v(&["g2o", file, "--json", "--optimizer", "gn"]));
            }
            c
        }
        Kind::Nmea => vec![
            v(&[
                "sim",
                "scenarios/missions/ros_mission.toml",
                "--ais",
                file,
                "--datum",
                "50.0,-4.0",
                "--max-time",
                "20",
                "--json",
            ]),
            v(&["ais", file, "--json", "--datum", "50.0,-4.0"]),
        ],
    }
}

#[test]
fn mutated_inputs_give_named_errors_or_finite_answers() {
    let cases: u32 = std::env::var("FUZZ_CASES").ok().and_then(|v| v.parse().ok()).unwrap_or(150);
    let seed: u64 = std::env::var("FUZZ_SEED").ok().and_then(|v| v.parse().ok()).unwrap_or(1);
    let seeds = seeds();
    let dir = std::env::temp_dir().join(format!("dgpmp2-fuzz-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    // a copy of the program, so that a long run is not disturbed by a rebuild
    let bin = dir.join("dgpmp2");
    std::fs::copy(env!("CARGO_BIN_EXE_dgpmp2"), &bin).unwrap();
    let failures = root().join("target/fuzz-failures");
    let mut key = [0u8; 32];
    key[..8].copy_from_slice(&seed.to_le_bytes());
    let config = Config { cases, failure_persistence: None, max_shrink_iters: 64, ..Config::default() };
    let mut runner = TestRunner::new_with_rng(config, TestRng::from_seed(RngAlgorithm::ChaCha, &key));
    let counter = std::sync::atomic::AtomicU64::new(0);
    let (errors, answers, slowest) = (
        std::sync::atomic::AtomicU64::new(0),
        std::sync::atomic::AtomicU64::new(0),
        std::sync::Mutex::new(Duration::ZERO),
    );
    let strategy = (0..seeds.len(), proptest::collection::vec(edit(), 1..5));
    let result = runner.run(&strategy, |(which, edits)| {
        let case = counter.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
        let s = &seeds[which];
        let text = apply(&s.text, &edits);
        let ext = match s.kind {
            Kind::Scenario => "toml",
            Kind::G2o => "g2o",
            Kind::Nmea => "nmea",
        };
        let file = dir.join(format!("mutant.{ext}"));
        std::fs::write(&file, &text).unwrap();
        for args in commands(s.kind, file.to_str().unwrap(), case) {
            let args: Vec<&str> = args.iter().map(String::as_str).collect();
            let r = run(&bin, &args);
            {
                let mut w = slowest.lock().unwrap();
                *w = (*w).max(r.elapsed);
            }
            if std::env::var_os("FUZZ_VERBOSE").is_some() {
                let first = r.stderr.lines().find(|l| l.starts_with("error: ")).unwrap_or("");
                println!("{:?} {} {:?} {}", r.code, args[0], r.elapsed, first.chars().take(110).collect::<String>());
            }
            if r.code == Some(1) {
                errors.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            } else {
                answers.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
            }
            if let Err(why) = judge(&r) {
                std::fs::create_dir_all(&failures).unwrap();
                let keep = failures.join(format!("case{case}.{ext}"));
                std::fs::write(&keep, &text).unwrap();
                return Err(TestCaseError::fail(format!(
                    "{}: dgpmp2 {} (mutant of {} kept as {}): {why}",
                    s.name,
                    args.join(" "),
                    s.name,
                    keep.display()
                )));
            }
        }
        Ok(())
    });
    let _ = std::fs::remove_dir_all(&dir);
    println!(
        "{cases} mutants: {} runs ended with a named error, {} with an answer; slowest run {:?}",
        errors.into_inner(),
        answers.into_inner(),
        slowest.into_inner().unwrap()
    );
    if let Err(e) = result {
        panic!("{e}");
    }
}

#[test]
fn the_mutation_engine_edits_what_it_says() {
    assert_eq!(numbers("x_m = 1.5e-3\ny = -2, z3 = 4"), vec![(6, 12), (17, 19), (26, 27)]);
    let t = apply("a = 1\nb = 2\n", &[Edit::Number { which: 1, value: 7 }]);
    assert_eq!(t, "a = 1\nb = inf\n");
    assert_eq!(apply("a\nb\n", &[Edit::SwapLines(0, 1)]), "b\na\n");
    assert_eq!(apply("abc", &[Edit::Cut(2)]), "ab");
}
