//! Shared test helpers: the Clarabel reference solver, small evaluators, contact geometry,
//! and the generator of barely feasible grasps ([`boundary`]).
#![allow(dead_code, non_snake_case)]

pub mod boundary;
pub mod clarabel_ref;

use ipm::{ConeKind, ConicProblem};

/// The slack `s = b − A x` of every block of `problem` (PSD blocks column-major, both
/// triangles), evaluated from the problem data alone.
pub fn slacks(problem: &ConicProblem, x: &[f64]) -> Vec<Vec<f64>> {
    problem
        .blocks
        .iter()
        .map(|blk| {
            let mut s = blk.b.clone();
            for e in &blk.a {
                match blk.kind {
                    ConeKind::Psd => {
                        let d = blk.dim;
                        s[e.row + e.col * d] -= e.val * x[e.var];
                        if e.row != e.col {
                            s[e.col + e.row * d] -= e.val * x[e.var];
                        }
                    }
                    _ => s[e.row] -= e.val * x[e.var],
                }
            }
            s
        })
        .collect()
}

/// How far `s` is inside block `k`'s cone: `−max|s|` for Zero blocks (0 is exact), `min s` for
/// NonNeg, `λ_min` for PSD.
pub fn cone_margin(problem: &ConicProblem, k: usize, s: &[f64]) -> f64 {
    let blk = &problem.blocks[k];
    match blk.kind {
        ConeKind::Zero => -s.iter().fold(0.0f64, |m, v| m.max(v.abs())),
        ConeKind::NonNeg => s.iter().copied().fold(f64::INFINITY, f64::min),
        ConeKind::Psd => {
            let d = blk.dim;
            let m = faer::Mat::<f64>::from_fn(d, d, |r, c| s[r + c * d]);
            m.self_adjoint_eigenvalues(faer::Side::Lower).unwrap()[0]
        }
        // A second-order cone (t, u): t − ‖u‖.
        #[allow(unreachable_patterns)]
        _ => s[0] - s[1..].iter().map(|v| v * v).sum::<f64>().sqrt(),
    }
}

/// `q'x`.
pub fn objective(problem: &ConicProblem, x: &[f64]) -> f64 {
    problem.q.iter().zip(x).map(|(a, b)| a * b).sum()
}

/// Relative difference `|a − b| / max(1, |b|)`.
pub fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1.0)
}

use grasp_model::solve::{Formulation, GraspOutcome, interpret};
use grasp_model::spec::{ContactSpec, WrenchSpec};
use grasp_model::{Grasp, GraspError, Reduction, Spec};

/// A point on the sphere of radius `radius` about the origin at longitude `theta` and height
/// `z ∈ [−1, 1]` (in radii), with the inward normal: `(position, normal)`.
pub fn sphere_point(theta: f64, z: f64, radius: f64) -> ([f64; 3], [f64; 3]) {
    let s = (1.0 - z * z).sqrt();
    let u = [s * theta.cos(), s * theta.sin(), z];
    let len = (u[0] * u[0] + u[1] * u[1] + u[2] * u[2]).sqrt();
    let u = u.map(|x| x / len);
    (u.map(|x| x * radius), u.map(|x| -x))
}

/// A point on face `face` (0..6: +x, −x, +y, −y, +z, −z) of the box with half sizes `half`
/// about the origin, at face coordinates `u, v ∈ [−1, 1]`, with the inward normal:
/// `(position, normal)`.
pub fn box_point(face: usize, u: f64, v: f64, half: [f64; 3]) -> ([f64; 3], [f64; 3]) {
    let axis = face / 2;
    let sign = [1.0, -1.0][face % 2];
    let mut p = [0.0; 3];
    let (a, b) = ((axis + 1) % 3, (axis + 2) % 3);
    p[axis] = sign * half[axis];
    p[a] = u * half[a];
    p[b] = v * half[b];
    let mut n = [0.0; 3];
    n[axis] = -sign;
    (p, n)
}

/// The spec of a grasp (contact names, tangents, torsion and weight spelled out): parsing its
/// TOML and building the grasp gives the grasp back.
pub fn spec_of(grasp: &Grasp) -> Spec {
    Spec {
        name: Some(grasp.name.clone()),
        model: grasp.model,
        margin: (grasp.margin != 0.0).then_some(grasp.margin),
        torsion_axis: Some(grasp.torsion_axis),
        // The grasp holds the model's coefficients: the thesis' law reads them as they are.
        friction_law: None,
        wrench: WrenchSpec {
            force: [grasp.wrench[0], grasp.wrench[1], grasp.wrench[2]],
            torque: [grasp.wrench[3], grasp.wrench[4], grasp.wrench[5]],
        },
        defaults: None,
        contacts: grasp
            .contacts
            .iter()
            .enumerate()
            .map(|(i, c)| ContactSpec {
                name: Some(c.name.clone()),
                position: c.position,
                normal: c.normal,
                tangents: Some([c.t1, c.t2]),
                friction: Some(c.mu),
                torsion: if grasp.contact_model(i).is_soft() {
                    c.mu_t
                } else {
                    None
                },
                weight: Some(c.weight),
                model: c.model,
                max_normal: c.max_normal,
                min_normal: c.min_normal,
                tilt: None,
            })
            .collect(),
        uncertain: Vec::new(),
    }
}

/// Runs Clarabel ([`clarabel_ref::solve`]) in place of `ipm` and passes its answer, translated
/// into an `ipm::Solution` for `formulation`, through `grasp_model::solve::interpret` — the
/// same path `grasp_model::solve` takes with our solver.
pub fn clarabel_outcome(
    grasp: &Grasp,
    formulation: Formulation,
    tol: f64,
) -> (clarabel_ref::RefAnswer, Result<GraspOutcome, GraspError>) {
    let red = match Reduction::new(grasp) {
        Ok(r) => r,
        Err(e) => return (clarabel_ref::solve(grasp, tol), Err(e)),
    };
    let ans = clarabel_ref::solve(grasp, tol);
    let status = if ans.almost_solved() {
        ipm::Status::Optimal
    } else if ans.infeasible() {
        ipm::Status::PrimalInfeasible
    } else {
        ipm::Status::MaxIterations
    };
    let blocks = clarabel_ref::lmi_duals(grasp, &ans.z);
    let (x, z) = match formulation {
        Formulation::Reduced => (red.phi_of(&ans.c), blocks),
        Formulation::FullSpace | Formulation::Structured => {
            let mut z = vec![ans.z[..6].to_vec()];
            z.extend(blocks);
            (ans.c.clone(), z)
        }
    };
    let info = ipm::Info {
        iterations: ans.iterations as usize,
        primal_objective: ans.objective,
        dual_objective: ans.objective,
        gap_abs: ans.gap_abs,
        ..ipm::Info::default()
    };
    let solution = ipm::Solution {
        status,
        x,
        s: Vec::new(),
        z,
        info,
    };
    let out = interpret(
        grasp,
        &red,
        formulation,
        &solution,
        &ipm::Settings::default(),
    );
    (ans, out)
}
