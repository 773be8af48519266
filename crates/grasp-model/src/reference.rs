//! The thesis' four-finger box grasp (docs/theory.md §9–§10) and its reference optima
//! (docs/theory.md §11).
//!
//! Contacts (position; inward normal; t1; t2), `a = (0.1, 0.15, 0.05, 0.065)`, `b = 0.02`:
//! `(−a1, −b, 0)`, `(a2, −b, 0)` with `n = (0, 1, 0)` and `(a3, b, 0)`, `(−a4, b, 0)` with
//! `n = (0, −1, 0)`; all with `t1 = (1, 0, 0)`, `t2 = (0, 0, 1)`; `μ = 0.4`, `μ_t = √0.2`,
//! `w = 1`, torsion about the outward normal (`s = −1`, the thesis' `W`).

use crate::model::{Contact, FrictionModel, Grasp, TorsionAxis};

/// The offsets `a_1..a_4` of docs/theory.md §9.
pub const OFFSETS: [f64; 4] = [0.1, 0.15, 0.05, 0.065];
/// The half-width `b` of docs/theory.md §9.
pub const HALF_WIDTH: f64 = 0.02;
/// `μ_i` of both examples.
pub const MU: f64 = 0.4;
/// Example 1's wrench `[0, 0, −1, 0, 0, 0]` (docs/theory.md §9).
pub const EXAMPLE1_WRENCH: [f64; 6] = [0.0, 0.0, -1.0, 0.0, 0.0, 0.0];
/// Example 2's corrected wrench `[1, 1, −1, 0, 0.5, 0.5]` (docs/theory.md §10, docs/errata.md §1).
pub const EXAMPLE2_WRENCH: [f64; 6] = [1.0, 1.0, -1.0, 0.0, 0.5, 0.5];

/// `μ_ti = √0.2` of Example 2.
pub fn mu_t() -> f64 {
    0.2f64.sqrt()
}

/// The four box contacts for offsets `a`, half-width `b`, friction `mu` and optional `mu_t`.
pub fn box_contacts(a: [f64; 4], b: f64, mu: f64, mu_t: Option<f64>) -> Vec<Contact> {
    let (t1, t2) = ([1.0, 0.0, 0.0], [0.0, 0.0, 1.0]);
    let spots = [
        ([-a[0], -b, 0.0], 1.0),
        ([a[1], -b, 0.0], 1.0),
        ([a[2], b, 0.0], -1.0),
        ([-a[3], b, 0.0], -1.0),
    ];
    spots
        .iter()
        .enumerate()
        .map(|(i, &(p, ny))| {
            let c = Contact::new(p, [0.0, ny, 0.0], mu)
                .with_tangents(t1, t2)
                .named(format!("finger {}", i + 1));
            match mu_t {
                Some(t) => c.with_torsion(t),
                None => c,
            }
        })
        .collect()
}

/// The box grasp under `model` with the given wrench and margin (`μ_t` is set for every
/// model; point models ignore it).
pub fn box_grasp(model: FrictionModel, wrench: [f64; 6], margin: f64) -> Grasp {
    Grasp::builder(model)
        .name(format!("four-finger box grasp ({model})"))
        .torsion_axis(TorsionAxis::Outward)
        .wrench(wrench)
        .margin(margin)
        .contacts(box_contacts(OFFSETS, HALF_WIDTH, MU, Some(mu_t())))
        .build()
        .expect("the reference grasp is valid")
}

/// Example 1 (Antoniou & Lu Example 16.6): the LP.
pub fn example1() -> Grasp {
    box_grasp(FrictionModel::PointPyramid, EXAMPLE1_WRENCH, 0.0)
}

/// Example 2 (Antoniou & Lu Example 16.7): soft-elliptic, corrected wrench.
pub fn example2() -> Grasp {
    box_grasp(FrictionModel::SoftElliptic, EXAMPLE2_WRENCH, 0.0)
}

/// The table of reference optima of docs/theory.md §11 (Clarabel at 1e-11, cross-checked): per model,
/// `p*` for Example 1's wrench, for Example 2's wrench, and for Example 2's wrench with
/// `ε = 0.05` (`None` for the LP, which has no margin).
pub const REFERENCE_OPTIMA: [(FrictionModel, f64, f64, Option<f64>); 4] = [
    (FrictionModel::PointPyramid, 3.535533906, 29.840144117, None),
    (
        FrictionModel::PointCone,
        2.500000000,
        23.128749745,
        Some(23.725556132),
    ),
    (
        FrictionModel::SoftLinear,
        2.500000000,
        6.718117177,
        Some(7.314984328),
    ),
    (
        FrictionModel::SoftElliptic,
        1.581138830,
        6.396468736,
        Some(6.633306157),
    ),
];

/// The margin of the table's last column.
pub const REFERENCE_MARGIN: f64 = 0.05;
