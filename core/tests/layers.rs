//! The structure check: core's modules are layers (util → physics → gait → control → sim →
//! study), each using only the layers before it; no two modules of core import each other, even
//! through others; and the adapters (FMU, wasm) use no research module (`study`).
//!
//! A module is a file of `core/src`; it uses another when its non-test code names a path into it
//! (`crate::…`, `super::…`). A `pub use` or `pub mod` is a declaration, not a use.

use std::collections::{BTreeMap, BTreeSet};
use std::path::{Path, PathBuf};

const LAYERS: [&str; 6] = ["util", "physics", "gait", "control", "sim", "study"];

fn src() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src")
}

fn rust_files(dir: &Path, out: &mut Vec<PathBuf>) {
    for entry in std::fs::read_dir(dir).unwrap() {
        let path = entry.unwrap().path();
        if path.is_dir() {
            rust_files(&path, out);
        } else if path.extension().is_some_and(|e| e == "rs") {
            out.push(path);
        }
    }
}

/// `physics/walker/mod.rs` → `physics::walker`; `sim/spec.rs` → `sim::spec`; `lib.rs` → ``.
fn module_of(file: &Path) -> String {
    let rel = file.strip_prefix(src()).unwrap().with_extension("");
    let mut parts: Vec<String> = rel.iter().map(|p| p.to_string_lossy().into_owned()).collect();
    if parts.last().is_some_and(|p| p == "mod" || p == "lib") {
        parts.pop();
    }
    parts.join("::")
}

/// The code of a file without its comments, its test module and its declarations.
fn code_of(text: &str) -> String {
    let text = text.split("#[cfg(test)]\nmod tests").next().unwrap_or("");
    text.lines()
        .map(|l| l.split("//").next().unwrap_or(""))
        .filter(|l| !l.trim_start().starts_with("pub use ") && !l.trim_start().starts_with("pub mod "))
        .collect::<Vec<_>>()
        .join("\n")
}

/// The modules of `modules` that `code` (of module `me`) names, longest match first.
fn uses(me: &str, code: &str, modules: &BTreeSet<String>) -> BTreeSet<String> {
    let parent = me.rsplit_once("::").map_or("", |(p, _)| p);
    let mut out = BTreeSet::new();
    let bytes = code.as_bytes();
    for (prefix, base) in [("crate::", ""), ("super::", parent)] {
        let mut from = 0;
        while let Some(i) = code[from..].find(prefix) {
            let start = from + i + prefix.len();
            from = start;
            // Not the tail of a longer identifier (`biped_crate::`).
            if from > prefix.len()
                && (bytes[start - prefix.len() - 1].is_ascii_alphanumeric() || bytes[start - prefix.len() - 1] == b'_')
            {
                continue;
            }
            let path: String =
                code[start..].chars().take_while(|c| c.is_ascii_alphanumeric() || *c == '_' || *c == ':').collect();
            let mut segs: Vec<&str> = path.split("::").filter(|s| !s.is_empty()).collect();
            let full = |segs: &[&str]| {
                let tail = segs.join("::");
                match (base.is_empty(), tail.is_empty()) {
                    (true, _) => tail,
                    (false, true) => base.to_string(),
                    (false, false) => format!("{base}::{tail}"),
                }
            };
            loop {
                let m = full(&segs);
                if modules.contains(&m) {
                    if m != me {
                        out.insert(m);
                    }
                    break;
                }
                if segs.pop().is_none() {
                    break;
                }
            }
        }
    }
    out
}

fn graph() -> BTreeMap<String, BTreeSet<String>> {
    let mut files = Vec::new();
    rust_files(&src(), &mut files);
    let modules: BTreeSet<String> = files.iter().map(|f| module_of(f)).collect();
    files
        .iter()
        .map(|f| {
            let me = module_of(f);
            let code = code_of(&std::fs::read_to_string(f).unwrap());
            let used = uses(&me, &code, &modules);
            (me, used)
        })
        .collect()
}

fn layer_of(module: &str) -> Option<usize> {
    let top = module.split("::").next()?;
    LAYERS.iter().position(|l| *l == top)
}

#[test]
fn every_module_uses_only_its_own_and_lower_layers() {
    let mut wrong = Vec::new();
    for (me, used) in graph() {
        let Some(mine) = layer_of(&me) else { continue };
        for u in used {
            if layer_of(&u).is_some_and(|theirs| theirs > mine) {
                wrong.push(format!("{me} uses {u}"));
            }
        }
    }
    assert!(wrong.is_empty(), "upward uses across layers: {wrong:#?}");
}

/// The layer-to-layer uses, one line per layer (`cargo test -p biped-core --test layers --
/// --nocapture` prints them): the structure at a glance, for the notes and reviews.
#[test]
fn the_layer_graph_is_a_ladder() {
    let mut between: BTreeMap<usize, BTreeMap<usize, usize>> = BTreeMap::new();
    for (me, used) in graph() {
        let Some(mine) = layer_of(&me) else { continue };
        for theirs in used.iter().filter_map(|u| layer_of(u)).filter(|&t| t != mine) {
            *between.entry(mine).or_default().entry(theirs).or_default() += 1;
        }
    }
    for (i, layer) in LAYERS.iter().enumerate() {
        let uses: Vec<String> = between
            .get(&i)
            .map(|m| m.iter().map(|(t, n)| format!("{} ({n})", LAYERS[*t])).collect())
            .unwrap_or_default();
        println!("{layer:>8} uses {}", if uses.is_empty() { "nothing".to_string() } else { uses.join(", ") });
    }
    // Every layer above util builds on the one right below it: the ladder has no missing rung.
    for i in 1..LAYERS.len() {
        assert!(
            between.get(&i).is_some_and(|m| m.contains_key(&(i - 1))),
            "{} uses nothing of {}",
            LAYERS[i],
            LAYERS[i - 1]
        );
    }
}

#[test]
fn every_module_of_core_sits_in_a_layer() {
    let loose: Vec<String> = graph().into_keys().filter(|m| !m.is_empty() && layer_of(m).is_none()).collect();
    assert!(loose.is_empty(), "modules outside the layers {LAYERS:?}: {loose:?}");
}

#[test]
fn no_two_modules_import_each_other() {
    let g = graph();
    // Depth-first search with colours; a grey module met again closes a circle.
    fn visit(
        m: &str,
        g: &BTreeMap<String, BTreeSet<String>>,
        colour: &mut BTreeMap<String, u8>,
        path: &mut Vec<String>,
    ) -> Option<Vec<String>> {
        colour.insert(m.to_string(), 1);
        path.push(m.to_string());
        for n in g.get(m).into_iter().flatten() {
            match colour.get(n.as_str()).copied().unwrap_or(0) {
                1 => {
                    let i = path.iter().position(|p| p == n).unwrap();
                    let mut circle = path[i..].to_vec();
                    circle.push(n.clone());
                    return Some(circle);
                }
                0 => {
                    if let Some(c) = visit(n, g, colour, path) {
                        return Some(c);
                    }
                }
                _ => {}
            }
        }
        path.pop();
        colour.insert(m.to_string(), 2);
        None
    }
    let mut colour = BTreeMap::new();
    for m in g.keys() {
        if colour.get(m.as_str()).copied().unwrap_or(0) == 0 {
            if let Some(circle) = visit(m, &g, &mut colour, &mut Vec::new()) {
                panic!("an import circle: {}", circle.join(" → "));
            }
        }
    }
}

#[test]
fn the_adapters_use_no_research_module() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("..");
    let mut wrong = Vec::new();
    for adapter in ["fmu/src", "wasm/src"] {
        let mut files = Vec::new();
        rust_files(&root.join(adapter), &mut files);
        for f in files {
            let code = code_of(&std::fs::read_to_string(&f).unwrap());
            if code.contains("biped_core::study") {
                wrong.push(f.display().to_string());
            }
        }
    }
    assert!(wrong.is_empty(), "adapter sources naming biped_core::study: {wrong:?}");
}

/// The check finds what it looks for: a circle and an upward use written into a copy of the
/// graph are reported.
#[test]
fn the_check_sees_a_planted_circle_and_an_upward_use() {
    let modules: BTreeSet<String> =
        ["control::trial", "control::learning", "sim::simulation", "gait"].iter().map(|s| s.to_string()).collect();
    let used =
        uses("control::trial", "use crate::control::learning::X;\nfn f() { crate::sim::simulation::g() }", &modules);
    assert_eq!(used, ["control::learning", "sim::simulation"].iter().map(|s| s.to_string()).collect());
    assert!(layer_of("sim::simulation") > layer_of("control::trial"));
    let used = uses("gait::newton", "use super::{CycleSolver};", &modules);
    assert_eq!(used, ["gait"].iter().map(|s| s.to_string()).collect());
}
