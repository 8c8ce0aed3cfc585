//! Cluster runs: a deterministic part of a grid per task, a manifest per part, and merging.
//!
//! Shard `i` of `N` holds the points whose index is `i` modulo `N` (round-robin, so every
//! shard gets a similar mix of cheap and expensive points). Its part file
//! `part-IIII-of-NNNN.csv` has the same columns as the full table, and
//! `part-IIII-of-NNNN.json` its [`Manifest`]: the scenario hash, the grid, the settings and
//! the vibrobot version. Merging checks that the manifests agree and that every shard is
//! there once, reads each part as CSV (its header must be the grid's, every row must have the
//! header's field count and a point of its shard; an error names the file and the row), then
//! writes the rows in grid order: the result equals the unsharded table byte for byte.

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use thiserror::Error;

use crate::argument::{Argument, ArgumentError, Flaw};
use crate::grid::Grid;
use crate::sweep::{Study, StudyOptions};
use crate::table::{self, Table, TableError};

/// Shard `index` of `count`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    /// This shard, `0 <= index < count`.
    pub index: usize,
    /// Number of shards, at least 1.
    pub count: usize,
}

/// Errors of merging.
#[derive(Debug, Error, PartialEq)]
pub enum ShardError {
    /// A file or directory that cannot be read.
    #[error("cannot read {path}: {message}")]
    Read {
        /// The file or directory.
        path: String,
        /// The system's message.
        message: String,
    },
    /// A part's `.json` that is not a manifest, or one that names no shard.
    #[error("{path}: not a part manifest: {message}")]
    Manifest {
        /// The manifest file.
        path: String,
        /// The parser's message, or what is missing.
        message: String,
    },
    /// A manifest that disagrees with the first part's.
    #[error("{path} does not match {first}: different {what}")]
    Mismatch {
        /// The disagreeing manifest.
        path: String,
        /// The first part's manifest.
        first: String,
        /// What differs: the vibrobot version, the scenario hash or grid, the shard count.
        what: &'static str,
    },
    /// A part CSV that is not a table.
    #[error("{path}, {error}")]
    Table {
        /// The part file.
        path: String,
        /// What is wrong with it.
        error: TableError,
    },
    /// A part whose header is not the grid's.
    #[error("{path}: header {found:?} is not the table's header {expected:?}")]
    Header {
        /// The part file.
        path: String,
        /// The grid's header, comma-separated.
        expected: String,
        /// The part's header, comma-separated.
        found: String,
    },
    /// A row whose `point` is not a grid index of its shard, or is given twice.
    #[error("{path}, row {row}: {message}")]
    Row {
        /// The part file.
        path: String,
        /// Data row, from 1.
        row: u64,
        /// What is wrong with it.
        message: String,
    },
    /// No part file among the inputs.
    #[error("no part files given (part-*.csv with their .json manifests)")]
    Empty,
    /// A shard missing, given twice, or incomplete (its run was interrupted).
    #[error("shard {index} of {count} is {problem}")]
    Coverage {
        /// The shard's index.
        index: usize,
        /// The shard count.
        count: usize,
        /// `missing`, `given twice` or `incomplete (interrupted run)`.
        problem: &'static str,
    },
}

impl Shard {
    /// Parses `I/N`.
    pub fn parse(spec: &str) -> Result<Shard, ArgumentError> {
        let flawed = |flaw| ArgumentError::new(Argument::Shard, spec, flaw);
        let err = || flawed(Flaw::Syntax("I/N with whole numbers 0 <= I < N"));
        let (i, n) = spec.split_once('/').ok_or_else(err)?;
        let index: usize = i.trim().parse().map_err(|_| err())?;
        let count: usize = n.trim().parse().map_err(|_| err())?;
        if count == 0 || index >= count {
            return Err(flawed(Flaw::ShardIndex { index, count }));
        }
        Ok(Shard { index, count })
    }

    /// The grid indices of this shard, ascending.
    pub fn indices(&self, points: usize) -> Vec<usize> {
        (self.index..points).step_by(self.count).collect()
    }

    /// File stem of this shard's part: `part-IIII-of-NNNN`.
    pub fn stem(&self) -> String {
        format!("part-{:04}-of-{:04}", self.index, self.count)
    }
}

/// What a table was computed from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Manifest {
    /// Version of the vibrobot crates that computed the table.
    pub vibrobot_version: String,
    /// SHA-256 of the base scenario, the overrides, the grid and the settings.
    pub scenario_hash: String,
    /// The base scenario as given.
    pub scenario: String,
    /// The overrides (`key.path=value`), as given.
    pub sets: Vec<String>,
    /// The whole grid (of every shard).
    pub grid: Grid,
    /// The steady-state settings.
    pub options: StudyOptions,
    /// Points of the whole grid.
    pub points: usize,
    /// The shard this table is (`None`: the whole grid, or a merge).
    pub shard: Option<Shard>,
    /// Rows in this table.
    pub rows: usize,
    /// Whether the run was interrupted before every point of it had finished.
    pub interrupted: bool,
}

impl Manifest {
    /// The manifest of `rows` rows of `study`, of `shard` (or of the whole grid), computed by
    /// this version; `interrupted` if the run stopped before all its points finished.
    pub fn new(study: &Study, shard: Option<Shard>, rows: usize, interrupted: bool) -> Manifest {
        let scenario = toml::to_string(&study.source.table).expect("a TOML table serialises");
        let identity = serde_json::json!({
            "scenario": scenario, "sets": study.source.sets, "grid": study.grid, "options": study.options,
        });
        let digest = Sha256::digest(identity.to_string().as_bytes());
        Manifest {
            vibrobot_version: env!("CARGO_PKG_VERSION").to_string(),
            scenario_hash: digest.iter().map(|b| format!("{b:02x}")).collect(),
            scenario,
            sets: study.source.sets.clone(),
            grid: study.grid.clone(),
            options: study.options,
            points: study.grid.len(),
            shard,
            rows,
            interrupted,
        }
    }

    /// Pretty-printed JSON, with a final newline: the part's `.json` file.
    pub fn to_json(&self) -> String {
        serde_json::to_string_pretty(self).expect("a manifest serialises") + "\n"
    }
}

fn read(path: &Path) -> Result<String, ShardError> {
    fs::read_to_string(path)
        .map_err(|e| ShardError::Read { path: path.display().to_string(), message: e.to_string() })
}

/// Part CSV files named by `inputs`: files as given, directories searched for `part-*.csv`.
pub fn part_files(inputs: &[PathBuf]) -> Result<Vec<PathBuf>, ShardError> {
    let mut out = Vec::new();
    for p in inputs {
        if p.is_dir() {
            let entries = fs::read_dir(p)
                .map_err(|e| ShardError::Read { path: p.display().to_string(), message: e.to_string() })?;
            let mut found: Vec<PathBuf> = entries
                .filter_map(|e| e.ok().map(|e| e.path()))
                .filter(|f| {
                    let name = f.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
                    name.starts_with("part-") && name.ends_with(".csv")
                })
                .collect();
            found.sort();
            out.extend(found);
        } else {
            out.push(p.clone());
        }
    }
    if out.is_empty() {
        return Err(ShardError::Empty);
    }
    Ok(out)
}

/// Checks and joins part files; returns the merged manifest and table text.
pub fn merge(parts: &[PathBuf]) -> Result<(Manifest, String), ShardError> {
    let mut first: Option<(PathBuf, Manifest)> = None;
    let mut rows: BTreeMap<usize, Vec<String>> = BTreeMap::new();
    let mut seen: BTreeMap<usize, PathBuf> = BTreeMap::new();
    for csv in parts {
        let json = csv.with_extension("json");
        let m: Manifest = serde_json::from_str(&read(&json)?)
            .map_err(|e| ShardError::Manifest { path: json.display().to_string(), message: e.to_string() })?;
        let shard = m.shard.ok_or(ShardError::Manifest {
            path: json.display().to_string(),
            message: "it names no shard".into(),
        })?;
        if let Some((p0, m0)) = &first {
            let mismatch = |what| ShardError::Mismatch {
                path: json.display().to_string(),
                first: p0.with_extension("json").display().to_string(),
                what,
            };
            if m.vibrobot_version != m0.vibrobot_version {
                return Err(mismatch("vibrobot version"));
            }
            if m.scenario_hash != m0.scenario_hash || m.grid != m0.grid {
                return Err(mismatch("scenario, grid or settings (scenario hash)"));
            }
            if m.shard.map(|s| s.count) != m0.shard.map(|s| s.count) {
                return Err(mismatch("shard count"));
            }
        }
        if seen.insert(shard.index, csv.clone()).is_some() {
            return Err(ShardError::Coverage {
                index: shard.index,
                count: shard.count,
                problem: "given twice",
            });
        }
        let path = csv.display().to_string();
        let part =
            Table::read(&read(csv)?).map_err(|error| ShardError::Table { path: path.clone(), error })?;
        let expected = table::header(&m.grid);
        if part.header != expected {
            return Err(ShardError::Header {
                path,
                expected: expected.join(","),
                found: part.header.join(","),
            });
        }
        if m.interrupted || part.rows.len() != shard.indices(m.points).len() {
            return Err(ShardError::Coverage {
                index: shard.index,
                count: shard.count,
                problem: "incomplete (interrupted run)",
            });
        }
        for (row, fields) in (1..).zip(part.rows) {
            let bad = |message: String| ShardError::Row { path: path.clone(), row, message };
            let idx: usize =
                fields[0].parse().map_err(|_| bad(format!("point = {:?}: not a grid index", fields[0])))?;
            if idx >= m.points || idx % shard.count != shard.index {
                return Err(bad(format!(
                    "point = {idx}: not a point of shard {} of {}",
                    shard.index, shard.count
                )));
            }
            if rows.insert(idx, fields).is_some() {
                return Err(bad(format!("point = {idx}: given twice")));
            }
        }
        if first.is_none() {
            first = Some((csv.clone(), m));
        }
    }
    let (_, m0) = first.ok_or(ShardError::Empty)?;
    let count = m0.shard.expect("checked above").count;
    if let Some(missing) = (0..count).find(|i| !seen.contains_key(i)) {
        return Err(ShardError::Coverage { index: missing, count, problem: "missing" });
    }
    let merged = Table { header: table::header(&m0.grid), rows: rows.into_values().collect() };
    Ok((Manifest { shard: None, rows: merged.rows.len(), ..m0 }, merged.to_csv()))
}
