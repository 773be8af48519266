//! From a primal-infeasibility certificate to the wrench the grasp cannot resist.
//!
//! `ipm` reports `PrimalInfeasible` with `z ∈ K*`, `Aᵀz = 0`, `bᵀz < 0`. On the friction blocks
//! `z` defines the linear functional `g'c = Σ_k ⟨P_k(c), Z_k⟩` (SDP; `g = P*(Z)`, the adjoint of
//! [`crate::friction::ArrowLmi`]) or `g'c = (Aᵀz)ᵀc` (LP, (3.3)). `Aᵀz = 0` says `g ⟂ null(W)`
//! (reduced form: `V_ηᵀ g = 0`; full space: `g = Wᵀ z_0`), so `g = Wᵀ w`; `w` is recovered by least
//! squares and normalised.
//!
//! The claim is then checked for `w` itself, not taken from the solver. With `h = Wᵀ w` and the
//! closed-form dual margins `d_i` of [`crate::friction::dual_margin`] (`h_i'c_i ≥ d_i c_i1` on
//! contact `i`'s cone `K_i`), and since the margin's cone is `K_i` shifted to its apex
//! `a_i = (c_i1,min, 0, …)` ([`crate::friction::min_normal_force`]), every admissible `c` has
//!
//! ```text
//!     w'(W c) = Σ_i h_i'c_i ≥ Σ_i h_i1 c_i1,min − Σ_{d_i < 0} |d_i| (c_i1 − c_i1,min)
//! ```
//!
//! (the first sum is exact: the minimum over the shifted cones when all `d_i ≥ 0`).
//! Equilibrium needs `w'(W c) = −w'f_ext`, so with `D = w'f_ext + Σ_i h_i1 c_i1,min > 0` no
//! balancing `c` exists unless some `c_i1 ≥ D / Σ_{d_i<0} |d_i|`. In words (`ε = 0`, all `d_i ≥ 0`): every
//! contact wrench has a nonnegative component along `w`, the load needs a negative one — the
//! contacts cannot push the object along `−w`. The certificate is accepted when
//! `Σ_{d_i<0} |d_i| (1 + ‖c0‖₂) / D ≤ CERTIFICATE_TOLERANCE`; `w` is first tried with its entries
//! below `1e-3 ‖w‖∞` set to zero, which usually gives a plainer direction that verifies as well.
//!
//! Normal-force limits `lo_i ≤ c_i1 ≤ hi_i` make the bound exact per contact: over
//! `{a_i + c' : c' ∈ K_i, lo_i ≤ c_i1 ≤ hi_i}` the least `h_i'c_i` is `h_i1 a_i1 + d_i c'_1` at the
//! smallest `c'_1 = max(lo_i − a_i1, 0)` when `d_i ≥ 0`, at the largest `c'_1 = hi_i − a_i1`
//! when `d_i < 0`. Such a contact adds that term to `D` instead of `|d_i|` to the residual, and
//! the certificate names its limit ([`InfeasibleGrasp::binding_limits`]): the limit is what
//! keeps the contacts from balancing the load. The linear rows' part of `z` (pyramid rows and
//! limits, [`crate::friction::linear_rows`]) enters `g` as `(Aᵀz)ᵀc` like the pyramid's.
//!
//! [`crate::solve`](mod@crate::solve) verifies the certificate of the grasp with its load scaled to unit size
//! ([`crate::solve::load_scale`]): `W` and the cones do not change, `D` scales with the load and
//! `Σ |d_i|` does not, so `w` proves the same for both grasps and the bound `D / Σ |d_i|` scales
//! with the load. The residual is that of the unit-size grasp: balancing forces would need to
//! exceed `(1 + ‖c0‖₂) / CERTIFICATE_TOLERANCE` in the units where the load is about 1, i.e.
//! to be a million times the least-norm balancing forces, whatever the load's unit.

use faer::{Mat, Side};

use crate::friction::{RowKind, dual_margin, linear_rows, lmi_blocks, min_normal_force};
use crate::model::{Grasp, contact_label};
use crate::reduce::Reduction;
use crate::vec3::norm;
use crate::words;

/// Accept a certificate when `Σ_{d_i<0} |d_i| (1 + ‖c0‖) / D ≤ CERTIFICATE_TOLERANCE` (module
/// documentation).
pub const CERTIFICATE_TOLERANCE: f64 = 1e-6;

/// A verified infeasible grasp: the contacts cannot balance the wrench.
#[derive(Clone, Debug, PartialEq)]
pub struct InfeasibleGrasp {
    /// Unit `w = [force; torque]` with `w'(W c) ≥ margin_bound` for every admissible `c`
    /// (up to the residual), while balancing needs `w'(W c) = −w'f_ext` below that: the
    /// contacts cannot push the object along `−w`.
    pub wrench_direction: [f64; 6],
    /// The reason in plain words.
    pub description: String,
    /// `Σ_{d_i<0} |d_i| (1 + ‖c0‖₂) / D` (module documentation; for the grasp with its load
    /// scaled to unit size when it came from [`crate::solve`](mod@crate::solve)); at most
    /// [`CERTIFICATE_TOLERANCE`], 0 when `Wᵀ w` is exactly in the dual cones.
    pub certificate_residual: f64,
    /// `w'f_ext`: how hard the external wrench pushes along `w`.
    pub load: f64,
    /// The least component along `w` the contacts' wrench has under the margin and the
    /// normal-force limits (module documentation): `Σ_i h_i1 c_i1,min` from the margin, plus
    /// per contact whose limit binds `d_i` times its least (`min_normal`) or largest
    /// (`max_normal`) normal force beyond the margin's; 0 without a margin or limits.
    pub margin_bound: f64,
    /// `D / Σ_{d_i<0} |d_i|`: any balancing forces would need a normal force at least this
    /// large (∞ when every `d_i ≥ 0`).
    pub min_force_norm: f64,
    /// The normal-force limits the proof uses (contact index, `MinNormal` or `MaxNormal`):
    /// without them the contacts could balance the load along `−w`.
    pub binding_limits: Vec<(usize, RowKind)>,
    /// Solver iterations.
    pub iterations: usize,
    /// The solver's summary.
    pub info: ipm::Info,
}

impl InfeasibleGrasp {
    /// This certificate of the grasp with its load divided by `sigma`
    /// ([`crate::solve::load_scale`]) as one of `grasp` (module documentation): the same
    /// direction and residual; `load`, `margin_bound` and `min_force_norm` times `sigma`; the
    /// description in `grasp`'s numbers. `info` is left for the caller.
    pub(crate) fn scaled_back(self, grasp: &Grasp, sigma: f64) -> InfeasibleGrasp {
        let mut inf = InfeasibleGrasp {
            load: self.load * sigma,
            margin_bound: self.margin_bound * sigma,
            min_force_norm: self.min_force_norm * sigma,
            ..self
        };
        inf.description = describe(grasp, &inf);
        inf
    }
}

fn psd_part(Z: &[f64], d: usize) -> Result<Vec<f64>, String> {
    let S = Mat::<f64>::from_fn(d, d, |r, c| 0.5 * (Z[r + c * d] + Z[c + r * d]));
    let evd = S
        .self_adjoint_eigen(Side::Lower)
        .map_err(|e| format!("eigen decomposition failed: {e:?}"))?;
    let (Q, lam) = (evd.U(), evd.S().column_vector());
    let mut out = vec![0.0; d * d];
    for k in 0..d {
        let l = lam[k].max(0.0);
        if l > 0.0 {
            for c in 0..d {
                for r in 0..d {
                    out[r + c * d] += l * Q[(r, k)] * Q[(c, k)];
                }
            }
        }
    }
    Ok(out)
}

/// Interprets the friction-block part `z` of a certificate (the cone blocks of
/// [`crate::reduce::Reduction::conic_problem`], i.e. every block but the Zero block of the full
/// space form) and verifies it. `Err` says why it does not prove infeasibility.
/// `iterations` and `info` of the result are left at zero for the caller to fill.
pub fn interpret_certificate(
    grasp: &Grasp,
    red: &Reduction,
    z: &[Vec<f64>],
) -> Result<InfeasibleGrasp, String> {
    let n = grasp.components();
    let ranges = grasp.ranges();
    let mut g = vec![0.0; n];
    let rows = linear_rows(grasp);
    let z = if rows.is_empty() {
        z
    } else {
        let zb = z.first().ok_or("the certificate has no friction block")?;
        if zb.len() != rows.len() {
            return Err(format!(
                "the certificate's linear block has {} entries, expected {}",
                zb.len(),
                rows.len()
            ));
        }
        for (row, &zr) in rows.iter().zip(zb) {
            let zr = zr.max(0.0);
            let off = ranges[row.contact].start;
            for (t, &a) in row.coef.iter().enumerate() {
                g[off + t] += a * zr;
            }
        }
        &z[1..]
    };
    let blocks = lmi_blocks(grasp);
    if z.len() != blocks.len() {
        return Err(format!(
            "the certificate has {} LMI blocks, expected {}",
            z.len(),
            blocks.len()
        ));
    }
    for ((i, lmi), Zk) in blocks.iter().zip(z) {
        let d = lmi.dim();
        if Zk.len() != d * d {
            return Err(format!(
                "a certificate block has {} entries, expected {}",
                Zk.len(),
                d * d
            ));
        }
        let Zp = psd_part(Zk, d)?;
        let off = ranges[*i].start;
        for (t, v) in lmi.adjoint(&Zp).into_iter().enumerate() {
            g[off + t] += v;
        }
    }
    let mut w = red.wrench_least_squares(&g);
    let scale = w.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    if !(scale.is_finite() && scale > 0.0) {
        return Err("the certificate is zero on the friction blocks".to_string());
    }
    let n = norm(&w);
    w.iter_mut().for_each(|x| *x /= n);
    let mut plain = w.map(|x| if x.abs() < 1e-3 * scale / n { 0.0 } else { x });
    let np = norm(&plain);
    plain.iter_mut().for_each(|x| *x /= np);
    let first = check_direction(grasp, red, &plain);
    let checked = if plain != w && first.is_err() {
        check_direction(grasp, red, &w)
    } else {
        first
    };
    let mut inf = checked?;
    inf.description = describe(grasp, &inf);
    Ok(inf)
}

/// Verifies the unit direction `w` with the closed-form dual margins (module documentation).
fn check_direction(
    grasp: &Grasp,
    red: &Reduction,
    w: &[f64; 6],
) -> Result<InfeasibleGrasp, String> {
    let W = red.W();
    let (mut margin_bound, mut negative) = (0.0, 0.0);
    let mut binding_limits = Vec::new();
    for (i, (contact, range)) in grasp.contacts.iter().zip(grasp.ranges()).enumerate() {
        let model = grasp.contact_model(i);
        let h: Vec<f64> = range
            .map(|j| (0..6).map(|r| W[(r, j)] * w[r]).sum())
            .collect();
        // Over the contact's admissible set {c = a + c', c' ∈ K_i, lo ≤ c_1 ≤ hi} the least
        // h'c is h_1 a_1 + d_i c'_1 at the smallest c'_1 (d_i ≥ 0) or the largest (d_i < 0).
        let apex = min_normal_force(model, contact, grasp.margin);
        let d = dual_margin(model, contact, &h);
        margin_bound += h[0] * apex;
        if d >= 0.0 {
            let least = contact.min_normal.map_or(0.0, |lo| (lo - apex).max(0.0));
            if least > 0.0 && d > 0.0 {
                margin_bound += d * least;
                binding_limits.push((i, RowKind::MinNormal));
            }
        } else if let Some(hi) = contact.max_normal {
            margin_bound += d * (hi - apex).max(0.0);
            binding_limits.push((i, RowKind::MaxNormal));
        } else {
            negative -= d;
        }
    }
    let load: f64 = w.iter().zip(&grasp.wrench).map(|(a, b)| a * b).sum();
    let D = load + margin_bound;
    if D.is_nan() || D <= 0.0 {
        return Err(format!(
            "the certificate does not separate: w'f_ext + margin bound = {D:e} is not positive (w = {})",
            words::vec(w)
        ));
    }
    let min_force_norm = if negative > 0.0 {
        D / negative
    } else {
        f64::INFINITY
    };
    let certificate_residual = negative * (1.0 + norm(&red.c0)) / D;
    if certificate_residual.is_nan() || certificate_residual > CERTIFICATE_TOLERANCE {
        return Err(format!(
            "the certificate is too inexact: residual {certificate_residual:e} > {CERTIFICATE_TOLERANCE:e} \
             (balancing forces would need a normal force >= {min_force_norm:e}; w = {})",
            words::vec(w)
        ));
    }
    Ok(InfeasibleGrasp {
        wrench_direction: *w,
        description: String::new(),
        certificate_residual,
        load,
        margin_bound,
        min_force_norm,
        binding_limits,
        iterations: 0,
        info: ipm::Info::default(),
    })
}

/// The unit wrench direction `w = [force; torque]` in words, with `w`'s own sign (the sign
/// of [`InfeasibleGrasp::wrench_direction`]): `force (…)`, `torque (…)` or both parts.
fn direction(w: &[f64; 6]) -> String {
    let (f, t) = ([w[0], w[1], w[2]], [w[3], w[4], w[5]]);
    let (nf, nt) = (norm(&f), norm(&t));
    if nt <= 1e-9 * (nf + nt) {
        format!("force {}", words::vec(&f.map(|x| x / nf)))
    } else if nf <= 1e-9 * (nf + nt) {
        format!("torque {}", words::vec(&t.map(|x| x / nt)))
    } else {
        format!("force {}, torque {}", words::vec(&f), words::vec(&t))
    }
}

/// The limits of `inf.binding_limits` in words: `max_normal = 2 of contact 1 and min_normal = 1
/// of contact 3`.
fn limits_in_words(grasp: &Grasp, limits: &[(usize, RowKind)]) -> String {
    let items: Vec<String> = limits
        .iter()
        .map(|&(i, kind)| {
            let c = &grasp.contacts[i];
            let (key, v) = match kind {
                RowKind::MaxNormal => ("max_normal", c.max_normal),
                _ => ("min_normal", c.min_normal),
            };
            format!(
                "{key} = {} of {}",
                words::num(v.unwrap_or(f64::NAN)),
                contact_label(i, &c.name)
            )
        })
        .collect();
    words::and_list(&items)
}

/// The reason in words, naming `w` with the sign of [`InfeasibleGrasp::wrench_direction`]:
/// every admissible contact wrench has a component of at least `margin_bound` (0 without a
/// margin or limits) along `w`, while balancing needs `−w'f_ext`, which is less; the
/// normal-force limits the proof uses are named.
fn describe(grasp: &Grasp, inf: &InfeasibleGrasp) -> String {
    let along = direction(&inf.wrench_direction);
    let needs = words::num(-inf.load);
    let limits = !inf.binding_limits.is_empty();
    if grasp.margin > 0.0 || limits {
        let under = match (grasp.margin > 0.0, limits) {
            (true, false) => format!("with the margin eps = {}", words::num(grasp.margin)),
            (true, true) => format!(
                "with the margin eps = {} and the normal-force limits {}",
                words::num(grasp.margin),
                limits_in_words(grasp, &inf.binding_limits)
            ),
            _ => format!(
                "with the normal-force limits {}",
                limits_in_words(grasp, &inf.binding_limits)
            ),
        };
        format!(
            "{under}, the contacts cannot resist the external wrench along {along}: their wrench \
             has a component of at least {} along it, but balancing the external wrench needs \
             {needs}",
            words::num(inf.margin_bound)
        )
    } else {
        format!(
            "the contacts cannot resist the external wrench along {along}: with these friction \
             limits their wrench has no negative component along it, but balancing the external \
             wrench needs {needs}"
        )
    }
}
