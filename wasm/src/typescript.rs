//! The TypeScript declarations of the plain data the package exchanges (`types.d.ts`, put into
//! `biped_wasm.d.ts` by wasm-bindgen's `typescript_custom_section`), generated from the serde
//! types themselves: the shapes are traced with serde-reflection (field names, renames, enum
//! names as serde writes them), the doc comments and `#[serde(default)]` are read from the Rust
//! sources with syn. Nothing is kept by hand: `cargo run -p biped-wasm --example write_types`
//! rewrites the file, and a test fails when it is stale. Native only (not in the wasm module).

use serde_reflection::{ContainerFormat, Format, Named, Registry, Tracer, TracerConfig, VariantFormat};
use std::collections::{BTreeMap, BTreeSet};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Path of the generated declarations, next to this file.
pub fn types_path() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("src/types.d.ts")
}

/// The declarations, as `types_path()` should hold them.
pub fn declarations() -> Result<String, String> {
    declarations_for(&biped_core::SimConfig::default())
}

/// The declarations with the defaults of `config` stated on the parameters of the core's
/// parameter table (`biped_core::sim::spec`), as the CLI's help and the FMU's start values state them.
pub fn declarations_for(config: &biped_core::SimConfig) -> Result<String, String> {
    let registry = trace()?;
    let docs = read_docs()?;
    Ok(render(&registry, &docs, config))
}

/// The serde key prefix of each struct reachable from `SimConfig` by plain fields (`PdParams` →
/// `pd`, `SarsaParams` → `learning.sarsa`).
fn key_prefixes(registry: &Registry) -> BTreeMap<String, String> {
    fn visit(registry: &Registry, name: &str, prefix: &str, out: &mut BTreeMap<String, String>) {
        let Some(ContainerFormat::Struct(fields)) = registry.get(name) else { return };
        for f in fields {
            if let Format::TypeName(t) = &f.value {
                let key = if prefix.is_empty() { f.name.clone() } else { format!("{prefix}.{}", f.name) };
                if !out.contains_key(t) {
                    out.insert(t.clone(), key.clone());
                    visit(registry, t, &key, out);
                }
            }
        }
    }
    let mut out = BTreeMap::new();
    visit(registry, CONFIG, "", &mut out);
    out
}

/// The serde types whose declarations are generated, roots first (the order of the file).
const ROOTS: [&str; 5] = ["SimConfig", "TrialSummary", "HeelStrikeEvent", "FallEvent", "NominalGait"];
/// The configuration, whose partial input form (`SimConfigInput`) is generated too.
const CONFIG: &str = "SimConfig";

fn trace() -> Result<Registry, String> {
    let mut tracer = Tracer::new(TracerConfig::default());
    let err = |what: &str, e: serde_reflection::Error| format!("tracing {what}: {e}");
    // serde-reflection learns the variants of an enum only when the enum itself is traced: every
    // enum of these types is listed (a new one makes `registry()` fail, naming it).
    macro_rules! trace {
        ($($t:ty),* $(,)?) => {
            $(tracer.trace_simple_type::<$t>().map_err(|e| err(stringify!($t), e))?;)*
        };
    }
    use biped_core::control::{agent, features, learning, sarsa, trial};
    use biped_core::physics::{params, walker};
    use biped_core::sim::simulation;
    trace!(
        simulation::ControllerMode,
        agent::AgentKind,
        features::Feature,
        walker::FailureKind,
        walker::FailureCause,
        params::ContactRule,
        sarsa::TraceKind,
        sarsa::TieBreak,
        learning::Actuator,
        learning::ConvergedValue,
        learning::Truncation,
        learning::Untriggered,
        learning::RewardDeviation,
        learning::ChainedEpisode,
        trial::TrialStart,
        crate::shapes::HeelStrikeTag,
        crate::shapes::FallTag,
        crate::shapes::TrialEndTag,
    );
    tracer.trace_simple_type::<biped_core::SimConfig>().map_err(|e| err("SimConfig", e))?;
    tracer.trace_simple_type::<trial::TrialSummary>().map_err(|e| err("TrialSummary", e))?;
    tracer.trace_simple_type::<crate::shapes::HeelStrikeEvent>().map_err(|e| err("HeelStrikeEvent", e))?;
    tracer.trace_simple_type::<crate::shapes::FallEvent>().map_err(|e| err("FallEvent", e))?;
    tracer.trace_simple_type::<crate::shapes::NominalGait>().map_err(|e| err("NominalGait", e))?;
    tracer.registry().map_err(|e| format!("serde-reflection registry: {e}"))
}

/// What the sources say about one struct or enum.
#[derive(Default)]
struct ItemDocs {
    doc: String,
    /// Fields (structs) or variants (enums) in declaration order: doc, `#[serde(default)]`.
    members: Vec<(String, bool)>,
    /// `#[serde(default)]` on the container: every field may be missing.
    default: bool,
}

/// Docs of every struct and enum of the core's sources and of `shapes.rs`, by Rust name (all the
/// items of one name, for the rare name used twice).
fn read_docs() -> Result<BTreeMap<String, Vec<ItemDocs>>, String> {
    let manifest = Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut files = vec![manifest.join("src/shapes.rs")];
    collect_rs(&manifest.join("../core/src"), &mut files)?;
    let mut out: BTreeMap<String, Vec<ItemDocs>> = BTreeMap::new();
    for file in files {
        let text = std::fs::read_to_string(&file).map_err(|e| format!("cannot read {}: {e}", file.display()))?;
        let ast = syn::parse_file(&text).map_err(|e| format!("cannot parse {}: {e}", file.display()))?;
        items_docs(&ast.items, &mut out);
    }
    Ok(out)
}

fn collect_rs(dir: &Path, out: &mut Vec<PathBuf>) -> Result<(), String> {
    let entries = std::fs::read_dir(dir).map_err(|e| format!("cannot read {}: {e}", dir.display()))?;
    let mut paths: Vec<PathBuf> = entries.filter_map(|e| e.ok().map(|e| e.path())).collect();
    paths.sort();
    for path in paths {
        if path.is_dir() {
            collect_rs(&path, out)?;
        } else if path.extension().is_some_and(|x| x == "rs") {
            out.push(path);
        }
    }
    Ok(())
}

fn items_docs(items: &[syn::Item], out: &mut BTreeMap<String, Vec<ItemDocs>>) {
    for item in items {
        let (name, docs) = match item {
            syn::Item::Struct(s) => {
                let members = s.fields.iter().map(|f| (doc_of(&f.attrs), serde_default(&f.attrs))).collect();
                (s.ident.to_string(), ItemDocs { doc: doc_of(&s.attrs), members, default: serde_default(&s.attrs) })
            }
            syn::Item::Enum(e) => {
                let members = e.variants.iter().map(|v| (doc_of(&v.attrs), false)).collect();
                (e.ident.to_string(), ItemDocs { doc: doc_of(&e.attrs), members, default: false })
            }
            // An enum declared by `coded_enum!` (core::util::coded): read its docs from the body.
            syn::Item::Macro(m) if m.mac.path.segments.last().is_some_and(|s| s.ident == "coded_enum") => {
                match m.mac.parse_body_with(coded_enum_docs) {
                    Ok(found) => found,
                    Err(_) => continue,
                }
            }
            syn::Item::Mod(m) => {
                if let Some((_, inner)) = &m.content {
                    items_docs(inner, out);
                }
                continue;
            }
            _ => continue,
        };
        out.entry(name).or_default().push(docs);
    }
}

/// The name and docs of a `coded_enum!` body: `#[..] vis enum Name (none = "..")? { #[..] Variant
/// = code => "name": "description", .. }`.
fn coded_enum_docs(input: syn::parse::ParseStream) -> syn::Result<(String, ItemDocs)> {
    let attrs = input.call(syn::Attribute::parse_outer)?;
    let _: syn::Visibility = input.parse()?;
    let _: syn::Token![enum] = input.parse()?;
    let ident: syn::Ident = input.parse()?;
    if input.peek(syn::token::Paren) {
        let none;
        syn::parenthesized!(none in input);
        let _: syn::Ident = none.parse()?;
        let _: syn::Token![=] = none.parse()?;
        let _: syn::LitStr = none.parse()?;
    }
    let body;
    syn::braced!(body in input);
    let mut members = Vec::new();
    while !body.is_empty() {
        let variant_attrs = body.call(syn::Attribute::parse_outer)?;
        let _: syn::Ident = body.parse()?;
        let _: syn::Token![=] = body.parse()?;
        let _: syn::LitInt = body.parse()?;
        let _: syn::Token![=>] = body.parse()?;
        let _: syn::LitStr = body.parse()?;
        let _: syn::Token![:] = body.parse()?;
        let _: syn::LitStr = body.parse()?;
        if body.peek(syn::Token![,]) {
            let _: syn::Token![,] = body.parse()?;
        }
        members.push((doc_of(&variant_attrs), false));
    }
    Ok((ident.to_string(), ItemDocs { doc: doc_of(&attrs), members, default: false }))
}

/// The `///` lines of an item, joined with newlines, trimmed.
fn doc_of(attrs: &[syn::Attribute]) -> String {
    let lines: Vec<String> = attrs
        .iter()
        .filter(|a| a.path().is_ident("doc"))
        .filter_map(|a| match &a.meta {
            syn::Meta::NameValue(syn::MetaNameValue {
                value: syn::Expr::Lit(syn::ExprLit { lit: syn::Lit::Str(s), .. }),
                ..
            }) => Some(s.value().trim().to_string()),
            _ => None,
        })
        .collect();
    // Rustdoc links read as plain code in TypeScript.
    lines.join("\n").trim().replace("[`", "`").replace("`]", "`")
}

/// Whether `#[serde(default ...)]` is among the attributes.
fn serde_default(attrs: &[syn::Attribute]) -> bool {
    let mut found = false;
    for a in attrs.iter().filter(|a| a.path().is_ident("serde")) {
        let _ = a.parse_nested_meta(|meta| {
            if meta.path.is_ident("default") {
                found = true;
            }
            // Skip a value (`= "..."`) so that parsing goes on.
            if meta.input.peek(syn::Token![=]) {
                let _: syn::Expr = meta.value()?.parse()?;
            }
            Ok(())
        });
    }
    found
}

/// Docs of the container `name` whose member count is `n` (the one meant when a name is used twice).
fn docs_for<'a>(docs: &'a BTreeMap<String, Vec<ItemDocs>>, name: &str, n: usize) -> Option<&'a ItemDocs> {
    docs.get(name)?.iter().find(|d| d.members.len() == n)
}

/// A doc comment at `indent`, or nothing.
fn comment(out: &mut String, doc: &str, indent: &str) {
    if doc.is_empty() {
        return;
    }
    let doc = doc.replace("*/", "*\u{200b}/");
    if doc.contains('\n') {
        let _ = writeln!(out, "{indent}/**");
        for line in doc.lines() {
            let _ = writeln!(out, "{indent} * {line}").map(|_| ());
        }
        let _ = writeln!(out, "{indent} */");
    } else {
        let _ = writeln!(out, "{indent}/** {doc} */");
    }
}

/// The names a container's formats refer to, in order of appearance.
fn referenced(format: &Format, out: &mut Vec<String>) {
    match format {
        Format::TypeName(n) => out.push(n.clone()),
        Format::Option(f) | Format::Seq(f) | Format::TupleArray { content: f, .. } => referenced(f, out),
        Format::Map { key, value } => {
            referenced(key, out);
            referenced(value, out);
        }
        Format::Tuple(fs) => fs.iter().for_each(|f| referenced(f, out)),
        _ => {}
    }
}

fn container_refs(c: &ContainerFormat) -> Vec<String> {
    let mut out = Vec::new();
    match c {
        ContainerFormat::Struct(fields) => fields.iter().for_each(|f| referenced(&f.value, &mut out)),
        ContainerFormat::NewTypeStruct(f) => referenced(f, &mut out),
        ContainerFormat::TupleStruct(fs) => fs.iter().for_each(|f| referenced(f, &mut out)),
        _ => {}
    }
    out
}

/// Containers reachable from `roots`, depth-first in field order (the order of the file).
fn reachable(registry: &Registry, roots: &[&str]) -> Vec<String> {
    fn visit(registry: &Registry, name: &str, seen: &mut BTreeSet<String>, out: &mut Vec<String>) {
        if !seen.insert(name.to_string()) {
            return;
        }
        out.push(name.to_string());
        if let Some(c) = registry.get(name) {
            for r in container_refs(c) {
                visit(registry, &r, seen, out);
            }
        }
    }
    let (mut seen, mut out) = (BTreeSet::new(), Vec::new());
    for r in roots {
        visit(registry, r, &mut seen, &mut out);
    }
    out
}

/// A single-variant unit enum is a tag: written as its string literal.
fn tag_literal(registry: &Registry, name: &str) -> Option<String> {
    match registry.get(name)? {
        ContainerFormat::Enum(variants) if variants.len() == 1 => {
            let v = variants.values().next()?;
            matches!(v.value, VariantFormat::Unit).then(|| format!("{:?}", v.name))
        }
        _ => None,
    }
}

/// The TS type of a format; `input` names the input form of the structs in `inputs`.
fn ts(registry: &Registry, format: &Format, inputs: Option<&BTreeSet<String>>) -> String {
    match format {
        Format::TypeName(n) => {
            if let Some(lit) = tag_literal(registry, n) {
                lit
            } else if inputs.is_some_and(|i| i.contains(n)) {
                format!("{n}Input")
            } else {
                n.clone()
            }
        }
        Format::Unit => "null".into(),
        Format::Bool => "boolean".into(),
        Format::Str | Format::Char => "string".into(),
        Format::Bytes => "Uint8Array".into(),
        Format::Option(f) => format!("{} | null", ts(registry, f, inputs)),
        Format::Seq(f) | Format::TupleArray { content: f, .. } => {
            let inner = ts(registry, f, inputs);
            if inner.contains(' ') {
                format!("({inner})[]")
            } else {
                format!("{inner}[]")
            }
        }
        Format::Map { value, .. } => format!("Record<string, {}>", ts(registry, value, inputs)),
        Format::Tuple(fs) => format!("[{}]", fs.iter().map(|f| ts(registry, f, inputs)).collect::<Vec<_>>().join(", ")),
        Format::Variable(_) => "unknown".into(),
        // Every integer and float is a JS number (the seed is checked against 2^53 − 1).
        _ => "number".into(),
    }
}

fn render(registry: &Registry, docs: &BTreeMap<String, Vec<ItemDocs>>, config: &biped_core::SimConfig) -> String {
    let defaults = Defaults { prefixes: key_prefixes(registry), config };
    let mut out = String::from(
        "// Generated from the serde types of biped-core and biped-wasm (wasm/src/typescript.rs):\n\
         // `cargo run -p biped-wasm --example write_types` rewrites this file. Do not edit.\n",
    );
    let names = reachable(registry, &ROOTS);
    // The structs of the configuration, which have an input form (fields of a defaulted struct
    // may be missing; a struct without defaults is the same in both forms).
    let config_structs: BTreeSet<String> = reachable(registry, &[CONFIG])
        .into_iter()
        .filter(|n| matches!(registry.get(n), Some(ContainerFormat::Struct(_))))
        .collect();
    for name in &names {
        let Some(container) = registry.get(name) else { continue };
        match container {
            ContainerFormat::Struct(fields) => {
                render_struct(&mut out, registry, docs, &defaults, name, fields, None);
            }
            ContainerFormat::Enum(variants) if tag_literal(registry, name).is_none() => {
                let d = docs_for(docs, name, variants.len());
                out.push('\n');
                comment(&mut out, d.map_or("", |d| d.doc.as_str()), "");
                let mut lines = Vec::new();
                for (i, v) in variants.values().enumerate() {
                    let vdoc = d.and_then(|d| d.members.get(i)).map_or("", |m| m.0.as_str());
                    let vdoc = vdoc.replace('\n', " ");
                    lines.push(if vdoc.is_empty() {
                        format!("  | {:?}", v.name)
                    } else {
                        format!("  /** {vdoc} */\n  | {:?}", v.name)
                    });
                }
                let _ = writeln!(out, "export type {name} =\n{};", lines.join("\n"));
            }
            _ => {}
        }
    }
    for name in reachable(registry, &[CONFIG]) {
        if let Some(ContainerFormat::Struct(fields)) = registry.get(&name) {
            render_struct(&mut out, registry, docs, &defaults, &name, fields, Some(&config_structs));
        }
    }
    // A tag and a flattened struct (serde-reflection does not trace `flatten`): an intersection.
    let (name, tag, body) = crate::shapes::TRIAL_END_EVENT;
    let d = docs.get(name).and_then(|d| d.first()).map_or("", |d| d.doc.as_str());
    out.push('\n');
    comment(&mut out, d, "");
    let tag = tag_literal(registry, tag).unwrap_or_else(|| tag.to_string());
    let _ = writeln!(out, "export type {name} = {{ type: {tag} }} & {body};");
    let (union, members) = crate::shapes::SIM_EVENT_UNION;
    let _ =
        writeln!(out, "\n/** An event of `Simulation.advance` and `Simulation.lastEvents`, told apart by `type`. */");
    let _ = writeln!(out, "export type {union} = {};", members.join(" | "));
    let _ = writeln!(out, "\n/** One coded value of the core: its name, its stable code and a short description. */");
    let _ = writeln!(
        out,
        "export interface VocabularyEntry {{\n  name: string;\n  code: number;\n  description: string;\n}}"
    );
    let _ = writeln!(
        out,
        "\n/** What `vocabulary()` returns: each list in code order (code 0 first where it means none). */"
    );
    let _ = writeln!(out, "export interface Vocabulary {{");
    for key in crate::VOCABULARY_KEYS {
        let _ = writeln!(out, "  {key}: VocabularyEntry[];");
    }
    out.push_str("}\n");
    out
}

/// Where the defaults stated in the declarations come from.
struct Defaults<'a> {
    prefixes: BTreeMap<String, String>,
    config: &'a biped_core::SimConfig,
}

impl Defaults<'_> {
    /// " [range R] [default X]" for field `field` of struct `name` when the parameter table lists it.
    fn note(&self, name: &str, field: &str) -> String {
        let Some(prefix) = self.prefixes.get(name) else { return String::new() };
        let key = format!("{prefix}.{field}");
        // The table's range and default (`[range ≥ 0] [default 3]`), after the field's own sentence.
        let Some(p) = biped_core::sim::spec::find_key(&key) else { return String::new() };
        let range =
            if p.min.is_some() || p.max.is_some() { format!(" [range {}]", p.range_text()) } else { String::new() };
        match biped_core::sim::spec::default_text(self.config, p) {
            d if d.is_empty() => range,
            d => format!("{range} [default {d}]"),
        }
    }
}

/// One interface: the full form, or with `inputs` the input form `{name}Input` (optional fields
/// where serde has a default, nested structs in their input form).
fn render_struct(
    out: &mut String,
    registry: &Registry,
    docs: &BTreeMap<String, Vec<ItemDocs>>,
    defaults: &Defaults,
    name: &str,
    fields: &[Named<Format>],
    inputs: Option<&BTreeSet<String>>,
) {
    let d = docs_for(docs, name, fields.len());
    out.push('\n');
    let doc = d.map_or(String::new(), |d| d.doc.clone());
    let title = match inputs {
        Some(_) => {
            let note = if d.is_some_and(|d| d.default) {
                "Missing fields take their defaults; an unknown field throws."
            } else {
                "Every field is required; an unknown field throws."
            };
            comment(out, &format!("{doc}\n\nThe input form of `{name}`: {note}"), "");
            format!("{name}Input")
        }
        None => {
            comment(out, &doc, "");
            name.to_string()
        }
    };
    let _ = writeln!(out, "export interface {title} {{");
    for (i, f) in fields.iter().enumerate() {
        let member = d.and_then(|d| d.members.get(i));
        let doc = member.map_or("", |m| m.0.as_str());
        let note = defaults.note(name, &f.name);
        comment(out, &if doc.is_empty() { note.trim().to_string() } else { format!("{doc}{note}") }, "  ");
        let optional = inputs.is_some() && (d.is_some_and(|d| d.default) || member.is_some_and(|m| m.1));
        let _ = writeln!(out, "  {}{}: {};", f.name, if optional { "?" } else { "" }, ts(registry, &f.value, inputs));
    }
    out.push_str("}\n");
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_committed_declarations_are_the_generated_ones() {
        let generated = declarations().expect("the declarations generate");
        let committed = std::fs::read_to_string(types_path()).unwrap_or_default();
        assert!(
            generated == committed,
            "wasm/src/types.d.ts is stale: run `cargo run -p biped-wasm --example write_types`"
        );
    }

    #[test]
    fn the_declarations_name_every_configuration_field_with_its_doc() {
        let text = declarations().unwrap();
        for s in [
            "export interface SimConfig {",
            "export interface SimConfigInput {",
            "  pd?: PdParamsInput;",
            "  terrain?: StepDownInput[];",
            "export interface StepDownInput {\n",
            "  mode: ControllerMode;",
            "  failure: FailureKind | null;",
            "  type: \"heelStrike\";",
            "export type SimEvent = HeelStrikeEvent | FallEvent | TrialEndEvent;",
        ] {
            assert!(text.contains(s), "declares `{s}`:\n{text}");
        }
        // StepDown has no serde default: its input fields are required.
        let step_down = text.split("export interface StepDownInput {").nth(1).unwrap();
        assert!(step_down.split('}').next().unwrap().contains("  height: number;"));
    }

    /// The defaults stated in the declarations are the configuration's: one changed there
    /// changes the types' documentation (in the full and the input form).
    #[test]
    fn a_changed_default_changes_the_declarations() {
        let d = biped_core::SimConfig::default();
        let changed = biped_core::sim::spec::with_value(&d, "pd.kp", 3.5).unwrap();
        let (before, after) = (declarations_for(&d).unwrap(), declarations_for(&changed).unwrap());
        let kp_docs = |text: &str| {
            text.lines().filter(|l| l.contains("Proportional gain")).map(str::to_string).collect::<Vec<_>>()
        };
        assert_eq!(kp_docs(&before).len(), 2, "PdParams and PdParamsInput");
        assert!(kp_docs(&before).iter().all(|l| l.ends_with("[default 3] */")), "{:?}", kp_docs(&before));
        assert!(kp_docs(&after).iter().all(|l| l.ends_with("[default 3.5] */")), "{:?}", kp_docs(&after));
        assert!(before.contains("[default 1e-9] */"), "rtol");
        let phi_d = format!("[range {}] [default 0.5] */", biped_core::sim::spec::PHI_D.range_text());
        assert!(before.contains(&phi_d), "phi_d's range is the table's: {phi_d}");
    }
}
