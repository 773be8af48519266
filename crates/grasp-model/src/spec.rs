//! The TOML grasp spec of docs/interface.md §1: serde types, parsing and validation.
//!
//! The spec describes the data of docs/theory.md §2–§3 (contacts `p_i, n_i, t_i1, t_i2, μ_i, μ_ti, w_i`,
//! the wrench `f_ext`, the margin `ε`) and the uncertain parameters of §8 (intervals
//! `[lo, hi]`). Unknown keys and wrong types are rejected by the TOML parser, whose message keeps
//! the line and column; every other rule of docs/interface.md's bad-input list is checked by
//! [`Spec::validate`], whose messages name the key path, the value and what is allowed, e.g.
//! `contact 2: friction = -0.4: must be > 0`.

use std::fmt;

use serde::{Deserialize, Serialize};

use crate::model::{
    Contact, FrictionLaw, FrictionModel, Grasp, MAX_MAGNITUDE, TorsionAxis, check_magnitude,
    contact_label, normalise_frame,
};
use crate::vec3::{dot, norm, sub};

/// At most this many `[[uncertain]]` entries (`2^20` vertices) are accepted.
pub const MAX_UNCERTAIN_PARAMETERS: usize = 20;

/// At most this many `[[contact]]` tables are accepted in a spec. `grasp check` on 1000
/// contacts takes about 9 s and 0.7 GB (the SVD's `V` and the full-space problem grow with
/// the square of the number of force components), so a 2 MB spec of 10000 contacts would run
/// out of memory instead of failing with a message. Grasps built in code are not limited.
pub const MAX_CONTACTS: usize = 1000;

/// What was wrong with a spec.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SpecError {
    /// The TOML did not parse or did not fit the schema (unknown key, wrong type, missing
    /// field). The message starts `TOML parse error at line L, column C`; prefix the file name.
    #[error(transparent)]
    Toml(#[from] toml::de::Error),
    /// A value outside what is allowed: `{key} = {value}: {allowed}`.
    #[error("{key} = {value}: {allowed}")]
    Invalid {
        /// Key path, e.g. `contact 2: friction`.
        key: String,
        /// The offending value as written.
        value: String,
        /// What is allowed.
        allowed: String,
    },
    /// A required value is absent.
    #[error("{key} is missing: {needed}")]
    Missing {
        /// Key path.
        key: String,
        /// Why it is needed and where to give it.
        needed: String,
    },
    /// The spec has no `[[contact]]`.
    #[error("no contacts: give at least one [[contact]] table")]
    NoContacts,
    /// A parameter name that does not follow docs/interface.md's grammar or names nothing.
    #[error("unknown parameter \"{name}\": {reason}")]
    UnknownParameter {
        /// The name given.
        name: String,
        /// What is wrong with it.
        reason: String,
    },
    /// More `[[uncertain]]` entries than [`MAX_UNCERTAIN_PARAMETERS`].
    #[error(
        "{count} [[uncertain]] parameters would give 2^{count} vertices; at most {max} parameters are allowed"
    )]
    TooManyVertices {
        /// Entries given.
        count: usize,
        /// The limit.
        max: usize,
    },
}

impl SpecError {
    /// An [`SpecError::Invalid`] from its parts.
    pub fn invalid(
        key: impl Into<String>,
        value: impl fmt::Display,
        allowed: impl Into<String>,
    ) -> SpecError {
        SpecError::Invalid {
            key: key.into(),
            value: value.to_string(),
            allowed: allowed.into(),
        }
    }
}

/// A grasp spec as written in TOML (docs/interface.md §1). Serialises back to the same TOML.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Spec {
    /// Optional display name.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Friction model.
    pub model: FrictionModel,
    /// Optional margin `ε ≥ 0` (SDP models; `0` is accepted for the LP).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub margin: Option<f64>,
    /// Torsion-axis convention (soft models), default inward.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torsion_axis: Option<TorsionAxis>,
    /// How `friction` and `torsion` of soft-elliptic contacts are read, default the thesis'.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub friction_law: Option<FrictionLaw>,
    /// The external wrench.
    pub wrench: WrenchSpec,
    /// Defaults for all contacts.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub defaults: Option<DefaultsSpec>,
    /// The `[[contact]]` tables.
    #[serde(rename = "contact", default)]
    pub contacts: Vec<ContactSpec>,
    /// The `[[uncertain]]` tables.
    #[serde(rename = "uncertain", default, skip_serializing_if = "Vec::is_empty")]
    pub uncertain: Vec<UncertainSpec>,
}

/// `[wrench]`: external force and torque (each defaults to zero).
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WrenchSpec {
    /// Force on the object, object frame.
    #[serde(default, deserialize_with = "exact::vec3")]
    pub force: [f64; 3],
    /// Torque about the centre of mass, object frame.
    #[serde(default, deserialize_with = "exact::vec3")]
    pub torque: [f64; 3],
}

/// `[defaults]`: values used by contacts that do not give their own.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DefaultsSpec {
    /// Default `μ`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub friction: Option<f64>,
    /// Default `μ_t`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torsion: Option<f64>,
    /// Default weight.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub weight: Option<f64>,
    /// Default upper limit on the normal force.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_normal: Option<f64>,
    /// Default lower limit on the normal force.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_normal: Option<f64>,
}

/// One `[[contact]]` table.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ContactSpec {
    /// Optional name, default `contact N`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<String>,
    /// Position in the object frame.
    #[serde(deserialize_with = "exact::vec3")]
    pub position: [f64; 3],
    /// Inward unit normal.
    #[serde(deserialize_with = "exact::vec3")]
    pub normal: [f64; 3],
    /// Optional tangents `[t1, t2]`, orthonormal with the normal.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "exact::tangents"
    )]
    pub tangents: Option<[[f64; 3]; 2]>,
    /// `μ > 0` (or from `[defaults]`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub friction: Option<f64>,
    /// `μ_t > 0`, soft models (or from `[defaults]`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torsion: Option<f64>,
    /// Objective weight `≥ 0` (or from `[defaults]`, else 1).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub weight: Option<f64>,
    /// This contact's friction model, overriding the top-level `model`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub model: Option<FrictionModel>,
    /// Upper limit on the normal force `c_i1` (or from `[defaults]`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_normal: Option<f64>,
    /// Lower limit on the normal force `c_i1` (or from `[defaults]`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub min_normal: Option<f64>,
    /// Tilt `[a1, a2]` of the normal and tangents from the given ones, radians: `a1` about
    /// `t1`, then `a2` about `t2` ([`crate::model::Tilt`]). What `[[uncertain]]`
    /// `contact.N.normal` varies.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "exact::tilt"
    )]
    pub tilt: Option<[f64; 2]>,
}

/// One `[[uncertain]]` table: a parameter and exactly one interval form.
#[derive(Clone, Debug, Default, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct UncertainSpec {
    /// Parameter name ([`Parameter`]).
    pub parameter: String,
    /// `s ≥ 0`: the interval `[v − |v| s, v + |v| s]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub relative: Option<f64>,
    /// `d ≥ 0`: the interval `[v − d, v + d]`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub absolute: Option<f64>,
    /// `[lo, hi]`, `lo ≤ hi`.
    #[serde(
        default,
        skip_serializing_if = "Option::is_none",
        deserialize_with = "exact::interval"
    )]
    pub interval: Option<[f64; 2]>,
}

impl UncertainSpec {
    /// How the interval is given, as reports say it: `relative 0.1`, `absolute 0.01`,
    /// `interval [lo, hi]` (empty when no form is given).
    pub fn given_as(&self) -> String {
        if let Some(s) = self.relative {
            format!("relative {s}")
        } else if let Some(d) = self.absolute {
            format!("absolute {d}")
        } else if let Some([lo, hi]) = self.interval {
            format!("interval [{lo}, {hi}]")
        } else {
            String::new()
        }
    }
}

/// Arrays of an exact length. serde reads `[f64; 3]` as "the first three entries" and the TOML
/// deserializer does not object to more, so `position = [1, 2, 3, 4]` would be cut to three
/// without a word; these read the whole list and insist on its length (the error carries the
/// value's line and column like any other TOML error).
mod exact {
    use serde::de::{Deserialize, Deserializer, Error};

    fn array<E: Error, T, const N: usize>(v: Vec<T>) -> Result<[T; N], E> {
        let len = v.len();
        v.try_into()
            .map_err(|_| E::invalid_length(len, &format!("an array of length {N}").as_str()))
    }

    pub(super) fn vec3<'de, D: Deserializer<'de>>(d: D) -> Result<[f64; 3], D::Error> {
        array(Vec::<f64>::deserialize(d)?)
    }

    pub(super) fn interval<'de, D: Deserializer<'de>>(d: D) -> Result<Option<[f64; 2]>, D::Error> {
        Option::<Vec<f64>>::deserialize(d)?.map(array).transpose()
    }

    pub(super) fn tilt<'de, D: Deserializer<'de>>(d: D) -> Result<Option<[f64; 2]>, D::Error> {
        interval(d)
    }

    pub(super) fn tangents<'de, D: Deserializer<'de>>(
        d: D,
    ) -> Result<Option<[[f64; 3]; 2]>, D::Error> {
        let Some(rows) = Option::<Vec<Vec<f64>>>::deserialize(d)? else {
            return Ok(None);
        };
        let rows = rows
            .into_iter()
            .map(array)
            .collect::<Result<Vec<[f64; 3]>, D::Error>>()?;
        array(rows).map(Some)
    }
}

/// One scalar of the spec that `[[uncertain]]` can vary (docs/interface.md §1's grammar). Contact
/// indices here are 0-based; names are 1-based.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Parameter {
    /// `contact.N.position.{x,y,z}`.
    Position {
        /// 0-based contact index.
        contact: usize,
        /// 0, 1, 2 for x, y, z.
        axis: usize,
    },
    /// `contact.N.friction`.
    Friction {
        /// 0-based contact index.
        contact: usize,
    },
    /// `contact.N.torsion`.
    Torsion {
        /// 0-based contact index.
        contact: usize,
    },
    /// `contact.N.weight`.
    Weight {
        /// 0-based contact index.
        contact: usize,
    },
    /// `contact.N.max_normal`.
    MaxNormal {
        /// 0-based contact index.
        contact: usize,
    },
    /// `contact.N.min_normal`.
    MinNormal {
        /// 0-based contact index.
        contact: usize,
    },
    /// `contact.N.normal.t1` or `.t2`: the tilt angle (radians) of the normal and tangents
    /// about the nominal tangent `t1` (`about = 0`) or `t2` (`about = 1`). `[[uncertain]]`
    /// `contact.N.normal` is both.
    Tilt {
        /// 0-based contact index.
        contact: usize,
        /// 0 for `t1`, 1 for `t2`.
        about: usize,
    },
    /// `wrench.force.{x,y,z}`.
    Force {
        /// 0, 1, 2 for x, y, z.
        axis: usize,
    },
    /// `wrench.torque.{x,y,z}`.
    Torque {
        /// 0, 1, 2 for x, y, z.
        axis: usize,
    },
}

const GRAMMAR: &str = "expected contact.N.position.{x,y,z}, contact.N.friction, contact.N.torsion, \
                       contact.N.weight, contact.N.max_normal, contact.N.min_normal, \
                       contact.N.normal.{t1,t2}, wrench.force.{x,y,z} or wrench.torque.{x,y,z} \
                       (and contact.N.normal for both tilts in [[uncertain]])";

/// The largest tilt of a normal accepted, in radians (a tilt of `π/2` turns the normal into
/// a tangent).
pub const MAX_TILT: f64 = 1.0;

fn axis_of(s: &str) -> Option<usize> {
    match s {
        "x" => Some(0),
        "y" => Some(1),
        "z" => Some(2),
        _ => None,
    }
}

impl Parameter {
    /// Parses a parameter name for a spec with `contacts` contacts.
    pub fn parse(name: &str, contacts: usize) -> Result<Parameter, SpecError> {
        let unknown = |reason: String| SpecError::UnknownParameter {
            name: name.to_string(),
            reason,
        };
        let parts: Vec<&str> = name.split('.').collect();
        match parts.as_slice() {
            ["wrench", kind @ ("force" | "torque"), a] => {
                let axis = axis_of(a)
                    .ok_or_else(|| unknown(format!("the axis must be x, y or z, not \"{a}\"")))?;
                Ok(if *kind == "force" {
                    Parameter::Force { axis }
                } else {
                    Parameter::Torque { axis }
                })
            }
            ["contact", n, rest @ ..] => {
                let index: usize = n
                    .parse()
                    .map_err(|_| unknown(format!("\"{n}\" is not a contact number (1-based)")))?;
                if index == 0 || index > contacts {
                    return Err(unknown(format!(
                        "contact {index} does not exist: the spec has {contacts} contacts, numbered from 1"
                    )));
                }
                let contact = index - 1;
                match rest {
                    ["position", a] => {
                        let axis = axis_of(a).ok_or_else(|| {
                            unknown(format!("the axis must be x, y or z, not \"{a}\""))
                        })?;
                        Ok(Parameter::Position { contact, axis })
                    }
                    ["friction"] => Ok(Parameter::Friction { contact }),
                    ["torsion"] => Ok(Parameter::Torsion { contact }),
                    ["weight"] => Ok(Parameter::Weight { contact }),
                    ["max_normal"] => Ok(Parameter::MaxNormal { contact }),
                    ["min_normal"] => Ok(Parameter::MinNormal { contact }),
                    ["normal", "t1"] => Ok(Parameter::Tilt { contact, about: 0 }),
                    ["normal", "t2"] => Ok(Parameter::Tilt { contact, about: 1 }),
                    _ => Err(unknown(GRAMMAR.to_string())),
                }
            }
            _ => Err(unknown(GRAMMAR.to_string())),
        }
    }
}

impl fmt::Display for Parameter {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        const AXES: [&str; 3] = ["x", "y", "z"];
        match *self {
            Parameter::Position { contact, axis } => {
                write!(f, "contact.{}.position.{}", contact + 1, AXES[axis])
            }
            Parameter::Friction { contact } => write!(f, "contact.{}.friction", contact + 1),
            Parameter::Torsion { contact } => write!(f, "contact.{}.torsion", contact + 1),
            Parameter::Weight { contact } => write!(f, "contact.{}.weight", contact + 1),
            Parameter::MaxNormal { contact } => write!(f, "contact.{}.max_normal", contact + 1),
            Parameter::MinNormal { contact } => write!(f, "contact.{}.min_normal", contact + 1),
            Parameter::Tilt { contact, about } => {
                write!(f, "contact.{}.normal.t{}", contact + 1, about + 1)
            }
            Parameter::Force { axis } => write!(f, "wrench.force.{}", AXES[axis]),
            Parameter::Torque { axis } => write!(f, "wrench.torque.{}", AXES[axis]),
        }
    }
}

impl Parameter {
    /// Whether `value` is allowed for this parameter: finite, at most [`MAX_MAGNITUDE`] in
    /// magnitude, `μ, μ_t > 0`, weight `≥ 0`. The key is formatted only for the error (this
    /// runs at every vertex of a sweep).
    pub fn check_value(self, value: f64) -> Result<(), SpecError> {
        let allowed = value.is_finite()
            && value.abs() <= MAX_MAGNITUDE
            && match self {
                Parameter::Friction { .. } | Parameter::Torsion { .. } => value > 0.0,
                Parameter::Weight { .. }
                | Parameter::MaxNormal { .. }
                | Parameter::MinNormal { .. } => value >= 0.0,
                Parameter::Tilt { .. } => value.abs() <= MAX_TILT,
                _ => true,
            };
        if allowed {
            return Ok(());
        }
        let key = self.to_string();
        if !value.is_finite() {
            return Err(SpecError::invalid(key, value, "must be a finite number"));
        }
        check_magnitude(&key, value)?;
        match self {
            Parameter::Friction { .. } | Parameter::Torsion { .. } => {
                check_positive(&key, Some(value))
            }
            Parameter::Weight { .. }
            | Parameter::MaxNormal { .. }
            | Parameter::MinNormal { .. } => check_weight(&key, Some(value)),
            Parameter::Tilt { .. } => Err(SpecError::invalid(
                key,
                value,
                format!("a tilt must be at most {MAX_TILT} rad in magnitude"),
            )),
            _ => Ok(()),
        }
    }
}

impl Grasp {
    /// Sets one parameter on the grasp itself, with the checks of [`Spec::set`]: what
    /// [`Spec::set`] followed by [`Grasp::from_spec`] gives, without validating and building
    /// the whole spec again (a sweep moves its nominal grasp to every vertex this way).
    pub fn set_parameter(&mut self, p: Parameter, value: f64) -> Result<(), SpecError> {
        if let Parameter::Torsion { contact } = p
            && !self.contact_model(contact).is_soft()
        {
            return Err(SpecError::UnknownParameter {
                name: p.to_string(),
                reason: format!("the {} model has no torsion", self.contact_model(contact)),
            });
        }
        p.check_value(value)?;
        let law = self.friction_law;
        let model = |i: usize| self.contact_model(i);
        match p {
            Parameter::Friction { contact } => {
                let mu = law.coefficient(model(contact), value);
                self.contacts[contact].mu = mu;
            }
            Parameter::Torsion { contact } => {
                let mu_t = law.coefficient(model(contact), value);
                self.contacts[contact].mu_t = Some(mu_t);
            }
            Parameter::Position { contact, axis } => self.contacts[contact].position[axis] = value,
            Parameter::Weight { contact } => self.contacts[contact].weight = value,
            Parameter::MaxNormal { contact } => self.contacts[contact].max_normal = Some(value),
            Parameter::MinNormal { contact } => self.contacts[contact].min_normal = Some(value),
            Parameter::Tilt { contact, about } => {
                let c = &mut self.contacts[contact];
                let mut angles = c.tilt.map_or([0.0; 2], |t| t.angles);
                angles[about] = value;
                c.set_tilt(angles);
            }
            Parameter::Force { axis } => self.wrench[axis] = value,
            Parameter::Torque { axis } => self.wrench[3 + axis] = value,
        }
        Ok(())
    }
}

/// An `[[uncertain]]` entry resolved to its interval (an entry `contact.N.normal` gives two,
/// its tilts about `t1` and `t2`).
#[derive(Clone, Debug, PartialEq)]
pub struct UncertainParameter {
    /// The 0-based index of the `[[uncertain]]` entry it comes from.
    pub entry: usize,
    /// Which scalar.
    pub parameter: Parameter,
    /// Lower end of the interval.
    pub lower: f64,
    /// Upper end of the interval.
    pub upper: f64,
}

/// Parses and validates a spec (`toml` text): [`Spec::validate`] runs before it is returned.
///
/// ```
/// let spec = grasp_model::parse_spec(r#"
///     model = "point-cone"
///     [wrench]
///     force = [0.0, 0.0, -1.0]
///     [[contact]]
///     position = [0.0, -0.02, 0.0]
///     normal = [0.0, 1.0, 0.0]
///     friction = 0.5
/// "#).unwrap();
/// assert_eq!(spec.contacts.len(), 1);
/// let err = grasp_model::parse_spec("model = \"point-cone\"\nfriction = 1\n").unwrap_err();
/// assert!(err.to_string().contains("line 2"));
/// ```
pub fn parse_spec(text: &str) -> Result<Spec, SpecError> {
    let spec: Spec = toml::from_str(text)?;
    spec.validate()?;
    Ok(spec)
}

fn check_positive(key: &str, v: Option<f64>) -> Result<(), SpecError> {
    match v {
        Some(v) if !(v.is_finite() && v > 0.0) => Err(SpecError::invalid(key, v, "must be > 0")),
        Some(v) => check_magnitude(key, v),
        None => Ok(()),
    }
}

fn check_weight(key: &str, v: Option<f64>) -> Result<(), SpecError> {
    match v {
        Some(v) if !(v.is_finite() && v >= 0.0) => {
            Err(SpecError::invalid(key, v, "must be a finite number >= 0"))
        }
        Some(v) => check_magnitude(key, v),
        None => Ok(()),
    }
}

impl Spec {
    /// Serialises back to TOML (parsing the result gives an equal `Spec`).
    pub fn to_toml(&self) -> Result<String, toml::ser::Error> {
        toml::to_string(self)
    }

    /// Checks every rule of docs/interface.md's bad-input list that the TOML schema does not
    /// already enforce (see [`Grasp::validate`] for the numeric rules, plus `[defaults]`
    /// values, the `[[uncertain]]` entries, the vertex limit and [`MAX_CONTACTS`]).
    pub fn validate(&self) -> Result<(), SpecError> {
        if self.contacts.len() > MAX_CONTACTS {
            return Err(SpecError::invalid(
                "contacts",
                self.contacts.len(),
                format!("at most {MAX_CONTACTS} [[contact]] tables are allowed"),
            ));
        }
        if let Some(d) = &self.defaults {
            check_positive("defaults: friction", d.friction)?;
            check_positive("defaults: torsion", d.torsion)?;
            check_weight("defaults: weight", d.weight)?;
            check_weight("defaults: max_normal", d.max_normal)?;
            check_weight("defaults: min_normal", d.min_normal)?;
        }
        if let Some(eps) = self.margin
            && !(eps.is_finite() && eps >= 0.0)
        {
            return Err(SpecError::invalid(
                "margin",
                eps,
                "must be a finite number >= 0",
            ));
        }
        for (i, c) in self.contacts.iter().enumerate() {
            let at = contact_label(i, c.name.as_deref().unwrap_or(""));
            check_positive(&format!("{at}: friction"), c.friction)?;
            check_positive(&format!("{at}: torsion"), c.torsion)?;
            check_weight(&format!("{at}: weight"), c.weight)?;
            if let Some(t) = c.tilt {
                for (k, a) in t.into_iter().enumerate() {
                    Parameter::Tilt {
                        contact: i,
                        about: k,
                    }
                    .check_value(a)
                    .map_err(|_| {
                        SpecError::invalid(
                            format!("{at}: tilt"),
                            format!("{t:?}"),
                            format!(
                                "each angle must be finite and at most {MAX_TILT} rad in magnitude"
                            ),
                        )
                    })?;
                }
            }
        }
        self.build_grasp()?.validate()?;
        self.uncertain_parameters()?;
        Ok(())
    }

    /// The grasp the spec describes, defaults resolved and tangents filled in, unvalidated.
    pub(crate) fn build_grasp(&self) -> Result<Grasp, SpecError> {
        if self.contacts.is_empty() {
            return Err(SpecError::NoContacts);
        }
        let defaults = self.defaults.clone().unwrap_or_default();
        let mut contacts = Vec::with_capacity(self.contacts.len());
        for (i, c) in self.contacts.iter().enumerate() {
            let name = c
                .name
                .clone()
                .unwrap_or_else(|| format!("contact {}", i + 1));
            let mu = c
                .friction
                .or(defaults.friction)
                .ok_or_else(|| SpecError::Missing {
                    key: format!("{}: friction", contact_label(i, &name)),
                    needed: "give friction > 0 on the contact or in [defaults]".to_string(),
                })?;
            let law = self.friction_law.unwrap_or_default();
            let model = c.model.unwrap_or(self.model);
            let mut contact =
                Contact::new(c.position, c.normal, law.coefficient(model, mu)).named(name);
            if let Some([t1, t2]) = c.tangents {
                contact = contact.with_tangents(t1, t2);
            }
            normalise_frame(&mut contact);
            if let Some(angles) = c.tilt {
                contact.set_tilt(angles);
            }
            contact.mu_t = c
                .torsion
                .or(defaults.torsion)
                .map(|t| law.coefficient(model, t));
            contact.weight = c.weight.or(defaults.weight).unwrap_or(1.0);
            contact.model = c.model;
            contact.max_normal = c.max_normal.or(defaults.max_normal);
            contact.min_normal = c.min_normal.or(defaults.min_normal);
            contacts.push(contact);
        }
        let f = self.wrench.force;
        let t = self.wrench.torque;
        Ok(Grasp {
            name: self.name.clone().unwrap_or_default(),
            model: self.model,
            torsion_axis: self.torsion_axis.unwrap_or_default(),
            contacts,
            wrench: [f[0], f[1], f[2], t[0], t[1], t[2]],
            margin: self.margin.unwrap_or(0.0),
            friction_law: self.friction_law.unwrap_or_default(),
        })
    }

    /// The value of one parameter (defaults resolved).
    pub fn get(&self, p: Parameter) -> Result<f64, SpecError> {
        let defaults = self.defaults.clone().unwrap_or_default();
        let missing = |what: &str| SpecError::Missing {
            key: format!("{p}"),
            needed: format!(
                "the spec gives no {what} for this contact (neither on it nor in [defaults])"
            ),
        };
        match p {
            Parameter::Position { contact, axis } => Ok(self.contacts[contact].position[axis]),
            Parameter::Friction { contact } => self.contacts[contact]
                .friction
                .or(defaults.friction)
                .ok_or_else(|| missing("friction")),
            Parameter::Torsion { contact } => {
                let model = self.contacts[contact].model.unwrap_or(self.model);
                if !model.is_soft() {
                    return Err(SpecError::UnknownParameter {
                        name: p.to_string(),
                        reason: format!("the {model} model has no torsion"),
                    });
                }
                self.contacts[contact]
                    .torsion
                    .or(defaults.torsion)
                    .ok_or_else(|| missing("torsion"))
            }
            Parameter::Weight { contact } => Ok(self.contacts[contact]
                .weight
                .or(defaults.weight)
                .unwrap_or(1.0)),
            Parameter::MaxNormal { contact } => self.contacts[contact]
                .max_normal
                .or(defaults.max_normal)
                .ok_or_else(|| missing("max_normal")),
            Parameter::MinNormal { contact } => self.contacts[contact]
                .min_normal
                .or(defaults.min_normal)
                .ok_or_else(|| missing("min_normal")),
            Parameter::Tilt { contact, about } => {
                Ok(self.contacts[contact].tilt.map_or(0.0, |t| t[about]))
            }
            Parameter::Force { axis } => Ok(self.wrench.force[axis]),
            Parameter::Torque { axis } => Ok(self.wrench.torque[axis]),
        }
    }

    /// Sets one parameter on the spec (a contact's own value overrides `[defaults]`). The
    /// value must be allowed for that parameter (finite, at most [`MAX_MAGNITUDE`] in magnitude;
    /// `μ, μ_t > 0`; weight `≥ 0`).
    pub fn set(&mut self, p: Parameter, value: f64) -> Result<(), SpecError> {
        if let Parameter::Torsion { .. } = p {
            self.get(p)?; // the model must have torsion
        }
        p.check_value(value)?;
        match p {
            Parameter::Position { contact, axis } => self.contacts[contact].position[axis] = value,
            Parameter::Friction { contact } => self.contacts[contact].friction = Some(value),
            Parameter::Torsion { contact } => self.contacts[contact].torsion = Some(value),
            Parameter::Weight { contact } => self.contacts[contact].weight = Some(value),
            Parameter::MaxNormal { contact } => self.contacts[contact].max_normal = Some(value),
            Parameter::MinNormal { contact } => self.contacts[contact].min_normal = Some(value),
            Parameter::Tilt { contact, about } => {
                self.contacts[contact].tilt.get_or_insert([0.0; 2])[about] = value
            }
            Parameter::Force { axis } => self.wrench.force[axis] = value,
            Parameter::Torque { axis } => self.wrench.torque[axis] = value,
        }
        Ok(())
    }

    /// The value of the parameter named `name` (docs/interface.md §1's grammar).
    pub fn get_parameter(&self, name: &str) -> Result<f64, SpecError> {
        self.get(Parameter::parse(name, self.contacts.len())?)
    }

    /// Sets the parameter named `name`, e.g. to move the spec to a vertex of the box.
    pub fn set_parameter(&mut self, name: &str, value: f64) -> Result<(), SpecError> {
        self.set(Parameter::parse(name, self.contacts.len())?, value)
    }

    /// The `[[uncertain]]` entries resolved to intervals, validated: a known parameter, used
    /// once, exactly one interval form, `relative, absolute ≥ 0`, `lo ≤ hi`, both ends allowed
    /// values of the parameter (within [`MAX_MAGNITUDE`]), at most
    /// [`MAX_UNCERTAIN_PARAMETERS`] entries.
    pub fn uncertain_parameters(&self) -> Result<Vec<UncertainParameter>, SpecError> {
        if self.uncertain.len() > MAX_UNCERTAIN_PARAMETERS {
            return Err(SpecError::TooManyVertices {
                count: self.uncertain.len(),
                max: MAX_UNCERTAIN_PARAMETERS,
            });
        }
        let mut out: Vec<UncertainParameter> = Vec::with_capacity(self.uncertain.len());
        for (k, u) in self.uncertain.iter().enumerate() {
            // `contact.N.normal`: both tilts, `.t1` and `.t2`, with the same interval.
            let names: Vec<String> = match u.parameter.split('.').collect::<Vec<_>>()[..] {
                ["contact", n, "normal"] => vec![
                    format!("contact.{n}.normal.t1"),
                    format!("contact.{n}.normal.t2"),
                ],
                _ => vec![u.parameter.clone()],
            };
            for name in &names {
                self.uncertain_entry(k, u, name, &mut out)?;
            }
        }
        if out.len() > MAX_UNCERTAIN_PARAMETERS {
            return Err(SpecError::TooManyVertices {
                count: out.len(),
                max: MAX_UNCERTAIN_PARAMETERS,
            });
        }
        Ok(out)
    }

    /// One scalar parameter `name` of the `[[uncertain]]` entry `u` (labelled `at`), resolved
    /// and checked, appended to `out`.
    fn uncertain_entry(
        &self,
        entry: usize,
        u: &UncertainSpec,
        name: &str,
        out: &mut Vec<UncertainParameter>,
    ) -> Result<(), SpecError> {
        let at = format!("uncertain {}", entry + 1);
        {
            let parameter = Parameter::parse(name, self.contacts.len()).map_err(|e| match e {
                SpecError::UnknownParameter { reason, .. } => SpecError::invalid(
                    format!("{at}: parameter"),
                    format!("\"{}\"", u.parameter),
                    reason,
                ),
                other => other,
            })?;
            if let Some(j) = out.iter().position(|o| o.parameter == parameter) {
                return Err(SpecError::invalid(
                    format!("{at}: parameter"),
                    format!("\"{}\"", u.parameter),
                    format!("already made uncertain by uncertain {}", out[j].entry + 1),
                ));
            }
            let v = self.get(parameter).map_err(|e| match e {
                SpecError::UnknownParameter { reason, .. } => SpecError::invalid(
                    format!("{at}: parameter"),
                    format!("\"{}\"", u.parameter),
                    reason,
                ),
                other => other,
            })?;
            let forms = [
                u.relative.is_some(),
                u.absolute.is_some(),
                u.interval.is_some(),
            ];
            let count = forms.iter().filter(|&&b| b).count();
            if count != 1 {
                return Err(SpecError::invalid(
                    at,
                    format!("{count} interval forms"),
                    "give exactly one of relative, absolute or interval",
                ));
            }
            let (lower, upper) = if let Some(s) = u.relative {
                if !(s.is_finite() && s >= 0.0) {
                    return Err(SpecError::invalid(
                        format!("{at}: relative"),
                        s,
                        "must be a finite number >= 0",
                    ));
                }
                if v == 0.0 && s > 0.0 {
                    return Err(SpecError::invalid(
                        format!("{at}: relative"),
                        s,
                        format!(
                            "{parameter} is 0, and an interval relative to 0 is the single point 0: \
                             give absolute = d or interval = [lo, hi]"
                        ),
                    ));
                }
                (v - v.abs() * s, v + v.abs() * s)
            } else if let Some(d) = u.absolute {
                if !(d.is_finite() && d >= 0.0) {
                    return Err(SpecError::invalid(
                        format!("{at}: absolute"),
                        d,
                        "must be a finite number >= 0",
                    ));
                }
                (v - d, v + d)
            } else {
                let [lo, hi] = u.interval.unwrap_or_default();
                if !(lo.is_finite() && hi.is_finite()) {
                    return Err(SpecError::invalid(
                        format!("{at}: interval"),
                        format!("[{lo}, {hi}]"),
                        "must be finite",
                    ));
                }
                if lo > hi {
                    return Err(SpecError::invalid(
                        format!("{at}: interval"),
                        format!("[{lo}, {hi}]"),
                        "needs lo <= hi",
                    ));
                }
                (lo, hi)
            };
            let allowed = match parameter {
                Parameter::Friction { .. } | Parameter::Torsion { .. } => lower > 0.0,
                Parameter::Weight { .. }
                | Parameter::MaxNormal { .. }
                | Parameter::MinNormal { .. } => lower >= 0.0,
                Parameter::Tilt { .. } => lower >= -MAX_TILT && upper <= MAX_TILT,
                _ => true,
            };
            if !allowed {
                return Err(SpecError::invalid(
                    at,
                    format!("[{lower}, {upper}] for {parameter}"),
                    format!(
                        "the whole interval must be allowed values (friction and torsion > 0, \
                         weight and normal-force limits >= 0, tilts within ±{MAX_TILT} rad)"
                    ),
                ));
            }
            if !(lower.abs() <= MAX_MAGNITUDE && upper.abs() <= MAX_MAGNITUDE) {
                return Err(SpecError::invalid(
                    at,
                    format!("[{lower}, {upper}] for {parameter}"),
                    format!("the interval must stay within ±{MAX_MAGNITUDE:e} (rescale the units)"),
                ));
            }
            out.push(UncertainParameter {
                entry,
                parameter,
                lower,
                upper,
            });
        }
        Ok(())
    }
}

impl Spec {
    /// What is allowed but probably not meant, one sentence each (the CLI prints them on
    /// stderr): a `torsion` on a point contact (ignored), a normal that points away from the
    /// other contacts (normals point into the object), two contacts with the same position
    /// and normal, soft-elliptic contacts without `friction_law` (their `friction` is the
    /// thesis' `μ`, not a Coulomb coefficient). Call on a validated spec.
    pub fn warnings(&self) -> Vec<String> {
        let mut out = Vec::new();
        let Ok(grasp) = self.build_grasp() else {
            return out;
        };
        let label = |i: usize| contact_label(i, &grasp.contacts[i].name);
        for (i, c) in self.contacts.iter().enumerate() {
            let model = grasp.contact_model(i);
            if let Some(t) = c.torsion
                && !model.is_soft()
            {
                out.push(format!(
                    "{}: torsion = {t} is ignored: the {model} model has no torsion",
                    label(i)
                ));
            }
        }
        if let Some(t) = self.defaults.as_ref().and_then(|d| d.torsion)
            && !grasp.has_soft()
        {
            out.push(format!(
                "defaults: torsion = {t} is ignored: no contact has a soft-finger model"
            ));
        }
        let m = grasp.contacts.len();
        if m >= 2 {
            let sum = grasp.contacts.iter().fold([0.0; 3], |a, c| {
                [
                    a[0] + c.position[0],
                    a[1] + c.position[1],
                    a[2] + c.position[2],
                ]
            });
            for (i, c) in grasp.contacts.iter().enumerate() {
                let others: [f64; 3] =
                    std::array::from_fn(|k| (sum[k] - c.position[k]) / (m - 1) as f64);
                let to_others = sub(others, c.position);
                let d = norm(&to_others);
                if d > 0.0 && dot(c.normal, to_others) < -1e-9 * d {
                    out.push(format!(
                        "{}: the normal {} points away from the other contacts: normals point \
                         into the object (is it the outward normal?)",
                        label(i),
                        crate::words::vec(&c.normal)
                    ));
                }
            }
        }
        for i in 0..m {
            for j in i + 1..m {
                let (a, b) = (&grasp.contacts[i], &grasp.contacts[j]);
                let scale = 1.0 + norm(&a.position).max(norm(&b.position));
                if norm(&sub(a.position, b.position)) <= 1e-12 * scale
                    && norm(&sub(a.normal, b.normal)) <= 1e-12
                {
                    out.push(format!(
                        "{} and {} have the same position and normal: one contact given twice?",
                        label(i),
                        label(j)
                    ));
                }
            }
        }
        let elliptic = (0..m).any(|i| grasp.contact_model(i) == FrictionModel::SoftElliptic);
        if elliptic && self.friction_law.is_none() {
            out.push(
                "soft-elliptic contacts read friction = mu as the thesis' coefficient \
                 (tangential force <= sqrt(mu) x normal force, torsional moment <= sqrt(mu_t) x \
                 normal force); write friction_law = \"coulomb\" for Coulomb coefficients, or \
                 friction_law = \"thesis\" to keep these and silence this note"
                    .to_string(),
            );
        }
        out
    }
}

impl Grasp {
    /// The grasp a spec describes, after [`Spec::validate`].
    pub fn from_spec(spec: &Spec) -> Result<Grasp, SpecError> {
        spec.validate()?;
        spec.build_grasp()
    }
}
