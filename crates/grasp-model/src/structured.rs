//! The structured full-space problem (docs/theory.md §4, "structured"): the
//! unknowns are the contact forces `c` themselves, equilibrium `W c = −f_ext` is an equality
//! block, and each friction constraint is a second-order cone on its own contact's forces.
//!
//! Every LMI of docs/theory.md §3 is an arrow matrix `P(c) = [[a(c) I, v(c)], [v(c)ᵀ, a(c)]]`,
//! whose eigenvalues are `a` (repeated) and `a ± ‖v‖`; hence
//!
//! ```text
//!     P(c) − ε I ⪰ 0   ⟺   ‖v(c)‖₂ ≤ a(c) − ε   ⟺   (a(c) − ε, v(c)) ∈ SOC.
//! ```
//!
//! The feasible set, the optimum `p*` and the optimal forces are exactly those of the LMI
//! formulations; only the cone the solver works in changes (point cone: SOC(3) on
//! `(μ c1, c2, c3)`; soft linear: two SOC(3); elliptic: SOC(4) on
//! `(c1, c2/√μ, c3/√μ, c4/√μ_t)`). The linearised pyramid stays an orthant, one block of five
//! rows per contact, with the normal-force limits as further rows of the contact's orthant
//! block. Because each cone
//! block touches one contact's variables only, the solver's Schur complement is block
//! diagonal plus the 6 equality rows: the cost of an iteration grows linearly with the number
//! of contacts.

use ipm::{Block, ConeKind, ConicProblem, Entry};

use crate::friction::{ArrowLmi, contact_rows, lmi_blocks};
use crate::model::Grasp;
use crate::reduce::{Reduction, equilibrium_problem, linear_block_full};

/// `min wᵀc s.t. W c = −f_ext, (a(c) − ε, v(c)) ∈ SOC per arrow block` (module
/// documentation), contact by contact: the contact's linear rows (pyramid, normal-force
/// limits) as one orthant block, then its cones.
pub fn structured_problem(grasp: &Grasp, red: &Reduction) -> ConicProblem {
    let mut problem = equilibrium_problem(grasp, red);
    problem.blocks.reserve(grasp.contacts.len() * 2);
    let ranges = grasp.ranges();
    let lmis = lmi_blocks(grasp);
    let mut next_lmi = lmis.iter().peekable();
    for (i, range) in ranges.iter().enumerate() {
        let rows: Vec<_> = contact_rows(grasp, i).collect();
        problem.blocks.extend(linear_block_full(&rows, &ranges));
        while let Some((_, lmi)) = next_lmi.next_if(|(j, _)| *j == i) {
            problem
                .blocks
                .push(soc_block(lmi, range.start, grasp.margin));
        }
    }
    problem
}

/// The SOC form `(a(c) − ε, v(c))` of one arrow LMI on the variables from `off`.
fn soc_block(lmi: &ArrowLmi, off: usize, margin: f64) -> Block {
    let d = lmi.dim();
    let mut a = Vec::with_capacity(d * lmi.diag().len());
    // s = b − A c: row 0 is a(c) − ε, rows 1.. are v(c).
    for (t, &coef) in lmi.diag().iter().enumerate() {
        if coef != 0.0 {
            a.push(Entry {
                row: 0,
                col: 0,
                var: off + t,
                val: -coef,
            });
        }
    }
    for (r, arm) in lmi.arm().enumerate() {
        for (t, &coef) in arm.iter().enumerate() {
            if coef != 0.0 {
                a.push(Entry {
                    row: r + 1,
                    col: 0,
                    var: off + t,
                    val: -coef,
                });
            }
        }
    }
    let mut b = vec![0.0; d];
    b[0] = -margin;
    Block {
        kind: ConeKind::Soc,
        dim: d,
        b,
        a,
    }
}
