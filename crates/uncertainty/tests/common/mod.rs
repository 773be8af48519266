//! Helpers shared by the uncertainty tests: the example specs and a sweep runner.
#![allow(dead_code)]

pub mod tables;

use std::path::PathBuf;

use uncertainty::{SweepOptions, SweepResult, UncertainBox};

/// The workspace's `examples/` directory.
pub fn example(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../../examples")
        .join(name)
}

/// The box of an example spec.
pub fn example_box(name: &str) -> UncertainBox {
    let text = std::fs::read_to_string(example(name)).expect("example readable");
    box_of(&text)
}

/// The box of a spec text.
pub fn box_of(text: &str) -> UncertainBox {
    let (spec, params) = grasp_model::sweep::parse_sweep_spec(text).expect("valid spec");
    UncertainBox::new(&spec, params).expect("valid box")
}

/// Runs a sweep with default settings.
pub fn sweep(b: &UncertainBox, options: &SweepOptions, parallel: bool) -> SweepResult {
    uncertainty::run(b, &ipm::Settings::default(), options, parallel, &|_| {}).expect("sweep runs")
}

/// Normal-force bounds `[lower, upper]` per contact.
pub fn normal_bounds(r: &SweepResult, per_contact: usize) -> Vec<[f64; 2]> {
    let s = r.vertex.bounds.as_ref().expect("some vertex optimal");
    s.components
        .chunks(per_contact)
        .map(|c| [c[0].lower.value, c[0].upper.value])
        .collect()
}
