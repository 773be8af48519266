//! Shared by the public-instance tests: where the copied data live and how optima.tsv reads.
#![allow(dead_code)]

use std::collections::HashMap;
use std::path::PathBuf;

/// `tests/data/<collection>` (`sdplib` or `netlib`).
pub fn data_dir(collection: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests/data")
        .join(collection)
}

/// The row of `<collection>/optima.tsv` for `name`, as (column header → value).
pub fn optima_row(collection: &str, name: &str) -> HashMap<String, String> {
    let text = std::fs::read_to_string(data_dir(collection).join("optima.tsv")).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split('\t').collect();
    lines
        .map(|l| l.split('\t').collect::<Vec<_>>())
        .find(|f| f.first() == Some(&name))
        .map(|f| {
            header
                .iter()
                .zip(f)
                .map(|(h, v)| (h.to_string(), v.to_string()))
                .collect()
        })
        .unwrap_or_else(|| panic!("{name} not in {collection}/optima.tsv"))
}
