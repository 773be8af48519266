//! Barely feasible grasps: a deterministic generator of grasps a relative distance
//! `d ∈ {1e-2, …, 1e-6}` from their feasibility boundary, on either side, with rank-deficient
//! grasps among them, and the bookkeeping of how `grasp_model::solve` does on them. The
//! `boundary_corpus` example runs a large corpus and prints the tables; `tests/boundary.rs`
//! asserts on a small one.
//!
//! A *group* is one random grasp pushed to its boundary. Its model is the group number modulo
//! 4 (all four models equally often), and it gives [`CASES_PER_GROUP`] cases:
//!
//! * five barely feasible ones at `t = t*(1 − d)`, one for every `d` of [`DISTANCES`];
//! * two barely infeasible ones at `t = t*(1 + d)`, `d` drawn from [`DISTANCES`];
//! * one rank-deficient grasp of the same model ([`Deficiency`]).
//!
//! The base grasp ([`draw_base`]) has 2–40 contacts (one in seven 41–80) on a cap of a
//! sphere or on up to three faces of a box, inward normals (tilted in some), `μ` 0.1–1, `μ_t`
//! 0.01–0.5 for the soft models, a margin in some, unit weights or weights 0.5–2, and a
//! random wrench. The parameter `t` moves it along one of the [`Family`]s, oriented so that
//! the grasp is feasible iff `t ≤ t*`.
//!
//! Feasibility is decided independently of `ipm`, by the sign of the grasp's largest extra
//! margin `δ` ([`clarabel_ref::max_margin`]): a strictly feasible problem even on the
//! boundary, so Clarabel solves it accurately there; `t*` is bracketed, and the bracket
//! narrowed to 1e-11 relative by the Illinois variant of regula falsi on `δ(t)`. Each case
//! is classified by the same criterion at its own `t` ([`Expected`]); where `|δ|` is within
//! the verification tolerance of `grasp_model::solve` either answer is acceptable.
//!
//! Everything is a function of the seed and the group number ([`group_rng`]): case `i` of a
//! corpus is case `i % 8` of `group(seed, i / 8)`, whatever the corpus' size.
//!
//! [`run_case`] solves a case as `grasp solve` does ([`cli_settings`]) and judges the outcome
//! ([`Verdict`]); [`Summary`] prints the tables, [`dump`] writes a case as a TOML spec.

use std::fmt::{self, Write as _};
use std::path::{Path, PathBuf};
use std::time::Instant;

use grasp_model::matrix::grasp_matrix;
use grasp_model::solve::{Formulation, answer_tolerance, verify_tolerance};
use grasp_model::{
    Contact, FrictionModel, Grasp, GraspError, GraspOutcome, Reduction, TorsionAxis,
};

use super::clarabel_ref;
use super::{box_point, spec_of, sphere_point};

/// The relative distances from the boundary.
pub const DISTANCES: [f64; 5] = [1e-2, 1e-3, 1e-4, 1e-5, 1e-6];

/// Cases per group: five barely feasible, two barely infeasible, one rank-deficient.
pub const CASES_PER_GROUP: usize = 8;

/// Barely infeasible cases per group.
const INFEASIBLE_PER_GROUP: usize = 2;

/// Clarabel's tolerances (gap and feasibility) for the margin `δ` and the reference `p*`, tried
/// in turn until one gives a full-accuracy answer: at 1e-10 Clarabel often stops at its
/// reduced accuracy on these grasps, at 1e-9 it rarely does. All are well below
/// [`OBJECTIVE_TOL`].
pub const REFERENCE_TOLS: [f64; 3] = [1e-10, 1e-9, 1e-8];

/// Objective errors `(|p − p_ref| − slack)⁺ / max(1, |p_ref|)` (`slack`: the reference's
/// own uncertainty, [`Case::reference_slack`]) above this are wrong answers (above
/// [`REDUCED_OBJECTIVE_FACTOR`] times the solver's reduced tolerance for an answer reported at
/// reduced accuracy).
pub const OBJECTIVE_TOL: f64 = 1e-7;

/// A reduced-accuracy answer's residuals and gap are within `tol_reduced`; its objective
/// error, which the residuals bound only up to the problem's conditioning, is held to this
/// many times `tol_reduced` (1e-5 by default; seeds 1-3 of 1000 cases: at most 1.8e-6).
pub const REDUCED_OBJECTIVE_FACTOR: f64 = 10.0;

/// The upper bound on `δ` in [`clarabel_ref::max_margin`]: a margin this large means no
/// margin bounds the grasp (the wrenches are about unit size).
const MARGIN_CAP: f64 = 100.0;

/// The base grasp is drawn again (with the group's generator running on) at most this often
/// when none of its families has a boundary.
const ATTEMPTS: usize = 50;

/// The settings of `grasp solve` without `--tol`: `ipm::Settings::default()` with the gap
/// and feasibility tolerances at 1e-11 (`GRASP_TOL` in src/main.rs).
pub fn cli_settings() -> ipm::Settings {
    ipm::Settings {
        tol_gap_rel: 1e-11,
        tol_gap_abs: 1e-11,
        tol_feas: 1e-11,
        ..ipm::Settings::default()
    }
}

/// SplitMix64: a small, fixed pseudo-random generator, so that a corpus depends on its seed
/// alone (no crate's algorithm choice).
#[derive(Clone, Debug)]
pub struct Rng(u64);

impl Rng {
    /// The generator started at `seed`.
    pub fn new(seed: u64) -> Rng {
        Rng(seed)
    }

    /// The next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in `[0, 1)`.
    pub fn unit(&mut self) -> f64 {
        (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64
    }

    /// Uniform in `[lo, hi)`.
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        lo + (hi - lo) * self.unit()
    }

    /// Log-uniform in `[lo, hi)`, `0 < lo < hi`.
    pub fn log_uniform(&mut self, lo: f64, hi: f64) -> f64 {
        (lo.ln() + (hi.ln() - lo.ln()) * self.unit()).exp()
    }

    /// Uniform in `lo..=hi`.
    pub fn between(&mut self, lo: usize, hi: usize) -> usize {
        lo + (self.next_u64() % (hi - lo + 1) as u64) as usize
    }

    /// True with probability `p`.
    pub fn chance(&mut self, p: f64) -> bool {
        self.unit() < p
    }

    /// A uniformly distributed unit vector.
    pub fn direction(&mut self) -> [f64; 3] {
        loop {
            let v = [
                self.uniform(-1.0, 1.0),
                self.uniform(-1.0, 1.0),
                self.uniform(-1.0, 1.0),
            ];
            let n = norm(v);
            if n > 0.1 && n <= 1.0 {
                return v.map(|x| x / n);
            }
        }
    }
}

/// The generator of group `group` of the corpus `seed`: every group is reproducible alone.
pub fn group_rng(seed: u64, group: usize) -> Rng {
    let mut rng = Rng::new(seed ^ (group as u64).wrapping_mul(0xD1B5_4A32_D192_ED03));
    rng.next_u64();
    rng
}

fn norm(v: [f64; 3]) -> f64 {
    (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt()
}

fn unit(v: [f64; 3]) -> [f64; 3] {
    let n = norm(v);
    v.map(|x| x / n)
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn norm_inf(v: &[f64]) -> f64 {
    v.iter().fold(0.0, |m: f64, x| m.max(x.abs()))
}

/// How a group's parameter `t` moves its base grasp; the grasp is feasible iff `t ≤ t*`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Family {
    /// Every `μ_i` (and `μ_ti`) divided by `t`: the friction boundary.
    Friction,
    /// The margin `ε = t` (not for the pyramid): the margin boundary.
    Margin,
    /// The wrench `f_0 + t g`, `g` the base grasp's wrench and `f_0 = −W c_in` for forces
    /// `c_in` strictly inside the cones: the boundary of the cone of resistible wrenches.
    Wrench,
    /// `rank W < 6` by construction.
    RankDeficient(Deficiency),
}

/// How a rank-deficient grasp is built.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Deficiency {
    /// Two point contacts opposite each other on a sphere: no torque about their line.
    Pinch,
    /// 3–8 point contacts on a line, random normals: no torque about the line.
    Collinear,
    /// 2–8 contacts on a line on one face, the face's normal for all: no torque about the
    /// line (soft contacts' torsion is about the normal, across the line).
    Flat,
    /// One contact: 3 or 4 force components for 6 wrench components.
    Single,
}

impl fmt::Display for Family {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Family::Friction => f.write_str("friction"),
            Family::Margin => f.write_str("margin"),
            Family::Wrench => f.write_str("wrench"),
            Family::RankDeficient(d) => write!(f, "rank-deficient ({})", d.as_str()),
        }
    }
}

impl Deficiency {
    /// A short name.
    pub fn as_str(self) -> &'static str {
        match self {
            Deficiency::Pinch => "pinch",
            Deficiency::Collinear => "collinear",
            Deficiency::Flat => "flat",
            Deficiency::Single => "single",
        }
    }
}

/// Which side of the boundary a case is on, by the sign of its margin `δ`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Expected {
    /// `δ > tol (1 + ‖c‖∞)`: the optimum exists and every answer but it is wrong.
    Feasible,
    /// `δ < −tol (1 + ‖c‖∞)`: no balancing forces within the verification tolerance.
    Infeasible,
    /// `rank W < 6` by construction.
    RankDeficient,
    /// `|δ|` within the verification tolerance `tol (1 + ‖c‖∞)` (`tol` of
    /// `grasp_model::solve::verify_tolerance`), or Clarabel could not tell: an optimum and an
    /// infeasibility certificate are both acceptable.
    Ambiguous,
}

impl Expected {
    /// A short name.
    pub fn as_str(self) -> &'static str {
        match self {
            Expected::Feasible => "feasible",
            Expected::Infeasible => "infeasible",
            Expected::RankDeficient => "rank-deficient",
            Expected::Ambiguous => "ambiguous",
        }
    }
}

/// One case of the corpus.
#[derive(Clone, Debug)]
pub struct Case {
    /// Position in the corpus (0-based).
    pub index: usize,
    /// The group it belongs to.
    pub group: usize,
    /// How its parameter moves the base grasp.
    pub family: Family,
    /// Relative distance from the boundary (0 for rank-deficient cases).
    pub d: f64,
    /// `Some(true)` at `t*(1 − d)`, `Some(false)` at `t*(1 + d)`, `None` for rank-deficient
    /// cases.
    pub inside: Option<bool>,
    /// The group's boundary `t*` (0 for rank-deficient cases).
    pub t_star: f64,
    /// The grasp.
    pub grasp: Grasp,
    /// The side of the boundary by Clarabel's margin.
    pub expected: Expected,
    /// The largest extra margin `δ` (`−∞` when no forces balance the wrench at all, NaN when
    /// not computed).
    pub delta: f64,
    /// `‖c‖∞` of the forces attaining `δ`.
    pub force: f64,
    /// Clarabel's `p*` when it solved the grasp to full accuracy at one of
    /// [`REFERENCE_TOLS`] (not for infeasible and rank-deficient cases).
    pub reference: Option<f64>,
    /// The reference's own uncertainty, `clarabel_ref::RefAnswer::objective_slack` (0
    /// without a reference): an objective error within it is not counted.
    pub reference_slack: f64,
}

/// The largest extra margin of a grasp and the size of the forces attaining it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Margin {
    /// `δ` of [`clarabel_ref::max_margin`]; `−∞` when no forces balance the wrench.
    pub delta: f64,
    /// `‖c‖∞` of the forces attaining it.
    pub force: f64,
}

/// [`clarabel_ref::max_margin`] with the cap [`MARGIN_CAP`] at the first of
/// [`REFERENCE_TOLS`] that gives a full-accuracy answer (or an infeasibility certificate:
/// `δ = −∞`); `None` when none does.
pub fn extra_margin(grasp: &Grasp) -> Option<Margin> {
    REFERENCE_TOLS.iter().find_map(|&tol| {
        let ans = clarabel_ref::max_margin(grasp, MARGIN_CAP, tol);
        if ans.solved() {
            Some(Margin {
                delta: ans.objective,
                force: norm_inf(&ans.c),
            })
        } else if ans.infeasible() {
            Some(Margin {
                delta: f64::NEG_INFINITY,
                force: 0.0,
            })
        } else {
            None
        }
    })
}

/// `v` in the orthonormal frame whose third axis is the unit vector `axis`: the rotation that
/// takes `(0, 0, 1)` onto `axis`, applied to `v`.
fn onto(axis: [f64; 3], v: [f64; 3]) -> [f64; 3] {
    let helper = if axis[0].abs() < 0.9 {
        [1.0, 0.0, 0.0]
    } else {
        [0.0, 1.0, 0.0]
    };
    let e1 = unit(cross(helper, axis));
    let e2 = cross(axis, e1);
    std::array::from_fn(|k| v[0] * e1[k] + v[1] * e2[k] + v[2] * axis[k])
}

/// A random grasp of `model` (module documentation), with no margin.
pub fn draw_base(rng: &mut Rng, model: FrictionModel) -> Grasp {
    let m = if rng.chance(1.0 / 7.0) {
        rng.between(41, 80)
    } else {
        rng.between(2, 40)
    };
    let sphere = rng.chance(0.5);
    let radius = rng.uniform(0.03, 0.15);
    let half = [
        rng.uniform(0.02, 0.15),
        rng.uniform(0.02, 0.15),
        rng.uniform(0.02, 0.15),
    ];
    let size = if sphere {
        radius
    } else {
        half.iter().copied().fold(0.0, f64::max)
    };
    let tilt = if rng.chance(0.5) {
        rng.uniform(0.0, 0.3)
    } else {
        0.0
    };
    // The contacts cover part of the object, as a hand does: a cap of the sphere about a
    // random axis (half-angle 30°-120°), or 1-3 faces of the box meeting at one corner.
    // Contacts all round it make most grasps hold at any friction (force closure), and
    // those have no boundary.
    let axis = rng.direction();
    let cap = rng.uniform(30f64, 120.0).to_radians().cos();
    let corner = [
        rng.between(0, 1),
        2 + rng.between(0, 1),
        4 + rng.between(0, 1),
    ];
    let faces = &corner[..rng.between(1, 3)];
    let common_mu = rng.chance(0.3).then(|| rng.uniform(0.1, 1.0));
    let weighted = rng.chance(0.2);
    let mut contacts = Vec::with_capacity(m);
    for _ in 0..m {
        let (p, mut n) = if sphere {
            // A point of the cap: z measured along `axis`, rotated onto it below.
            let theta = rng.uniform(0.0, std::f64::consts::TAU);
            let z = rng.uniform(cap, 1.0);
            let (p, n) = sphere_point(theta, z, 1.0);
            let (p, n) = (onto(axis, p), onto(axis, n));
            (p.map(|x| x * radius), n)
        } else {
            let face = faces[rng.between(0, faces.len() - 1)];
            let (u, v) = (rng.uniform(-1.0, 1.0), rng.uniform(-1.0, 1.0));
            box_point(face, u, v, half)
        };
        if tilt > 0.0 {
            let e = rng.direction();
            n = unit([n[0] + tilt * e[0], n[1] + tilt * e[1], n[2] + tilt * e[2]]);
        }
        let mu = common_mu.unwrap_or_else(|| rng.uniform(0.1, 1.0));
        let mut c = Contact::new(p, n, mu);
        if model.is_soft() {
            c = c.with_torsion(rng.uniform(0.01, 0.5));
        }
        if weighted {
            c = c.with_weight(rng.uniform(0.5, 2.0));
        }
        contacts.push(c);
    }
    let mut wrench = [0.0; 6];
    for (k, w) in wrench.iter_mut().enumerate() {
        *w = rng.uniform(-1.0, 1.0) * if k < 3 { 1.0 } else { size };
    }
    let axis = if model.is_soft() && rng.chance(0.2) {
        TorsionAxis::Outward
    } else {
        TorsionAxis::Inward
    };
    Grasp::builder(model)
        .torsion_axis(axis)
        .wrench(wrench)
        .contacts(contacts)
        .build()
        .expect("generated grasps are valid")
}

/// A base grasp moved along a family: [`Pushed::at`] is the grasp at `t`.
#[derive(Clone, Debug)]
pub struct Pushed {
    /// The grasp at `t = 1` for [`Family::Friction`]; its wrench is `g` for
    /// [`Family::Wrench`]; its margin is replaced by `t` for [`Family::Margin`].
    pub base: Grasp,
    /// The family.
    pub family: Family,
    /// `f_0` of [`Family::Wrench`] (zero otherwise).
    pub offset: [f64; 6],
}

impl Pushed {
    /// The grasp at `t`.
    pub fn at(&self, t: f64) -> Grasp {
        let mut g = self.base.clone();
        match self.family {
            Family::Friction => {
                for c in &mut g.contacts {
                    c.mu /= t;
                    c.mu_t = c.mu_t.map(|m| m / t);
                }
            }
            Family::Margin => g.margin = t,
            Family::Wrench => {
                for (w, f0) in g.wrench.iter_mut().zip(self.offset) {
                    *w = f0 + t * *w;
                }
            }
            Family::RankDeficient(_) => {}
        }
        g
    }

    /// `δ` at `t`.
    fn delta(&self, t: f64) -> Option<f64> {
        extra_margin(&self.at(t)).map(|m| m.delta)
    }

    /// `t*`, the largest `t` with `δ(t) ≥ 0`, to 1e-11 relative; `None` when the family has
    /// no boundary in its range or Clarabel could not tell a side.
    pub fn boundary(&self) -> Option<f64> {
        let (a, fa, b, fb) = match self.family {
            Family::Friction => {
                // μ from 100 times to a hundredth of the drawn ones.
                let (lo, hi) = (1e-2, 1e2);
                let mut t = 1.0;
                let mut f = self.delta(t)?;
                if f >= 0.0 {
                    loop {
                        let (t2, f2) = (2.0 * t, self.delta(2.0 * t)?);
                        if f2 < 0.0 {
                            break (t, f, t2, f2);
                        }
                        if t2 > hi {
                            return None;
                        }
                        (t, f) = (t2, f2);
                    }
                } else {
                    loop {
                        let (t2, f2) = (0.5 * t, self.delta(0.5 * t)?);
                        if f2 >= 0.0 {
                            break (t2, f2, t, f);
                        }
                        if t2 < lo {
                            return None;
                        }
                        (t, f) = (t2, f2);
                    }
                }
            }
            Family::Margin => {
                // δ(ε) = δ(0) − ε: the boundary is δ(0), bracketed by 0 and 2 δ(0).
                let f0 = self.delta(0.0)?;
                if !(f0 > 1e-6 && f0 < MARGIN_CAP * (1.0 - 1e-6)) {
                    return None;
                }
                (0.0, f0, 2.0 * f0, self.delta(2.0 * f0)?)
            }
            Family::Wrench => {
                let f0 = self.delta(0.0)?;
                if f0 <= 0.0 {
                    return None;
                }
                let (mut t, mut f) = (0.0, f0);
                let mut next = 1.0;
                loop {
                    let f2 = self.delta(next)?;
                    if f2 < 0.0 {
                        break (t, f, next, f2);
                    }
                    if next > 1e6 {
                        return None;
                    }
                    (t, f) = (next, f2);
                    next *= 2.0;
                }
            }
            Family::RankDeficient(_) => return None,
        };
        self.refine(a, fa, b, fb)
    }

    /// The Illinois variant of regula falsi on `δ(t)` from `δ(a) ≥ 0 > δ(b)`: the sign change
    /// to 1e-11 relative, or `None` if 100 steps do not get there.
    fn refine(&self, mut a: f64, mut fa: f64, mut b: f64, mut fb: f64) -> Option<f64> {
        let mut side = 0;
        for _ in 0..100 {
            if b - a <= 1e-11 * b.abs() {
                return Some(0.5 * (a + b));
            }
            let mut x = b - fb * (b - a) / (fb - fa);
            if !(x > a && x < b) {
                x = 0.5 * (a + b);
            }
            let fx = self.delta(x)?;
            if fx >= 0.0 {
                (a, fa) = (x, fx);
                if side == 1 {
                    fb *= 0.5;
                }
                side = 1;
            } else {
                (b, fb) = (x, fx);
                if side == -1 {
                    fa *= 0.5;
                }
                side = -1;
            }
        }
        None
    }
}

/// Forces strictly inside every contact's cone: `c1` 0.5–2, the tangential components within
/// half the pyramid's limit, `|c4| ≤ 0.3 μ_t c1`.
fn interior_forces(rng: &mut Rng, grasp: &Grasp) -> Vec<f64> {
    let mut c = Vec::with_capacity(grasp.components());
    for ct in &grasp.contacts {
        let c1 = rng.uniform(0.5, 2.0);
        let lim = ct.mu / 2f64.sqrt() * c1;
        c.push(c1);
        c.push(rng.uniform(-0.5, 0.5) * lim);
        c.push(rng.uniform(-0.5, 0.5) * lim);
        if let Some(mt) = ct.mu_t.filter(|_| grasp.model.is_soft()) {
            c.push(rng.uniform(-0.3, 0.3) * mt * c1);
        }
    }
    c
}

/// The base grasp moved along `family`, or `None` when that family does not apply.
fn along(rng: &mut Rng, base: &Grasp, family: Family) -> Option<Pushed> {
    let mut base = base.clone();
    let margin = (!base.model.is_lp() && rng.chance(0.3)).then(|| rng.log_uniform(1e-3, 5e-2));
    let mut offset = [0.0; 6];
    match family {
        Family::Friction => base.margin = margin.unwrap_or(0.0),
        Family::Margin if base.model.is_lp() => return None,
        Family::Margin => {}
        Family::Wrench => {
            base.margin = margin.unwrap_or(0.0);
            let W = grasp_matrix(&base);
            let c = interior_forces(rng, &base);
            // f_0 = −W c_in, with c_in scaled up until its margin clears ε.
            let mut scale = 1.0;
            for _ in 0..6 {
                for (r, f) in offset.iter_mut().enumerate() {
                    *f = -scale * (0..c.len()).map(|j| W[(r, j)] * c[j]).sum::<f64>();
                }
                let pushed = Pushed {
                    base: base.clone(),
                    family,
                    offset,
                };
                if pushed.delta(0.0)? > 1e-3 {
                    return Some(pushed);
                }
                scale *= 4.0;
            }
            return None;
        }
        Family::RankDeficient(_) => return None,
    }
    Some(Pushed {
        base,
        family,
        offset,
    })
}

/// A rank-deficient grasp of `model` built as `how` says, with a random wrench.
pub fn deficient(rng: &mut Rng, model: FrictionModel, how: Deficiency) -> Grasp {
    let r = rng.uniform(0.03, 0.15);
    let mu = |rng: &mut Rng| rng.uniform(0.1, 1.0);
    let mut contacts = Vec::new();
    match how {
        Deficiency::Pinch => {
            let u = rng.direction();
            contacts.push(Contact::new(u.map(|x| x * r), u.map(|x| -x), mu(rng)));
            contacts.push(Contact::new(u.map(|x| -x * r), u, mu(rng)));
        }
        Deficiency::Collinear | Deficiency::Flat => {
            let n = rng.direction();
            let e = unit(cross(n, rng.direction()));
            let o = n.map(|x| -x * r);
            let k = if how == Deficiency::Collinear {
                rng.between(3, 8)
            } else {
                rng.between(2, 8)
            };
            for _ in 0..k {
                let s = rng.uniform(-r, r);
                let p = [o[0] + s * e[0], o[1] + s * e[1], o[2] + s * e[2]];
                let normal = if how == Deficiency::Collinear {
                    rng.direction()
                } else {
                    n
                };
                contacts.push(Contact::new(p, normal, mu(rng)));
            }
        }
        Deficiency::Single => {
            let u = rng.direction();
            contacts.push(Contact::new(u.map(|x| x * r), u.map(|x| -x), mu(rng)));
        }
    }
    if model.is_soft() {
        contacts = contacts
            .into_iter()
            .map(|c| {
                let mt = rng.uniform(0.01, 0.5);
                c.with_torsion(mt)
            })
            .collect();
    }
    let mut wrench = [0.0; 6];
    for (k, w) in wrench.iter_mut().enumerate() {
        *w = rng.uniform(-1.0, 1.0) * if k < 3 { 1.0 } else { r };
    }
    Grasp::builder(model)
        .wrench(wrench)
        .contacts(contacts)
        .build()
        .expect("generated grasps are valid")
}

/// The deficiency of group `group`'s rank-deficient case: pinches, collinear and flat lines
/// for the point models; flat lines and single contacts for the soft ones (a soft pinch
/// resists torque about its line by torsion and has full rank).
fn deficiency_of(model: FrictionModel, group: usize) -> Deficiency {
    let turn = group / 4;
    if model.is_soft() {
        [Deficiency::Flat, Deficiency::Single][turn % 2]
    } else {
        [Deficiency::Pinch, Deficiency::Collinear, Deficiency::Flat][turn % 3]
    }
}

/// The side of `grasp` by its margin, with the margin (module documentation).
fn classify(grasp: &Grasp) -> (Expected, f64, f64) {
    let tol = verify_tolerance(&cli_settings());
    match extra_margin(grasp) {
        Some(m) if m.delta > tol * (1.0 + m.force) => (Expected::Feasible, m.delta, m.force),
        Some(m) if m.delta < -tol * (1.0 + m.force) => (Expected::Infeasible, m.delta, m.force),
        Some(m) => (Expected::Ambiguous, m.delta, m.force),
        None => (Expected::Ambiguous, f64::NAN, f64::NAN),
    }
}

/// Clarabel's `p*` at the first of [`REFERENCE_TOLS`] it reaches full accuracy with, and
/// how far from the true optimum its residuals let it be.
fn reference(grasp: &Grasp) -> Option<(f64, f64)> {
    REFERENCE_TOLS.iter().find_map(|&tol| {
        let ans = clarabel_ref::solve(grasp, tol);
        ans.solved().then_some((ans.objective, ans.objective_slack))
    })
}

/// The [`CASES_PER_GROUP`] cases of group `group` of the corpus `seed` (module
/// documentation), numbered from `group * CASES_PER_GROUP`.
pub fn group(seed: u64, group: usize) -> Vec<Case> {
    let model = FrictionModel::ALL[group % 4];
    let mut rng = group_rng(seed, group);
    let families: &[Family] = if model.is_lp() {
        &[Family::Friction, Family::Wrench]
    } else {
        &[Family::Friction, Family::Margin, Family::Wrench]
    };
    let (pushed, t_star) = (0..ATTEMPTS)
        .find_map(|_| {
            let base = draw_base(&mut rng, model);
            let first = rng.between(0, families.len() - 1);
            (0..families.len()).find_map(|k| {
                let family = families[(first + k) % families.len()];
                let pushed = along(&mut rng, &base, family)?;
                let t_star = pushed.boundary()?;
                Some((pushed, t_star))
            })
        })
        .unwrap_or_else(|| panic!("group {group}: no boundary in {ATTEMPTS} base grasps"));
    let mut outside = DISTANCES.to_vec();
    let mut sides: Vec<(f64, bool)> = DISTANCES.iter().map(|&d| (d, true)).collect();
    for _ in 0..INFEASIBLE_PER_GROUP {
        let d = outside.remove(rng.between(0, outside.len() - 1));
        sides.push((d, false));
    }
    let first = group * CASES_PER_GROUP;
    let name = |index: usize| format!("boundary corpus seed {seed} case {index}");
    let mut cases: Vec<Case> = sides
        .into_iter()
        .enumerate()
        .map(|(k, (d, inside))| {
            let t = if inside {
                t_star * (1.0 - d)
            } else {
                t_star * (1.0 + d)
            };
            let mut grasp = pushed.at(t);
            grasp.name = name(first + k);
            let (expected, delta, force) = classify(&grasp);
            let reference = match expected {
                Expected::Feasible | Expected::Ambiguous => reference(&grasp),
                _ => None,
            };
            let (reference, reference_slack) = match reference {
                Some((p, slack)) => (Some(p), slack),
                None => (None, 0.0),
            };
            Case {
                index: first + k,
                group,
                family: pushed.family,
                d,
                inside: Some(inside),
                t_star,
                grasp,
                expected,
                delta,
                force,
                reference,
                reference_slack,
            }
        })
        .collect();
    let how = deficiency_of(model, group);
    let mut grasp = deficient(&mut rng, model, how);
    let index = first + cases.len();
    grasp.name = name(index);
    cases.push(Case {
        index,
        group,
        family: Family::RankDeficient(how),
        d: 0.0,
        inside: None,
        t_star: 0.0,
        grasp,
        expected: Expected::RankDeficient,
        delta: f64::NAN,
        force: f64::NAN,
        reference: None,
        reference_slack: 0.0,
    });
    debug_assert_eq!(cases.len(), CASES_PER_GROUP);
    cases
}

/// The first `count` cases of the corpus `seed`.
pub fn generate(count: usize, seed: u64) -> Vec<Case> {
    let mut cases: Vec<Case> = (0..count.div_ceil(CASES_PER_GROUP))
        .flat_map(|g| group(seed, g))
        .collect();
    cases.truncate(count);
    cases
}

/// What `grasp_model::solve` gave.
#[derive(Clone, Debug, PartialEq)]
pub enum Outcome {
    /// A verified optimum.
    Optimal {
        /// `p*`.
        objective: f64,
        /// `‖c*‖∞`.
        force: f64,
        /// The formulation that gave it.
        formulation: Formulation,
        /// At the solver's reduced accuracy only (`AlmostOptimal`, verified at it).
        reduced: bool,
    },
    /// A verified infeasibility certificate.
    Infeasible,
    /// `GraspError::RankDeficient`.
    RankDeficient,
    /// No answer: `GraspError::NotConverged` or `GraspError::Unverified` (the CLI's exit 3).
    NoAnswer {
        /// The solver's status.
        status: ipm::Status,
        /// Whether a claimed answer failed verification (`Unverified`).
        unverified: bool,
        /// The solver's primal objective where it stopped.
        objective: f64,
        /// The error message.
        message: String,
    },
    /// Any other error.
    Error(String),
}

impl Outcome {
    /// The column the summary counts it in.
    pub fn label(&self) -> &'static str {
        match self {
            Outcome::Optimal { .. } => "optimal",
            Outcome::Infeasible => "infeasible",
            Outcome::RankDeficient => "rank-deficient",
            Outcome::NoAnswer { .. } => "no answer",
            Outcome::Error(_) => "error",
        }
    }
}

/// The judgement of an outcome against the case's [`Expected`] side.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Verdict {
    /// The right status, and for an optimum `p*` within [`OBJECTIVE_TOL`] of Clarabel's.
    Right,
    /// An answer the verification tolerance allows on a case within it of the boundary: an
    /// optimum whose forces violate friction by at most `tol (1 + ‖c‖∞)`, or a certificate for
    /// a grasp whose margin is that small.
    WithinTolerance,
    /// An optimum of a feasible case without a full-accuracy reference `p*` to compare with.
    Unchecked,
    /// No answer (the number the solver fix is to drive to zero).
    NoAnswer,
    /// A wrong status: infeasible for a feasible grasp, optimal for an infeasible one beyond
    /// tolerance, a rank error for a full-rank grasp or none for a deficient one, any other
    /// error.
    WrongStatus,
    /// An optimum more than [`OBJECTIVE_TOL`] from Clarabel's `p*`.
    WrongObjective,
}

impl Verdict {
    /// A short name.
    pub fn as_str(self) -> &'static str {
        match self {
            Verdict::Right => "right",
            Verdict::WithinTolerance => "within-tolerance",
            Verdict::Unchecked => "unchecked",
            Verdict::NoAnswer => "no-answer",
            Verdict::WrongStatus => "wrong-status",
            Verdict::WrongObjective => "wrong-objective",
        }
    }

    /// True for an answer that is wrong.
    pub fn is_wrong(self) -> bool {
        matches!(self, Verdict::WrongStatus | Verdict::WrongObjective)
    }
}

/// One case's run.
#[derive(Clone, Debug)]
pub struct Record {
    /// The case's index.
    pub index: usize,
    /// What the solve gave.
    pub outcome: Outcome,
    /// Solver iterations of the attempt that gave the outcome (0 for errors before solving).
    pub iterations: usize,
    /// Wall-clock seconds of the whole `grasp_model::solve` call (all attempts).
    pub seconds: f64,
    /// `|p − p_ref| / max(1, |p_ref|)` for an optimum (or for the objective where a run with
    /// no answer stopped) when a reference exists.
    pub objective_error: Option<f64>,
    /// The judgement.
    pub verdict: Verdict,
}

/// Solves `case` with `settings` through `grasp_model::solve` and judges the outcome.
pub fn run_case(case: &Case, settings: &ipm::Settings) -> Record {
    let start = Instant::now();
    let result = grasp_model::solve(&case.grasp, settings);
    let seconds = start.elapsed().as_secs_f64();
    let (outcome, iterations) = match result {
        Ok(GraspOutcome::Optimal(sol)) => (
            Outcome::Optimal {
                objective: sol.objective,
                force: norm_inf(&sol.c),
                formulation: sol.formulation,
                reduced: sol.status == ipm::Status::AlmostOptimal,
            },
            sol.iterations,
        ),
        Ok(GraspOutcome::Infeasible(inf)) => (Outcome::Infeasible, inf.iterations),
        Err(GraspError::RankDeficient { .. }) => (Outcome::RankDeficient, 0),
        Err(e) if e.is_solver_failure() => {
            let message = e.to_string();
            let (status, info, unverified) = match e {
                GraspError::NotConverged { status, info, .. } => (status, info, false),
                GraspError::Unverified { status, info, .. } => (status, info, true),
                _ => unreachable!("is_solver_failure is true for these two only"),
            };
            (
                Outcome::NoAnswer {
                    status,
                    unverified,
                    objective: info.primal_objective,
                    message,
                },
                info.iterations,
            )
        }
        Err(e) => (Outcome::Error(e.to_string()), 0),
    };
    // the error beyond what the reference's own residuals allow
    let error = |o: f64, p: f64| ((o - p).abs() - case.reference_slack).max(0.0) / p.abs().max(1.0);
    let objective_error = match (&outcome, case.reference) {
        (Outcome::Optimal { objective, .. }, Some(p)) => Some(error(*objective, p)),
        (Outcome::NoAnswer { objective, .. }, Some(p)) if objective.is_finite() => {
            Some(error(*objective, p))
        }
        _ => None,
    };
    let verdict = judge(case, &outcome, objective_error, settings);
    Record {
        index: case.index,
        outcome,
        iterations,
        seconds,
        objective_error,
        verdict,
    }
}

/// The [`Verdict`] of `outcome` on `case`.
fn judge(
    case: &Case,
    outcome: &Outcome,
    objective_error: Option<f64>,
    settings: &ipm::Settings,
) -> Verdict {
    // An answer at reduced accuracy says so; it is held to the accuracy it claims: residuals
    // and gap within `tol_reduced`, and so its objective within ten times that (the slack of
    // the verification's gap test) of the reference.
    let (tol, objective_tol) = match outcome {
        Outcome::Optimal { reduced: true, .. } => (
            answer_tolerance(settings, ipm::Status::AlmostOptimal),
            REDUCED_OBJECTIVE_FACTOR * settings.tol_reduced,
        ),
        _ => (verify_tolerance(settings), OBJECTIVE_TOL),
    };
    let optimum = |error: Option<f64>| match error {
        Some(e) if e <= objective_tol => Verdict::Right,
        Some(_) => Verdict::WrongObjective,
        None => Verdict::Unchecked,
    };
    match (case.expected, outcome) {
        (_, Outcome::NoAnswer { .. }) => Verdict::NoAnswer,
        (_, Outcome::Error(_)) => Verdict::WrongStatus,
        (Expected::RankDeficient, Outcome::RankDeficient) => Verdict::Right,
        (Expected::RankDeficient, _) | (_, Outcome::RankDeficient) => Verdict::WrongStatus,
        (Expected::Feasible, Outcome::Optimal { .. }) => optimum(objective_error),
        (Expected::Feasible, Outcome::Infeasible) => Verdict::WrongStatus,
        (Expected::Infeasible, Outcome::Infeasible) => Verdict::Right,
        // Every balancing `c` violates friction by at least `−δ`; the answer passed
        // verification, so `−δ ≤ tol (1 + ‖c‖∞)` unless the verification is wrong.
        (Expected::Infeasible, Outcome::Optimal { force, .. }) => {
            if -case.delta <= tol * (1.0 + force) {
                Verdict::WithinTolerance
            } else {
                Verdict::WrongStatus
            }
        }
        (Expected::Ambiguous, Outcome::Infeasible) => Verdict::WithinTolerance,
        (Expected::Ambiguous, Outcome::Optimal { .. }) => match optimum(objective_error) {
            Verdict::Right => Verdict::WithinTolerance,
            v => v,
        },
    }
}

/// Contact-count buckets of the summary.
const BUCKETS: [(usize, usize); 4] = [(1, 10), (11, 20), (21, 40), (41, 80)];

/// The tables of a run (its `Display`).
pub struct Summary<'a> {
    /// The cases.
    pub cases: &'a [Case],
    /// Their records, in the same order.
    pub records: &'a [Record],
    /// The settings the cases were solved with.
    pub settings: &'a ipm::Settings,
}

impl Summary<'_> {
    /// The cases the solver gave no answer for.
    pub fn no_answers(&self) -> usize {
        self.count(|_, r| r.verdict == Verdict::NoAnswer)
    }

    /// The cases with a wrong answer.
    pub fn wrong(&self) -> Vec<usize> {
        self.records
            .iter()
            .filter(|r| r.verdict.is_wrong())
            .map(|r| r.index)
            .collect()
    }

    /// The largest objective error of an optimum, with the case's index.
    pub fn worst_objective_error(&self) -> Option<(f64, usize)> {
        self.records
            .iter()
            .filter(|r| matches!(r.outcome, Outcome::Optimal { .. }))
            .filter_map(|r| r.objective_error.map(|e| (e, r.index)))
            .max_by(|a, b| a.0.total_cmp(&b.0))
    }

    fn count(&self, f: impl Fn(&Case, &Record) -> bool) -> usize {
        self.cases
            .iter()
            .zip(self.records)
            .filter(|(c, r)| f(c, r))
            .count()
    }
}

const OUTCOMES: [&str; 5] = [
    "optimal",
    "infeasible",
    "rank-deficient",
    "no answer",
    "error",
];

const EXPECTED: [Expected; 4] = [
    Expected::Feasible,
    Expected::Infeasible,
    Expected::Ambiguous,
    Expected::RankDeficient,
];

const VERDICTS: [Verdict; 6] = [
    Verdict::Right,
    Verdict::WithinTolerance,
    Verdict::Unchecked,
    Verdict::NoAnswer,
    Verdict::WrongStatus,
    Verdict::WrongObjective,
];

impl fmt::Display for Summary<'_> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let n = self.cases.len();
        let st = self.settings;
        writeln!(
            f,
            "{n} cases; grasp_model::solve with tol_gap_rel {:e}, tol_gap_abs {:e}, tol_feas {:e}, \
             max_iter {}; reference Clarabel at {:?}",
            st.tol_gap_rel, st.tol_gap_abs, st.tol_feas, st.max_iter, REFERENCE_TOLS
        )?;
        writeln!(f)?;
        // Outcome by model.
        write!(f, "{:<16}{:>7}", "model", "cases")?;
        for o in OUTCOMES {
            write!(f, "{o:>16}")?;
        }
        writeln!(f)?;
        let models: Vec<Option<FrictionModel>> = FrictionModel::ALL
            .iter()
            .copied()
            .map(Some)
            .chain([None])
            .collect();
        for m in &models {
            let of = |c: &Case| m.is_none_or(|m| c.grasp.model == m);
            let label = m.map_or("all", |m| m.as_str());
            write!(f, "{label:<16}{:>7}", self.count(|c, _| of(c)))?;
            for o in OUTCOMES {
                write!(
                    f,
                    "{:>16}",
                    self.count(|c, r| of(c) && r.outcome.label() == o)
                )?;
            }
            writeln!(f)?;
        }
        writeln!(f)?;
        // Outcome by the expected side.
        write!(f, "{:<16}{:>7}", "expected", "cases")?;
        for o in OUTCOMES {
            write!(f, "{o:>16}")?;
        }
        writeln!(f)?;
        for e in EXPECTED {
            write!(
                f,
                "{:<16}{:>7}",
                e.as_str(),
                self.count(|c, _| c.expected == e)
            )?;
            for o in OUTCOMES {
                write!(
                    f,
                    "{:>16}",
                    self.count(|c, r| c.expected == e && r.outcome.label() == o)
                )?;
            }
            writeln!(f)?;
        }
        writeln!(f)?;
        // Verdicts by model.
        write!(f, "{:<16}", "verdict")?;
        for m in &models {
            write!(f, "{:>15}", m.map_or("all", |m| m.as_str()))?;
        }
        writeln!(f)?;
        for v in VERDICTS {
            write!(f, "{:<16}", v.as_str())?;
            for m in &models {
                let of = |c: &Case| m.is_none_or(|m| c.grasp.model == m);
                write!(f, "{:>15}", self.count(|c, r| of(c) && r.verdict == v))?;
            }
            writeln!(f)?;
        }
        writeln!(f)?;
        // No answers by distance and side.
        writeln!(f, "no answer / cases, by distance from the boundary:")?;
        writeln!(f, "{:<10}{:>16}{:>16}", "d", "t*(1 - d)", "t*(1 + d)")?;
        for d in DISTANCES {
            write!(f, "{d:<10.0e}")?;
            for inside in [true, false] {
                let at = |c: &Case| c.inside == Some(inside) && c.d == d;
                let cell = format!(
                    "{} / {}",
                    self.count(|c, r| at(c) && r.verdict == Verdict::NoAnswer),
                    self.count(|c, _| at(c))
                );
                write!(f, "{cell:>16}")?;
            }
            writeln!(f)?;
        }
        writeln!(f)?;
        writeln!(f, "no answer / cases, by family and contacts:")?;
        write!(f, "{:<16}", "family")?;
        for (lo, hi) in BUCKETS {
            write!(f, "{:>12}", format!("{lo}-{hi}"))?;
        }
        writeln!(f)?;
        for fam in ["friction", "margin", "wrench", "rank-deficient"] {
            write!(f, "{fam:<16}")?;
            for (lo, hi) in BUCKETS {
                let at = |c: &Case| {
                    c.family.to_string().starts_with(fam)
                        && (lo..=hi).contains(&c.grasp.contacts.len())
                };
                let cell = format!(
                    "{} / {}",
                    self.count(|c, r| at(c) && r.verdict == Verdict::NoAnswer),
                    self.count(|c, _| at(c))
                );
                write!(f, "{cell:>12}")?;
            }
            writeln!(f)?;
        }
        writeln!(f)?;
        let no = self.no_answers();
        writeln!(
            f,
            "no answer (did not converge or unverified): {no} of {n} cases"
        )?;
        let unverified = self
            .records
            .iter()
            .filter(|r| {
                matches!(
                    r.outcome,
                    Outcome::NoAnswer {
                        unverified: true,
                        ..
                    }
                )
            })
            .count();
        writeln!(f, "  of them unverified answers: {unverified}")?;
        let stop = self
            .records
            .iter()
            .filter(|r| r.verdict == Verdict::NoAnswer)
            .filter_map(|r| r.objective_error.map(|e| (e, r.index)))
            .max_by(|a, b| a.0.total_cmp(&b.0));
        if let Some((e, i)) = stop {
            writeln!(
                f,
                "  worst objective where they stopped vs the reference: {e:.2e} (case {i})"
            )?;
        }
        match self.worst_objective_error() {
            Some((e, i)) => writeln!(
                f,
                "worst objective error of an optimum: {e:.2e} (case {i}; tolerance {OBJECTIVE_TOL:e}, \
                 reduced-accuracy answers {REDUCED_OBJECTIVE_FACTOR} times the reduced tolerance)"
            )?,
            None => writeln!(f, "worst objective error of an optimum: none compared")?,
        }
        let wrong = self.wrong();
        writeln!(f, "wrong answers: {} {:?}", wrong.len(), wrong)?;
        let opt: Vec<&Record> = self
            .records
            .iter()
            .filter(|r| matches!(r.outcome, Outcome::Optimal { .. }))
            .collect();
        let reduced = opt
            .iter()
            .filter(|r| matches!(r.outcome, Outcome::Optimal { reduced: true, .. }))
            .count();
        writeln!(
            f,
            "optima at the solver's reduced accuracy only (held to it): {reduced} of {}",
            opt.len()
        )?;
        if !opt.is_empty() {
            let mean = opt.iter().map(|r| r.iterations).sum::<usize>() as f64 / opt.len() as f64;
            let max = opt.iter().map(|r| r.iterations).max().unwrap_or(0);
            writeln!(f, "iterations of optima: mean {mean:.1}, max {max}")?;
        }
        let total: f64 = self.records.iter().map(|r| r.seconds).sum();
        let slowest = self
            .records
            .iter()
            .max_by(|a, b| a.seconds.total_cmp(&b.seconds));
        if let Some(s) = slowest {
            writeln!(
                f,
                "solve time: total {total:.3} s, slowest {:.4} s (case {}, {})",
                s.seconds,
                s.index,
                s.outcome.label()
            )?;
        }
        Ok(())
    }
}

/// One line of tab-separated values for a case and its record ([`RECORD_HEADER`] names the
/// columns).
pub fn record_line(case: &Case, r: &Record) -> String {
    let mut s = String::new();
    let objective = match &r.outcome {
        Outcome::Optimal { objective, .. } | Outcome::NoAnswer { objective, .. } => *objective,
        _ => f64::NAN,
    };
    let _ = write!(
        s,
        "{}\t{}\t{}\t{}\t{}\t{:e}\t{}\t{:.12e}\t{:e}\t{}\t{}\t{}\t{:e}\t{}\t{}\t{:e}\t{:e}",
        case.index,
        case.group,
        case.grasp.model,
        case.family,
        case.grasp.contacts.len(),
        case.d,
        match case.inside {
            Some(true) => "inside",
            Some(false) => "outside",
            None => "-",
        },
        case.t_star,
        case.delta,
        case.expected.as_str(),
        r.outcome.label(),
        r.verdict.as_str(),
        objective,
        case.reference
            .map_or("-".to_string(), |p| format!("{p:.12e}")),
        r.iterations,
        r.objective_error.unwrap_or(f64::NAN),
        r.seconds,
    );
    s
}

/// The column names of [`record_line`].
pub const RECORD_HEADER: &str = "index\tgroup\tmodel\tfamily\tcontacts\td\tside\tt_star\tdelta\t\
                                 expected\toutcome\tverdict\tobjective\treference\titerations\t\
                                 objective_error\tseconds";

/// Writes `case` as a TOML spec into `dir` (created if missing), with comment lines saying
/// what it is and what the solver gave: `grasp solve <file>` replays it. Returns the path.
pub fn dump(dir: &Path, case: &Case, record: &Record) -> std::io::Result<PathBuf> {
    std::fs::create_dir_all(dir)?;
    let path = dir.join(format!(
        "case-{:05}-{}-{}.toml",
        case.index,
        case.grasp.model,
        record.verdict.as_str()
    ));
    let mut text = String::new();
    let _ = writeln!(text, "# {}", case.grasp.name);
    let _ = writeln!(
        text,
        "# {} contacts, family {}, d = {:e} {}, t* = {:.12e}",
        case.grasp.contacts.len(),
        case.family,
        case.d,
        match case.inside {
            Some(true) => "inside (t = t*(1 - d))",
            Some(false) => "outside (t = t*(1 + d))",
            None => "",
        },
        case.t_star
    );
    let _ = writeln!(
        text,
        "# expected {} (Clarabel's largest extra margin {:e}, forces {:e}); reference p* {}",
        case.expected.as_str(),
        case.delta,
        case.force,
        case.reference
            .map_or("-".to_string(), |p| format!("{p:.12e}"))
    );
    let outcome = match &record.outcome {
        Outcome::NoAnswer { message, .. } | Outcome::Error(message) => message.clone(),
        Outcome::Optimal { objective, .. } => format!("optimal, p* = {objective:.12e}"),
        other => other.label().to_string(),
    };
    let _ = writeln!(
        text,
        "# grasp_model::solve: {} after {} iterations: {outcome}",
        record.verdict.as_str(),
        record.iterations
    );
    text.push_str(
        &spec_of(&case.grasp)
            .to_toml()
            .map_err(std::io::Error::other)?,
    );
    std::fs::write(&path, text)?;
    Ok(path)
}

/// True when `rank W < 6` by `grasp_model`'s own test (for the generator's self-checks).
pub fn rank_deficient(grasp: &Grasp) -> bool {
    matches!(Reduction::new(grasp), Err(GraspError::RankDeficient { .. }))
}
