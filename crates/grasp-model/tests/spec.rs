//! The TOML spec of docs/interface.md §1: parsing, round trips, every bad-input rule, parameters.

use grasp_model::reference;
use grasp_model::spec::{MAX_UNCERTAIN_PARAMETERS, Parameter};
use grasp_model::{FrictionModel, Grasp, Spec, SpecError, TorsionAxis, parse_spec};

/// Example 2 (docs/theory.md §10) as a spec, with the corrected wrench and the thesis' outward
/// torsion axis.
const EXAMPLE2: &str = r#"
name   = "Four-finger box grasp (Antoniou & Lu, Example 16.7)"
model  = "soft-elliptic"
torsion_axis = "outward"

[wrench]
force  = [1.0, 1.0, -1.0]
torque = [0.0, 0.5, 0.5]

[defaults]
friction = 0.4
torsion  = 0.4472135954999579

[[contact]]
name     = "finger 1"
position = [-0.1, -0.02, 0.0]
normal   = [0.0, 1.0, 0.0]
tangents = [[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]

[[contact]]
name     = "finger 2"
position = [0.15, -0.02, 0.0]
normal   = [0.0, 1.0, 0.0]
tangents = [[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]

[[contact]]
name     = "finger 3"
position = [0.05, 0.02, 0.0]
normal   = [0.0, -1.0, 0.0]
tangents = [[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]

[[contact]]
name     = "finger 4"
position = [-0.065, 0.02, 0.0]
normal   = [0.0, -1.0, 0.0]
tangents = [[1.0, 0.0, 0.0], [0.0, 0.0, 1.0]]

[[uncertain]]
parameter = "contact.1.position.x"
relative  = 0.1

[[uncertain]]
parameter = "contact.2.position.x"
absolute  = 0.015

[[uncertain]]
parameter = "wrench.torque.z"
interval  = [0.4, 0.6]
"#;

/// A one-contact spec with `extra` lines appended to the contact table.
fn one_contact(model: &str, top: &str, contact_extra: &str) -> String {
    format!(
        "model = \"{model}\"\n{top}\n[wrench]\nforce = [0.0, 0.0, -1.0]\n\n[[contact]]\n\
         position = [0.0, 0.0, -0.1]\nnormal = [0.0, 0.0, 1.0]\nfriction = 0.5\n{contact_extra}\n"
    )
}

fn err(text: &str) -> String {
    parse_spec(text)
        .expect_err("spec should be rejected")
        .to_string()
}

#[test]
fn example_2_spec_builds_the_reference_grasp() {
    let spec = parse_spec(EXAMPLE2).unwrap();
    let grasp = Grasp::from_spec(&spec).unwrap();
    let expect = reference::example2();
    assert_eq!(grasp.model, FrictionModel::SoftElliptic);
    assert_eq!(grasp.torsion_axis, TorsionAxis::Outward);
    assert_eq!(grasp.wrench, expect.wrench);
    assert_eq!(grasp.contacts, expect.contacts);
    assert_eq!(grasp.margin, 0.0);
}

#[test]
fn spec_round_trips_through_toml() {
    let spec = parse_spec(EXAMPLE2).unwrap();
    let text = spec.to_toml().unwrap();
    let again = parse_spec(&text).unwrap();
    assert_eq!(spec, again, "{text}");
    let minimal = parse_spec(&one_contact("point-cone", "", "")).unwrap();
    assert_eq!(parse_spec(&minimal.to_toml().unwrap()).unwrap(), minimal);
}

#[test]
fn defaults_fill_in_and_integers_are_numbers() {
    let spec = parse_spec(&one_contact("point-cone", "margin = 0", "weight = 2")).unwrap();
    let grasp = Grasp::from_spec(&spec).unwrap();
    assert_eq!(grasp.contacts[0].name, "contact 1");
    assert_eq!(grasp.contacts[0].weight, 2.0);
    // Default tangents (model.rs rule): n = (0, 0, 1) gives t1 = (1, 0, 0), t2 = t1 × n.
    assert_eq!(grasp.contacts[0].t1, [1.0, 0.0, 0.0]);
    assert_eq!(grasp.contacts[0].t2, [0.0, -1.0, 0.0]);
    assert_eq!(grasp.torsion_axis, TorsionAxis::Inward);
}

#[test]
fn toml_errors_keep_line_and_column() {
    // unknown key
    let e = err(&one_contact("point-cone", "", "frction = 0.3"));
    assert!(e.contains("line 10") && e.contains("column"), "{e}");
    assert!(e.contains("unknown field `frction`"), "{e}");
    // wrong type
    let e = err(&one_contact("point-cone", "", "weight = \"heavy\""));
    assert!(e.contains("line 10") && e.contains("invalid type"), "{e}");
    // unknown model
    let e = err(&one_contact("point-pyramids", "", ""));
    assert!(e.contains("line 1") && e.contains("point-pyramid"), "{e}");
    // wrong array length
    let e = err("model = \"point-cone\"\n[wrench]\nforce = [0.0, 1.0]\n");
    assert!(e.contains("line 3"), "{e}");
    assert!(matches!(parse_spec("model = 3"), Err(SpecError::Toml(_))));
}

#[test]
fn every_bad_value_is_named_with_its_key() {
    let cases: &[(&str, &str, &str, &str)] = &[
        (
            "point-cone",
            "",
            "weight = nan",
            "contact 1: weight = NaN: must be a finite number >= 0",
        ),
        (
            "point-cone",
            "",
            "weight = -1.0",
            "contact 1: weight = -1: must be a finite number >= 0",
        ),
        (
            "point-cone",
            "[defaults]\nfriction = -0.4",
            "",
            "defaults: friction = -0.4: must be > 0",
        ),
        (
            "point-cone",
            "margin = -0.1",
            "",
            "margin = -0.1: must be a finite number >= 0",
        ),
        (
            "soft-linear",
            "",
            "torsion = 0.0",
            "contact 1: torsion = 0: must be > 0",
        ),
    ];
    for (model, top, extra, want) in cases {
        assert_eq!(err(&one_contact(model, top, extra)), *want);
    }
    let e = err(&one_contact("soft-elliptic", "", ""));
    assert!(
        e.starts_with("contact 1: torsion is missing: the soft-elliptic model needs torsion > 0"),
        "{e}"
    );
    let e = err(&one_contact("point-pyramid", "margin = 0.05", ""));
    assert!(
        e.starts_with("margin = 0.05: the point-pyramid model (an LP) has no margin"),
        "{e}"
    );
    // margin = 0 with the LP, as in docs/interface.md's own example, is accepted.
    parse_spec(&one_contact("point-pyramid", "margin = 0.0", "")).unwrap();
    // non-finite position (TOML has inf)
    let e = err(&one_contact("point-cone", "", "").replace("[0.0, 0.0, -0.1]", "[inf, 0.0, -0.1]"));
    assert_eq!(
        e,
        "contact 1: position = [inf, 0.0, -0.1]: every entry must be a finite number"
    );
    // wrench
    let e = err(&one_contact("point-cone", "", "")
        .replace("force = [0.0, 0.0, -1.0]", "force = [0.0, nan, -1.0]"));
    assert!(e.starts_with("wrench = [0.0, NaN, -1.0"), "{e}");
}

#[test]
fn friction_message_matches_the_brief() {
    // docs/interface.md §1: "contact 2: friction = -0.4: must be > 0".
    let text = EXAMPLE2.replacen(
        "name     = \"finger 2\"\n",
        "name     = \"finger 2\"\nfriction = -0.4\n",
        1,
    );
    assert_eq!(
        err(&text),
        "contact 2 (\"finger 2\"): friction = -0.4: must be > 0"
    );
    let text = one_contact("point-cone", "", "").replace("friction = 0.5\n", "");
    assert_eq!(
        err(&text),
        "contact 1: friction is missing: give friction > 0 on the contact or in [defaults]"
    );
}

#[test]
fn normals_and_tangents_are_checked() {
    let normal = |n: &str| one_contact("point-cone", "", "").replace("normal = [0.0, 0.0, 1.0]", n);
    assert_eq!(
        err(&normal("normal = [0.0, 0.0, 0.0]")),
        "contact 1: normal = [0.0, 0.0, 0.0]: must not be zero"
    );
    let e = err(&normal("normal = [0.0, 0.0, 1.00001]"));
    assert!(
        e.starts_with("contact 1: normal = [0.0, 0.0, 1.00001]: must have unit length"),
        "{e}"
    );
    // Float32 data (within 1e-6 of unit length and of orthogonality) are made orthonormal.
    for n in [
        "normal = [0.0, 0.0, 1.000001]",
        "normal = [0.70710677, 0.0, 0.70710677]",
    ] {
        let g = Grasp::from_spec(&parse_spec(&normal(n)).unwrap()).unwrap();
        let c = &g.contacts[0];
        let unit = |v: [f64; 3]| (v.iter().map(|x| x * x).sum::<f64>().sqrt() - 1.0).abs();
        let dot = |a: [f64; 3], b: [f64; 3]| (0..3).map(|k| a[k] * b[k]).sum::<f64>().abs();
        assert!(
            unit(c.normal) < 1e-15 && unit(c.t1) < 1e-15 && unit(c.t2) < 1e-15,
            "{n}"
        );
        assert!(
            dot(c.normal, c.t1) < 1e-15 && dot(c.normal, c.t2) < 1e-15,
            "{n}"
        );
    }
    let g = Grasp::from_spec(
        &parse_spec(&one_contact(
            "point-cone",
            "",
            "tangents = [[1.0000004, 0.0, 0.0], [0.0, 0.9999997, 0.0000005]]",
        ))
        .unwrap(),
    )
    .unwrap();
    assert!((g.contacts[0].t1[0] - 1.0).abs() < 1e-15 && g.contacts[0].t2[2] == 0.0);
    // 10 digits of 1/√2 are unit to 1e-9.
    parse_spec(&normal("normal = [0.7071067812, 0.0, 0.7071067812]")).unwrap();
    let e = err(&one_contact(
        "point-cone",
        "",
        "tangents = [[1.0, 0.0, 0.0], [1.0, 0.0, 0.0]]",
    ));
    assert!(
        e.contains("contact 1: tangents = ") && e.contains("the two tangents must be orthogonal"),
        "{e}"
    );
    let e = err(&one_contact(
        "point-cone",
        "",
        "tangents = [[0.6, 0.0, 0.8], [0.0, 1.0, 0.0]]",
    ));
    assert!(
        e.contains("the first tangent and the normal must be orthogonal"),
        "{e}"
    );
    let e = err(&one_contact(
        "point-cone",
        "",
        "tangents = [[2.0, 0.0, 0.0], [0.0, 1.0, 0.0]]",
    ));
    assert!(e.contains("the first tangent must have unit length"), "{e}");
    parse_spec(&one_contact(
        "point-cone",
        "",
        "tangents = [[0.0, 1.0, 0.0], [1.0, 0.0, 0.0]]",
    ))
    .unwrap();
}

#[test]
fn no_contacts_is_an_error() {
    assert_eq!(
        err("model = \"point-cone\"\n[wrench]\nforce = [0.0, 0.0, -1.0]\n"),
        "no contacts: give at least one [[contact]] table"
    );
}

#[test]
fn uncertain_entries_are_validated() {
    let with = |entry: &str| format!("{EXAMPLE2}\n[[uncertain]]\n{entry}\n");
    let cases: &[(&str, &str)] = &[
        (
            "parameter = \"contact.5.friction\"\nrelative = 0.1",
            "uncertain 4: parameter = \"contact.5.friction\": contact 5 does not exist",
        ),
        (
            "parameter = \"contact.0.friction\"\nrelative = 0.1",
            "uncertain 4: parameter = \"contact.0.friction\": contact 0 does not exist",
        ),
        (
            "parameter = \"contact.1.position.w\"\nrelative = 0.1",
            "the axis must be x, y or z",
        ),
        (
            "parameter = \"contact.1.colour\"\nrelative = 0.1",
            "expected contact.N.position.{x,y,z}",
        ),
        (
            "parameter = \"gravity\"\nrelative = 0.1",
            "expected contact.N.position.{x,y,z}",
        ),
        (
            "parameter = \"contact.one.friction\"\nrelative = 0.1",
            "\"one\" is not a contact number",
        ),
        (
            "parameter = \"contact.3.weight\"\ninterval = [2.0, 1.0]",
            "uncertain 4: interval = [2, 1]: needs lo <= hi",
        ),
        (
            "parameter = \"contact.3.weight\"\nrelative = 0.1\nabsolute = 0.2",
            "uncertain 4 = 2 interval forms: give exactly one of relative, absolute or interval",
        ),
        (
            "parameter = \"contact.3.weight\"",
            "uncertain 4 = 0 interval forms",
        ),
        (
            "parameter = \"contact.3.weight\"\nrelative = -0.1",
            "uncertain 4: relative = -0.1: must be a finite number >= 0",
        ),
        (
            "parameter = \"contact.3.friction\"\nabsolute = 0.5",
            "the whole interval must be allowed values",
        ),
        (
            "parameter = \"contact.1.position.x\"\nabsolute = 0.5",
            "already made uncertain by uncertain 1",
        ),
    ];
    for (entry, want) in cases {
        let e = err(&with(entry));
        assert!(e.contains(want), "{entry}: {e}");
    }
    let e = err(&one_contact("point-cone", "", "").replace(
        "[[contact]]",
        "[[uncertain]]\nparameter = \"contact.1.torsion\"\nrelative = 0.1\n\n[[contact]]",
    ));
    assert!(e.contains("the point-cone model has no torsion"), "{e}");
    let many: String = (0..=MAX_UNCERTAIN_PARAMETERS)
        .map(|k| format!("[[uncertain]]\nparameter = \"wrench.force.x\"\nabsolute = {k}\n"))
        .collect();
    let e = parse_spec(&format!("{EXAMPLE2}\n{many}")).unwrap_err();
    assert!(
        matches!(e, SpecError::TooManyVertices { count: 24, .. }),
        "{e}"
    );
}

#[test]
fn uncertain_intervals_follow_interface_md() {
    // docs/interface.md §1: relative s gives [v − |v| s, v + |v| s]; contact 1 at x = −0.1 with 0.1
    // gives [−0.11, −0.09].
    let spec = parse_spec(EXAMPLE2).unwrap();
    let u = spec.uncertain_parameters().unwrap();
    assert_eq!(
        u[0].parameter,
        Parameter::Position {
            contact: 0,
            axis: 0
        }
    );
    assert!((u[0].lower + 0.11).abs() < 1e-15 && (u[0].upper + 0.09).abs() < 1e-15);
    assert!((u[1].lower - 0.135).abs() < 1e-15 && (u[1].upper - 0.165).abs() < 1e-15);
    assert_eq!((u[2].lower, u[2].upper), (0.4, 0.6));
    assert_eq!(u[2].parameter.to_string(), "wrench.torque.z");
}

#[test]
fn parameters_can_be_read_and_moved() {
    let mut spec = parse_spec(EXAMPLE2).unwrap();
    assert_eq!(spec.get_parameter("contact.4.position.x").unwrap(), -0.065);
    assert_eq!(spec.get_parameter("contact.2.friction").unwrap(), 0.4); // from [defaults]
    assert_eq!(spec.get_parameter("contact.2.weight").unwrap(), 1.0);
    spec.set_parameter("contact.1.position.x", -0.11).unwrap();
    spec.set_parameter("contact.3.torsion", 0.3).unwrap();
    spec.set_parameter("wrench.force.z", -2.0).unwrap();
    let grasp = Grasp::from_spec(&spec).unwrap();
    assert_eq!(grasp.contacts[0].position[0], -0.11);
    assert_eq!(grasp.contacts[2].mu_t, Some(0.3));
    assert_eq!(grasp.contacts[1].mu_t, Some(0.4472135954999579));
    assert_eq!(grasp.wrench[2], -2.0);
    let e = spec.set_parameter("contact.2.friction", 0.0).unwrap_err();
    assert_eq!(e.to_string(), "contact.2.friction = 0: must be > 0");
    let e = spec.set_parameter("contact.9.weight", 1.0).unwrap_err();
    assert!(matches!(e, SpecError::UnknownParameter { .. }), "{e}");
    assert!(spec.set_parameter("wrench.force.x", f64::NAN).is_err());
    for p in [
        "contact.3.position.z",
        "contact.1.friction",
        "contact.2.torsion",
        "contact.4.weight",
        "wrench.force.y",
        "wrench.torque.x",
    ] {
        assert_eq!(Parameter::parse(p, 4).unwrap().to_string(), p);
    }
}

#[test]
fn spec_types_are_plain_data() {
    // A spec built in code validates like a parsed one.
    let mut spec: Spec = parse_spec(EXAMPLE2).unwrap();
    spec.contacts.clear();
    assert_eq!(spec.validate(), Err(SpecError::NoContacts));
}

#[test]
fn contacts_take_their_own_model_and_normal_force_limits() {
    let text = r#"
model = "point-cone"
[wrench]
force = [0.0, 0.0, -1.0]
[defaults]
friction = 0.5
max_normal = 4.0
[[contact]]
name = "thumb"
model = "soft-linear"
torsion = 0.01
min_normal = 0.5
position = [0.0, -0.03, 0.0]
normal = [0.0, 1.0, 0.0]
[[contact]]
position = [0.0, 0.03, 0.0]
normal = [0.0, -1.0, 0.0]
max_normal = 2.0
"#;
    let spec = parse_spec(text).unwrap();
    let g = Grasp::from_spec(&spec).unwrap();
    assert_eq!(g.contact_model(0), FrictionModel::SoftLinear);
    assert_eq!(g.contact_model(1), FrictionModel::PointCone);
    assert_eq!((g.components(), g.offset(1)), (7, 4));
    assert_eq!(
        (g.contacts[0].min_normal, g.contacts[0].max_normal),
        (Some(0.5), Some(4.0))
    );
    assert_eq!(g.contacts[1].max_normal, Some(2.0));
    assert_eq!(parse_spec(&spec.to_toml().unwrap()).unwrap(), spec);
    // Limits as uncertain parameters.
    let p = Parameter::parse("contact.2.max_normal", 2).unwrap();
    assert_eq!(spec.get(p).unwrap(), 2.0);
    assert!(
        spec.get(Parameter::parse("contact.2.min_normal", 2).unwrap())
            .is_err()
    );
    // Bad limits are named.
    let bad = |extra: &str| err(&one_contact("point-cone", "", extra));
    assert_eq!(
        bad("max_normal = -1.0"),
        "contact 1: max_normal = -1: must be a finite number >= 0 (a force, in the units of the wrench)"
    );
    assert_eq!(
        bad("min_normal = 3.0\nmax_normal = 2.0"),
        "contact 1: min_normal = 3: must be at most max_normal = 2"
    );
    let e = err(&one_contact(
        "point-cone",
        "margin = 0.1",
        "max_normal = 0.1",
    ));
    assert!(e.contains("least normal force 0.2"), "{e}");
    // A point contact's torsion is ignored with a warning; soft models still need one.
    let spec = parse_spec(&one_contact("point-cone", "", "torsion = 0.2")).unwrap();
    assert_eq!(
        spec.warnings(),
        ["contact 1: torsion = 0.2 is ignored: the point-cone model has no torsion"]
    );
    let e = err(&one_contact("point-cone", "", "model = \"soft-elliptic\""));
    assert!(e.starts_with("contact 1: torsion is missing"), "{e}");
}

#[test]
fn the_friction_law_reads_coulomb_coefficients_for_the_elliptic_model() {
    // Coulomb mu = 0.4, mu_t = 0.02 m are the thesis' mu = 0.16, mu_t = 0.0004.
    let spec = |top: &str, mu: f64, mu_t: f64| {
        let text = one_contact("soft-elliptic", top, &format!("torsion = {mu_t}"))
            .replace("friction = 0.5", &format!("friction = {mu}"));
        parse_spec(&text).unwrap()
    };
    let coulomb = Grasp::from_spec(&spec("friction_law = \"coulomb\"", 0.4, 0.02)).unwrap();
    let thesis = Grasp::from_spec(&spec("", 0.16, 0.0004)).unwrap();
    assert!((coulomb.contacts[0].mu - 0.16).abs() < 1e-16);
    assert!((coulomb.contacts[0].mu_t.unwrap() - 0.0004).abs() < 1e-18);
    assert_eq!(thesis.contacts[0].mu, 0.16);
    // A sweep moves the Coulomb coefficient the same way.
    let mut moved = coulomb.clone();
    moved
        .set_parameter(Parameter::Friction { contact: 0 }, 0.5)
        .unwrap();
    assert!((moved.contacts[0].mu - 0.25).abs() < 1e-16);
    // Only the elliptic model's coefficients change; without friction_law a note says how
    // they are read.
    let cone = Grasp::from_spec(
        &parse_spec(&one_contact("point-cone", "friction_law = \"coulomb\"", "")).unwrap(),
    )
    .unwrap();
    assert_eq!(cone.contacts[0].mu, 0.5);
    let notes = spec("", 0.16, 0.0004).warnings();
    assert!(
        notes.len() == 1 && notes[0].contains("friction_law = \"coulomb\""),
        "{notes:?}"
    );
    assert!(
        spec("friction_law = \"thesis\"", 0.16, 0.0004)
            .warnings()
            .is_empty()
    );
}

#[test]
fn normals_tilt_as_uncertain_parameters() {
    let text = one_contact("point-cone", "", "")
        + "[[uncertain]]\nparameter = \"contact.1.normal\"\ninterval = [-0.1, 0.1]\n";
    let spec = parse_spec(&text).unwrap();
    let params = spec.uncertain_parameters().unwrap();
    let names: Vec<String> = params.iter().map(|p| p.parameter.to_string()).collect();
    assert_eq!(names, ["contact.1.normal.t1", "contact.1.normal.t2"]);
    assert!(
        params
            .iter()
            .all(|p| p.entry == 0 && p.lower == -0.1 && p.upper == 0.1)
    );
    // Moving the grasp and building the moved spec agree, and the frame stays orthonormal.
    let nominal = Grasp::from_spec(&spec).unwrap();
    let mut moved = nominal.clone();
    let mut moved_spec = spec.clone();
    for (p, v) in params.iter().zip([0.1, -0.05]) {
        moved.set_parameter(p.parameter, v).unwrap();
        moved_spec.set(p.parameter, v).unwrap();
    }
    let built = Grasp::from_spec(&moved_spec).unwrap();
    let c = &moved.contacts[0];
    for (a, b) in [
        (c.normal, built.contacts[0].normal),
        (c.t1, built.contacts[0].t1),
    ] {
        assert!(
            (0..3).all(|k| (a[k] - b[k]).abs() < 1e-15),
            "{a:?} vs {b:?}"
        );
    }
    // n = (0, 0, 1) has t1 = (1, 0, 0), t2 = t1 × n = (0, −1, 0) (default rule): 0.1 about t1
    // then −0.05 about t2 (+0.05 about y) gives n = R_y(0.05) R_x(0.1) e_z.
    let (s1, c1, s2, c2) = (0.1f64.sin(), 0.1f64.cos(), 0.05f64.sin(), 0.05f64.cos());
    let expect = [s2 * c1, -s1, c2 * c1];
    assert!(
        (0..3).all(|k| (c.normal[k] - expect[k]).abs() < 1e-15),
        "{:?}",
        c.normal
    );
    let dot = |a: [f64; 3], b: [f64; 3]| (0..3).map(|k| a[k] * b[k]).sum::<f64>();
    assert!(dot(c.normal, c.t1).abs() < 1e-15 && dot(c.t1, c.t2).abs() < 1e-15);
    // Setting the same tilt again from elsewhere gives the same frame (not a compounded one).
    moved.set_parameter(params[0].parameter, 0.1).unwrap();
    assert!((0..3).all(|k| (moved.contacts[0].normal[k] - expect[k]).abs() < 1e-15));
    // Tilts beyond a radian, and a relative interval around the zero nominal, are refused.
    let e = err(&(one_contact("point-cone", "", "")
        + "[[uncertain]]\nparameter = \"contact.1.normal.t1\"\nrelative = 0.1\n"));
    assert!(e.contains("an interval relative to 0"), "{e}");
    let e = err(&(one_contact("point-cone", "", "")
        + "[[uncertain]]\nparameter = \"contact.1.normal\"\ninterval = [-2.0, 0.0]\n"));
    assert!(e.contains("tilts within"), "{e}");
}

#[test]
fn warnings_name_outward_normals_and_duplicate_contacts() {
    let text = r#"
model = "point-cone"
[wrench]
force = [0.0, 0.0, -1.0]
[defaults]
friction = 0.5
[[contact]]
position = [0.0, -0.03, 0.0]
normal = [0.0, -1.0, 0.0]
[[contact]]
position = [0.0, 0.03, 0.0]
normal = [0.0, -1.0, 0.0]
[[contact]]
position = [0.0, 0.03, 0.0]
normal = [0.0, -1.0, 0.0]
"#;
    let w = parse_spec(text).unwrap().warnings();
    assert_eq!(w.len(), 2, "{w:?}");
    assert!(
        w[0].starts_with("contact 1: the normal (0, -1, 0) points away from the other contacts")
    );
    assert_eq!(
        w[1],
        "contact 2 and contact 3 have the same position and normal: one contact given twice?"
    );
    assert!(
        parse_spec(EXAMPLE2).unwrap().warnings().len() == 1,
        "the friction_law note only"
    );
}
