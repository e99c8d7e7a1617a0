//! biped-fuzz: property fuzzing of every entry point that reads outside data, on stable Rust.
//!
//! Each [`Target`] checks a property, not only "no crash": an input is refused with an error
//! (and nothing changed), or it is accepted and round-trips. The driver ([`fuzz`]) is a seeded
//! mutation loop (no nightly toolchain, no compiler instrumentation): byte mutations, the
//! target's structure-aware mutations (JSON trees, FMU states re-sealed with a valid checksum),
//! and a corpus that keeps every input producing a refusal of a kind not seen before, so that
//! the loop walks deeper into the parsers than blind mutation does.
//!
//! A violated property or a panic is a finding: it is written to `fuzz/findings/<target>/`, and
//! once fixed it is copied to `fuzz/regressions/<target>/`, which every run replays first
//! (with the seeds) and fails on.

pub mod mutate;
pub mod targets;

use mutate::Rng;
use std::collections::HashSet;
use std::panic::{catch_unwind, AssertUnwindSafe};
use std::time::{Duration, Instant};

/// What a target did with an input.
#[derive(Debug, Clone, PartialEq)]
pub enum Verdict {
    /// Refused with this error message (and the property "nothing changed" held).
    Refused(String),
    /// Accepted, and it round-tripped.
    Accepted,
}

/// A property-checking fuzz target.
pub trait Target {
    /// Short name (`fmu_state`, …): the folder of its findings and regressions.
    fn name(&self) -> &'static str;
    /// Valid inputs to start from.
    fn seeds(&mut self) -> Vec<Vec<u8>>;
    /// A mutant of `input` (default: stacked byte mutations, sometimes spliced with `other`).
    fn mutate(&mut self, input: &[u8], other: &[u8], rng: &mut Rng) -> Vec<u8> {
        mutate::bytes(input, other, rng)
    }
    /// Runs the input and checks the property: `Err` says how it was violated.
    fn check(&mut self, input: &[u8]) -> Result<Verdict, String>;
}

/// Every target, in the order `scripts/fuzz.sh` runs them.
pub fn all_targets() -> Vec<Box<dyn Target>> {
    vec![
        Box::new(targets::fmu_state::FmuState::new()),
        Box::new(targets::policy_json::PolicyJson::new()),
        Box::new(targets::params::Params::new()),
        Box::new(targets::snapshot::PostcardSnapshot::new()),
        Box::new(targets::variables::Variables::new()),
        Box::new(targets::floor::Floor::new()),
    ]
}

/// A violated property or a panic.
#[derive(Debug, Clone)]
pub struct Finding {
    /// What went wrong.
    pub message: String,
    /// The input.
    pub input: Vec<u8>,
}

/// Figures of one fuzz run of one target.
#[derive(Debug, Clone, Default)]
pub struct Stats {
    /// Inputs run.
    pub executions: u64,
    /// Inputs refused with an error.
    pub refused: u64,
    /// Inputs accepted (and round-tripped).
    pub accepted: u64,
    /// Kinds of refusal seen (messages with their numbers and quoted parts blanked).
    pub refusal_kinds: usize,
    /// Size of the corpus at the end.
    pub corpus: usize,
    /// Wall time, s.
    pub seconds: f64,
    /// Findings (first of each message kind).
    pub findings: Vec<Finding>,
    /// The first refusal kinds seen (for `--show-kinds`).
    pub kinds_sample: Vec<String>,
}

/// Runs one input: a panic is caught and reported as a violation.
pub fn run_one(target: &mut dyn Target, input: &[u8]) -> Result<Verdict, String> {
    match catch_unwind(AssertUnwindSafe(|| target.check(input))) {
        Ok(r) => r,
        Err(p) => Err(format!(
            "panic: {}",
            p.downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| p.downcast_ref::<String>().cloned())
                .unwrap_or_default()
        )),
    }
}

/// The kind of a message (a proxy for "a new code path"): the text before its first quote
/// (what follows quotes the input back), its first 12 words, each word with a character other
/// than letters and punctuation (numbers, hex, foreign bytes) written `#`.
pub fn kind_of(message: &str) -> String {
    let head = message.split(['`', '"']).next().unwrap_or_default();
    // A foreign GUID is quoted back unquoted.
    let head = head.split(" GUID ").next().unwrap_or_default();
    let words = head.split_whitespace().take(12).map(|w| {
        if w.chars().any(|c| !(c.is_ascii_alphabetic() || ".,:;()=_-".contains(c))) {
            "#"
        } else {
            w
        }
    });
    words.collect::<Vec<_>>().join(" ")
}

/// Replays a target's seeds and every committed finding in `dir` (`fuzz/regressions/<target>/`):
/// each must satisfy the property now. Returns how many inputs were replayed.
pub fn replay(target: &mut dyn Target, dir: &std::path::Path) -> Result<usize, String> {
    let mut inputs: Vec<(String, Vec<u8>)> =
        target.seeds().into_iter().enumerate().map(|(i, s)| (format!("seed {i}"), s)).collect();
    if let Ok(entries) = std::fs::read_dir(dir) {
        for e in entries.flatten() {
            // Bounded like every file the project reads: a finding is an input of a target, so
            // the policy limit (16 MiB) bounds it, and a stray FIFO in the folder cannot hang the replay.
            let bytes = biped_core::util::files::read_bytes(&e.path(), biped_core::util::files::FileKind::Policy)
                .map_err(|err| err.to_string())?;
            inputs.push((e.path().display().to_string(), bytes));
        }
    }
    for (what, input) in &inputs {
        run_one(target, input).map_err(|m| format!("{} {what}: {m}", target.name()))?;
    }
    Ok(inputs.len())
}

/// Largest corpus kept per target.
const MAX_CORPUS: usize = 4096;

/// Fuzzes `target` for `budget` (and at most `max_executions` inputs), from `seed`.
pub fn fuzz(target: &mut dyn Target, budget: Duration, max_executions: u64, seed: u64) -> Stats {
    let start = Instant::now();
    let mut rng = Rng::new(seed);
    let mut corpus = target.seeds();
    assert!(!corpus.is_empty(), "{} has no seeds", target.name());
    let mut kinds = HashSet::new();
    let mut finding_kinds = HashSet::new();
    let mut stats = Stats::default();
    // The seeds themselves must pass.
    let seeds = corpus.clone();
    for s in &seeds {
        record(target, s, &mut stats, &mut kinds, &mut finding_kinds, &mut corpus);
    }
    while stats.executions < max_executions {
        if stats.executions % 64 == 0 && start.elapsed() >= budget {
            break;
        }
        let a = &corpus[rng.below(corpus.len())];
        let b = &corpus[rng.below(corpus.len())];
        let input = target.mutate(a, b, &mut rng);
        record(target, &input, &mut stats, &mut kinds, &mut finding_kinds, &mut corpus);
    }
    stats.refusal_kinds = kinds.len();
    stats.corpus = corpus.len();
    stats.seconds = start.elapsed().as_secs_f64();
    stats
}

fn record(
    target: &mut dyn Target,
    input: &[u8],
    stats: &mut Stats,
    kinds: &mut HashSet<String>,
    finding_kinds: &mut HashSet<String>,
    corpus: &mut Vec<Vec<u8>>,
) {
    stats.executions += 1;
    match run_one(target, input) {
        Ok(Verdict::Refused(m)) => {
            stats.refused += 1;
            let kind = kind_of(&m);
            if !kinds.contains(&kind) {
                if stats.kinds_sample.len() < 200 {
                    stats.kinds_sample.push(kind.clone());
                }
                kinds.insert(kind);
                if corpus.len() < MAX_CORPUS {
                    corpus.push(input.to_vec());
                }
            }
        }
        Ok(Verdict::Accepted) => {
            stats.accepted += 1;
            // Accepted mutants are kept now and then: they are the way to deeper refusals.
            if corpus.len() < MAX_CORPUS && stats.accepted.is_power_of_two() {
                corpus.push(input.to_vec());
            }
        }
        Err(m) => {
            if finding_kinds.insert(kind_of(&m)) {
                stats.findings.push(Finding { message: m, input: input.to_vec() });
            }
        }
    }
}
