//! Invariants, as property tests with a fixed seed and modest case counts:
//!
//! * spec → TOML → spec is the identity (for valid specs through `parse_spec`, and
//!   structurally for any numbers and strings);
//! * at an optimum the primal and dual objectives agree, with the dual point checked here from
//!   the problem data (`Aᵀz + q = 0`, `z` in the cone), not taken from the solver's summary;
//! * every infeasibility certificate verifies against closed-form dual cones written here from
//!   docs/theory.md §3 (not the crate's `friction::dual_margin`);
//! * permuting the contacts permutes the answer (status, `p*`, the forces).

#![allow(non_snake_case)]

mod common;

use common::{cone_margin, slacks, spec_of};
use grasp_model::reduce::Reduction;
use grasp_model::spec::{ContactSpec, DefaultsSpec, UncertainSpec, WrenchSpec};
use grasp_model::{
    Contact, FrictionLaw, FrictionModel, Grasp, GraspError, GraspOutcome, Spec, TorsionAxis,
    parse_spec,
};
use ipm::{ConeKind, ConicProblem, Status};
use proptest::prelude::*;
use proptest::test_runner::{Config, RngAlgorithm, TestRng, TestRunner};

/// A runner with `cases` cases and a fixed seed, so that the counts asserted below (how many
/// grasps came out infeasible, say) are the same on every run.
fn runner(cases: u32) -> TestRunner {
    TestRunner::new_with_rng(
        Config {
            cases,
            failure_persistence: None,
            ..Config::default()
        },
        TestRng::deterministic_rng(RngAlgorithm::ChaCha),
    )
}

fn model() -> impl Strategy<Value = FrictionModel> {
    prop_oneof![
        Just(FrictionModel::PointPyramid),
        Just(FrictionModel::PointCone),
        Just(FrictionModel::SoftLinear),
        Just(FrictionModel::SoftElliptic),
    ]
}

fn unit(v: [f64; 3]) -> [f64; 3] {
    let n = (v[0] * v[0] + v[1] * v[1] + v[2] * v[2]).sqrt();
    v.map(|x| x / n)
}

/// One contact on a sphere of radius `r`: direction `u`, normal `−u` tilted by `tilt`.
#[derive(Clone, Debug)]
struct RawContact {
    u: [f64; 3],
    tilt: [f64; 3],
    mu: f64,
    mu_t: f64,
    weight: f64,
}

fn raw_contact() -> impl Strategy<Value = RawContact> {
    (
        prop::array::uniform3(-1.0..1.0f64),
        prop::array::uniform3(-0.4..0.4f64),
        0.05..1.0f64,
        0.01..0.5f64,
        prop_oneof![Just(1.0), 0.0..3.0f64],
    )
        .prop_filter("a direction", |(u, ..)| {
            u.iter().map(|x| x * x).sum::<f64>() > 0.01
        })
        .prop_map(|(u, tilt, mu, mu_t, weight)| RawContact {
            u: unit(u),
            tilt,
            mu,
            mu_t,
            weight,
        })
}

/// A random grasp: 3–6 contacts on a sphere of radius 0.05–0.2 with tilted inward normals,
/// `μ` 0.05–1, a random wrench (torques scaled by the radius). Some hold, some do not.
fn random_grasp() -> impl Strategy<Value = Grasp> {
    (
        model(),
        0.05..0.2f64,
        prop::collection::vec(raw_contact(), 3..=6),
        prop::array::uniform6(-1.0..1.0f64),
    )
        .prop_map(|(model, r, raw, mut wrench)| {
            for t in &mut wrench[3..] {
                *t *= r;
            }
            let contacts = raw.iter().map(|c| {
                let n = unit([
                    -c.u[0] + c.tilt[0],
                    -c.u[1] + c.tilt[1],
                    -c.u[2] + c.tilt[2],
                ]);
                Contact::new(c.u.map(|x| x * r), n, c.mu)
                    .with_torsion(c.mu_t)
                    .with_weight(c.weight)
            });
            Grasp::builder(model)
                .wrench(wrench)
                .contacts(contacts)
                .build()
                .expect("random grasps are valid")
        })
}

fn solve(grasp: &Grasp) -> Result<GraspOutcome, GraspError> {
    grasp_model::solve(grasp, &ipm::Settings::default())
}

// ---------------------------------------------------------------------------------------
// spec → TOML → spec
// ---------------------------------------------------------------------------------------

/// Any `f64` but NaN (which equals nothing), with the awkward ones made likely.
fn number() -> impl Strategy<Value = f64> {
    prop_oneof![
        any::<f64>().prop_filter("not NaN", |x| !x.is_nan()),
        Just(-0.0),
        Just(f64::INFINITY),
        Just(f64::NEG_INFINITY),
        Just(f64::MIN_POSITIVE / 4.0),
        Just(f64::MAX),
        Just(0.1),
        Just(1e-300),
    ]
}

fn opt<T: std::fmt::Debug + Clone>(
    s: impl Strategy<Value = T>,
) -> impl Strategy<Value = Option<T>> {
    prop::option::of(s)
}

fn any_spec() -> impl Strategy<Value = Spec> {
    let contact = (
        opt(any::<String>()),
        prop::array::uniform3(number()),
        prop::array::uniform3(number()),
        opt(prop::array::uniform2(prop::array::uniform3(number()))),
        (opt(number()), opt(number()), opt(number())),
        (
            opt(model()),
            opt(number()),
            opt(number()),
            opt(prop::array::uniform2(number())),
        ),
    )
        .prop_map(
            |(
                name,
                position,
                normal,
                tangents,
                (friction, torsion, weight),
                (model, max_normal, min_normal, tilt),
            )| ContactSpec {
                name,
                position,
                normal,
                tangents,
                friction,
                torsion,
                weight,
                model,
                max_normal,
                min_normal,
                tilt,
            },
        );
    let uncertain = (
        any::<String>(),
        opt(number()),
        opt(number()),
        opt(prop::array::uniform2(number())),
    )
        .prop_map(|(parameter, relative, absolute, interval)| UncertainSpec {
            parameter,
            relative,
            absolute,
            interval,
        });
    (
        (opt(any::<String>()), model(), opt(number())),
        opt(prop_oneof![
            Just(TorsionAxis::Inward),
            Just(TorsionAxis::Outward)
        ]),
        (
            prop::array::uniform3(number()),
            prop::array::uniform3(number()),
        ),
        (
            opt((
                opt(number()),
                opt(number()),
                opt(number()),
                opt(number()),
                opt(number()),
            )),
            opt(prop_oneof![
                Just(FrictionLaw::Thesis),
                Just(FrictionLaw::Coulomb)
            ]),
        ),
        prop::collection::vec(contact, 0..4),
        prop::collection::vec(uncertain, 0..3),
    )
        .prop_map(
            |(
                (name, model, margin),
                torsion_axis,
                (force, torque),
                (defaults, friction_law),
                contacts,
                uncertain,
            )| {
                Spec {
                    name,
                    model,
                    margin,
                    torsion_axis,
                    friction_law,
                    wrench: WrenchSpec { force, torque },
                    defaults: defaults.map(
                        |(friction, torsion, weight, max_normal, min_normal)| DefaultsSpec {
                            friction,
                            torsion,
                            weight,
                            max_normal,
                            min_normal,
                        },
                    ),
                    contacts,
                    uncertain,
                }
            },
        )
}

/// Structural round trip: whatever the numbers (±inf, −0, subnormals, f64::MAX) and strings
/// (quotes, newlines, control characters, any Unicode), the TOML reads back to the same spec.
#[test]
fn any_spec_round_trips_through_toml() {
    runner(64)
        .run(&any_spec(), |spec| {
            let text = spec.to_toml().expect("every spec serialises");
            let again: Spec =
                toml::from_str(&text).map_err(|e| TestCaseError::fail(format!("{e}\n{text}")))?;
            prop_assert_eq!(&again, &spec, "{}", text);
            Ok(())
        })
        .unwrap();
}

/// Valid specs (random grasps, with uncertain entries) round trip through `parse_spec`, and
/// the grasp built from the copy is the same grasp.
#[test]
fn valid_spec_round_trips_through_parse_spec() {
    let entry = (
        0usize..4,
        prop_oneof![Just(0usize), Just(1), Just(2)],
        0.0..0.5f64,
    );
    runner(48)
        .run(
            &(random_grasp(), prop::collection::vec(entry, 0..3)),
            |(grasp, entries)| {
                let mut spec = spec_of(&grasp);
                for (k, (contact, form, d)) in entries.into_iter().enumerate() {
                    let contact = contact % grasp.contacts.len();
                    // distinct parameters: a position axis per entry
                    let parameter =
                        format!("contact.{}.position.{}", contact + 1, ["x", "y", "z"][k]);
                    let mut u = UncertainSpec {
                        parameter,
                        ..UncertainSpec::default()
                    };
                    let v = grasp.contacts[contact].position[k];
                    match form {
                        0 => u.relative = Some(d),
                        1 => u.absolute = Some(d),
                        _ => u.interval = Some([v - d, v + d]),
                    }
                    spec.uncertain.push(u);
                }
                spec.validate()
                    .map_err(|e| TestCaseError::fail(e.to_string()))?;
                let text = spec.to_toml().unwrap();
                let again =
                    parse_spec(&text).map_err(|e| TestCaseError::fail(format!("{e}\n{text}")))?;
                prop_assert_eq!(&again, &spec);
                prop_assert_eq!(
                    Grasp::from_spec(&again).unwrap(),
                    Grasp::from_spec(&spec).unwrap()
                );
                Ok(())
            },
        )
        .unwrap();
}

// ---------------------------------------------------------------------------------------
// Strong duality at an optimum
// ---------------------------------------------------------------------------------------

/// `Aᵀz + q` and `−bᵀz` from the problem data, with the trace inner product on PSD blocks.
fn dual_residual_and_objective(p: &ConicProblem, z: &[Vec<f64>]) -> (f64, f64) {
    let mut atz = p.q.clone();
    let mut btz = 0.0;
    for (blk, zk) in p.blocks.iter().zip(z) {
        let d = blk.dim;
        for e in &blk.a {
            let v = match blk.kind {
                ConeKind::Psd if e.row != e.col => zk[e.row + e.col * d] + zk[e.col + e.row * d],
                ConeKind::Psd => zk[e.row + e.row * d],
                _ => zk[e.row],
            };
            atz[e.var] += e.val * v;
        }
        btz += blk.b.iter().zip(zk).map(|(b, z)| b * z).sum::<f64>();
    }
    (atz.iter().fold(0.0, |m: f64, x| m.max(x.abs())), -btz)
}

/// At every optimum of the reduced problem: `s = b − A x` and `z` lie in their cones, `Aᵀz +
/// q = 0`, and the primal objective `q'x` equals the dual `−b'z`, all to 1e-7 relative; and
/// the grasp's `p* = w'c0 + q'x`. At least a third of the random grasps are optimal.
#[test]
fn primal_and_dual_objectives_agree_at_an_optimum() {
    let optimal = std::cell::Cell::new(0);
    runner(48)
        .run(&random_grasp(), |grasp| {
            let Ok(red) = Reduction::new(&grasp) else {
                return Ok(());
            };
            let problem = red.conic_problem(&grasp);
            let sol = ipm::solve(&problem, &ipm::Settings::default()).unwrap();
            if sol.status != Status::Optimal {
                return Ok(());
            }
            optimal.set(optimal.get() + 1);
            let primal: f64 = problem.q.iter().zip(&sol.x).map(|(a, b)| a * b).sum();
            let (dres, dual) = dual_residual_and_objective(&problem, &sol.z);
            let scale = 1.0 + primal.abs();
            prop_assert!(
                dres <= 1e-7 * (1.0 + problem.q.iter().fold(0.0f64, |m, x| m.max(x.abs()))),
                "A'z + q = {dres:e}"
            );
            prop_assert!(
                (primal - dual).abs() <= 1e-7 * scale,
                "primal {primal} dual {dual}"
            );
            let s = slacks(&problem, &sol.x);
            for (k, blk) in problem.blocks.iter().enumerate() {
                prop_assert!(
                    cone_margin(&problem, k, &s[k]) >= -1e-7 * scale,
                    "s outside block {k}"
                );
                let zk = &sol.z[k];
                let zmargin = match blk.kind {
                    ConeKind::Psd => {
                        let d = blk.dim;
                        let m = faer::Mat::<f64>::from_fn(d, d, |r, c| {
                            0.5 * (zk[r + c * d] + zk[c + r * d])
                        });
                        m.self_adjoint_eigenvalues(faer::Side::Lower).unwrap()[0]
                    }
                    _ => zk.iter().copied().fold(f64::INFINITY, f64::min),
                };
                prop_assert!(zmargin >= -1e-7 * scale, "z outside block {k}: {zmargin:e}");
            }
            let w = grasp.objective_vector();
            let p: f64 = w.iter().zip(&red.c0).map(|(a, b)| a * b).sum::<f64>() + primal;
            let c = red.back_map(&sol.x);
            prop_assert!((p - grasp.objective(&c)).abs() <= 1e-9 * (1.0 + p.abs()));
            Ok(())
        })
        .unwrap();
    println!("optimal: {}", optimal.get());
    assert!(
        optimal.get() >= 16,
        "only {} of 48 random grasps were optimal",
        optimal.get()
    );
}

// ---------------------------------------------------------------------------------------
// Infeasibility certificates
// ---------------------------------------------------------------------------------------

/// How far `h` (contact `i`'s row of `Wᵀw`) is outside the dual cone `K_i*`: `max(0, ‖h‖_* −
/// h1)`, with the dual norms of docs/theory.md §3's cones: pyramid `μ/√2 (|h2| + |h3|)`, cone
/// `μ ‖(h2, h3)‖`, soft-linear `max(μ ‖(h2, h3)‖, μ_t |h4|)` (the cone's base is the hull of
/// the disc `‖t‖ ≤ μ` and the points `c4 = ±μ_t`), elliptic `√(μ (h2² + h3²) + μ_t h4²)`.
fn outside_dual_cone(model: FrictionModel, c: &Contact, h: &[f64]) -> f64 {
    let mu = c.mu;
    let ht = h[1].hypot(h[2]);
    let dual_norm = match model {
        FrictionModel::PointPyramid => mu / 2f64.sqrt() * (h[1].abs() + h[2].abs()),
        FrictionModel::PointCone => mu * ht,
        FrictionModel::SoftLinear => (mu * ht).max(c.mu_t.unwrap() * h[3].abs()),
        FrictionModel::SoftElliptic => {
            (mu * (h[1] * h[1] + h[2] * h[2]) + c.mu_t.unwrap() * h[3] * h[3]).sqrt()
        }
    };
    (dual_norm - h[0]).max(0.0)
}

/// `Wᵀ w` for contact `i`, from the contact data.
fn contact_row(grasp: &Grasp, i: usize, w: &[f64; 6]) -> Vec<f64> {
    let c = &grasp.contacts[i];
    let cross = |a: [f64; 3], b: [f64; 3]| {
        [
            a[1] * b[2] - a[2] * b[1],
            a[2] * b[0] - a[0] * b[2],
            a[0] * b[1] - a[1] * b[0],
        ]
    };
    let dot6 =
        |f: [f64; 3], t: [f64; 3]| (0..3).map(|r| w[r] * f[r] + w[3 + r] * t[r]).sum::<f64>();
    let mut h: Vec<f64> = [c.normal, c.t1, c.t2]
        .iter()
        .map(|&d| dot6(d, cross(c.position, d)))
        .collect();
    if grasp.model.is_soft() {
        h.push(dot6(
            [0.0; 3],
            c.normal.map(|x| x * grasp.torsion_axis.sign()),
        ));
    }
    h
}

/// Every `Infeasible` answer for a random grasp: `w` is a unit vector, `w'f_ext > 0`, and
/// every `h_i = (Wᵀw)_i` is in the dual friction cone up to `1e-6 w'f_ext` (so no forces of
/// total normal load below ~1e6 can balance the wrench). At least 8 of 64 are infeasible.
#[test]
fn every_infeasibility_certificate_verifies() {
    let infeasible = std::cell::Cell::new(0);
    runner(64)
        .run(&random_grasp(), |grasp| {
            let Ok(GraspOutcome::Infeasible(inf)) = solve(&grasp) else {
                return Ok(());
            };
            infeasible.set(infeasible.get() + 1);
            let w = inf.wrench_direction;
            let norm = w.iter().map(|x| x * x).sum::<f64>().sqrt();
            prop_assert!((norm - 1.0).abs() <= 1e-12, "|w| = {norm}");
            let load: f64 = w.iter().zip(&grasp.wrench).map(|(a, b)| a * b).sum();
            prop_assert!(load > 0.0, "w'f_ext = {load}");
            let outside: f64 = (0..grasp.contacts.len())
                .map(|i| {
                    outside_dual_cone(grasp.model, &grasp.contacts[i], &contact_row(&grasp, i, &w))
                })
                .sum();
            prop_assert!(
                outside <= 1e-6 * load,
                "outside the dual cones by {outside:e}, load {load:e}"
            );
            Ok(())
        })
        .unwrap();
    println!("infeasible: {}", infeasible.get());
    assert!(
        infeasible.get() >= 8,
        "only {} of 64 random grasps were infeasible",
        infeasible.get()
    );
}

// ---------------------------------------------------------------------------------------
// Permutation
// ---------------------------------------------------------------------------------------

/// Reordering the contacts reorders the answer: the same status, the same `p*` (1e-7), and
/// contact `π(i)`'s forces are contact `i`'s (1e-5: the interior-point method ends near the
/// analytic centre of the optimal face, which does not depend on the order, even where the
/// minimiser is not unique).
#[test]
fn permuting_the_contacts_permutes_the_answer() {
    let strategy = random_grasp().prop_flat_map(|g| {
        let m = g.contacts.len();
        (Just(g), Just((0..m).collect::<Vec<usize>>()).prop_shuffle())
    });
    runner(48)
        .run(&strategy, |(grasp, perm)| {
            let mut permuted = grasp.clone();
            permuted.contacts = perm.iter().map(|&i| grasp.contacts[i].clone()).collect();
            let (a, b) = (solve(&grasp), solve(&permuted));
            match (&a, &b) {
                (Ok(GraspOutcome::Optimal(x)), Ok(GraspOutcome::Optimal(y))) => {
                    let scale = 1.0 + x.objective.abs();
                    prop_assert!(
                        (x.objective - y.objective).abs() <= 1e-7 * scale,
                        "p* {} vs {}",
                        x.objective,
                        y.objective
                    );
                    for (j, &i) in perm.iter().enumerate() {
                        for (u, v) in x.forces[i].iter().zip(&y.forces[j]) {
                            prop_assert!(
                                (u - v).abs() <= 1e-5 * scale,
                                "contact {i} -> {j}: {:?} vs {:?}",
                                x.forces[i],
                                y.forces[j]
                            );
                        }
                    }
                }
                (Ok(GraspOutcome::Infeasible(_)), Ok(GraspOutcome::Infeasible(_))) => {}
                (
                    Err(GraspError::RankDeficient { rank: r1, .. }),
                    Err(GraspError::RankDeficient { rank: r2, .. }),
                ) => {
                    prop_assert_eq!(r1, r2)
                }
                _ => prop_assert!(
                    false,
                    "status changed: {:?} vs {:?}",
                    a.map(|o| matches!(o, GraspOutcome::Optimal(_))),
                    b.map(|o| matches!(o, GraspOutcome::Optimal(_)))
                ),
            }
            Ok(())
        })
        .unwrap();
}
