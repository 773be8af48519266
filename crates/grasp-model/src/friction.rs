//! Friction constraints on the contact forces `c`, per model (docs/theory.md §3).
//!
//! * point-pyramid (2.3), as LP rows (3.3): `A_i c_i ≥ 0` with the five rows
//!   `c1 ≥ 0`, `μ/√2 c1 ± c2 ≥ 0`, `μ/√2 c1 ± c3 ≥ 0`; `A = diag(A_1, …, A_m)`.
//! * the SDP models, as linear matrix inequalities `P_i(c_i) − ε I ⪰ 0`. Every block of the
//!   table is an *arrow* matrix
//!
//!   ```text
//!       P(c) = [ a(c) I   v(c) ]        a(c) = diag · c,   v_r(c) = arm_r · c,
//!              [ v(c)ᵀ    a(c) ]
//!   ```
//!
//!   linear in `c` (no constant part), with eigenvalues `a` (multiplicity `dim − 2`) and
//!   `a ± ‖v‖`, so `λ_min = a − ‖v‖`:
//!   - point-cone (2.2): `a = μ c1`, `v = (c2, c3)`, 3×3;
//!   - soft-linear (2.4): two 3×3 blocks, `a = μ (c1 + c4/μ_t)` and `a = μ (c1 − c4/μ_t)`,
//!     `v = (c2, c3)`;
//!   - soft-elliptic (4.4): `a = c1`, `v = (c2/√μ, c3/√μ, c4/√μ_t)`, 4×4 (the book's model with
//!     `μ`, `μ_t` unsquared).
//!
//! Because `P` is linear, `P(c0 + V_η φ) = P(c0) + Σ_j φ_j P(V_η[:, j])`: the reduction of
//! docs/theory.md §5 applies [`ArrowLmi::matrix`] to `c0` and to the columns of `V_η`.

use crate::model::{Contact, FrictionModel, Grasp};
use crate::vec3::norm;

/// The five pyramid rows `A_i` of one contact (3.3), `A_i c_i ≥ 0`.
pub fn pyramid_rows(mu: f64) -> [[f64; 3]; 5] {
    let m = mu / std::f64::consts::SQRT_2;
    [
        [1.0, 0.0, 0.0],
        [m, 1.0, 0.0],
        [m, -1.0, 0.0],
        [m, 0.0, 1.0],
        [m, 0.0, -1.0],
    ]
}

/// What a [`LinearRow`] bounds.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum RowKind {
    /// One of the five pyramid rows (3.3) of a point-pyramid contact.
    Pyramid,
    /// `c_i1 ≥ min_normal`.
    MinNormal,
    /// `c_i1 ≤ max_normal`, written `−c_i1 ≥ −max_normal`.
    MaxNormal,
}

/// One linear constraint on contact `contact`'s force: `coef · (c_i1, c_i2, c_i3) ≥ rhs`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct LinearRow {
    /// 0-based contact index.
    pub contact: usize,
    /// Coefficients of the normal and the two tangential components.
    pub coef: [f64; 3],
    /// Right-hand side.
    pub rhs: f64,
    /// Which constraint it is.
    pub kind: RowKind,
}

/// The linear rows of contact `i`, in order: its five pyramid rows (point-pyramid contacts),
/// then `c_i1 ≥ min_normal` and `c_i1 ≤ max_normal` where given.
pub fn contact_rows(grasp: &Grasp, i: usize) -> impl Iterator<Item = LinearRow> + '_ {
    let c = &grasp.contacts[i];
    let pyramid = grasp.contact_model(i).is_lp();
    let rows = pyramid.then(|| pyramid_rows(c.mu)).into_iter().flatten();
    rows.map(move |coef| LinearRow {
        contact: i,
        coef,
        rhs: 0.0,
        kind: RowKind::Pyramid,
    })
    .chain(c.min_normal.map(|lo| LinearRow {
        contact: i,
        coef: [1.0, 0.0, 0.0],
        rhs: lo,
        kind: RowKind::MinNormal,
    }))
    .chain(c.max_normal.map(|hi| LinearRow {
        contact: i,
        coef: [-1.0, 0.0, 0.0],
        rhs: -hi,
        kind: RowKind::MaxNormal,
    }))
}

/// Every linear row of the grasp ([`contact_rows`]), contact by contact. For a point-pyramid
/// grasp without limits these are the `5m` rows of the block-diagonal pyramid matrix `A` of
/// (3.3). In the conic problems of [`crate::reduce`] they form one NonNeg block, before the
/// PSD blocks.
pub fn linear_rows(grasp: &Grasp) -> Vec<LinearRow> {
    (0..grasp.contacts.len())
        .flat_map(|i| contact_rows(grasp, i))
        .collect()
}

/// At most this many force components per contact (soft finger: normal, two tangential,
/// torsion) and arm rows per block (soft-elliptic: three).
const MAX_K: usize = 4;
const MAX_ARM: usize = 3;

/// One arrow LMI block `P(c) = [[a I, v], [vᵀ, a]]` of a contact, linear in the contact's
/// force `c_i` (module documentation). Fixed-size storage: the blocks are built per contact
/// in every solve and verification, without allocating.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArrowLmi {
    /// Number of force components (the length of `diag` and of each arm row) and of arm
    /// rows (`dim − 1`).
    k: usize,
    rows: usize,
    diag: [f64; MAX_K],
    arm: [[f64; MAX_K]; MAX_ARM],
}

impl ArrowLmi {
    /// The block with `a(c) = diag · c` and arm rows `arm` (each as long as `diag`, at most
    /// four components and three rows).
    pub fn new(diag: &[f64], arm: &[&[f64]]) -> ArrowLmi {
        let (k, rows) = (diag.len(), arm.len());
        assert!(k <= MAX_K && rows <= MAX_ARM && arm.iter().all(|r| r.len() == k));
        let mut b = ArrowLmi {
            k,
            rows,
            diag: [0.0; MAX_K],
            arm: [[0.0; MAX_K]; MAX_ARM],
        };
        b.diag[..k].copy_from_slice(diag);
        for (dst, src) in b.arm.iter_mut().zip(arm) {
            dst[..k].copy_from_slice(src);
        }
        b
    }

    /// Matrix order (arm rows + 1).
    pub fn dim(&self) -> usize {
        self.rows + 1
    }

    /// Coefficients of `a(c) = diag · c`, one per force component.
    pub fn diag(&self) -> &[f64] {
        &self.diag[..self.k]
    }

    /// Coefficients of the arm `v_r(c) = arm_r · c`, `r = 0 .. dim − 1`.
    pub fn arm(&self) -> impl Iterator<Item = &[f64]> {
        self.arm[..self.rows].iter().map(|r| &r[..self.k])
    }

    /// The diagonal value `a(c)`.
    pub fn a(&self, c: &[f64]) -> f64 {
        self.diag().iter().zip(c).map(|(d, x)| d * x).sum()
    }

    /// The arm `v(c)`.
    pub fn v(&self, c: &[f64]) -> Vec<f64> {
        self.arm()
            .map(|row| row.iter().zip(c).map(|(d, x)| d * x).sum())
            .collect()
    }

    /// `P(c)` as a dense `dim × dim` column-major matrix (both triangles), the layout of
    /// `ipm::Block::b`.
    pub fn matrix(&self, c: &[f64]) -> Vec<f64> {
        let d = self.dim();
        let (a, v) = (self.a(c), self.v(c));
        let mut m = vec![0.0; d * d];
        for r in 0..d {
            m[r + r * d] = a;
        }
        for (r, &vr) in v.iter().enumerate() {
            m[r + (d - 1) * d] = vr;
            m[(d - 1) + r * d] = vr;
        }
        m
    }

    /// `λ_min(P(c)) = a − ‖v‖` (closed form for an arrow matrix with constant diagonal).
    pub fn min_eig(&self, c: &[f64]) -> f64 {
        let mut v = [0.0; 3];
        for (vr, row) in v.iter_mut().zip(self.arm()) {
            *vr = row.iter().zip(c).map(|(d, x)| d * x).sum();
        }
        self.a(c) - norm(&v)
    }

    /// The adjoint `P*(Z)`: the vector `g` with `g'c = ⟨P(c), Z⟩` for a symmetric `Z`
    /// (column-major `dim × dim`; the two triangles are averaged).
    pub fn adjoint(&self, Z: &[f64]) -> Vec<f64> {
        let d = self.dim();
        let trace: f64 = (0..d).map(|r| Z[r + r * d]).sum();
        let mut g: Vec<f64> = self.diag().iter().map(|x| x * trace).collect();
        for (r, row) in self.arm().enumerate() {
            let z = Z[r + (d - 1) * d] + Z[(d - 1) + r * d]; // 2 × the symmetric part
            for (gk, a) in g.iter_mut().zip(row) {
                *gk += a * z;
            }
        }
        g
    }
}

/// The LMI blocks of one contact under `model` (none for the LP model): at most two.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ContactLmis {
    blocks: [ArrowLmi; 2],
    len: usize,
}

impl std::ops::Deref for ContactLmis {
    type Target = [ArrowLmi];
    fn deref(&self) -> &[ArrowLmi] {
        &self.blocks[..self.len]
    }
}

/// The LMI blocks of one contact under `model` (empty for the LP model).
///
/// # Panics
/// For a soft model when `contact.mu_t` is `None` (a validated grasp always has it).
pub fn contact_lmis(model: FrictionModel, contact: &Contact) -> ContactLmis {
    let mu = contact.mu;
    let mu_t = || {
        contact
            .mu_t
            .expect("soft-finger model needs mu_t (validate the grasp first)")
    };
    let none = ArrowLmi::new(&[], &[]);
    let (blocks, len) = match model {
        FrictionModel::PointPyramid => ([none, none], 0),
        FrictionModel::PointCone => {
            let b = ArrowLmi::new(&[mu, 0.0, 0.0], &[&[0.0, 1.0, 0.0], &[0.0, 0.0, 1.0]]);
            ([b, none], 1)
        }
        FrictionModel::SoftLinear => {
            let r = mu / mu_t();
            let arm: [&[f64]; 2] = [&[0.0, 1.0, 0.0, 0.0], &[0.0, 0.0, 1.0, 0.0]];
            (
                [
                    ArrowLmi::new(&[mu, 0.0, 0.0, r], &arm),
                    ArrowLmi::new(&[mu, 0.0, 0.0, -r], &arm),
                ],
                2,
            )
        }
        FrictionModel::SoftElliptic => {
            let al = 1.0 / mu.sqrt();
            let be = 1.0 / mu_t().sqrt();
            let b = ArrowLmi::new(
                &[1.0, 0.0, 0.0, 0.0],
                &[
                    &[0.0, al, 0.0, 0.0],
                    &[0.0, 0.0, al, 0.0],
                    &[0.0, 0.0, 0.0, be],
                ],
            );
            ([b, none], 1)
        }
    };
    ContactLmis { blocks, len }
}

/// All LMI blocks of the grasp, in contact order, each with its contact's index. This is
/// the order of the PSD blocks in the conic problems of [`crate::reduce`].
pub fn lmi_blocks(grasp: &Grasp) -> Vec<(usize, ArrowLmi)> {
    grasp
        .contacts
        .iter()
        .enumerate()
        .flat_map(|(i, c)| {
            let blocks = contact_lmis(grasp.contact_model(i), c);
            (0..blocks.len()).map(move |k| (i, blocks[k]))
        })
        .collect()
}

/// How far contact `i`'s force `c_i` is inside its constraints: the least of `min(A_i c_i)`
/// (point-pyramid) or `min_blocks λ_min(P_i(c_i)) − ε` (the SDP models) and of the normal-force
/// limits' slacks `c_i1 − min_normal`, `max_normal − c_i1`. Negative means violated.
pub fn contact_margin(grasp: &Grasp, i: usize, c_i: &[f64]) -> f64 {
    let contact = &grasp.contacts[i];
    let model = grasp.contact_model(i);
    let friction = if model.is_lp() {
        pyramid_rows(contact.mu)
            .iter()
            .map(|row| row.iter().zip(c_i).map(|(a, x)| a * x).sum::<f64>())
            .fold(f64::INFINITY, f64::min)
    } else {
        contact_lmis(model, contact)
            .iter()
            .map(|b| b.min_eig(c_i) - grasp.margin)
            .fold(f64::INFINITY, f64::min)
    };
    let lo = contact.min_normal.map_or(f64::INFINITY, |lo| c_i[0] - lo);
    let hi = contact.max_normal.map_or(f64::INFINITY, |hi| hi - c_i[0]);
    friction.min(lo).min(hi)
}

/// How far `h` (a linear functional on contact `i`'s force, `h'c_i`) is inside the dual cone
/// of the contact's friction cone `K_i`: `d_i` with `h'c_i ≥ d_i c_i1` for every `c_i ∈ K_i`,
/// and `h ∈ K_i*` iff `d_i ≥ 0`. Closed forms (dual norms of the cones of the table):
///
/// * point-pyramid: `d = h1 − μ/√2 (|h2| + |h3|)`;
/// * point-cone: `d = h1 − μ ‖(h2, h3)‖`;
/// * soft-linear (`‖(c2, c3)‖ + (μ/μ_t)|c4| ≤ μ c1`): `d = h1 − max(μ ‖(h2, h3)‖, μ_t |h4|)`;
/// * soft-elliptic: `d = h1 − ‖(√μ h2, √μ h3, √μ_t h4)‖`.
pub fn dual_margin(model: FrictionModel, contact: &Contact, h: &[f64]) -> f64 {
    let mu = contact.mu;
    let mu_t = || {
        contact
            .mu_t
            .expect("soft-finger model needs mu_t (validate the grasp first)")
    };
    match model {
        FrictionModel::PointPyramid => {
            h[0] - mu / std::f64::consts::SQRT_2 * (h[1].abs() + h[2].abs())
        }
        FrictionModel::PointCone => h[0] - mu * h[1].hypot(h[2]),
        FrictionModel::SoftLinear => h[0] - (mu * h[1].hypot(h[2])).max(mu_t() * h[3].abs()),
        FrictionModel::SoftElliptic => {
            let (s, st) = (mu.sqrt(), mu_t().sqrt());
            h[0] - norm(&[s * h[1], s * h[2], st * h[3]])
        }
    }
}

/// The least normal force `c_i1` that the margin `ε` allows: `ε/μ` (point-cone,
/// soft-linear), `ε` (soft-elliptic), 0 (point-pyramid: the margin applies to the LMI models
/// only). The set `{P_i(c) ⪰ ε I}` is the cone shifted to
/// the apex `(c_i1 = this, 0, …)`.
pub fn min_normal_force(model: FrictionModel, contact: &Contact, eps: f64) -> f64 {
    match model {
        FrictionModel::PointPyramid => 0.0,
        FrictionModel::PointCone | FrictionModel::SoftLinear => eps / contact.mu,
        FrictionModel::SoftElliptic => eps,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use faer::{Mat, Side};

    fn dense(m: &[f64], d: usize) -> Mat<f64> {
        Mat::from_fn(d, d, |r, c| m[r + c * d])
    }

    #[test]
    fn arrow_min_eig_matches_a_dense_eigensolver() {
        let contact = Contact::new([0.0; 3], [0.0, 0.0, 1.0], 0.4).with_torsion(0.2f64.sqrt());
        let c = [1.3, -0.2, 0.35, 0.1];
        for model in [
            FrictionModel::PointCone,
            FrictionModel::SoftLinear,
            FrictionModel::SoftElliptic,
        ] {
            for b in contact_lmis(model, &contact).iter() {
                let m = dense(&b.matrix(&c), b.dim());
                let eig = m.self_adjoint_eigenvalues(Side::Lower).unwrap();
                assert!(
                    (eig[0] - b.min_eig(&c)).abs() < 1e-14,
                    "{model}: {} vs {}",
                    eig[0],
                    b.min_eig(&c)
                );
            }
        }
    }

    #[test]
    fn lmis_are_the_cones_of_the_table() {
        // docs/theory.md §3: the elliptic LMI (4.4) holds iff (c2² + c3²)/μ + c4²/μ_t ≤ c1².
        let (mu, mu_t) = (0.4, 0.2f64.sqrt());
        let contact = Contact::new([0.0; 3], [0.0, 0.0, 1.0], mu).with_torsion(mu_t);
        let c = [1.0, 0.5, 0.2, 0.3];
        let lhs = (c[1] * c[1] + c[2] * c[2]) / mu + c[3] * c[3] / mu_t;
        let b = &contact_lmis(FrictionModel::SoftElliptic, &contact)[0];
        assert_eq!(lhs <= c[0] * c[0], b.min_eig(&c) >= 0.0);
        // soft-linear: √(c2² + c3²) ≤ μ (c1 ± c4/μ_t)
        let blocks = contact_lmis(FrictionModel::SoftLinear, &contact);
        let t = (c[1] * c[1] + c[2] * c[2]).sqrt();
        assert!((blocks[0].min_eig(&c) - (mu * (c[0] + c[3] / mu_t) - t)).abs() < 1e-15);
        assert!((blocks[1].min_eig(&c) - (mu * (c[0] - c[3] / mu_t) - t)).abs() < 1e-15);
    }

    #[test]
    fn adjoint_is_the_trace_pairing() {
        let contact = Contact::new([0.0; 3], [0.0, 0.0, 1.0], 0.7).with_torsion(0.3);
        let c = [0.9, -0.4, 0.25, 0.05];
        for b in contact_lmis(FrictionModel::SoftElliptic, &contact).iter() {
            let d = b.dim();
            let Z: Vec<f64> = (0..d * d)
                .map(|k| ((k / d) + (k % d)) as f64 * 0.1 + 0.3)
                .collect();
            let P = b.matrix(&c);
            let pairing: f64 = P.iter().zip(&Z).map(|(p, z)| p * z).sum();
            let g = b.adjoint(&Z);
            let gc: f64 = g.iter().zip(&c).map(|(g, c)| g * c).sum();
            assert!((pairing - gc).abs() < 1e-14);
        }
    }

    #[test]
    fn dual_margin_is_the_minimum_over_the_cone() {
        // Sample c on the boundary of K (c1 = 1) and compare min h'c with d·1.
        let contact = Contact::new([0.0; 3], [0.0, 0.0, 1.0], 0.6).with_torsion(0.35);
        let h = [1.0, 0.3, -0.7, 0.9];
        for model in FrictionModel::ALL {
            let k = model.components();
            let mut best = f64::INFINITY;
            for a in 0..720 {
                let th = a as f64 * std::f64::consts::PI / 360.0;
                for b in 0..=40 {
                    let t = -1.0 + b as f64 / 20.0; // torsion share
                    let c: Vec<f64> = match model {
                        FrictionModel::PointPyramid => {
                            let m = 0.6 / std::f64::consts::SQRT_2;
                            let (x, y) = (th.cos(), th.sin());
                            let s = m / x.abs().max(y.abs());
                            vec![1.0, s * x, s * y]
                        }
                        FrictionModel::PointCone => vec![1.0, 0.6 * th.cos(), 0.6 * th.sin()],
                        FrictionModel::SoftLinear => {
                            let c4 = t * 0.35; // |c4| ≤ μ_t c1
                            let rho = 0.6 - 0.6 / 0.35 * c4.abs();
                            vec![1.0, rho * th.cos(), rho * th.sin(), c4]
                        }
                        FrictionModel::SoftElliptic => {
                            let c4 = t * 0.35f64.sqrt();
                            let rho = ((1.0 - c4 * c4 / 0.35) * 0.6).max(0.0).sqrt();
                            vec![1.0, rho * th.cos(), rho * th.sin(), c4]
                        }
                    };
                    assert!(
                        contact_margin_of(model, &contact, &c) > -1e-12,
                        "{model}: {c:?}"
                    );
                    best = best.min(h[..k].iter().zip(&c).map(|(a, b)| a * b).sum());
                }
            }
            let d = dual_margin(model, &contact, &h[..k]);
            assert!(
                best >= d - 1e-12 && best - d < 2e-3,
                "{model}: min h'c = {best}, d = {d}"
            );
        }
    }

    fn contact_margin_of(model: FrictionModel, contact: &Contact, c: &[f64]) -> f64 {
        let g = Grasp::builder(model)
            .contact(contact.clone())
            .build()
            .unwrap();
        contact_margin(&g, 0, c)
    }
}
