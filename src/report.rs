//! What the commands print: tables for people, JSON for programs (docs/interface.md §3).
//! Numbers are printed only for answers that converged and verified.

use std::fmt::Write as _;
use std::path::Path;

use grasp_model::forces::snap;
use grasp_model::{
    CheckReport, Contact, Grasp, GraspError, GraspSolution, InfeasibleGrasp, TorsionAxis,
};
use serde_json::{Value, json};

fn to_string(v: &Value) -> String {
    let mut s = serde_json::to_string_pretty(v).expect("JSON values always serialise");
    s.push('\n');
    s
}

/// Column headings of a contact's components, in model order.
pub(crate) fn component_names(grasp: &Grasp) -> &'static [&'static str] {
    if grasp.components_per_contact() == 4 {
        &["normal", "tangent 1", "tangent 2", "torsion"]
    } else {
        &["normal", "tangent 1", "tangent 2"]
    }
}

fn contact_name(grasp: &Grasp, i: usize) -> &str {
    &grasp.contacts[i].name
}

/// Wall-clock times of repeated whole solves (`grasp solve --repeat N`).
#[derive(Clone, Debug)]
pub struct Timing {
    pub repeats: u32,
    pub median_us: f64,
    pub min_us: f64,
}

/// `torsion_axis` as the spec writes it.
fn torsion_axis_name(axis: TorsionAxis) -> &'static str {
    match axis {
        TorsionAxis::Inward => "inward",
        TorsionAxis::Outward => "outward",
    }
}

/// A contact's force in the forms a controller uses (docs/interface.md §3): its components,
/// the force in the object frame (from the components as reported), the torsional moment
/// (soft fingers), each with the values within `zero` of 0 reported as 0.
pub(crate) fn contact_force_json(contact: &Contact, f: &[f64], zero: f64) -> Value {
    let components: Vec<f64> = f.iter().map(|v| snap(*v, zero)).collect();
    let mut v = json!({
        "name": contact.name,
        "force_xyz": contact.force_xyz(&components).map(|x| snap(x, zero)),
        "force": components,
    });
    if let Some(m) = contact.torsion_moment(f) {
        v["torsion_moment"] = json!(snap(m, zero));
    }
    v
}

/// A contact's frame: `normal` and `tangents` as used (given or by the default rule).
fn frame_json(contact: &Contact) -> Value {
    json!({ "normal": contact.normal, "tangents": [contact.t1, contact.t2] })
}

/// `grasp solve`: per contact its components and its force in the object frame, then p*
/// (like the thesis' answers). Values within `zero` of 0 are reported as 0
/// ([`grasp_model::forces::zero_threshold`]).
pub fn solution(
    grasp: &Grasp,
    sol: &GraspSolution,
    zero: f64,
    json: bool,
    timing: Option<&Timing>,
) -> String {
    if json {
        return to_string(&solution_json(grasp, sol, zero, timing));
    }
    solution_table(grasp, sol, zero, timing)
}

/// The JSON object of an optimal answer (docs/interface.md §3).
pub fn solution_json(
    grasp: &Grasp,
    sol: &GraspSolution,
    zero: f64,
    timing: Option<&Timing>,
) -> Value {
    let soft = grasp.has_soft();
    {
        let contacts: Vec<Value> = sol
            .forces
            .iter()
            .enumerate()
            .zip(&grasp.contacts)
            .map(|((i, f), contact)| {
                let mut v = contact_force_json(contact, f, zero);
                v["model"] = json!(grasp.contact_model(i).as_str());
                let frame = frame_json(contact);
                v["normal"] = frame["normal"].clone();
                v["tangents"] = frame["tangents"].clone();
                v
            })
            .collect();
        let mut v = json!({
            "status": "optimal",
            "name": grasp.name,
            "model": grasp.model.as_str(),
            "objective": snap(sol.objective, zero),
            "iterations": sol.iterations,
            "contacts": contacts,
            "residuals": {
                "equilibrium": sol.residuals.equilibrium,
                "friction": sol.residuals.friction,
                "gap": sol.residuals.gap,
                "dual": sol.info.dual_residual,
            },
            "solver_status": sol.status.as_str(),
            "formulation": sol.formulation.as_str(),
            "zero_threshold": zero,
        });
        if let Some((directions, description)) = &sol.unresisted {
            v["unresisted"] = json!({ "description": description, "directions": directions });
        }
        if soft {
            v["torsion_axis"] = json!(torsion_axis_name(grasp.torsion_axis));
        }
        if let Some(t) = timing {
            v["timing"] =
                json!({ "repeats": t.repeats, "median_us": t.median_us, "min_us": t.min_us });
        }
        v
    }
}

/// The table of an optimal answer.
fn solution_table(
    grasp: &Grasp,
    sol: &GraspSolution,
    zero: f64,
    timing: Option<&Timing>,
) -> String {
    let soft = grasp.has_soft();
    let mut s = String::new();
    if !grasp.name.is_empty() {
        let _ = writeln!(s, "{}", grasp.name);
    }
    let accuracy = if sol.status == ipm::Status::AlmostOptimal {
        format!(
            " (reduced accuracy: the solver stopped at a relative gap of {:.1e} and residuals \
             of {:.1e}, short of --tol; verified at the reduced tolerance 1e-6)",
            sol.info.gap_rel,
            sol.info.primal_residual.max(sol.info.dual_residual)
        )
    } else {
        String::new()
    };
    let _ = writeln!(
        s,
        "model {}, {} contacts: optimal after {} iterations{accuracy}\n",
        grasp.model.as_str(),
        grasp.contacts.len(),
        sol.iterations
    );
    let width = (0..grasp.contacts.len())
        .map(|i| contact_name(grasp, i).len())
        .max()
        .unwrap_or(7)
        .max(7);
    // A hand of mixed models shows each contact's model; a point contact has no torsion.
    let mixed = !grasp.is_uniform();
    let columns = component_names(grasp).len();
    let row = |s: &mut String, name: &str, model: Option<&str>, values: &[f64], columns: usize| {
        let _ = write!(s, "{name:<width$}");
        if let Some(m) = model {
            let _ = write!(s, " {m:<13}");
        }
        for v in values {
            let _ = write!(s, " {:>13}", table_num(*v, zero));
        }
        for _ in values.len()..columns {
            let _ = write!(s, " {:>13}", "-");
        }
        s.push('\n');
    };
    let heading = |s: &mut String, model: bool, names: &[&str]| {
        let _ = write!(s, "{:<width$}", "contact");
        if model {
            let _ = write!(s, " {:<13}", "model");
        }
        for n in names {
            let _ = write!(s, " {n:>13}");
        }
        s.push('\n');
    };
    heading(&mut s, mixed, component_names(grasp));
    for (i, f) in sol.forces.iter().enumerate() {
        let model = mixed.then(|| grasp.contact_model(i).as_str());
        row(&mut s, contact_name(grasp, i), model, f, columns);
    }
    let _ = writeln!(s, "\nforce in the object frame:");
    heading(&mut s, false, &["f_x", "f_y", "f_z"]);
    for (i, f) in sol.forces.iter().enumerate() {
        // From the components as printed.
        let reported: Vec<f64> = f.iter().map(|v| snap(*v, zero)).collect();
        let xyz = grasp.contacts[i].force_xyz(&reported);
        row(&mut s, contact_name(grasp, i), None, &xyz, 3);
    }
    if soft {
        let _ = writeln!(
            s,
            "torsion: the moment about the {} normal (torsion_axis = \"{}\")",
            torsion_axis_name(grasp.torsion_axis),
            torsion_axis_name(grasp.torsion_axis)
        );
    }
    if let Some((_, description)) = &sol.unresisted {
        let _ = writeln!(
            s,
            "\nnote: rank W < 6: the contacts cannot resist {description}; the load has no \
             component there, so it is balanced, but any such disturbance would move the object"
        );
    }
    let _ = writeln!(s, "\np* = {:.10}", snap(sol.objective, zero));
    let _ = writeln!(
        s,
        "residuals: equilibrium {:.1e}, friction {:.1e}, gap {:.1e}, dual {:.1e}",
        sol.residuals.equilibrium,
        sol.residuals.friction,
        sol.residuals.gap,
        sol.info.dual_residual
    );
    if let Some(t) = timing {
        let _ = writeln!(
            s,
            "timing: {} solves, median {:.1} us, min {:.1} us (model, reduction, IPM, back-map)",
            t.repeats, t.median_us, t.min_us
        );
    }
    s
}

/// A force value as the table prints it: 6 decimals, 0 within `zero` of 0 and below half
/// the last printed digit (no "-0.000000").
fn table_num(v: f64, zero: f64) -> String {
    format!("{:.6}", snap(v, zero.max(5e-7)))
}

/// `grasp solve --format json` for an infeasible grasp.
pub fn infeasible_value(grasp: &Grasp, inf: &InfeasibleGrasp) -> Value {
    let mut v = json!({
        "status": "infeasible",
        "name": grasp.name,
        "model": grasp.model.as_str(),
        "reason": inf.description,
        "wrench_direction": inf.wrench_direction,
        "iterations": inf.iterations,
        "certificate_residual": inf.certificate_residual,
    });
    if !inf.binding_limits.is_empty() {
        v["binding_limits"] = inf
            .binding_limits
            .iter()
            .map(|&(i, kind)| {
                let c = &grasp.contacts[i];
                let (limit, value) = match kind {
                    grasp_model::friction::RowKind::MaxNormal => ("max_normal", c.max_normal),
                    _ => ("min_normal", c.min_normal),
                };
                json!({ "contact": c.name, "limit": limit, "value": value })
            })
            .collect();
    }
    v
}

/// `grasp solve --format json` when no answer could be given.
pub fn error_value(grasp: &Grasp, e: &GraspError) -> Value {
    let status = match e {
        GraspError::RankDeficient { .. } => "rank_deficient",
        GraspError::NotConverged { .. } => "not_converged",
        GraspError::Unverified { .. } => "unverified",
        _ => "error",
    };
    let mut v = json!({
        "status": status,
        "name": grasp.name,
        "model": grasp.model.as_str(),
        "reason": e.to_string(),
    });
    if let GraspError::RankDeficient {
        rank,
        directions,
        load_outside,
        ..
    } = e
    {
        v["rank"] = json!(rank);
        v["unresisted_directions"] = json!(directions);
        v["load_outside"] = json!(load_outside);
    }
    if let GraspError::NotConverged { status, info, .. }
    | GraspError::Unverified { status, info, .. } = e
    {
        v["solver_status"] = json!(status.as_str());
        v["iterations"] = json!(info.iterations);
    }
    v
}

/// `grasp check`. `given[i]`: contact `i`'s tangents are the spec's (else the default rule's,
/// docs/interface.md §1).
pub fn check(grasp: &Grasp, rep: &CheckReport, given: &[bool], json: bool) -> String {
    let source = |i: usize| {
        if given.get(i).copied().unwrap_or(false) {
            "given"
        } else {
            "default rule"
        }
    };
    let size = |p: &grasp_model::solve::ProblemSize| {
        json!({
            "variables": p.variables,
            "equalities": p.equalities,
            "inequalities": p.inequalities,
            "psd_blocks": p.psd_orders,
        })
    };
    if json {
        return to_string(&json!({
            "valid": true,
            "name": grasp.name,
            "model": rep.model.as_str(),
            "contacts": rep.contacts,
            "components": rep.components,
            "rank": rep.rank,
            "singular_values": rep.singular_values,
            "rank_tolerance": rep.rank_tolerance,
            "unresisted": rep.deficiency.as_ref().map(|(_, d)| d.clone()),
            "load_balanceable": rep.load_outside.is_none(),
            "load_outside": rep.load_outside,
            "reduced_problem": rep.reduced.as_ref().map(size),
            "full_space_problem": size(&rep.full_space),
            "contact_frames": grasp.contacts.iter().enumerate().map(|(i, c)| {
                let mut v = frame_json(c);
                v["name"] = json!(c.name);
                v["tangents_from"] = json!(source(i));
                v
            }).collect::<Vec<_>>(),
        }));
    }
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{}: valid spec",
        if grasp.name.is_empty() {
            "grasp"
        } else {
            &grasp.name
        }
    );
    let _ = writeln!(
        s,
        "model {}, {} contacts, {} force components",
        rep.model.as_str(),
        rep.contacts,
        rep.components
    );
    let sv: Vec<String> = rep
        .singular_values
        .iter()
        .map(|v| format!("{v:.4e}"))
        .collect();
    let _ = writeln!(
        s,
        "rank W = {} (singular values {}; tolerance {:.1e})",
        rep.rank,
        sv.join(", "),
        rep.rank_tolerance
    );
    let describe = |p: &grasp_model::solve::ProblemSize| {
        let psd: Vec<String> = p.psd_orders.iter().map(|d| d.to_string()).collect();
        format!(
            "{} variables, {} equalities, {} inequalities, {} PSD blocks{}",
            p.variables,
            p.equalities,
            p.inequalities,
            p.psd_orders.len(),
            if psd.is_empty() {
                String::new()
            } else {
                format!(" of order {}", psd.join(", "))
            }
        )
    };
    if let Some((_, d)) = &rep.deficiency {
        match rep.load_outside {
            None => {
                let _ = writeln!(
                    s,
                    "note: the contacts cannot resist {d}; the load has no component there \
                     (it can be balanced)"
                );
            }
            Some(out) => {
                let _ = writeln!(
                    s,
                    "the contacts cannot resist {d}, and the load has the component {} \
                     (force; torque) there: no contact forces balance it",
                    grasp_model::words::vec(&out)
                );
            }
        }
    }
    match &rep.reduced {
        Some(r) => {
            let _ = writeln!(s, "reduced problem in phi: {}", describe(r));
        }
        None => {
            let _ = writeln!(s, "no reduced problem: the load cannot be balanced");
        }
    }
    let _ = writeln!(s, "full-space problem in c: {}", describe(&rep.full_space));
    let _ = writeln!(s, "contact frames (object frame):");
    let width = grasp
        .contacts
        .iter()
        .map(|c| c.name.len())
        .max()
        .unwrap_or(0);
    for (i, c) in grasp.contacts.iter().enumerate() {
        let _ = writeln!(
            s,
            "  {:<width$}  normal {}  t1 {}  t2 {}  (tangents: {})",
            c.name,
            vec3(&c.normal),
            vec3(&c.t1),
            vec3(&c.t2),
            source(i)
        );
    }
    s
}

/// `(x, y, z)` with up to 6 decimals, trailing zeros dropped.
fn vec3(v: &[f64; 3]) -> String {
    let parts: Vec<String> = v
        .iter()
        .map(|x| {
            let t = format!("{:.6}", if x.abs() < 5e-7 { 0.0 } else { *x });
            let t = t.trim_end_matches('0').trim_end_matches('.');
            t.to_string()
        })
        .collect();
    format!("({})", parts.join(", "))
}

/// A status in words, for messages.
pub fn status_words(status: ipm::Status) -> &'static str {
    match status {
        ipm::Status::Optimal => "optimal",
        ipm::Status::PrimalInfeasible => "primal infeasible: no point satisfies the constraints",
        ipm::Status::DualInfeasible => "dual infeasible: the objective is unbounded below",
        ipm::Status::AlmostOptimal => "almost optimal: only the reduced tolerance was reached",
        ipm::Status::AlmostPrimalInfeasible => {
            "almost primal infeasible: a certificate only to the reduced tolerance"
        }
        ipm::Status::MaxIterations => "iteration limit reached",
        ipm::Status::Stalled => "progress stalled",
        ipm::Status::NumericalError => "numerical error",
    }
}

/// `grasp lp` / `grasp sdp`: status, objective (when optimal, or at reduced accuracy when
/// almost optimal), iterations, residuals (whenever the solver returned a point), and every
/// attempt of the solve.
pub fn conic(file: &Path, sol: &ipm::Solution, objective: f64, json: bool) -> String {
    let i = &sol.info;
    let answer = matches!(
        sol.status,
        ipm::Status::Optimal | ipm::Status::AlmostOptimal
    );
    let infeasible = matches!(
        sol.status,
        ipm::Status::PrimalInfeasible
            | ipm::Status::DualInfeasible
            | ipm::Status::AlmostPrimalInfeasible
    );
    let point = answer || (!infeasible && !sol.s.is_empty());
    let num = |shown: bool, v: f64| {
        if shown && v.is_finite() {
            json!(v)
        } else {
            Value::Null
        }
    };
    if json {
        let attempts: Vec<Value> = i
            .attempts
            .iter()
            .map(|a| {
                json!({
                    "newton": a.newton.as_str(),
                    "status": a.status.as_str(),
                    "iterations": a.iterations,
                    "gap_rel": num(true, a.gap_rel),
                    "primal_residual": num(true, a.primal_residual),
                    "dual_residual": num(true, a.dual_residual),
                })
            })
            .collect();
        return to_string(&json!({
            "file": file.display().to_string(),
            "status": sol.status.as_str(),
            "objective": num(answer, objective),
            "iterations": i.iterations,
            "gap_rel": num(point, i.gap_rel),
            "primal_residual": num(point, i.primal_residual),
            "dual_residual": num(point, i.dual_residual),
            "attempts": attempts,
        }));
    }
    let mut s = String::new();
    let _ = writeln!(s, "{}: {}", file.display(), status_words(sol.status));
    match sol.status {
        ipm::Status::Optimal => {
            let _ = writeln!(s, "objective  {objective:.10e}");
        }
        ipm::Status::AlmostOptimal => {
            let _ = writeln!(s, "objective  {objective:.10e} (reduced accuracy)");
        }
        _ => {}
    }
    if point {
        let _ = writeln!(
            s,
            "iterations {}, relative gap {:.1e}, primal residual {:.1e}, dual residual {:.1e}",
            i.iterations, i.gap_rel, i.primal_residual, i.dual_residual
        );
    } else {
        let _ = writeln!(s, "iterations {}", i.iterations);
    }
    s
}
