//! The grasp matrix `W` of docs/theory.md §2, equation (2.1): `W c = −f_ext`.
//!
//! `W` is `6 × n` (3 columns per point contact, 4 per soft finger). Contact `i` contributes, in model
//! order, the columns `[d; p_i × d]` for `d = n_i, t_i1, t_i2`, and for soft fingers the torsion
//! column `[0; s n_i]` with `s = +1` (inward) or `−1` (outward, the book's `W`, docs/theory.md §2).

use faer::Mat;

use crate::model::Grasp;
use crate::vec3::cross;

/// The `6 × n` grasp matrix `W` of `grasp`.
pub fn grasp_matrix(grasp: &Grasp) -> Mat<f64> {
    let mut W = Mat::new();
    fill_grasp_matrix(grasp, &mut W);
    W
}

/// [`grasp_matrix`] into `W` (resized to `6 × n` if it is not).
pub fn fill_grasp_matrix(grasp: &Grasp, W: &mut Mat<f64>) {
    let n = grasp.components();
    if (W.nrows(), W.ncols()) == (6, n) {
        W.fill(0.0);
    } else {
        *W = Mat::<f64>::zeros(6, n);
    }
    let s = grasp.torsion_axis.sign();
    for (c, range) in grasp.contacts.iter().zip(grasp.ranges()) {
        let off = range.start;
        for (j, d) in [c.normal, c.t1, c.t2].into_iter().enumerate() {
            let m = cross(c.position, d);
            for r in 0..3 {
                W[(r, off + j)] = d[r];
                W[(r + 3, off + j)] = m[r];
            }
        }
        if range.len() == 4 {
            for r in 0..3 {
                W[(r + 3, off + 3)] = s * c.normal[r];
            }
        }
    }
}

/// `W c` for a stacked force vector `c` (the contacts' total wrench).
pub fn contact_wrench(W: faer::MatRef<'_, f64>, c: &[f64]) -> [f64; 6] {
    let mut out = [0.0; 6];
    for (j, &cj) in c.iter().enumerate() {
        for (r, o) in out.iter_mut().enumerate() {
            *o += W[(r, j)] * cj;
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::reference;

    #[test]
    fn example_2_torsion_columns_follow_the_thesis() {
        // docs/theory.md §10: with s = −1 the thesis' W^T has [0 0 0 0 −1 0] for contacts 1, 2 and
        // [0 0 0 0 1 0] for contacts 3, 4.
        let W = grasp_matrix(&reference::example2());
        for (i, expect) in [(0, -1.0), (1, -1.0), (2, 1.0), (3, 1.0)] {
            let col: Vec<f64> = (0..6).map(|r| W[(r, 4 * i + 3)]).collect();
            assert_eq!(col, vec![0.0, 0.0, 0.0, 0.0, expect, 0.0]);
        }
        // Contact 1's normal column: n = (0, 1, 0) at p = (−0.1, −0.02, 0): p × n = (0, 0, −0.1).
        let col: Vec<f64> = (0..6).map(|r| W[(r, 0)]).collect();
        assert_eq!(col, vec![0.0, 1.0, 0.0, 0.0, 0.0, -0.1]);
    }
}
