//! The grasp model of docs/theory.md §2–§3: contacts, friction models, the external wrench.
//!
//! Contact `i` has a position `p_i` (object frame, origin at the centre of mass), an inward unit
//! normal `n_i` and unit tangents `t_i1`, `t_i2` orthonormal with it. Its force `c_i` has the
//! components `[c_i1, c_i2, c_i3]` (normal, tangent 1, tangent 2) for point contacts and
//! `[c_i1, c_i2, c_i3, c_i4]` (plus the torsional moment about the normal) for soft fingers.
//! Equilibrium with the external wrench `f_ext = [force; torque]` is `W c = −f_ext` (2.1), and the
//! objective is `p = Σ_i w_i c_i1`.
//!
//! When a contact's tangents are not given they are computed by a fixed rule
//! ([`default_tangents`]): `t1` is the coordinate axis least aligned with `n` (the first such
//! axis on a tie), made orthogonal to `n` and normalised; `t2 = t1 × n`. For `n = (0, ±1, 0)`
//! this gives `t1 = (1, 0, 0)`, `t2 = (0, 0, ±1)`.

use serde::{Deserialize, Serialize};

use crate::spec::SpecError;
use crate::vec3::{cross, dot, norm, scale, sub};

/// Tolerance on `|‖n‖ − 1|`, `|‖t‖ − 1|` and on the pairwise dot products of `n, t1, t2`.
pub const UNIT_TOLERANCE: f64 = 1e-9;

/// Largest magnitude accepted for any number of a grasp (positions, wrench, `μ`, `μ_t`,
/// weights, margin). Far beyond any sensible choice of units, and far enough below `f64`'s
/// range that `W`, its SVD and the solver's products cannot overflow: at `1e300` the SVD of
/// `W` fails and at `1e20` the solver, with messages that do not point at the input.
pub const MAX_MAGNITUDE: f64 = 1e12;

/// `Err` when `v` exceeds [`MAX_MAGNITUDE`] in magnitude (NaN and infinities are left to the
/// callers' own finiteness checks).
pub(crate) fn check_magnitude(key: &str, v: f64) -> Result<(), SpecError> {
    check_magnitude_at(|| key.to_string(), v)
}

/// [`check_magnitude`] with the key built only for the error (validation runs on every
/// solve; formatting the keys of a valid grasp costs as much as a small solve).
fn check_magnitude_at(key: impl FnOnce() -> String, v: f64) -> Result<(), SpecError> {
    if v.abs() > MAX_MAGNITUDE {
        Err(SpecError::invalid(
            key(),
            format!("{v:e}"),
            format!("must be at most {MAX_MAGNITUDE:e} in magnitude (rescale the units)"),
        ))
    } else {
        Ok(())
    }
}

/// The friction model, docs/theory.md §3.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum FrictionModel {
    /// Point contact, linearised pyramid (2.3): `c1 ≥ 0`, `|c2|, |c3| ≤ μ/√2 c1`. An LP.
    PointPyramid,
    /// Point contact, exact cone (2.2): `√(c2² + c3²) ≤ μ c1`. One 3×3 LMI block.
    PointCone,
    /// Soft finger, linear model (2.4): `√(c2² + c3²) ≤ μ (c1 ± c4/μ_t)`. Two 3×3 LMI blocks.
    SoftLinear,
    /// Soft finger, elliptic model (2.5) as printed in the book, `μ` and `μ_t` unsquared:
    /// `(c2² + c3²)/μ + c4²/μ_t ≤ c1²`, `c1 ≥ 0`. One 4×4 LMI block (4.4).
    SoftElliptic,
}

impl FrictionModel {
    /// All four models, in the order of docs/theory.md §3.
    pub const ALL: [FrictionModel; 4] = [
        FrictionModel::PointPyramid,
        FrictionModel::PointCone,
        FrictionModel::SoftLinear,
        FrictionModel::SoftElliptic,
    ];

    /// Force components per contact: 3 (point) or 4 (soft finger).
    pub fn components(self) -> usize {
        if self.is_soft() { 4 } else { 3 }
    }

    /// True for the soft-finger models (they need `μ_t` and have a torsion component).
    pub fn is_soft(self) -> bool {
        matches!(
            self,
            FrictionModel::SoftLinear | FrictionModel::SoftElliptic
        )
    }

    /// True for the linear-programming model (the pyramid).
    pub fn is_lp(self) -> bool {
        self == FrictionModel::PointPyramid
    }

    /// The spec name: `point-pyramid`, `point-cone`, `soft-linear`, `soft-elliptic`.
    pub fn as_str(self) -> &'static str {
        match self {
            FrictionModel::PointPyramid => "point-pyramid",
            FrictionModel::PointCone => "point-cone",
            FrictionModel::SoftLinear => "soft-linear",
            FrictionModel::SoftElliptic => "soft-elliptic",
        }
    }
}

impl std::fmt::Display for FrictionModel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.as_str())
    }
}

/// Which way the soft-finger torsion column `[0; s n_i]` points (docs/theory.md §2).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TorsionAxis {
    /// `s = +1`: `c_i4` is a moment about the inward normal. The default.
    #[default]
    Inward,
    /// `s = −1`: a moment about the outward normal, the book's `W`.
    Outward,
}

impl TorsionAxis {
    /// The sign `s` of the torsion column.
    pub fn sign(self) -> f64 {
        match self {
            TorsionAxis::Inward => 1.0,
            TorsionAxis::Outward => -1.0,
        }
    }
}

/// How the spec's `friction` and `torsion` of a soft-elliptic contact are read (the other
/// models read them the same way under both laws).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum FrictionLaw {
    /// The thesis' (and the book's) coefficients, unsquared in (2.5): the tangential force is
    /// at most `√μ` times the normal force and the torsional moment at most `√μ_t` times it.
    /// The default, which keeps the thesis' examples exact.
    #[default]
    Thesis,
    /// Coulomb coefficients: tangential force at most `μ` times the normal force, torsional
    /// moment at most `μ_t` (a length) times it; the model's `μ`, `μ_t` are their squares.
    Coulomb,
}

impl FrictionLaw {
    /// The coefficient `μ` (or `μ_t`) of docs/theory.md §3 that a contact of `model` uses
    /// for the value `v` the spec gives.
    pub fn coefficient(self, model: FrictionModel, v: f64) -> f64 {
        match (self, model) {
            (FrictionLaw::Coulomb, FrictionModel::SoftElliptic) => v * v,
            _ => v,
        }
    }

    /// The spec name: `thesis` or `coulomb`.
    pub fn as_str(self) -> &'static str {
        match self {
            FrictionLaw::Thesis => "thesis",
            FrictionLaw::Coulomb => "coulomb",
        }
    }
}

/// A contact frame tilted from its nominal one (an uncertain normal direction): the normal
/// and tangents are `R (n, t1, t2)` with `R = R(t2, a2) R(t1, a1)`, the rotations by `a1`
/// about the nominal `t1` and then by `a2` about the nominal `t2` (radians, right-handed).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Tilt {
    /// `[a1, a2]`.
    pub angles: [f64; 2],
    /// The nominal `[n, t1, t2]`.
    pub frame: [[f64; 3]; 3],
}

/// `v` rotated by `angle` about the unit `axis` (Rodrigues).
fn rotate(v: [f64; 3], axis: [f64; 3], angle: f64) -> [f64; 3] {
    let (s, c) = angle.sin_cos();
    let kxv = cross(axis, v);
    let kv = dot(axis, v);
    std::array::from_fn(|i| v[i] * c + kxv[i] * s + axis[i] * kv * (1.0 - c))
}

impl Tilt {
    /// The tilted `[n, t1, t2]`.
    pub fn apply(&self) -> [[f64; 3]; 3] {
        let [_, t1, t2] = self.frame;
        self.frame
            .map(|v| rotate(rotate(v, t1, self.angles[0]), t2, self.angles[1]))
    }
}

/// Normals and tangents within this of unit length and orthogonality (float32 data from
/// sensors and CAD) are made orthonormal, in double precision, before the grasp is checked
/// with [`UNIT_TOLERANCE`]; larger deviations are refused.
pub const NORMALISE_TOLERANCE: f64 = 1e-6;

/// Makes the contact's frame orthonormal when it is within [`NORMALISE_TOLERANCE`] of it but
/// not within [`UNIT_TOLERANCE`]: `n` normalised, `t1` and then `t2` Gram-Schmidt
/// orthogonalised against it and normalised. A frame within [`UNIT_TOLERANCE`] is left as
/// it is (bit for bit), one beyond [`NORMALISE_TOLERANCE`] for [`Grasp::validate`] to refuse.
pub(crate) fn normalise_frame(c: &mut Contact) {
    let off = |a: [f64; 3], b: [f64; 3]| dot(a, b).abs();
    let unit_off = |a: [f64; 3]| (norm(&a) - 1.0).abs();
    let worst = unit_off(c.normal)
        .max(unit_off(c.t1))
        .max(unit_off(c.t2))
        .max(off(c.normal, c.t1))
        .max(off(c.normal, c.t2))
        .max(off(c.t1, c.t2));
    if !(worst > UNIT_TOLERANCE && worst <= NORMALISE_TOLERANCE) {
        return;
    }
    let n = scale(1.0 / norm(&c.normal), c.normal);
    let t1 = sub(c.t1, scale(dot(c.t1, n), n));
    let t1 = scale(1.0 / norm(&t1), t1);
    let t2 = sub(sub(c.t2, scale(dot(c.t2, n), n)), scale(dot(c.t2, t1), t1));
    let t2 = scale(1.0 / norm(&t2), t2);
    (c.normal, c.t1, c.t2) = (n, t1, t2);
}

/// One contact (docs/theory.md §2).
#[derive(Debug, PartialEq)]
pub struct Contact {
    /// Display name (`"contact N"` by default, 1-based).
    pub name: String,
    /// Position `p_i` in the object frame (origin at the centre of mass).
    pub position: [f64; 3],
    /// Inward unit normal `n_i`.
    pub normal: [f64; 3],
    /// First unit tangent `t_i1`.
    pub t1: [f64; 3],
    /// Second unit tangent `t_i2`.
    pub t2: [f64; 3],
    /// Tangential friction coefficient `μ_i > 0`.
    pub mu: f64,
    /// Torsional friction coefficient `μ_ti > 0` (soft models only).
    pub mu_t: Option<f64>,
    /// Objective weight `w_i ≥ 0` on the normal component.
    pub weight: f64,
    /// This contact's friction model when it differs from the grasp's ([`Grasp::model`]); see
    /// [`Grasp::contact_model`].
    pub model: Option<FrictionModel>,
    /// Upper limit on the normal force, `c_i1 ≤ max_normal` (force units), if any.
    pub max_normal: Option<f64>,
    /// Lower limit on the normal force, `c_i1 ≥ min_normal ≥ 0` (force units), if any.
    pub min_normal: Option<f64>,
    /// When the frame is tilted from a nominal one (uncertain normal directions): the
    /// nominal frame and the angles; `normal`, `t1`, `t2` are the tilted frame.
    pub tilt: Option<Tilt>,
}

/// The default tangents of a normal `n` (module documentation): `t1` = the coordinate axis
/// least aligned with `n`, orthogonalised against `n` and normalised; `t2 = t1 × n`.
/// `n` need not be exactly unit; a zero `n` gives zero tangents.
pub fn default_tangents(n: [f64; 3]) -> ([f64; 3], [f64; 3]) {
    let len = norm(&n);
    if len == 0.0 || !len.is_finite() {
        return ([0.0; 3], [0.0; 3]);
    }
    let n = scale(1.0 / len, n);
    let mut k = 0;
    for j in 1..3 {
        if n[j].abs() < n[k].abs() {
            k = j;
        }
    }
    let mut e = [0.0; 3];
    e[k] = 1.0;
    let t = sub(e, scale(dot(e, n), n));
    let t1 = scale(1.0 / norm(&t), t);
    (t1, cross(t1, n))
}

impl Contact {
    /// A contact at `position` with inward unit `normal` and friction `mu`, default tangents,
    /// no torsion coefficient, weight 1 and an empty name (the grasp builder names it).
    pub fn new(position: [f64; 3], normal: [f64; 3], mu: f64) -> Contact {
        let (t1, t2) = default_tangents(normal);
        Contact {
            name: String::new(),
            position,
            normal,
            t1,
            t2,
            mu,
            mu_t: None,
            weight: 1.0,
            model: None,
            max_normal: None,
            min_normal: None,
            tilt: None,
        }
    }

    /// Tilts the frame to `angles` from its nominal one ([`Tilt`]): the nominal frame is the
    /// current one the first time, and stays that of the first call afterwards.
    pub fn set_tilt(&mut self, angles: [f64; 2]) {
        let frame = match self.tilt {
            Some(t) => t.frame,
            None => [self.normal, self.t1, self.t2],
        };
        let tilt = Tilt { angles, frame };
        [self.normal, self.t1, self.t2] = tilt.apply();
        self.tilt = Some(tilt);
    }

    /// Sets the name.
    pub fn named(mut self, name: impl Into<String>) -> Contact {
        self.name = name.into();
        self
    }

    /// Sets the tangents (they must be orthonormal with the normal).
    pub fn with_tangents(mut self, t1: [f64; 3], t2: [f64; 3]) -> Contact {
        self.t1 = t1;
        self.t2 = t2;
        self
    }

    /// Sets the torsional friction coefficient `μ_t` (soft models).
    pub fn with_torsion(mut self, mu_t: f64) -> Contact {
        self.mu_t = Some(mu_t);
        self
    }

    /// Sets the objective weight.
    pub fn with_weight(mut self, weight: f64) -> Contact {
        self.weight = weight;
        self
    }

    /// Gives the contact a friction model of its own (a soft thumb among point fingers).
    pub fn with_model(mut self, model: FrictionModel) -> Contact {
        self.model = Some(model);
        self
    }

    /// Sets the normal-force limits `min ≤ c_i1 ≤ max` (`None`: no limit on that side).
    pub fn with_normal_limits(mut self, min: Option<f64>, max: Option<f64>) -> Contact {
        self.min_normal = min;
        self.max_normal = max;
        self
    }
}

/// A complete grasp: what the solver needs (docs/theory.md §2).
#[derive(Debug, PartialEq)]
pub struct Grasp {
    /// Display name.
    pub name: String,
    /// The hand's friction model: that of every contact without a model of its own
    /// ([`Contact::model`], [`Grasp::contact_model`]).
    pub model: FrictionModel,
    /// Direction of the torsion columns (soft models).
    pub torsion_axis: TorsionAxis,
    /// The contacts, at least one.
    pub contacts: Vec<Contact>,
    /// External wrench `f_ext = [force; torque]` on the object, about the centre of mass.
    pub wrench: [f64; 6],
    /// Margin `ε ≥ 0`: `P(c) − ε I ⪰ 0` (SDP models; 0 for the LP).
    pub margin: f64,
    /// How the contacts' `mu`, `mu_t` were given ([`FrictionLaw`]): they hold the
    /// coefficients of docs/theory.md §3 already converted; [`Grasp::set_parameter`] converts
    /// a new value the same way.
    pub friction_law: FrictionLaw,
}

// `Clone` by hand for `clone_from`, which keeps the names' and the contacts' storage (the
// derived one allocates anew): `grasp_model::solve` copies a grasp whose load it scales into
// the last copy's storage. `..*source` copies the other fields, which must be `Copy`: a new
// field that is not fails to compile here rather than being missed.
impl Clone for Contact {
    fn clone(&self) -> Self {
        Contact {
            name: self.name.clone(),
            ..*self
        }
    }

    fn clone_from(&mut self, source: &Self) {
        let name = std::mem::take(&mut self.name);
        *self = Contact { name, ..*source };
        self.name.clone_from(&source.name);
    }
}

impl Clone for Grasp {
    fn clone(&self) -> Self {
        Grasp {
            name: self.name.clone(),
            contacts: self.contacts.clone(),
            ..*self
        }
    }

    fn clone_from(&mut self, source: &Self) {
        let (name, contacts) = (
            std::mem::take(&mut self.name),
            std::mem::take(&mut self.contacts),
        );
        *self = Grasp {
            name,
            contacts,
            ..*source
        };
        self.name.clone_from(&source.name);
        // Vec::clone_from: `Contact::clone_from` on the contacts both have
        self.contacts.clone_from(&source.contacts);
    }
}

/// The label used in messages for contact `i` (0-based): `contact 2`, or `contact 2 ("thumb")`
/// when it has a name of its own.
pub(crate) fn contact_label(i: usize, name: &str) -> String {
    let default = format!("contact {}", i + 1);
    if name.is_empty() || name == default {
        default
    } else {
        format!("{default} (\"{name}\")")
    }
}

fn finite3(key: impl FnOnce() -> String, v: [f64; 3]) -> Result<(), SpecError> {
    if !v.iter().all(|x| x.is_finite()) {
        Err(SpecError::invalid(
            key(),
            format!("{v:?}"),
            "every entry must be a finite number",
        ))
    } else if v.iter().any(|x| x.abs() > MAX_MAGNITUDE) {
        Err(SpecError::invalid(
            key(),
            format!("{v:?}"),
            format!(
                "every entry must be at most {MAX_MAGNITUDE:e} in magnitude (rescale the units)"
            ),
        ))
    } else {
        Ok(())
    }
}

impl Grasp {
    /// Starts a [`GraspBuilder`] for a grasp under `model`.
    ///
    /// ```
    /// use grasp_model::{Contact, FrictionModel, Grasp};
    /// let grasp = Grasp::builder(FrictionModel::PointCone)
    ///     .force([0.0, 0.0, -1.0])
    ///     .contact(Contact::new([0.0, -0.02, 0.0], [0.0, 1.0, 0.0], 0.5))
    ///     .contact(Contact::new([0.0, 0.02, 0.0], [0.0, -1.0, 0.0], 0.5))
    ///     .build()
    ///     .unwrap();
    /// assert_eq!(grasp.contacts[1].name, "contact 2");
    /// assert_eq!(grasp.components(), 6);
    /// ```
    pub fn builder(model: FrictionModel) -> GraspBuilder {
        GraspBuilder {
            grasp: Grasp {
                name: String::new(),
                model,
                torsion_axis: TorsionAxis::default(),
                contacts: Vec::new(),
                wrench: [0.0; 6],
                margin: 0.0,
                friction_law: FrictionLaw::Thesis,
            },
        }
    }

    /// The friction model of contact `i`: its own ([`Contact::model`]) or the grasp's.
    pub fn contact_model(&self, i: usize) -> FrictionModel {
        self.contacts[i].model.unwrap_or(self.model)
    }

    /// True when every contact has one model (none overrides the grasp's with another).
    pub fn is_uniform(&self) -> bool {
        self.contacts
            .iter()
            .all(|c| c.model.is_none_or(|m| m == self.model))
    }

    /// True when the problem is a linear program: every contact is a point-pyramid contact.
    pub fn is_lp(&self) -> bool {
        (0..self.contacts.len()).all(|i| self.contact_model(i).is_lp())
    }

    /// True when some contact has a soft-finger model.
    pub fn has_soft(&self) -> bool {
        (0..self.contacts.len()).any(|i| self.contact_model(i).is_soft())
    }

    /// The most force components any contact has: 4 when some contact is a soft finger,
    /// else 3 (the columns of a table of forces).
    pub fn components_per_contact(&self) -> usize {
        if self.has_soft() { 4 } else { 3 }
    }

    /// Force components of contact `i` (3 point, 4 soft finger).
    pub fn contact_components(&self, i: usize) -> usize {
        self.contact_model(i).components()
    }

    /// Total number of force components `n` (the sum over the contacts), the columns of `W`.
    pub fn components(&self) -> usize {
        if self.is_uniform() {
            return self.model.components() * self.contacts.len();
        }
        (0..self.contacts.len())
            .map(|i| self.contact_components(i))
            .sum()
    }

    /// Index of contact `i`'s first component in the stacked force vector `c`.
    pub fn offset(&self, i: usize) -> usize {
        if self.is_uniform() {
            return i * self.model.components();
        }
        (0..i).map(|j| self.contact_components(j)).sum()
    }

    /// The range of contact `i`'s components in the stacked force vector `c`.
    pub fn range(&self, i: usize) -> std::ops::Range<usize> {
        let off = self.offset(i);
        off..off + self.contact_components(i)
    }

    /// Every contact's range in `c` ([`Grasp::range`]), in contact order.
    pub fn ranges(&self) -> Vec<std::ops::Range<usize>> {
        self.contact_ranges().collect()
    }

    /// [`Grasp::ranges`] one by one.
    pub(crate) fn contact_ranges(&self) -> impl Iterator<Item = std::ops::Range<usize>> + '_ {
        let mut off = 0;
        (0..self.contacts.len()).map(move |i| {
            let k = self.contact_components(i);
            off += k;
            off - k..off
        })
    }

    /// The objective vector `w` over `c`: `w_i` on each normal component, 0 elsewhere.
    pub fn objective_vector(&self) -> Vec<f64> {
        let mut w = vec![0.0; self.components()];
        for (contact, r) in self.contacts.iter().zip(self.contact_ranges()) {
            w[r.start] = contact.weight;
        }
        w
    }

    /// The objective `p = Σ_i w_i c_i1`.
    pub fn objective(&self, c: &[f64]) -> f64 {
        self.contacts
            .iter()
            .zip(self.contact_ranges())
            .map(|(contact, r)| contact.weight * c[r.start])
            .sum()
    }

    /// Splits a stacked force vector into per-contact forces (model order, normal first).
    pub fn split_forces(&self, c: &[f64]) -> Vec<Vec<f64>> {
        self.contact_ranges().map(|r| c[r].to_vec()).collect()
    }

    /// Checks every number against docs/theory.md §2–§3 and docs/interface.md §1: at least one contact,
    /// finite positions, unit normals, tangents orthonormal with the normal (tolerance
    /// [`UNIT_TOLERANCE`]), `μ > 0`, `μ_t > 0` present for soft models, `w ≥ 0`, a finite
    /// wrench, `ε ≥ 0` and `ε = 0` for the LP model, normal-force limits `≥ 0` with
    /// `min_normal ≤ max_normal` and `max_normal` at least the margin's least normal force
    /// ([`crate::friction::min_normal_force`]); no number above [`MAX_MAGNITUDE`] in
    /// magnitude.
    pub fn validate(&self) -> Result<(), SpecError> {
        if self.contacts.is_empty() {
            return Err(SpecError::NoContacts);
        }
        for (i, c) in self.contacts.iter().enumerate() {
            let at = || contact_label(i, &c.name);
            finite3(|| format!("{}: position", at()), c.position)?;
            finite3(|| format!("{}: normal", at()), c.normal)?;
            let nn = norm(&c.normal);
            if nn == 0.0 {
                return Err(SpecError::invalid(
                    format!("{}: normal", at()),
                    format!("{:?}", c.normal),
                    "must not be zero",
                ));
            }
            if (nn - 1.0).abs() > UNIT_TOLERANCE {
                return Err(SpecError::invalid(
                    format!("{}: normal", at()),
                    format!("{:?}", c.normal),
                    format!(
                        "must have unit length (its length is {nn:.12}; lengths within {NORMALISE_TOLERANCE:e} of 1 are normalised)"
                    ),
                ));
            }
            let key = || format!("{}: tangents", at());
            finite3(key, c.t1)?;
            finite3(key, c.t2)?;
            let value = || format!("[{:?}, {:?}]", c.t1, c.t2);
            for (label, t) in [("first", c.t1), ("second", c.t2)] {
                let len = norm(&t);
                if (len - 1.0).abs() > UNIT_TOLERANCE {
                    return Err(SpecError::invalid(
                        key(),
                        value(),
                        format!(
                            "the {label} tangent must have unit length (its length is {len:.12}; lengths within {NORMALISE_TOLERANCE:e} of 1 are normalised)"
                        ),
                    ));
                }
            }
            for (what, d) in [
                ("the first tangent and the normal", dot(c.t1, c.normal)),
                ("the second tangent and the normal", dot(c.t2, c.normal)),
                ("the two tangents", dot(c.t1, c.t2)),
            ] {
                if d.abs() > UNIT_TOLERANCE {
                    return Err(SpecError::invalid(
                        key(),
                        value(),
                        format!(
                            "{what} must be orthogonal (their dot product is {d:e}; up to {NORMALISE_TOLERANCE:e} they are orthogonalised)"
                        ),
                    ));
                }
            }
            if !(c.mu.is_finite() && c.mu > 0.0) {
                return Err(SpecError::invalid(
                    format!("{}: friction", at()),
                    c.mu,
                    "must be > 0",
                ));
            }
            check_magnitude_at(|| format!("{}: friction", at()), c.mu)?;
            let model = c.model.unwrap_or(self.model);
            match c.mu_t {
                None if model.is_soft() => {
                    return Err(SpecError::Missing {
                        key: format!("{}: torsion", at()),
                        needed: format!(
                            "the {model} model needs torsion > 0 (give it on the contact or in [defaults])"
                        ),
                    });
                }
                Some(t) if !(t.is_finite() && t > 0.0) => {
                    return Err(SpecError::invalid(
                        format!("{}: torsion", at()),
                        t,
                        "must be > 0",
                    ));
                }
                Some(t) => check_magnitude_at(|| format!("{}: torsion", at()), t)?,
                None => {}
            }
            if !(c.weight.is_finite() && c.weight >= 0.0) {
                return Err(SpecError::invalid(
                    format!("{}: weight", at()),
                    c.weight,
                    "must be a finite number >= 0",
                ));
            }
            check_magnitude_at(|| format!("{}: weight", at()), c.weight)?;
            for (key, v) in [("min_normal", c.min_normal), ("max_normal", c.max_normal)] {
                if let Some(v) = v {
                    if !(v.is_finite() && v >= 0.0) {
                        return Err(SpecError::invalid(
                            format!("{}: {key}", at()),
                            v,
                            "must be a finite number >= 0 (a force, in the units of the wrench)",
                        ));
                    }
                    check_magnitude_at(|| format!("{}: {key}", at()), v)?;
                }
            }
            if let (Some(lo), Some(hi)) = (c.min_normal, c.max_normal)
                && lo > hi
            {
                return Err(SpecError::invalid(
                    format!("{}: min_normal", at()),
                    lo,
                    format!("must be at most max_normal = {hi}"),
                ));
            }
            let apex = crate::friction::min_normal_force(model, c, self.margin);
            if let Some(hi) = c.max_normal
                && hi < apex
            {
                return Err(SpecError::invalid(
                    format!("{}: max_normal", at()),
                    hi,
                    format!(
                        "is below the least normal force {apex} that the margin eps = {} allows \
                         this contact",
                        self.margin
                    ),
                ));
            }
        }
        if self.wrench.iter().any(|v| !v.is_finite()) {
            return Err(SpecError::invalid(
                "wrench",
                format!("{:?}", self.wrench),
                "every entry must be a finite number",
            ));
        }
        if self.wrench.iter().any(|v| v.abs() > MAX_MAGNITUDE) {
            return Err(SpecError::invalid(
                "wrench",
                format!("{:?}", self.wrench),
                format!(
                    "every entry must be at most {MAX_MAGNITUDE:e} in magnitude (rescale the units)"
                ),
            ));
        }
        if !(self.margin.is_finite() && self.margin >= 0.0) {
            return Err(SpecError::invalid(
                "margin",
                self.margin,
                "must be a finite number >= 0",
            ));
        }
        check_magnitude("margin", self.margin)?;
        if self.is_lp() && self.margin != 0.0 {
            return Err(SpecError::invalid(
                "margin",
                self.margin,
                "the point-pyramid model (an LP) has no margin; use an SDP model or drop the key",
            ));
        }
        Ok(())
    }
}

/// Builds a [`Grasp`] in code, without TOML; see [`Grasp::builder`].
#[derive(Clone, Debug)]
pub struct GraspBuilder {
    grasp: Grasp,
}

impl GraspBuilder {
    /// Sets the display name.
    pub fn name(mut self, name: impl Into<String>) -> Self {
        self.grasp.name = name.into();
        self
    }

    /// Sets the torsion-axis convention (soft models).
    pub fn torsion_axis(mut self, axis: TorsionAxis) -> Self {
        self.grasp.torsion_axis = axis;
        self
    }

    /// Sets the whole external wrench `[force; torque]`.
    pub fn wrench(mut self, wrench: [f64; 6]) -> Self {
        self.grasp.wrench = wrench;
        self
    }

    /// Sets the external force (the first three wrench entries).
    pub fn force(mut self, force: [f64; 3]) -> Self {
        self.grasp.wrench[..3].copy_from_slice(&force);
        self
    }

    /// Sets the external torque (the last three wrench entries).
    pub fn torque(mut self, torque: [f64; 3]) -> Self {
        self.grasp.wrench[3..].copy_from_slice(&torque);
        self
    }

    /// Sets the margin `ε` (SDP models).
    pub fn margin(mut self, eps: f64) -> Self {
        self.grasp.margin = eps;
        self
    }

    /// Adds a contact.
    pub fn contact(mut self, contact: Contact) -> Self {
        self.grasp.contacts.push(contact);
        self
    }

    /// Adds several contacts.
    pub fn contacts(mut self, contacts: impl IntoIterator<Item = Contact>) -> Self {
        self.grasp.contacts.extend(contacts);
        self
    }

    /// Names unnamed contacts `contact N`, makes nearly orthonormal frames orthonormal
    /// ([`NORMALISE_TOLERANCE`]), then validates ([`Grasp::validate`]).
    pub fn build(mut self) -> Result<Grasp, SpecError> {
        for (i, c) in self.grasp.contacts.iter_mut().enumerate() {
            if c.name.is_empty() {
                c.name = format!("contact {}", i + 1);
            }
            normalise_frame(c);
        }
        self.grasp.validate()?;
        Ok(self.grasp)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn clone_from_copies_every_field() {
        // into a grasp with fewer, then more contacts than the source, of another model
        let a = crate::reference::example2();
        let mut b = crate::reference::example1();
        b.contacts.truncate(2);
        b.contacts[0].name = "a long name that is not the source's".into();
        b.clone_from(&a);
        assert_eq!(b, a);
        let mut c = crate::reference::example2();
        c.contacts.extend(a.contacts.clone());
        c.clone_from(&crate::reference::example1());
        assert_eq!(c, crate::reference::example1());
        assert_eq!(a.clone(), a);
    }

    #[test]
    fn default_tangents_are_orthonormal_and_match_example_1() {
        // docs/theory.md §2, §9: n = (0, 1, 0) has t1 = (1, 0, 0), t2 = (0, 0, 1).
        assert_eq!(
            default_tangents([0.0, 1.0, 0.0]),
            ([1.0, 0.0, 0.0], [0.0, 0.0, 1.0])
        );
        let s = 1.0 / 3f64.sqrt();
        for n in [
            [0.0, 0.0, 1.0],
            [s, -s, s],
            [0.6, 0.8, 0.0],
            [-1.0, 0.0, 0.0],
        ] {
            let (t1, t2) = default_tangents(n);
            assert!((norm(&t1) - 1.0).abs() < 1e-15 && (norm(&t2) - 1.0).abs() < 1e-15);
            assert!(
                dot(t1, n).abs() < 1e-15 && dot(t2, n).abs() < 1e-15 && dot(t1, t2).abs() < 1e-15
            );
        }
    }

    #[test]
    fn builder_rejects_bad_numbers() {
        let base = || Grasp::builder(FrictionModel::SoftElliptic).force([0.0, 0.0, -1.0]);
        let err = base()
            .contact(Contact::new([0.0; 3], [0.0, 1.0, 0.0], -0.4))
            .build()
            .unwrap_err();
        assert_eq!(err.to_string(), "contact 1: friction = -0.4: must be > 0");
        let err = base()
            .contact(Contact::new([0.0; 3], [0.0, 1.0, 0.0], 0.4))
            .build()
            .unwrap_err();
        assert!(
            err.to_string().starts_with("contact 1: torsion is missing"),
            "{err}"
        );
        let err = base()
            .contact(Contact::new([0.0; 3], [0.0, 2.0, 0.0], 0.4).with_torsion(0.3))
            .build()
            .unwrap_err();
        assert!(err.to_string().contains("unit length"), "{err}");
        let err = Grasp::builder(FrictionModel::PointPyramid)
            .margin(0.05)
            .contact(Contact::new([0.0; 3], [0.0, 1.0, 0.0], 0.4))
            .build()
            .unwrap_err();
        assert!(err.to_string().starts_with("margin = 0.05"), "{err}");
        assert!(matches!(
            Grasp::builder(FrictionModel::PointCone).build(),
            Err(SpecError::NoContacts)
        ));
    }
}
