//! What `grasp bounds` and `grasp merge` print: the thesis-style table (Tables 3.x/4.x), JSON
//! (docs/interface.md §3), CSV (one row per contact and component) and an SVG chart like the thesis'
//! Figures 3.3-3.6 (per finger the nominal normal force and the lower-upper bar), written by
//! hand. Nothing here computes a bound: every number comes from the `uncertainty` crate.

use std::fmt::Write as _;

use grasp_model::Grasp;
use grasp_model::spec::{Parameter, Spec};
use serde_json::{Value, json};
use uncertainty::bounds::{Extremum, Interval, Note, Summary, Tally};
use uncertainty::exceed::{Exceedance, SAMPLE_TOLERANCE, Side, exceedances, widened};
use uncertainty::sweep::sample_fractions;
use uncertainty::vertices::gray;
use uncertainty::{Nominal, SweepResult, UncertainBox};

use crate::report::{component_names, contact_force_json};

/// Everything a bounds report shows.
pub struct View<'a> {
    /// The spec as written (its `[[uncertain]]` entries say how each interval was given).
    pub spec: &'a Spec,
    /// The nominal grasp (names, model).
    pub grasp: &'a Grasp,
    /// The box.
    pub b: &'a UncertainBox,
    /// The complete sweep result.
    pub result: &'a SweepResult,
}

/// A value as the tables print it: 6 decimals, and no "-0.000000".
fn num(v: f64) -> String {
    let v = if v.abs() < 5e-7 { 0.0 } else { v };
    format!("{v:.6}")
}

/// A parameter value, short: 10 decimals with trailing zeros dropped (`-0.11`, not
/// `-0.11000000000000001`), or scientific below 1e-4.
fn short(v: f64) -> String {
    if v != 0.0 && v.abs() < 1e-4 {
        return format!("{v:e}");
    }
    let s = format!("{v:.10}");
    let s = s.trim_end_matches('0').trim_end_matches('.');
    if s == "-0" { "0".into() } else { s.into() }
}

/// `the 1 feasible vertex`, `the 3 feasible vertices`.
pub(crate) fn feasible_vertices(n: u64) -> String {
    format!(
        "{n} feasible {}",
        if n == 1 { "vertex" } else { "vertices" }
    )
}

/// `[a, b, ...]` with [`short`] numbers.
pub(crate) fn short_list(v: &[f64]) -> String {
    format!(
        "[{}]",
        v.iter().map(|x| short(*x)).collect::<Vec<_>>().join(", ")
    )
}

/// One line of `grasp bounds --verbose` for a solved point: which point (vertex number and
/// signs, or sample number) at which values, how it ended, the iterations and the start.
pub(crate) fn point_line(b: &UncertainBox, p: &uncertainty::PointLog) -> String {
    let which = if p.sample {
        format!("sample {}", p.point)
    } else {
        let mask = gray(p.point);
        let signs: String = (0..b.k())
            .map(|j| if mask >> j & 1 == 1 { '+' } else { '-' })
            .collect();
        format!("vertex {} ({signs})", p.point)
    };
    let end = match p.end {
        uncertainty::PointLogEnd::Optimal(objective) => format!("optimal, p* = {objective:.10}"),
        uncertainty::PointLogEnd::Infeasible(why) => format!("infeasible: {why}"),
        uncertainty::PointLogEnd::Failed(why) => format!("no answer: {why}"),
    };
    let start = if p.work.warm_kept > 0 {
        ", warm start"
    } else if p.work.warm_discarded > 0 {
        ", warm start discarded, solved cold"
    } else {
        ""
    };
    format!(
        "{which} = {}: {end}; {} iterations{start}",
        short_list(p.values),
        p.work.iterations
    )
}

/// The nominal answer in one line, for `grasp bounds --verbose`.
pub(crate) fn nominal_line(n: &Nominal) -> String {
    match n {
        Nominal::Optimal {
            objective,
            iterations,
            ..
        } => format!("nominal: optimal, p* = {objective:.10}; {iterations} iterations"),
        Nominal::Infeasible { reason } => format!("nominal: infeasible: {reason}"),
        Nominal::Failed { reason } => format!("nominal: no answer: {reason}"),
    }
}

/// Drops the padding at the ends of lines.
fn trim_lines(s: &str) -> String {
    let mut out = String::with_capacity(s.len());
    for line in s.lines() {
        out.push_str(line.trim_end());
        out.push('\n');
    }
    out
}

impl View<'_> {
    fn k(&self) -> usize {
        self.b.k()
    }

    /// A vertex as one sign per parameter: `-` lower end, `+` upper end.
    fn signs(&self, vertex: u64) -> String {
        let mask = gray(vertex);
        (0..self.k())
            .map(|j| if mask >> j & 1 == 1 { '+' } else { '-' })
            .collect()
    }

    /// The contact and the component within it of stacked component `j` (contacts of mixed
    /// models have 3 or 4 components each).
    fn contact_of(&self, j: usize) -> (usize, usize) {
        let ranges = self.grasp.ranges();
        let i = ranges.iter().position(|r| r.contains(&j)).unwrap_or(0);
        (i, j - ranges[i].start)
    }

    fn sample_values(&self, sample: u64) -> Vec<f64> {
        let o = &self.result.options;
        self.b
            .interior_values(&sample_fractions(o.seed, sample, self.k()))
    }

    fn has_samples(&self) -> bool {
        self.result.options.samples > 0
    }

    /// Sample bounds and where they leave the vertex bounds (both over the returned points).
    fn sample_check(&self) -> Option<(&Summary, &Summary, Vec<Exceedance>)> {
        let v = self.result.vertex.bounds.as_ref()?;
        let s = self.result.sample.bounds.as_ref()?;
        Some((v, s, exceedances(v, s)))
    }

    /// Sample face bounds against vertex face bounds (`--face` with samples).
    fn sample_face_check(&self) -> Option<(&Summary, &Summary, Vec<Exceedance>)> {
        let v = self.result.vertex.face_bounds.as_ref()?;
        let s = self.result.sample.face_bounds.as_ref()?;
        Some((v, s, exceedances(v, s)))
    }

    fn component_label(&self, j: usize) -> (String, &'static str) {
        let (i, t) = self.contact_of(j);
        (
            self.grasp.contacts[i].name.clone(),
            component_names(self.grasp)[t],
        )
    }

    fn nominal_forces(&self) -> Option<&Vec<Vec<f64>>> {
        match &self.result.nominal {
            Nominal::Optimal { forces, .. } => Some(forces),
            _ => None,
        }
    }
}

/// The short name of a contact's parameter (`x`, `mu`, ...) for the sigma column.
fn short_name(p: Parameter) -> &'static str {
    match p {
        Parameter::Position { axis, .. } => ["x", "y", "z"][axis],
        Parameter::Friction { .. } => "mu",
        Parameter::Torsion { .. } => "mu_t",
        Parameter::Weight { .. } => "w",
        Parameter::MaxNormal { .. } => "max",
        Parameter::MinNormal { .. } => "min",
        Parameter::Tilt { about: 0, .. } => "tilt t1",
        Parameter::Tilt { .. } => "tilt t2",
        Parameter::Force { .. } | Parameter::Torque { .. } => "",
    }
}

/// The sigma column of contact `i`: its parameters' uncertainty, `x 0.1` for a relative 0.1
/// (the thesis' Δ_j), `x ±0.01` for an absolute one, `x [lo, hi]` for an interval.
fn sigma(v: &View, i: usize) -> String {
    let entries: Vec<String> =
        v.b.contact_parameters(i)
            .into_iter()
            .map(|(_, p)| {
                let u = &v.spec.uncertain[p.entry];
                let name = short_name(p.parameter);
                if let Some(s) = u.relative {
                    format!("{name} {s}")
                } else if let Some(d) = u.absolute {
                    format!("{name} ±{d}")
                } else {
                    format!("{name} [{}, {}]", short(p.lower), short(p.upper))
                }
            })
            .collect();
    if entries.is_empty() {
        "-".into()
    } else {
        entries.join(", ")
    }
}

fn notes_table(s: &mut String, v: &View, notes: &[Note], count: u64, what: &str) {
    for n in notes {
        let _ = writeln!(
            s,
            "  {what} {} ({}): {}",
            n.point,
            v.signs(n.point),
            n.reason
        );
    }
    if count > notes.len() as u64 {
        let _ = writeln!(s, "  ... and {} more", count - notes.len() as u64);
    }
}

/// The human-readable report.
pub fn table(v: &View) -> String {
    let r = v.result;
    let t = &r.vertex;
    let mut s = String::new();
    if !v.grasp.name.is_empty() {
        let _ = writeln!(s, "{}", v.grasp.name);
    }
    let _ = writeln!(
        s,
        "model {}, {} contacts, {} uncertain parameters: 2^{} = {} vertices",
        v.grasp.model,
        v.grasp.contacts.len(),
        v.k(),
        v.k(),
        r.vertices
    );
    let _ = writeln!(
        s,
        "vertices: {} optimal, {} infeasible, {} not converged",
        t.optimal, t.infeasible, t.failed
    );
    if t.infeasible > 0 {
        let _ = writeln!(
            s,
            "\nINFEASIBLE at {} of {} vertices: the grasp cannot hold there. Every bound below is \
             over the {} only.",
            t.infeasible,
            r.vertices,
            feasible_vertices(t.optimal)
        );
        notes_table(&mut s, v, &t.infeasible_points, t.infeasible, "vertex");
    }
    if t.failed > 0 {
        let _ = writeln!(
            s,
            "\nNOT CONVERGED at {} of {} vertices: the solver gave no trustworthy answer there, and \
             none of its numbers is in any bound below.",
            t.failed, r.vertices
        );
        notes_table(&mut s, v, &t.failed_points, t.failed, "vertex");
    }

    // The parameters.
    let _ = writeln!(s);
    let pw =
        v.b.parameters()
            .iter()
            .map(|p| p.parameter.to_string().len())
            .max()
            .unwrap_or(9)
            .max(9);
    let _ = writeln!(
        s,
        "{:>3}  {:<pw$} {:>12} {:>12} {:>12}  given as",
        "#", "parameter", "nominal", "lower", "upper"
    );
    for ((j, p), nominal) in
        v.b.parameters()
            .iter()
            .enumerate()
            .zip(v.b.nominal_values())
    {
        let _ = writeln!(
            s,
            "{:>3}  {:<pw$} {:>12} {:>12} {:>12}  {}",
            j + 1,
            p.parameter.to_string(),
            short(nominal),
            short(p.lower),
            short(p.upper),
            v.spec.uncertain[p.entry].given_as()
        );
    }
    if v.k() > 0 {
        let _ = writeln!(
            s,
            "A vertex is written as one sign per parameter, in this order: - lower end, + upper end."
        );
    }

    // The thesis' table: per finger the nominal c*, sigma, lower and upper normal force.
    let face = t.face_bounds.as_ref();
    let _ = writeln!(
        s,
        "\nnormal force c_i1 over the vertices (the thesis' Tables 3.x/4.x){}",
        if face.is_some() {
            "; face: over each vertex's whole optimal face"
        } else {
            ""
        }
    );
    let nw = v
        .grasp
        .contacts
        .iter()
        .map(|c| c.name.len())
        .max()
        .unwrap_or(6)
        .max(6);
    let nominal_text: Vec<String> = (0..v.grasp.contacts.len())
        .map(|i| match &r.nominal {
            Nominal::Optimal { forces, .. } => format!(
                "({})",
                forces[i]
                    .iter()
                    .map(|x| num(*x))
                    .collect::<Vec<_>>()
                    .join(", ")
            ),
            Nominal::Infeasible { .. } => "(infeasible)".into(),
            Nominal::Failed { .. } => "(not converged)".into(),
        })
        .collect();
    let cw = nominal_text
        .iter()
        .map(|x| x.len())
        .max()
        .unwrap_or(10)
        .max(10);
    let sigmas: Vec<String> = (0..v.grasp.contacts.len()).map(|i| sigma(v, i)).collect();
    let sw = sigmas.iter().map(|x| x.len()).max().unwrap_or(5).max(5);
    let _ = write!(
        s,
        "{:<nw$}  {:<cw$}  {:<sw$} {:>12} {:>12}",
        "finger", "nominal c*", "sigma", "lower", "upper"
    );
    if face.is_some() {
        let _ = write!(s, " {:>12} {:>12}", "face lower", "face upper");
    }
    s.push('\n');
    for (i, c) in v.grasp.contacts.iter().enumerate() {
        let _ = write!(
            s,
            "{:<nw$}  {:<cw$}  {:<sw$}",
            c.name, nominal_text[i], sigmas[i]
        );
        match &t.bounds {
            Some(b) => {
                let iv = b.components[v.grasp.offset(i)];
                let _ = write!(
                    s,
                    " {:>12} {:>12}",
                    num(iv.lower.value),
                    num(iv.upper.value)
                );
            }
            None => {
                let _ = write!(s, " {:>12} {:>12}", "-", "-");
            }
        }
        if let Some(f) = face {
            let iv = f.components[v.grasp.offset(i)];
            let _ = write!(
                s,
                " {:>12} {:>12}",
                num(iv.lower.value),
                num(iv.upper.value)
            );
        }
        s.push('\n');
    }
    let nominal_p = match &r.nominal {
        Nominal::Optimal { objective, .. } => format!("{objective:.7}"),
        Nominal::Infeasible { reason } => format!("none (infeasible: {reason})"),
        Nominal::Failed { reason } => format!("none (not converged: {reason})"),
    };
    match &t.bounds {
        Some(b) => {
            let p = b.objective;
            let _ = writeln!(
                s,
                "\np*: nominal {nominal_p}; over the vertices [{:.7}, {:.7}] (at {} and {})",
                p.lower.value,
                p.upper.value,
                v.signs(p.lower.point),
                v.signs(p.upper.point)
            );
        }
        None => {
            let _ = writeln!(s, "\np*: nominal {nominal_p}; no vertex has an optimum");
        }
    }

    // Every component with the attaining vertices.
    if let Some(b) = &t.bounds {
        let vw = v.k().max(9);
        let _ = writeln!(
            s,
            "\nevery component over the vertices, with the vertex attaining each bound"
        );
        let _ = write!(
            s,
            "{:<nw$}  {:<9} {:>12}  {:<vw$} {:>12}  {:<vw$}",
            "contact", "component", "lower", "at vertex", "upper", "at vertex"
        );
        if face.is_some() {
            let _ = write!(s, " {:>12} {:>12}", "face lower", "face upper");
        }
        s.push('\n');
        for (j, iv) in b.components.iter().enumerate() {
            let (name, comp) = v.component_label(j);
            let _ = write!(
                s,
                "{:<nw$}  {:<9} {:>12}  {:<vw$} {:>12}  {:<vw$}",
                name,
                comp,
                num(iv.lower.value),
                v.signs(iv.lower.point),
                num(iv.upper.value),
                v.signs(iv.upper.point)
            );
            if let Some(f) = face {
                let fv = f.components[j];
                let _ = write!(
                    s,
                    " {:>12} {:>12}",
                    num(fv.lower.value),
                    num(fv.upper.value)
                );
            }
            s.push('\n');
        }
        if face.is_some() {
            let _ = writeln!(
                s,
                "face: at each vertex the least and greatest value of the component over all \
                 optimal forces (objective within 1e-7 max(1, |p*|) of p*), then over the vertices"
            );
        }
    }

    if v.has_samples() {
        samples_table(&mut s, v, nw);
    }

    let w = t.work;
    let _ = writeln!(
        s,
        "\nwork: {} vertex solves, {} interior-point iterations ({:.2} per vertex); {} started \
         from the previous vertex ({} of those redone cold); chunks of {} vertices",
        w.solves,
        w.iterations,
        if w.solves > 0 {
            w.iterations as f64 / w.solves as f64
        } else {
            0.0
        },
        w.warm_kept + w.warm_discarded,
        w.warm_discarded,
        r.options.chunk
    );
    if w.face_iterations > 0 {
        let _ = writeln!(
            s,
            "      {} iterations in the optimal-face LPs",
            w.face_iterations
        );
    }
    trim_lines(&s)
}

fn samples_table(s: &mut String, v: &View, nw: usize) {
    let r = v.result;
    let t: &Tally = &r.sample;
    let _ = writeln!(
        s,
        "\ninterior samples: {} (seed {}): {} optimal, {} infeasible, {} not converged",
        r.options.samples, r.options.seed, t.optimal, t.infeasible, t.failed
    );
    if t.infeasible > 0 {
        let _ = writeln!(
            s,
            "INFEASIBLE at {} samples inside the box: the grasp fails between the vertices.",
            t.infeasible
        );
        for n in &t.infeasible_points {
            let _ = writeln!(
                s,
                "  sample {} at {}: {}",
                n.point,
                short_list(&v.sample_values(n.point)),
                n.reason
            );
        }
    }
    if t.failed > 0 {
        let _ = writeln!(s, "NOT CONVERGED at {} samples (in no bound).", t.failed);
        for n in &t.failed_points {
            let _ = writeln!(s, "  sample {}: {}", n.point, n.reason);
        }
    }
    for (label, check) in [
        ("", v.sample_check()),
        (" (optimal faces)", v.sample_face_check()),
    ] {
        let Some((vb, sb, found)) = check else {
            continue;
        };
        if found.is_empty() {
            let _ = writeln!(
                s,
                "no sample left the vertex bounds{label} (by more than {SAMPLE_TOLERANCE:e} (1 + largest force))"
            );
            continue;
        }
        let _ = writeln!(
            s,
            "SAMPLES BEYOND THE VERTEX BOUNDS{label}: the vertex bounds are only an inner \
             approximation (the optimum is not monotone in the parameters); widened bounds:"
        );
        let _ = writeln!(
            s,
            "{:<nw$}  {:<9} {:<6} {:>12} {:>12} {:>8}  {:<25}  sample at",
            "contact", "component", "side", "vertex bound", "sample", "sample #", "widened bound"
        );
        let wide = widened(vb, sb);
        for e in &found {
            let (name, comp, iv) = match e.component {
                Some(j) => {
                    let (n, c) = v.component_label(j);
                    (n, c, wide.components[j])
                }
                None => ("p*".to_string(), "", wide.objective),
            };
            let _ = writeln!(
                s,
                "{:<nw$}  {:<9} {:<6} {:>12} {:>12} {:>8}  {:<25}  {}",
                name,
                comp,
                match e.side {
                    Side::Below => "below",
                    Side::Above => "above",
                },
                num(e.vertex.value),
                num(e.sample.value),
                e.sample.point,
                format!("[{}, {}]", num(iv.lower.value), num(iv.upper.value)),
                short_list(&v.sample_values(e.sample.point))
            );
        }
    }
}

// ---------------------------------------------------------------- JSON

fn vertex_json(v: &View, e: &Extremum) -> Value {
    json!({ "vertex": e.point, "signs": v.signs(e.point), "values": v.b.vertex_values(e.point) })
}

fn sample_json(v: &View, e: &Extremum) -> Value {
    json!({ "sample": e.point, "values": v.sample_values(e.point) })
}

fn interval_json(v: &View, iv: &Interval, at: fn(&View, &Extremum) -> Value) -> Value {
    json!({
        "lower": iv.lower.value,
        "upper": iv.upper.value,
        "lower_at": at(v, &iv.lower),
        "upper_at": at(v, &iv.upper),
    })
}

fn contacts_json(v: &View, b: &Summary, at: fn(&View, &Extremum) -> Value) -> Value {
    let contacts: Vec<Value> = v
        .grasp
        .contacts
        .iter()
        .zip(v.grasp.ranges())
        .map(|(c, range)| {
            let start = range.start;
            let comps: Vec<Value> = range
                .map(|j| {
                    let t = j - start;
                    let mut x = interval_json(v, &b.components[j], at);
                    x["component"] = json!(component_names(v.grasp)[t]);
                    x
                })
                .collect();
            json!({
                "name": c.name,
                "normal": interval_json(v, &b.components[start], at),
                "components": comps,
            })
        })
        .collect();
    Value::Array(contacts)
}

fn notes_json(v: &View, notes: &[Note], vertex: bool) -> Value {
    Value::Array(
        notes
            .iter()
            .map(|n| {
                if vertex {
                    json!({ "vertex": n.point, "signs": v.signs(n.point),
                            "values": v.b.vertex_values(n.point), "reason": n.reason })
                } else {
                    json!({ "sample": n.point, "values": v.sample_values(n.point),
                            "reason": n.reason })
                }
            })
            .collect(),
    )
}

fn exceed_json(v: &View, found: &[Exceedance]) -> Value {
    Value::Array(
        found
            .iter()
            .map(|e| {
                let (contact, component) = match e.component {
                    Some(j) => {
                        let (n, c) = v.component_label(j);
                        (json!(n), json!(c))
                    }
                    None => (Value::Null, json!("objective")),
                };
                json!({
                    "contact": contact,
                    "component": component,
                    "side": match e.side { Side::Below => "below", Side::Above => "above" },
                    "vertex_bound": e.vertex.value,
                    "vertex_at": vertex_json(v, &e.vertex),
                    "sample_value": e.sample.value,
                    "sample_at": sample_json(v, &e.sample),
                })
            })
            .collect(),
    )
}

/// The JSON report (docs/interface.md §3's fields and more).
pub fn json(v: &View) -> String {
    let r = v.result;
    let t = &r.vertex;
    let parameters: Vec<Value> =
        v.b.parameters()
            .iter()
            .zip(v.b.nominal_values())
            .map(|(p, nominal)| {
                json!({
                    "parameter": p.parameter.to_string(),
                    "nominal": nominal,
                    "lower": p.lower,
                    "upper": p.upper,
                    "given_as": v.spec.uncertain[p.entry].given_as(),
                })
            })
            .collect();
    let nominal = match &r.nominal {
        Nominal::Optimal {
            forces,
            objective,
            iterations,
        } => json!({
            "status": "optimal",
            "objective": objective,
            "iterations": iterations,
            // Zeros are set already (uncertainty::Nominal).
            "contacts": v.grasp.contacts.iter().zip(forces)
                .map(|(c, f)| contact_force_json(c, f, 0.0)).collect::<Vec<_>>(),
        }),
        Nominal::Infeasible { reason } => json!({ "status": "infeasible", "reason": reason }),
        Nominal::Failed { reason } => json!({ "status": "not_converged", "reason": reason }),
    };
    let bounds_over = if t.optimal == 0 {
        "no vertex: none is feasible with a converged solve".to_string()
    } else if t.infeasible + t.failed == 0 {
        "all vertices".to_string()
    } else {
        format!(
            "the {} feasible vertices only ({} infeasible, {} not converged)",
            t.optimal, t.infeasible, t.failed
        )
    };
    let mut out = json!({
        "name": v.grasp.name,
        "model": v.grasp.model.as_str(),
        "vertices": r.vertices,
        "feasible_vertices": t.optimal,
        "infeasible_vertices": t.infeasible,
        "unconverged_vertices": t.failed,
        "bounds_over": bounds_over,
        "parameters": parameters,
        "nominal": nominal,
        "objective": t.bounds.as_ref().map(|b| interval_json(v, &b.objective, vertex_json)),
        "contacts": t.bounds.as_ref().map(|b| contacts_json(v, b, vertex_json)),
        "infeasible": notes_json(v, &t.infeasible_points, true),
        "unconverged": notes_json(v, &t.failed_points, true),
        "work": {
            "solves": t.work.solves,
            "iterations": t.work.iterations,
            "warm_started": t.work.warm_kept + t.work.warm_discarded,
            "warm_redone_cold": t.work.warm_discarded,
            "face_iterations": t.work.face_iterations,
            "chunk": r.options.chunk,
            "warm_start": serde_json::to_value(r.options.warm_start).unwrap_or(Value::Null),
        },
    });
    if let Some(f) = &t.face_bounds {
        out["face"] = json!({
            "objective_slack": "1e-7 max(1, |p*|)",
            "contacts": contacts_json(v, f, vertex_json),
        });
    }
    if v.has_samples() {
        let st = &r.sample;
        let mut samples = json!({
            "count": r.options.samples,
            "seed": r.options.seed,
            "optimal": st.optimal,
            "infeasible": st.infeasible,
            "unconverged": st.failed,
            "infeasible_samples": notes_json(v, &st.infeasible_points, false),
            "unconverged_samples": notes_json(v, &st.failed_points, false),
            "tolerance": format!("{SAMPLE_TOLERANCE:e} (1 + largest force)"),
            "bounds": st.bounds.as_ref().map(|b| json!({
                "objective": interval_json(v, &b.objective, sample_json),
                "contacts": contacts_json(v, b, sample_json),
            })),
        });
        if let Some((vb, sb, found)) = v.sample_check() {
            samples["beyond_vertex_bounds"] = exceed_json(v, &found);
            let w = widened(vb, sb);
            samples["widened"] = json!({
                "objective": { "lower": w.objective.lower.value, "upper": w.objective.upper.value },
                "contacts": v.grasp.ranges().into_iter().map(|r| w.components[r].iter()
                    .map(|iv| json!({ "lower": iv.lower.value, "upper": iv.upper.value }))
                    .collect::<Vec<_>>()).collect::<Vec<_>>(),
            });
        }
        if let Some((_, _, found)) = v.sample_face_check() {
            samples["beyond_vertex_face_bounds"] = exceed_json(v, &found);
        }
        out["samples"] = samples;
    }
    let mut s = serde_json::to_string_pretty(&out).expect("JSON values always serialise");
    s.push('\n');
    s
}

// ---------------------------------------------------------------- CSV

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n', '\r']) {
        format!("\"{}\"", s.replace('"', "\"\""))
    } else {
        s.to_string()
    }
}

/// One row per contact and component: nominal, lower, upper, the attaining vertices (signs),
/// and the face and sample bounds when computed. Numbers in shortest round-trip form.
pub fn csv(v: &View) -> String {
    let r = v.result;
    let t = &r.vertex;
    let face = t.face_bounds.as_ref();
    let samples = if v.has_samples() {
        r.sample.bounds.as_ref()
    } else {
        None
    };
    let mut s = String::from("contact,component,nominal,lower,upper,lower_vertex,upper_vertex");
    if face.is_some() {
        s.push_str(",face_lower,face_upper");
    }
    if v.has_samples() {
        s.push_str(",sample_lower,sample_upper");
    }
    s.push('\n');
    let nominal = v.nominal_forces();
    for j in 0..v.grasp.components() {
        let (name, comp) = v.component_label(j);
        let _ = write!(s, "{},{}", csv_field(&name), comp);
        match nominal {
            Some(f) => {
                let (i, t) = v.contact_of(j);
                let _ = write!(s, ",{}", f[i][t]);
            }
            None => s.push(','),
        }
        match &t.bounds {
            Some(b) => {
                let iv = b.components[j];
                let _ = write!(
                    s,
                    ",{},{},{},{}",
                    iv.lower.value,
                    iv.upper.value,
                    v.signs(iv.lower.point),
                    v.signs(iv.upper.point)
                );
            }
            None => s.push_str(",,,,"),
        }
        if let Some(f) = face {
            let _ = write!(
                s,
                ",{},{}",
                f.components[j].lower.value, f.components[j].upper.value
            );
        }
        if v.has_samples() {
            match samples {
                Some(b) => {
                    let _ = write!(
                        s,
                        ",{},{}",
                        b.components[j].lower.value, b.components[j].upper.value
                    );
                }
                None => s.push_str(",,"),
            }
        }
        s.push('\n');
    }
    s
}

// ---------------------------------------------------------------- SVG

fn xml(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// A value as the chart labels it: 4 significant digits (scientific outside 1e-3..1e5), no
/// "-0".
fn sig4(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return if v.is_finite() {
            "0".into()
        } else {
            v.to_string()
        };
    }
    let mag = v.abs().log10().floor() as i32;
    let s = if (-3..5).contains(&mag) {
        format!("{:.*}", (3 - mag).max(0) as usize, v)
    } else {
        format!("{v:.3e}")
    };
    if s.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        "0".into()
    } else {
        s
    }
}

/// The SI unit of a parameter (docs/theory.md §1), with a leading space, or "" for the
/// dimensionless ones.
fn unit_of(parameter: &str, model: grasp_model::FrictionModel) -> &'static str {
    if parameter.contains(".position.") {
        " m"
    } else if parameter.starts_with("wrench.force") {
        " N"
    } else if parameter.starts_with("wrench.torque") {
        " N·m"
    } else if parameter.ends_with(".torsion") {
        match model {
            grasp_model::FrictionModel::SoftElliptic => " m²",
            _ => " m",
        }
    } else {
        ""
    }
}

/// A tick value of a grid with spacing `step`: the decimals the step needs and no more.
fn tick_label(tick: f64, step: f64) -> String {
    let decimals = (-step.log10().floor()).max(0.0) as usize;
    let s = format!("{:.*}", decimals, (tick / step).round() * step);
    if s.trim_start_matches('-')
        .chars()
        .all(|c| c == '0' || c == '.')
    {
        "0".into()
    } else {
        s
    }
}

/// A tick step of 1, 2 or 5 times a power of ten giving about five ticks over `span`.
fn tick_step(span: f64) -> f64 {
    let raw = (span / 5.0).max(1e-12);
    let p = 10f64.powf(raw.log10().floor());
    let f = raw / p;
    p * if f <= 1.0 {
        1.0
    } else if f <= 2.0 {
        2.0
    } else if f <= 5.0 {
        5.0
    } else {
        10.0
    }
}

/// The chart of the thesis' Figures 3.3-3.6: per finger its nominal normal force (a dot) and
/// the bar from the lower to the upper bound over the vertices; the samples' widened range
/// (dashed) and the optimal-face range (outline) when computed.
pub fn svg(v: &View) -> String {
    let r = v.result;
    let m = v.grasp.contacts.len();
    // Below the plot: the uncertain parameters, one line each (at most LISTED).
    const LISTED: usize = 12;
    let params = v.b.parameters();
    let listed = params.len().min(LISTED) + usize::from(params.len() > LISTED);
    let (w, h) = (
        (160.0 + 150.0 * m as f64).max(680.0),
        420.0 + 16.0 * (listed as f64 + 1.0),
    );
    let plot_bottom = 420.0 - 60.0;
    let (left, right, top) = (80.0, 20.0, 60.0);
    let normal = |b: &Summary, i: usize| b.components[v.grasp.offset(i)];
    let bounds = r.vertex.bounds.as_ref();
    let face = r.vertex.face_bounds.as_ref();
    let wide = v.sample_check().map(|(vb, sb, _)| widened(vb, sb));
    let nominal = v.nominal_forces();
    // The value range shown: every value drawn, and 0.
    let mut lo: f64 = 0.0;
    let mut hi: f64 = 0.0;
    for i in 0..m {
        for b in [bounds, face, wide.as_ref()].into_iter().flatten() {
            lo = lo.min(normal(b, i).lower.value);
            hi = hi.max(normal(b, i).upper.value);
        }
        if let Some(f) = nominal {
            lo = lo.min(f[i][0]);
            hi = hi.max(f[i][0]);
        }
    }
    // Solver noise below zero (a finger carrying nothing, -1e-9) does not get an axis of its own.
    if lo > -1e-6 * hi.abs().max(1.0) {
        lo = 0.0;
    }
    if hi - lo < 1e-9 {
        hi = lo + 1.0;
    }
    let step = tick_step(hi - lo);
    let lo = (lo / step).floor() * step;
    let hi = (hi / step).ceil() * step;
    let plot_h = plot_bottom - top;
    let y = |val: f64| top + plot_h * (hi - val) / (hi - lo);
    let x = |i: usize| left + 60.0 + 150.0 * i as f64;
    let mut s = String::new();
    let _ = writeln!(
        s,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{h}" viewBox="0 0 {w} {h}" font-family="sans-serif" font-size="12">"#
    );
    let _ = writeln!(s, r#"<rect width="{w}" height="{h}" fill="white"/>"#);
    let title = if v.grasp.name.is_empty() {
        "Normal-force bounds".to_string()
    } else {
        v.grasp.name.clone()
    };
    let _ = writeln!(
        s,
        r#"<text x="{}" y="22" text-anchor="middle" font-size="14">{}</text>"#,
        w / 2.0,
        xml(&title)
    );
    let _ = writeln!(
        s,
        r##"<text x="{}" y="40" text-anchor="middle" fill="#444">normal force c_i1: nominal (dot), bounds over the {} vertices (bar){}{}</text>"##,
        w / 2.0,
        r.vertices,
        if face.is_some() {
            ", optimal faces (outline)"
        } else {
            ""
        },
        if wide.is_some() {
            ", with samples (dashed)"
        } else {
            ""
        }
    );
    // Axis, its label and the grid.
    let _ = writeln!(
        s,
        r#"<line x1="{left}" y1="{top}" x2="{left}" y2="{plot_bottom}" stroke="black"/>"#
    );
    let mid = 0.5 * (top + plot_bottom);
    let _ = writeln!(
        s,
        r#"<text x="18" y="{mid}" text-anchor="middle" transform="rotate(-90 18 {mid})">normal force [N]</text>"#
    );
    let mut tick = lo;
    while tick <= hi + step * 1e-6 {
        let ty = y(tick);
        let _ = writeln!(
            s,
            r##"<line x1="{}" y1="{ty:.2}" x2="{}" y2="{ty:.2}" stroke="#ddd"/><text x="{}" y="{:.2}" text-anchor="end">{}</text>"##,
            left,
            w - right,
            left - 6.0,
            ty + 4.0,
            xml(&tick_label(tick, step))
        );
        tick += step;
    }
    let _ = writeln!(
        s,
        r#"<line x1="{left}" y1="{:.2}" x2="{}" y2="{:.2}" stroke="black"/>"#,
        y(0.0),
        w - right,
        y(0.0)
    );
    for (i, c) in v.grasp.contacts.iter().enumerate() {
        let cx = x(i);
        if let Some(f) = face {
            let iv = normal(f, i);
            let _ = writeln!(
                s,
                r##"<rect x="{:.2}" y="{:.2}" width="44" height="{:.2}" fill="none" stroke="#888" stroke-width="1.5"/>"##,
                cx - 22.0,
                y(iv.upper.value),
                (y(iv.lower.value) - y(iv.upper.value)).max(0.5)
            );
        }
        if let Some(wb) = &wide {
            let iv = normal(wb, i);
            let _ = writeln!(
                s,
                r##"<rect x="{:.2}" y="{:.2}" width="36" height="{:.2}" fill="none" stroke="#c60" stroke-dasharray="4 3"/>"##,
                cx - 18.0,
                y(iv.upper.value),
                (y(iv.lower.value) - y(iv.upper.value)).max(0.5)
            );
        }
        if let Some(b) = bounds {
            let iv = normal(b, i);
            let (yt, yb) = (y(iv.upper.value), y(iv.lower.value));
            let _ = writeln!(
                s,
                r##"<rect x="{:.2}" y="{yt:.2}" width="28" height="{:.2}" fill="#9cc3e6" stroke="#2b6ca3"/>"##,
                cx - 14.0,
                (yb - yt).max(0.5)
            );
            let (ut, lt) = (sig4(iv.upper.value), sig4(iv.lower.value));
            if yb - yt >= 12.0 {
                let _ = writeln!(
                    s,
                    r#"<text x="{:.2}" y="{:.2}" font-size="10">{ut}</text><text x="{:.2}" y="{:.2}" font-size="10">{lt}</text>"#,
                    cx + 24.0,
                    yt + 4.0,
                    cx + 24.0,
                    yb + 4.0,
                );
            } else {
                // Too short a bar for two labels.
                let text = if ut == lt { ut } else { format!("{lt}-{ut}") };
                let _ = writeln!(
                    s,
                    r#"<text x="{:.2}" y="{:.2}" font-size="10">{text}</text>"#,
                    cx + 24.0,
                    0.5 * (yt + yb) + 4.0,
                );
            }
        }
        if let Some(f) = nominal {
            let _ = writeln!(
                s,
                r##"<circle cx="{cx:.2}" cy="{:.2}" r="4" fill="#c00"><title>nominal {} N</title></circle>"##,
                y(f[i][0]),
                sig4(f[i][0])
            );
        }
        let _ = writeln!(
            s,
            r#"<text x="{cx:.2}" y="{}" text-anchor="middle">{}</text>"#,
            plot_bottom + 20.0,
            xml(&c.name)
        );
    }
    let mut line_y = plot_bottom + 48.0;
    let _ = writeln!(
        s,
        r#"<text x="{left}" y="{line_y}">uncertain parameters ({} vertices):</text>"#,
        r.vertices
    );
    for p in params.iter().take(LISTED) {
        line_y += 16.0;
        let _ = writeln!(
            s,
            r##"<text x="{}" y="{line_y}" fill="#444">{}</text>"##,
            left + 12.0,
            xml(&format!(
                "{} in [{}, {}]{} ({})",
                p.parameter,
                short(p.lower),
                short(p.upper),
                unit_of(&p.parameter.to_string(), v.grasp.model),
                v.spec.uncertain[p.entry].given_as()
            ))
        );
    }
    if params.len() > LISTED {
        line_y += 16.0;
        let _ = writeln!(
            s,
            r##"<text x="{}" y="{line_y}" fill="#444">and {} more (see the report)</text>"##,
            left + 12.0,
            params.len() - LISTED
        );
    }
    s.push_str("</svg>\n");
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chart_numbers_have_four_significant_digits() {
        assert_eq!(sig4(2.460874), "2.461");
        assert_eq!(sig4(3.980078), "3.980");
        assert_eq!(sig4(-0.0123456), "-0.01235");
        assert_eq!(sig4(1234.5678), "1235");
        assert_eq!(sig4(123456.0), "1.235e5");
        assert_eq!(sig4(-1e-9), "-1.000e-9");
        assert_eq!(sig4(0.0), "0");
        assert_eq!(tick_label(0.30000000000000004, 0.1), "0.3");
        assert_eq!(tick_label(-0.0, 0.5), "0");
        assert_eq!(tick_label(2.0, 1.0), "2");
        assert_eq!(tick_label(0.025, 0.005), "0.025");
    }
}
