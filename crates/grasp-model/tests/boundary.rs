//! The corpus of barely feasible grasps (`common::boundary`) in small size: 96 cases (12
//! groups, three per model) of seed 1, solved as `grasp solve` solves them
//! (`grasp_model::solve`, default settings with the CLI's tolerance 1e-11).
//!
//! * [`answers_given_are_right`] must pass: every optimum matches Clarabel's `p*` to
//!   `OBJECTIVE_TOL` (1e-7 relative), barely infeasible grasps are never reported optimal
//!   (beyond the verification tolerance), barely feasible ones never infeasible, rank-deficient
//!   ones are reported rank-deficient and no other, no other error occurs; and the corpus is
//!   what it should be (every model with cases on both sides, every spec round-tripping through
//!   TOML).
//! * [`every_case_has_an_answer`] asserts that no case is left without an answer (the CLI's
//!   exit 3). An answer at the solver's reduced accuracy counts, held to that accuracy.
//!
//! `cargo test -p grasp-model --test boundary -- --nocapture` prints the
//! tables; `cargo run --release -p grasp-model --example boundary_corpus` runs a large corpus.

mod common;

use std::sync::OnceLock;

use common::boundary::{
    Case, Expected, Outcome, Record, Summary, Verdict, cli_settings, generate, rank_deficient,
    record_line, run_case,
};
use common::spec_of;
use grasp_model::{FrictionModel, Grasp, parse_spec};

const COUNT: usize = 96;
const SEED: u64 = 1;

/// The corpus and its records, computed once for both tests.
fn corpus() -> &'static (Vec<Case>, Vec<Record>) {
    static CORPUS: OnceLock<(Vec<Case>, Vec<Record>)> = OnceLock::new();
    CORPUS.get_or_init(|| {
        let settings = cli_settings();
        let cases = generate(COUNT, SEED);
        let records: Vec<Record> = cases.iter().map(|c| run_case(c, &settings)).collect();
        let summary = Summary {
            cases: &cases,
            records: &records,
            settings: &settings,
        };
        println!("{summary}");
        (cases, records)
    })
}

/// The lines of the cases whose verdict `pick` selects.
fn lines(pick: impl Fn(&Record) -> bool) -> Vec<String> {
    let (cases, records) = corpus();
    cases
        .iter()
        .zip(records)
        .filter(|(_, r)| pick(r))
        .map(|(c, r)| record_line(c, r))
        .collect()
}

#[test]
fn answers_given_are_right() {
    let (cases, records) = corpus();
    assert_eq!(cases.len(), COUNT);
    let wrong = lines(|r| r.verdict.is_wrong());
    assert!(wrong.is_empty(), "wrong answers:\n{}", wrong.join("\n"));
    for (c, r) in cases.iter().zip(records) {
        // The judgement spelled out for the statuses the brief names.
        match (c.expected, &r.outcome) {
            (Expected::Infeasible, Outcome::Optimal { .. }) => {
                assert_eq!(r.verdict, Verdict::WithinTolerance, "{}", record_line(c, r))
            }
            (Expected::RankDeficient, o) => {
                assert_eq!(*o, Outcome::RankDeficient, "{}", record_line(c, r))
            }
            (_, Outcome::Error(e)) => panic!("{}: {e}", record_line(c, r)),
            _ => {}
        }
    }
    // The corpus itself: both sides for every model, deficient grasps deficient, full-rank
    // grasps full rank, specs that replay the grasp exactly.
    for model in FrictionModel::ALL {
        for side in [Expected::Feasible, Expected::Infeasible] {
            assert!(
                cases
                    .iter()
                    .any(|c| c.grasp.model == model && c.expected == side),
                "no {} case for {model}",
                side.as_str()
            );
        }
    }
    for c in cases {
        assert_eq!(
            rank_deficient(&c.grasp),
            c.expected == Expected::RankDeficient,
            "case {}",
            c.index
        );
        let text = spec_of(&c.grasp).to_toml().unwrap();
        let again = Grasp::from_spec(&parse_spec(&text).unwrap()).unwrap();
        assert_eq!(
            again, c.grasp,
            "case {}: the spec does not replay it",
            c.index
        );
    }
    // Answers were compared, not skipped: most optima have a reference.
    let optima = records
        .iter()
        .filter(|r| matches!(r.outcome, Outcome::Optimal { .. }))
        .count();
    let unchecked = records
        .iter()
        .filter(|r| r.verdict == Verdict::Unchecked)
        .count();
    assert!(
        optima >= 20 && unchecked * 10 <= optima,
        "{optima} optima, {unchecked} without a reference"
    );
}

#[test]
fn every_case_has_an_answer() {
    let none = lines(|r| r.verdict == Verdict::NoAnswer);
    assert!(
        none.is_empty(),
        "{} of {COUNT} cases without an answer:\n{}",
        none.len(),
        none.join("\n")
    );
}

/// Seed 3's case 693 (74 soft-linear contacts, 10⁻⁶ outside the friction boundary; Clarabel's
/// largest margin −2.3·10⁻¹⁰): no iterate meets a certificate to 10⁻⁸, the rounding of `A'z`
/// allows no better, and the solver reports the best one at its reduced tolerance
/// (`ipm::Status::AlmostPrimalInfeasible`). It is an answer because it verifies: the grasp is
/// infeasible, with the wrench it cannot resist.
#[test]
fn a_grasp_infeasible_by_less_than_rounding_gets_a_verified_certificate() {
    let case = common::boundary::group(3, 693 / common::boundary::CASES_PER_GROUP)
        .into_iter()
        .find(|c| c.index == 693)
        .expect("case 693 of seed 3");
    assert_eq!(case.grasp.contacts.len(), 74);
    let record = run_case(&case, &cli_settings());
    assert_eq!(
        record.outcome,
        Outcome::Infeasible,
        "{}",
        record_line(&case, &record)
    );
    assert!(
        !record.verdict.is_wrong(),
        "{}",
        record_line(&case, &record)
    );
}
