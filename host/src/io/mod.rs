//! Reading input files: JSON or TOML, chosen by the file extension, into typed
//! structs, with errors that name the file and the field path (`contacts[2].n`).

pub mod batch_line;
pub mod dxf;
pub mod gltf;
pub mod gmsh;
pub mod part_file;
pub mod svg;
pub mod views;
pub mod vtu;

use crate::error::{CliError, input_err};
use serde::de::{DeserializeOwned, IgnoredAny};
use std::collections::BTreeMap;
use std::path::Path;

/// The format of an input file.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// `.json` (and anything that is not `.toml`).
    Json,
    /// `.toml`.
    Toml,
}

impl Format {
    /// The format a path's extension selects.
    pub fn of(path: &Path) -> Format {
        match path.extension().and_then(|e| e.to_str()) {
            Some(e) if e.eq_ignore_ascii_case("toml") => Format::Toml,
            _ => Format::Json,
        }
    }
}

/// Parses a JSON string into `T`, naming the field path on error. Anything
/// but white space after the document is an error (a second document, a
/// stray brace), not ignored.
pub fn from_json_str<T: DeserializeOwned>(text: &str) -> Result<T, CliError> {
    let mut de = serde_json::Deserializer::from_str(text);
    let value = serde_path_to_error::deserialize(&mut de).map_err(|e| {
        let path = e.path().to_string();
        at_field(&path, &e.into_inner().to_string())
    })?;
    de.end()
        .map_err(|e| input_err(format!("after the JSON document: {e}")))?;
    Ok(value)
}

/// An input error at a field path (`.` is the document itself).
fn at_field(path: &str, what: &str) -> CliError {
    if path == "." || path.is_empty() {
        input_err(what)
    } else {
        input_err(format!("field `{path}`: {what}"))
    }
}

/// Parses a TOML string into `T`, naming the field path on error.
pub fn from_toml_str<T: DeserializeOwned>(text: &str) -> Result<T, CliError> {
    let de = toml::Deserializer::parse(text).map_err(|e| input_err(e.to_string()))?;
    serde_path_to_error::deserialize(de).map_err(|e| {
        let path = e.path().to_string();
        at_field(&path, e.into_inner().message())
    })
}

/// Reads a file's text, once: a pipe or a process substitution can be read
/// only once, so every reader parses what this returns.
pub fn read_text(path: &Path) -> Result<String, CliError> {
    std::fs::read_to_string(path)
        .map_err(|e| input_err(format!("{}: cannot read: {e}", path.display())))
}

/// Parses the text of `path` (as [`read_text`] gave it) into `T`, in the
/// format its extension selects; errors name the file and the field.
pub fn parse<T: DeserializeOwned>(text: &str, path: &Path) -> Result<T, CliError> {
    let parsed = match Format::of(path) {
        Format::Json => from_json_str(text),
        Format::Toml => from_toml_str(text),
    };
    parsed.map_err(|e| e.at(&path.display().to_string()))
}

/// Reads and parses a JSON or TOML file into `T`.
pub fn load<T: DeserializeOwned>(path: &Path) -> Result<T, CliError> {
    parse(&read_text(path)?, path)
}

/// Fails on the first top-level key of `text` that is not in `allowed` (a
/// typo such as `wrenchs` must not be ignored silently). `text` must
/// already have parsed as the document's type.
pub fn reject_unknown_keys(text: &str, format: Format, allowed: &[&str]) -> Result<(), CliError> {
    let keys: BTreeMap<String, IgnoredAny> = match format {
        Format::Json => from_json_str(text)?,
        Format::Toml => from_toml_str(text)?,
    };
    match keys.keys().find(|k| !allowed.contains(&k.as_str())) {
        Some(k) => Err(input_err(format!(
            "field `{k}`: unknown field, expected one of {}",
            allowed
                .iter()
                .map(|a| format!("`{a}`"))
                .collect::<Vec<_>>()
                .join(", ")
        ))),
        None => Ok(()),
    }
}

/// Reads an elastic input (JSON or TOML, by `path`'s extension) from its text. Errors name the file and
/// the field: the grasp is read on its own first, because behind serde's
/// `flatten` an error inside it (`contacts[2].p`) would lose its path; keys
/// that are not fields (a typo such as `stifness`) are errors, as in
/// `fixel design` and `fixel unilateral` (`description` is for comments).
pub fn parse_elastic(
    text: &str,
    path: &Path,
) -> Result<crate::elastic::analysis::ElasticIn, CliError> {
    let _: crate::rigid::grasp::GraspIn = parse(text, path)?;
    let input: crate::elastic::analysis::ElasticIn = parse(text, path)?;
    if let Some(k) = input.unknown.keys().next() {
        return Err(input_err(format!(
            "{}: field `{k}`: unknown field, expected one of {}",
            path.display(),
            crate::elastic::analysis::KEYS
                .map(|k| format!("`{k}`"))
                .join(", ")
        )));
    }
    Ok(input)
}

/// [`load`], and every top-level key must be in `allowed`.
pub fn load_known<T: DeserializeOwned>(path: &Path, allowed: &[&str]) -> Result<T, CliError> {
    let text = read_text(path)?;
    let value: T = parse(&text, path)?;
    reject_unknown_keys(&text, Format::of(path), allowed)
        .map_err(|e| e.at(&path.display().to_string()))?;
    Ok(value)
}

#[derive(serde::Deserialize)]
struct CatalogFile {
    #[serde(default)]
    part: Option<crate::service::PartEntry>,
    #[serde(default)]
    parts: Vec<crate::service::PartEntry>,
}

/// The keys of a catalog entry: its id and name, its thresholds, comments,
/// and exactly one planner.
const ENTRY_KEYS: [&str; 5] = ["id", "name", "plan", "_about", "_comment"];
const PLANNER_KEYS: [&str; 6] = ["grasp", "jaws", "regions", "vgrip", "fixture", "sheet"];

/// Checks that every entry names exactly one planner and nothing unknown
/// (the entry's planner is a flattened enum, which serde cannot check).
fn check_entry_keys(v: &serde_json::Value, place: &str) -> Result<(), CliError> {
    let entries = v
        .get("parts")
        .and_then(|p| p.as_array())
        .into_iter()
        .flatten();
    for (k, e) in entries.chain(v.get("part")).enumerate() {
        let Some(map) = e.as_object() else { continue };
        let planners: Vec<&String> = map
            .keys()
            .filter(|k| PLANNER_KEYS.contains(&k.as_str()))
            .collect();
        if planners.len() != 1 {
            return Err(input_err(format!(
                "{place}: part {k}: give exactly one of `grasp`, `jaws`, `regions`, `vgrip`, `fixture`, `sheet` (found {})",
                planners.len()
            )));
        }
        let known =
            |k: &String| ENTRY_KEYS.contains(&k.as_str()) || PLANNER_KEYS.contains(&k.as_str());
        if let Some(u) = map.keys().find(|k| !known(k)) {
            return Err(input_err(format!("{place}: part {k}: unknown field `{u}`")));
        }
    }
    Ok(())
}

/// Reads parts from a scenario file (`"part": {...}`) or a catalog
/// (`"parts": [...]`). Part files are resolved against the catalog's
/// directory and read once here, so a missing or broken one is bad input
/// before anything is served; ids must be unique.
pub fn load_catalog(path: &Path) -> Result<Vec<crate::service::PartEntry>, CliError> {
    let place = path.display().to_string();
    check_entry_keys(&load::<serde_json::Value>(path)?, &place)?;
    let f: CatalogFile = load(path)?;
    let mut v = f.parts;
    v.extend(f.part);
    if v.is_empty() {
        return Err(input_err(format!("{place}: no `part` or `parts` field")));
    }
    let dir = path.parent().unwrap_or(Path::new("."));
    let mut ids = std::collections::HashSet::new();
    for e in &mut v {
        e.resolve(dir);
        if !ids.insert(e.id) {
            return Err(input_err(format!(
                "{place}: part id {} appears twice",
                e.id
            )));
        }
        let at = |err: CliError| err.at(&format!("{place}: part {}", e.id));
        match &e.planned {
            crate::service::Planned::Fixture(f) => {
                load::<crate::elastic::design::DesignIn>(&f.file).map_err(at)?;
            }
            crate::service::Planned::Sheet(s) => {
                load::<crate::sheet::SheetFile>(&s.file).map_err(at)?;
            }
            p => {
                if let Some(file) = p.file() {
                    load::<crate::part::PartFile>(file).map_err(at)?;
                }
            }
        }
    }
    Ok(v)
}
