//! Shared by the benches: the grasps they time and the Clarabel reference (the same file the
//! grasp-model tests use, included rather than copied).
#![allow(dead_code, non_snake_case)]

#[path = "../../crates/grasp-model/tests/common/clarabel_ref.rs"]
pub mod clarabel_ref;

use grasp_model::{Contact, FrictionModel, Grasp};

/// `m` contacts spread over a sphere of radius 5 cm (Fibonacci lattice, deterministic),
/// inward normals, μ = 0.5 (μ_t = 0.05 for soft models), holding 1 kg against gravity with a
/// small torque.
pub fn sphere_grasp(model: FrictionModel, m: usize) -> Grasp {
    let r = 0.05;
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    let contacts = (0..m).map(|i| {
        let y = 1.0 - 2.0 * (i as f64 + 0.5) / m as f64;
        let rad = (1.0 - y * y).sqrt();
        let th = golden * i as f64;
        let p = [r * rad * th.cos(), r * y, r * rad * th.sin()];
        let n = [-p[0] / r, -p[1] / r, -p[2] / r];
        let c = Contact::new(p, n, 0.5);
        if model.is_soft() {
            c.with_torsion(0.05)
        } else {
            c
        }
    });
    Grasp::builder(model)
        .name(format!("{m} contacts on a sphere ({model})"))
        .wrench([0.1, 0.0, -9.81, 0.0, 0.02, 0.01])
        .contacts(contacts)
        .build()
        .expect("valid sphere grasp")
}

/// The problems both benches time: name and grasp.
pub fn cases() -> Vec<(String, Grasp)> {
    let mut v = vec![
        (
            "thesis LP (Example 1)".to_string(),
            grasp_model::reference::example1(),
        ),
        (
            "thesis SDP (Example 2)".to_string(),
            grasp_model::reference::example2(),
        ),
    ];
    for m in [4, 8, 16, 32, 64, 128, 256] {
        v.push((
            format!("point-cone m={m}"),
            sphere_grasp(FrictionModel::PointCone, m),
        ));
    }
    for m in [4, 16, 64, 256] {
        v.push((
            format!("point-pyramid m={m}"),
            sphere_grasp(FrictionModel::PointPyramid, m),
        ));
    }
    v
}

/// Our whole solve (formulation chosen automatically) by `solver`, returning p*. One
/// [`grasp_model::GraspSolver`] per problem, as a control loop keeps one: its storage is
/// reused and the SVD of `W` kept (the grasp does not move), every other value is computed
/// again and every solve starts cold.
pub fn ours(solver: &mut grasp_model::GraspSolver, grasp: &Grasp) -> f64 {
    match solver.solve(grasp).expect("our solve") {
        grasp_model::GraspOutcome::Optimal(s) => s.objective,
        grasp_model::GraspOutcome::Infeasible(_) => f64::NAN,
    }
}

/// Clarabel's whole solve (W, its LP/SOC problem, setup and solve), returning p*.
pub fn clarabel(grasp: &Grasp, tol: f64) -> f64 {
    clarabel_ref::solve(grasp, tol).objective
}
