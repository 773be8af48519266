//! What the commands print: tables for people, JSON for programs (docs/interface.md §3).
//! Numbers are printed only for answers that converged and verified.

use std::fmt::Write as _;
use std::path::Path;

use grasp_model::{CheckReport, Grasp, GraspError, GraspSolution, InfeasibleGrasp};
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

/// `grasp solve`: per contact its components, then p* (like the thesis' answers).
pub fn solution(grasp: &Grasp, sol: &GraspSolution, json: bool, timing: Option<&Timing>) -> String {
    if json {
        let contacts: Vec<Value> = sol
            .forces
            .iter()
            .enumerate()
            .map(|(i, f)| {
                json!({
                    "name": contact_name(grasp, i),
                    "model": grasp.contact_model(i).as_str(),
                    "force": f,
                })
            })
            .collect();
        let mut v = json!({
            "status": "optimal",
            "name": grasp.name,
            "model": grasp.model.as_str(),
            "objective": sol.objective,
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
        });
        if let Some((directions, description)) = &sol.unresisted {
            v["unresisted"] = json!({ "description": description, "directions": directions });
        }
        if let Some(t) = timing {
            v["timing"] =
                json!({ "repeats": t.repeats, "median_us": t.median_us, "min_us": t.min_us });
        }
        return to_string(&v);
    }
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
    let names = component_names(grasp);
    let width = (0..grasp.contacts.len())
        .map(|i| contact_name(grasp, i).len())
        .max()
        .unwrap_or(7)
        .max(7);
    // A hand of mixed models shows each contact's model; a point contact has no torsion.
    let mixed = !grasp.is_uniform();
    let _ = write!(s, "{:<width$}", "contact");
    if mixed {
        let _ = write!(s, " {:<13}", "model");
    }
    for n in names {
        let _ = write!(s, " {n:>13}");
    }
    s.push('\n');
    for (i, f) in sol.forces.iter().enumerate() {
        let _ = write!(s, "{:<width$}", contact_name(grasp, i));
        if mixed {
            let _ = write!(s, " {:<13}", grasp.contact_model(i).as_str());
        }
        for v in f {
            // Below half the last printed digit a value is zero to the precision shown, and
            // "-0.000000" would read as a sign (JSON keeps the raw values).
            let v = if v.abs() < 5e-7 { 0.0 } else { *v };
            let _ = write!(s, " {v:>13.6}");
        }
        if f.len() < names.len() {
            let _ = write!(s, " {:>13}", "-");
        }
        s.push('\n');
    }
    if let Some((_, description)) = &sol.unresisted {
        let _ = writeln!(
            s,
            "\nnote: rank W < 6: the contacts cannot resist {description}; the load has no \
             component there, so it is balanced, but any such disturbance would move the object"
        );
    }
    let _ = writeln!(s, "\np* = {:.10}", sol.objective);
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

/// `grasp solve --format json` for an infeasible grasp.
pub fn infeasible_json(grasp: &Grasp, inf: &InfeasibleGrasp) -> String {
    to_string(&json!({
        "status": "infeasible",
        "name": grasp.name,
        "model": grasp.model.as_str(),
        "reason": inf.description,
        "wrench_direction": inf.wrench_direction,
        "iterations": inf.iterations,
        "certificate_residual": inf.certificate_residual,
    }))
}

/// `grasp solve --format json` when no answer could be given.
pub fn error_json(grasp: &Grasp, e: &GraspError) -> String {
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
    to_string(&v)
}

/// `grasp check`.
pub fn check(grasp: &Grasp, rep: &CheckReport, json: bool) -> String {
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
    s
}

/// A status in words, for messages.
pub fn status_words(status: ipm::Status) -> &'static str {
    match status {
        ipm::Status::Optimal => "optimal",
        ipm::Status::PrimalInfeasible => "primal infeasible: no point satisfies the constraints",
        ipm::Status::DualInfeasible => "dual infeasible: the objective is unbounded below",
        ipm::Status::AlmostOptimal => "almost optimal: only the reduced tolerance was reached",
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
        ipm::Status::PrimalInfeasible | ipm::Status::DualInfeasible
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
