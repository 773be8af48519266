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
//! rows per contact. Because each cone
//! block touches one contact's variables only, the solver's Schur complement is block
//! diagonal plus the 6 equality rows: the cost of an iteration grows linearly with the number
//! of contacts.

use faer::MatRef;
use ipm::{Block, ConeKind, ConicProblem, Entry};

use crate::friction::{lmi_blocks, pyramid_rows};
use crate::model::Grasp;
use crate::reduce::equilibrium_problem;

/// `min wᵀc s.t. W c = −f_ext, (a(c) − ε, v(c)) ∈ SOC per arrow block` (module documentation).
pub fn structured_problem(grasp: &Grasp, W: MatRef<'_, f64>) -> ConicProblem {
    let mut problem = equilibrium_problem(grasp, W);
    problem.blocks.reserve(grasp.contacts.len() * 2);
    if grasp.model.is_lp() {
        // One orthant block of five pyramid rows (3.3) per contact, so that the solver sees
        // the block structure: `A_i c_i ≥ 0` is `s = 0 − (−A_i) c_i ∈ R₊⁵`.
        for (i, c) in grasp.contacts.iter().enumerate() {
            let off = grasp.offset(i);
            let rows = pyramid_rows(c.mu);
            let mut a = Vec::with_capacity(rows.len() * 3);
            for (r, row) in rows.iter().enumerate() {
                for (t, &v) in row.iter().enumerate() {
                    if v != 0.0 {
                        a.push(Entry {
                            row: r,
                            col: 0,
                            var: off + t,
                            val: -v,
                        });
                    }
                }
            }
            problem.blocks.push(Block {
                kind: ConeKind::NonNeg,
                dim: 5,
                b: vec![0.0; 5],
                a,
            });
        }
        return problem;
    }
    for (i, lmi) in lmi_blocks(grasp) {
        let off = grasp.offset(i);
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
        b[0] = -grasp.margin;
        problem.blocks.push(Block {
            kind: ConeKind::Soc,
            dim: d,
            b,
            a,
        });
    }
    problem
}
