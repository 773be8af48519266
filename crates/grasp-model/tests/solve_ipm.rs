//! docs/theory.md §11's table solved with our solver (`ipm`), reduced and full-space formulations.
//!
//! Reference values: docs/theory.md §11 (Clarabel at 1e-11, cross-checked); the Clarabel
//! reference of `common::clarabel_ref` for the forces.

mod common;

use common::{clarabel_ref, rel};
use grasp_model::reference::{
    self, EXAMPLE1_WRENCH, EXAMPLE2_WRENCH, REFERENCE_MARGIN, REFERENCE_OPTIMA,
};
use grasp_model::solve::{Formulation, GraspOutcome, GraspSolution, solve_with};
use grasp_model::{Grasp, solve};

fn optimum(grasp: &Grasp, settings: &ipm::Settings, formulation: Formulation) -> GraspSolution {
    match solve_with(grasp, settings, formulation) {
        Ok(GraspOutcome::Optimal(sol)) => sol,
        other => panic!(
            "{} eps={} {formulation:?}: {other:?}",
            grasp.name, grasp.margin
        ),
    }
}

/// Tolerances one decade tighter than the defaults: the residuals asked of the answers are
/// absolute (1e-9), the solver's are relative to the data (`‖b‖∞` up to ~20 here), and with
/// the defaults the friction residual reaches 4e-9 (soft-linear, Example 2's wrench).
fn tight() -> ipm::Settings {
    ipm::Settings {
        tol_feas: 1e-10,
        tol_gap_rel: 1e-10,
        tol_gap_abs: 1e-10,
        ..ipm::Settings::default()
    }
}

#[test]
fn reference_table_with_our_solver() {
    let settings = tight();
    for formulation in [
        Formulation::Reduced,
        Formulation::FullSpace,
        Formulation::Structured,
    ] {
        for (model, p1, p2, p_eps) in REFERENCE_OPTIMA {
            let mut cases = vec![
                (reference::box_grasp(model, EXAMPLE1_WRENCH, 0.0), p1, 1e-8),
                (reference::box_grasp(model, EXAMPLE2_WRENCH, 0.0), p2, 1e-8),
            ];
            if let Some(p) = p_eps {
                cases.push((
                    reference::box_grasp(model, EXAMPLE2_WRENCH, REFERENCE_MARGIN),
                    p,
                    1e-7,
                ));
            }
            for (grasp, p_ref, tol) in cases {
                let sol = optimum(&grasp, &settings, formulation);
                assert!(
                    rel(sol.objective, p_ref) < tol,
                    "{model} eps={} {formulation:?}: p = {:.10} vs {p_ref}",
                    grasp.margin,
                    sol.objective
                );
                let r = sol.residuals;
                assert!(
                    r.equilibrium <= 1e-9 && r.friction <= 1e-9,
                    "{model} {formulation:?}: {r:?}"
                );
            }
        }
    }
}

#[test]
fn reference_table_with_default_settings_verifies() {
    // Default tolerances: p* to 1e-8 and the crate's own verification (scaled 1e-8) passed,
    // or the outcome would not be Optimal.
    for (model, p1, p2, _) in REFERENCE_OPTIMA {
        for (wrench, p_ref) in [(EXAMPLE1_WRENCH, p1), (EXAMPLE2_WRENCH, p2)] {
            let grasp = reference::box_grasp(model, wrench, 0.0);
            let sol = optimum(&grasp, &ipm::Settings::default(), Formulation::Reduced);
            assert!(
                rel(sol.objective, p_ref) < 1e-8,
                "{model}: {}",
                sol.objective
            );
            assert!(sol.residuals.friction <= 1e-8 && sol.residuals.equilibrium <= 1e-12);
        }
    }
}

#[test]
fn example_1_exact_optimum() {
    // docs/theory.md §9: p* = 2.5 √2, and the (non-unique) minimiser is feasible.
    let sol = match solve(&reference::example1(), &ipm::Settings::default()) {
        Ok(GraspOutcome::Optimal(sol)) => sol,
        other => panic!("{other:?}"),
    };
    assert!((sol.objective - 2.5 * 2f64.sqrt()).abs() < 1e-8 * 3.6);
    assert!(sol.contact_margins.iter().all(|&m| m >= -1e-9));
    assert_eq!(sol.forces.len(), 4);
}

#[test]
fn example_2_forces_match_the_clarabel_reference() {
    // docs/theory.md §10: C2* = C4* = 0 (cones at their apex) — the degenerate optimum. The
    // forces are known only to ~√gap along the torsion exchange (see reference_clarabel.rs).
    let grasp = reference::example2();
    let reference = clarabel_ref::solve(&grasp, 1e-10);
    // The structured (SOC) problem follows another central path; along the flat torsion
    // exchange its point differs from Clarabel's by ~3e-5 at the default gap 1e-9 (measured),
    // within the √gap ≈ 8e-5 that the objective determines.
    for (formulation, tol) in [
        (Formulation::Reduced, 1e-5),
        (Formulation::FullSpace, 1e-5),
        (Formulation::Structured, 1e-4),
    ] {
        let sol = optimum(&grasp, &ipm::Settings::default(), formulation);
        for (a, b) in sol.c.iter().zip(&reference.c) {
            assert!((a - b).abs() < tol, "{formulation:?}: {:?}", sol.forces);
        }
        assert!(rel(sol.objective, 6.396468736) < 1e-8);
    }
}

#[test]
fn the_thesis_basic_method_also_solves_the_examples() {
    // Antoniou & Lu Algorithm 14.1 (docs/theory.md §13) via ipm's basic variant.
    let settings = ipm::Settings::basic(0.5, 0.9);
    for (grasp, p_ref) in [
        (reference::example1(), REFERENCE_OPTIMA[0].1),
        (reference::example2(), REFERENCE_OPTIMA[3].2),
    ] {
        let sol = optimum(&grasp, &settings, Formulation::Reduced);
        assert!(
            rel(sol.objective, p_ref) < 1e-7,
            "{}: {}",
            grasp.name,
            sol.objective
        );
    }
}

/// Fuzz-corpus grasp 0a285493 (fuzz/, soft-linear): torsion coefficients from 1.6e-5 to
/// 0.13 next to friction 0.03-1.6, millimetre positions: a badly scaled grasp, answered at
/// `grasp solve`'s tolerance 1e-11 with the dense Newton system's p*.
const BADLY_SCALED: &str = r#"
model = "soft-linear"
torsion_axis = "outward"

[wrench]
force = [0.018992853578032272, -0.011469230877429619, 0.005636538980862889]
torque = [-0.00020532527997658815, -0.00016676331728475324, 0.00013112539145860967]

[[contact]]
position = [-0.01219672636162658, 0.00041999178939135636, 0.009942390744247234]
normal = [-0.9238720499795399, 0.3260733389303679, -0.20034124114970442]
friction = 0.3382785290854183
torsion = 2.0034461610270897e-05
weight = 0.3632410162508583

[[contact]]
position = [0.015427730710250694, 0.007516956336729227, -0.013125894578895172]
normal = [-0.05685977752080167, 0.496964928976042, -0.8659057830203712]
friction = 0.27564165821499603
torsion = 1.5910304533710588e-05
weight = 1.5396658274204624

[[contact]]
position = [0.009942390744247234, -0.015482017011937747, 0.005464255554187507]
normal = [-0.3231352687922306, 0.4045430568587059, -0.8555282071387165]
friction = 1.5680548762237578
torsion = 0.13469476863055577
weight = 0.26033417257953767

[[contact]]
position = [-0.0036020415266726784, -0.011848227692760586, -0.008584748502948686]
normal = [-0.625557745986052, 0.5976278520400881, 0.5015161581672126]
friction = 0.029038486927176043
torsion = 0.0005072548580218993
weight = 1.7459372854200046
"#;

#[test]
fn a_badly_scaled_grasp_is_answered_as_the_dense_system_answers_it() {
    let spec = grasp_model::parse_spec(BADLY_SCALED).unwrap();
    let grasp = Grasp::from_spec(&spec).unwrap();
    // `grasp solve`'s default tolerance (src/main.rs)
    let cli = ipm::Settings {
        tol_gap_rel: 1e-11,
        tol_gap_abs: 1e-11,
        tol_feas: 1e-11,
        ..ipm::Settings::default()
    };
    let optimal = |st: &ipm::Settings| match solve(&grasp, st) {
        Ok(GraspOutcome::Optimal(sol)) => sol,
        other => panic!("{other:?}"),
    };
    let auto = optimal(&cli);
    let dense = optimal(&ipm::Settings {
        kkt: ipm::KktMethod::Dense,
        ..cli.clone()
    });
    // every attempt is listed, the last one the answer's
    let last = auto.info.attempts.last().expect("an attempt");
    assert_eq!(Some(last.newton), auto.info.kkt);
    assert_eq!(last.status, ipm::Status::Optimal);
    let (a, d) = (auto.info.primal_objective, dense.info.primal_objective);
    assert!((a - d).abs() <= 1e-9 * d.abs().max(1.0), "{a} vs {d}");
}

#[test]
fn a_reused_grasp_solver_gives_a_fresh_solves_bits() {
    // `GraspSolver` keeps its storage (W, the SVD, the conic problems, the interior-point
    // solvers) from one grasp to the next and promises the answers of a fresh `solve`: a run
    // of grasps of different sizes and models through one solver, each answer (forces,
    // objective, residuals, solver summary: `Debug` prints every bit) against `solve` on the
    // same grasp. Infeasible and rank-deficient grasps in the run.
    // three contacts under the object, which the load pulls up: no forces balance it
    // (tests/rank_and_infeasible.rs, `floor`)
    let up = [0.0, 0.0, 1.0];
    let infeasible = Grasp::builder(grasp_model::FrictionModel::PointPyramid)
        .wrench([0.0, 0.0, 1.0, 0.0, 0.0, 0.0])
        .contacts([
            grasp_model::Contact::new([0.1, 0.0, -0.05], up, 0.5),
            grasp_model::Contact::new([-0.05, 0.08, -0.05], up, 0.5),
            grasp_model::Contact::new([-0.05, -0.08, -0.05], up, 0.5),
        ])
        .build()
        .expect("valid floor grasp");
    let mut deficient = reference::example1();
    deficient.contacts.truncate(1);
    let grasps = [
        reference::example1(),
        reference::example2(),
        reference::box_grasp(grasp_model::FrictionModel::PointCone, EXAMPLE1_WRENCH, 0.0),
        infeasible,
        reference::example1(),
        deficient,
        reference::box_grasp(
            grasp_model::FrictionModel::SoftElliptic,
            EXAMPLE2_WRENCH,
            REFERENCE_MARGIN,
        ),
        reference::example2(),
        reference::example1(),
    ];
    let st = ipm::Settings::default();
    let mut kinds = Vec::new();
    let mut reused = grasp_model::GraspSolver::new(&st);
    for (k, g) in grasps.iter().enumerate() {
        let here = format!("{:?}", reused.solve(g));
        let fresh = format!("{:?}", solve(g, &st));
        assert_eq!(here, fresh, "grasp {k} ({})", g.name);
        kinds.push(here.split('(').take(2).collect::<Vec<_>>().join("("));
    }
    // the run holds what it claims to
    for kind in ["Ok(Optimal", "Ok(Infeasible", "Err(RankDeficient {"] {
        assert!(
            kinds.iter().any(|k| k.starts_with(kind)),
            "{kind}: {kinds:?}"
        );
    }
}

#[test]
fn a_reused_grasp_solver_follows_every_change_of_the_grasp() {
    // `GraspSolver` keeps the SVD while `W` is unchanged and, for a grasp identical to the
    // last one (bit for bit), the validation, the scaled copy and the solver's data: a run
    // of one grasp changed a field at a time (the load, small enough to be scaled and not,
    // friction, limits, weights, margin, a position, the sign of a zero) and repeated, in
    // each formulation, each answer against a fresh `solve_with` on the same grasp.
    let base = reference::box_grasp(grasp_model::FrictionModel::PointCone, EXAMPLE1_WRENCH, 0.0);
    let mut grasps = vec![base.clone(), base.clone()];
    let mut push = |change: &dyn Fn(&mut Grasp)| {
        let mut g = grasps.last().expect("a grasp").clone();
        change(&mut g);
        grasps.push(g.clone());
        grasps.push(g);
    };
    push(&|g| g.wrench[2] *= 0.5);
    push(&|g| g.wrench = g.wrench.map(|f| f * 1e-3));
    push(&|g| g.wrench = g.wrench.map(|f| f * 0.25));
    push(&|g| g.contacts[1].mu = 0.3);
    push(&|g| g.contacts[0].max_normal = Some(4.0));
    push(&|g| g.contacts[2].min_normal = Some(1e-4));
    push(&|g| g.contacts[3].weight = 2.0);
    push(&|g| g.margin = 1e-4);
    push(&|g| g.contacts[0].position[0] += 1e-3);
    push(&|g| {
        let p = &mut g.contacts[0].position;
        let k = p.iter().position(|x| *x == 0.0).expect("a zero coordinate");
        p[k] = -p[k];
    });
    push(&|g| g.wrench = EXAMPLE1_WRENCH);
    let st = ipm::Settings::default();
    for formulation in [
        Formulation::Reduced,
        Formulation::FullSpace,
        Formulation::Structured,
    ] {
        let mut reused = grasp_model::GraspSolver::with_formulation(&st, formulation);
        for (k, g) in grasps.iter().enumerate() {
            let here = format!("{:?}", reused.solve(g));
            let fresh = format!("{:?}", solve_with(g, &st, formulation));
            assert_eq!(here, fresh, "{formulation:?}, grasp {k}");
            assert!(
                here.starts_with("Ok(Optimal"),
                "{formulation:?}, grasp {k}: {here}"
            );
        }
    }
    let mut auto = grasp_model::GraspSolver::new(&st);
    for (k, g) in grasps.iter().enumerate() {
        assert_eq!(
            format!("{:?}", auto.solve(g)),
            format!("{:?}", solve(g, &st)),
            "grasp {k}"
        );
    }
}
