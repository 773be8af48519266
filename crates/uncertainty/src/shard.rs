//! Shard files and their merge: a huge sweep as a job array (a Slurm array, GNU parallel),
//! merged to exactly the unsharded result.
//!
//! Shard `I/N` solves the units `[⌊(I−1)U/N⌋, ⌊IU/N⌋)` of the `U` units of the sweep's
//! vertices (and the same share of the samples), with the same chunk boundaries as the
//! unsharded run, so every vertex is solved from the same warm-start chain. A unit is a chunk
//! when a chunk's solves are chained by warm starts and one vertex when every vertex is solved
//! cold ([`crate::SweepOptions::shard_unit`]); each shard then holds at most `⌈2^k/N⌉`
//! vertices rounded up to a whole unit. A shard file is JSON holding the
//! spec's text, a fingerprint of the solver settings, the options and the shard's
//! [`SweepResult`]; floats are written in shortest round-trip form and read back bit-exactly.
//! [`merge`] checks that the files are the `N` distinct shards of one sweep and combines their
//! tallies exactly ([`crate::bounds`]), giving the unsharded result.

use serde::{Deserialize, Serialize};

use crate::UncertaintyError;
use crate::bounds::Tally;
use crate::sweep::{Shard, SweepResult};
use crate::vertices::UncertainBox;

/// The `format` field of a shard file.
pub const SHARD_FORMAT: &str = "grasp-bounds-shard";
/// The `version` field of the shard files this crate writes and reads.
pub const SHARD_VERSION: u32 = 1;

/// One shard's file.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct ShardFile {
    /// Always [`SHARD_FORMAT`].
    pub format: String,
    /// Always [`SHARD_VERSION`].
    pub version: u32,
    /// The spec's TOML text, as read.
    pub spec: String,
    /// The solver settings (a fingerprint that all shards must share).
    pub settings: String,
    /// The shard's result.
    pub result: SweepResult,
}

impl ShardFile {
    /// A shard file for `result`.
    pub fn new(spec: String, settings: String, result: SweepResult) -> ShardFile {
        ShardFile {
            format: SHARD_FORMAT.to_string(),
            version: SHARD_VERSION,
            spec,
            settings,
            result,
        }
    }

    /// The file's JSON text.
    pub fn to_json(&self) -> String {
        let mut s = serde_json::to_string_pretty(self).expect("shard files always serialise");
        s.push('\n');
        s
    }

    /// Reads a shard file.
    pub fn from_json(text: &str) -> Result<ShardFile, UncertaintyError> {
        let probe: serde_json::Value = serde_json::from_str(text)
            .map_err(|e| UncertaintyError::Merge(format!("not JSON: {e}")))?;
        if probe.get("format").and_then(|f| f.as_str()) != Some(SHARD_FORMAT) {
            return Err(UncertaintyError::Merge(format!(
                "not a shard file (no \"format\": \"{SHARD_FORMAT}\"; write one with grasp bounds --shard I/N)"
            )));
        }
        let version = probe.get("version").and_then(|v| v.as_u64());
        if version != Some(SHARD_VERSION as u64) {
            return Err(UncertaintyError::Merge(format!(
                "shard file version {version:?}, this program reads version {SHARD_VERSION}"
            )));
        }
        serde_json::from_str(text)
            .map_err(|e| UncertaintyError::Merge(format!("malformed shard file: {e}")))
    }
}

/// The nominal grasp of the spec `text`, as [`crate::run`] finds it.
fn nominal_grasp(text: &str) -> Result<grasp_model::Grasp, UncertaintyError> {
    let bad = |e: &dyn std::fmt::Display| UncertaintyError::Merge(format!("the shards' spec: {e}"));
    let (spec, params) = grasp_model::sweep::parse_sweep_spec(text).map_err(|e| bad(&e))?;
    let b = UncertainBox::new(&spec, params).map_err(|e| bad(&e))?;
    b.nominal_grasp().map_err(|e| bad(&e))
}

/// Merges the `N` shard files of one sweep into the unsharded result; returns the spec text,
/// the settings fingerprint and the result. Refuses files of different sweeps (spec,
/// settings, options, nominal answer), a missing or repeated shard, and ranges that do not fit.
pub fn merge(files: Vec<ShardFile>) -> Result<(String, String, SweepResult), UncertaintyError> {
    let bad = |m: String| Err(UncertaintyError::Merge(m));
    let Some(first) = files.first() else {
        return bad("no shard files given".into());
    };
    let count = first.result.options.shard.count;
    if files.len() as u64 != count {
        return bad(format!(
            "{} files given, but the sweep was split into {count} shards",
            files.len()
        ));
    }
    // The shards' parts depend on the grasp (whole chains or single vertices).
    let nominal = nominal_grasp(&first.spec)?;
    let mut seen = vec![false; count as usize];
    let same = |f: &ShardFile| {
        let mut a = f.result.options.clone();
        let mut b = first.result.options.clone();
        a.shard.index = 0;
        b.shard.index = 0;
        f.spec == first.spec
            && f.settings == first.settings
            && a == b
            && f.result.k == first.result.k
            && f.result.vertices == first.result.vertices
            && f.result.nominal == first.result.nominal
    };
    for (n, f) in files.iter().enumerate() {
        if !same(f) {
            return bad(format!(
                "file {} is a shard of a different sweep than file 1 (spec, solver settings, options or nominal answer differ)",
                n + 1
            ));
        }
        let shard = f.result.options.shard;
        if shard.index >= count {
            return bad(format!(
                "file {}: shard {} of {count}",
                n + 1,
                shard.index + 1
            ));
        }
        if std::mem::replace(&mut seen[shard.index as usize], true) {
            return bad(format!(
                "shard {}/{count} is given twice (file {})",
                shard.index + 1,
                n + 1
            ));
        }
        let o = &f.result.options;
        let expect = o.shard_vertices(f.result.vertices, &nominal);
        if f.result.vertex_range != expect || f.result.sample_range != shard.range(o.samples) {
            return bad(format!(
                "file {}: shard {}/{count} covers vertices {:?} and samples {:?}, expected {:?} and {:?}",
                n + 1,
                shard.index + 1,
                f.result.vertex_range,
                f.result.sample_range,
                expect,
                shard.range(o.samples)
            ));
        }
        let tallied = f.result.vertex.points();
        if tallied != expect.1 - expect.0 {
            return bad(format!(
                "file {}: {tallied} vertices tallied for a range of {}",
                n + 1,
                expect.1 - expect.0
            ));
        }
        let (s0, s1) = f.result.sample_range;
        if f.result.sample.points() != s1 - s0 {
            return bad(format!(
                "file {}: {} samples tallied for a range of {}",
                n + 1,
                f.result.sample.points(),
                s1 - s0
            ));
        }
    }
    let spec = first.spec.clone();
    let settings = first.settings.clone();
    let mut options = first.result.options.clone();
    options.shard = Shard::WHOLE;
    let template = first.result.clone();
    let (mut vertex, mut sample) = (Tally::default(), Tally::default());
    for f in files {
        vertex = vertex.combine(f.result.vertex);
        sample = sample.combine(f.result.sample);
    }
    Ok((
        spec,
        settings,
        SweepResult {
            k: template.k,
            vertices: template.vertices,
            vertex_range: (0, template.vertices),
            sample_range: (0, options.samples),
            options,
            nominal: template.nominal,
            vertex,
            sample,
        },
    ))
}
