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
    if (W.nrows(), W.ncols()) != (6, n) {
        *W = Mat::<f64>::zeros(6, n);
    }
    for_each_column(grasp, |j, col| W.col_as_slice_mut(j).copy_from_slice(&col));
}

/// True when `W` is the grasp matrix of `grasp` bit for bit (as [`fill_grasp_matrix`] would
/// make it), without forming it.
pub fn is_grasp_matrix(grasp: &Grasp, W: &Mat<f64>) -> bool {
    if (W.nrows(), W.ncols()) != (6, grasp.components()) {
        return false;
    }
    let mut same = true;
    for_each_column(grasp, |j, col| {
        same &= W
            .col_as_slice(j)
            .iter()
            .zip(&col)
            .all(|(a, b)| a.to_bits() == b.to_bits());
    });
    same
}

/// Calls `f(j, column j of W)` for every column of `W` in order (module documentation).
fn for_each_column(grasp: &Grasp, mut f: impl FnMut(usize, [f64; 6])) {
    let s = grasp.torsion_axis.sign();
    let mut off = 0;
    for (i, c) in grasp.contacts.iter().enumerate() {
        for (j, d) in [c.normal, c.t1, c.t2].into_iter().enumerate() {
            let m = cross(c.position, d);
            f(off + j, [d[0], d[1], d[2], m[0], m[1], m[2]]);
        }
        let k = grasp.contact_components(i);
        if k == 4 {
            let n = c.normal;
            f(off + 3, [0.0, 0.0, 0.0, s * n[0], s * n[1], s * n[2]]);
        }
        off += k;
    }
}

/// `W c` for a stacked force vector `c` (the contacts' total wrench).
pub fn contact_wrench(W: faer::MatRef<'_, f64>, c: &[f64]) -> [f64; 6] {
    let mut out = [0.0; 6];
    for (j, &cj) in c.iter().enumerate() {
        for (o, w) in out.iter_mut().zip(W.col(j).iter()) {
            *o += w * cj;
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
