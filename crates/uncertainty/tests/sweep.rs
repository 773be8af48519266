//! The sweep's guarantees: vertex count and Gray order, bounds equal to a brute-force loop,
//! parallel = serial and sharded-then-merged = unsharded bit for bit, infeasible and
//! unconverged vertices reported apart, interior samples that leave the vertex bounds.

mod common;

use common::{box_of, example, example_box, sweep};
use grasp_model::GraspOutcome;
use uncertainty::exceed::{Side, exceedances};
use uncertainty::vertices::{gray, gray_inverse};
use uncertainty::{Shard, ShardFile, SweepOptions, SweepResult, WarmStart, merge};

fn example_text(name: &str) -> String {
    std::fs::read_to_string(example(name)).unwrap()
}

/// Table 4.1's spec with the four frictions uncertain as well: k = 8, 256 vertices.
fn table_4_1_with_frictions() -> String {
    let mut text = example_text("thesis-table-4-1.toml");
    for i in 1..=4 {
        text += &format!("\n[[uncertain]]\nparameter = \"contact.{i}.friction\"\nrelative = 0.2\n");
    }
    text
}

#[test]
fn vertex_count_and_gray_order() {
    let b = box_of(&table_4_1_with_frictions());
    assert_eq!((b.k(), b.vertex_count()), (8, 256));
    let p = b.parameters();
    // Vertex 0: every parameter at its lower end.
    let v0 = b.vertex_values(0);
    assert!(v0.iter().zip(p).all(|(v, q)| *v == q.lower));
    let mut seen = std::collections::HashSet::new();
    for v in 0..256 {
        let values = b.vertex_values(v);
        for (j, (x, q)) in values.iter().zip(p).enumerate() {
            let upper = gray(v) >> j & 1 == 1;
            assert_eq!(*x, if upper { q.upper } else { q.lower });
        }
        assert!(seen.insert(gray(v)), "vertex {v} repeats a corner");
        if v + 1 < 256 {
            let next = b.vertex_values(v + 1);
            let changed = values.iter().zip(&next).filter(|(a, b)| a != b).count();
            assert_eq!(
                changed,
                1,
                "vertices {v} and {} differ in one parameter",
                v + 1
            );
        }
    }
    assert_eq!(seen.len(), 256);
}

/// Bounds from a plain loop over all 2^k corners in binary order, each solved cold with
/// `grasp_model::solve` on a spec set by name: (lower, upper, lower corner, upper corner) per
/// stacked component, and the same for p*.
fn brute_force(text: &str) -> (Vec<[f64; 2]>, Vec<[u64; 2]>, [f64; 2]) {
    let spec = grasp_model::parse_spec(text).unwrap();
    let params = spec.uncertain_parameters().unwrap();
    let k = params.len();
    let mut lo: Vec<(f64, u64)> = vec![];
    let mut hi: Vec<(f64, u64)> = vec![];
    let mut p = [f64::INFINITY, f64::NEG_INFINITY];
    for mask in 0..1u64 << k {
        let mut s = spec.clone();
        s.uncertain.clear();
        for (j, q) in params.iter().enumerate() {
            let v = if mask >> j & 1 == 1 { q.upper } else { q.lower };
            s.set_parameter(&q.parameter.to_string(), v).unwrap();
        }
        let g = grasp_model::Grasp::from_spec(&s).unwrap();
        let settings = ipm::Settings::default();
        let GraspOutcome::Optimal(mut sol) = grasp_model::solve(&g, &settings).unwrap() else {
            panic!("corner {mask:b} not optimal");
        };
        // Values within the answer's zero threshold are tallied as 0 (grasp_model::forces).
        let zero = grasp_model::forces::zero_threshold(&sol, &settings);
        sol.c
            .iter_mut()
            .for_each(|c| *c = grasp_model::forces::snap(*c, zero));
        sol.objective = grasp_model::forces::snap(sol.objective, zero);
        if lo.is_empty() {
            lo = vec![(f64::INFINITY, 0); sol.c.len()];
            hi = vec![(f64::NEG_INFINITY, 0); sol.c.len()];
        }
        for (j, &c) in sol.c.iter().enumerate() {
            if c < lo[j].0 {
                lo[j] = (c, mask);
            }
            if c > hi[j].0 {
                hi[j] = (c, mask);
            }
        }
        p = [p[0].min(sol.objective), p[1].max(sol.objective)];
    }
    (
        lo.iter().zip(&hi).map(|(a, b)| [a.0, b.0]).collect(),
        lo.iter().zip(&hi).map(|(a, b)| [a.1, b.1]).collect(),
        p,
    )
}

#[test]
fn bounds_equal_a_brute_force_loop() {
    for name in ["thesis-table-4-2.toml", "thesis-table-3-3.toml"] {
        let text = example_text(name);
        let (want, corners, p) = brute_force(&text);
        let b = box_of(&text);
        // Cold solves: the very same floating-point operations, hence the same bits.
        let cold = SweepOptions {
            warm_start: WarmStart::Off,
            ..SweepOptions::default()
        };
        let r = sweep(&b, &cold, false);
        let s = r.vertex.bounds.as_ref().unwrap();
        for (j, iv) in s.components.iter().enumerate() {
            assert_eq!(
                [iv.lower.value, iv.upper.value],
                want[j],
                "{name} component {j}"
            );
            // The attaining corner (unique here unless the value is tied).
            for (e, ext) in [iv.lower, iv.upper].iter().enumerate() {
                let corner = gray(ext.point);
                if corner != corners[j][e] {
                    // A tie: the brute-force loop kept the first corner in binary order.
                    assert_eq!(
                        ext.value, want[j][e],
                        "{name} component {j}: corner {corner:b} vs {:b}",
                        corners[j][e]
                    );
                } else {
                    assert_eq!(ext.point, gray_inverse(corners[j][e]));
                }
            }
        }
        assert_eq!([s.objective.lower.value, s.objective.upper.value], p);
        // Warm starts (the default for the SDP) move the iterates, not the answer: the
        // normal forces agree to 1e-6. The torsion of finger 1 is 0 at the optimum, where the
        // elliptic cone is quadratic in it (c_14^2 / mu_t), so p* is flat to second order and
        // c_14 is determined only to about sqrt(tol_gap) times the force scale F (measured:
        // 1.4e-4 at F = 4.6); the samples' tolerance, 1e-4 (1 + F), applies.
        if name.contains("4-") {
            let r = sweep(&b, &SweepOptions::default(), false);
            assert!(r.vertex.work.warm_kept > 0);
            let s = r.vertex.bounds.as_ref().unwrap();
            let f = want
                .iter()
                .fold(0.0, |m: f64, w| m.max(w[0].abs()).max(w[1].abs()));
            for (j, iv) in s.components.iter().enumerate() {
                let tol = if j % 4 == 0 { 1e-6 } else { 1e-4 * (1.0 + f) };
                for (got, want) in [iv.lower.value, iv.upper.value].iter().zip(want[j]) {
                    assert!(
                        (got - want).abs() < tol,
                        "{name} component {j}: {got} vs {want}"
                    );
                }
            }
        }
    }
}

#[test]
fn parallel_equals_serial_bit_for_bit() {
    let b = box_of(&table_4_1_with_frictions());
    let o = SweepOptions {
        chunk: 16,
        samples: 24,
        seed: 7,
        ..SweepOptions::default()
    };
    let serial = sweep(&b, &o, false);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(4)
        .build()
        .unwrap();
    let parallel = pool.install(|| sweep(&b, &o, true));
    assert_eq!(serial.vertex.optimal, 256);
    assert!(
        serial.vertex.work.warm_kept > 200,
        "{:?}",
        serial.vertex.work
    );
    assert_eq!(serial, parallel);
}

#[test]
fn sharded_then_merged_equals_unsharded() {
    let text = table_4_1_with_frictions();
    let b = box_of(&text);
    let o = SweepOptions {
        chunk: 16,
        samples: 10,
        seed: 3,
        ..SweepOptions::default()
    };
    let whole = sweep(&b, &o, true);
    // 16 chunks in 3 shards (5, 5, 6 chunks); shards written and read back as files, in a
    // shuffled order.
    let mut files: Vec<ShardFile> = [2, 0, 1]
        .iter()
        .map(|&index| {
            let so = SweepOptions {
                shard: Shard { index, count: 3 },
                ..o.clone()
            };
            let part = sweep(&b, &so, true);
            assert!(!part.is_complete());
            let json = ShardFile::new(text.clone(), "default".into(), part).to_json();
            ShardFile::from_json(&json).unwrap()
        })
        .collect();
    let (_, _, merged) = merge(files.clone()).unwrap();
    assert!(merged.is_complete());
    assert_eq!(merged, whole);
    // A missing shard, a repeated one, or a shard of another sweep is refused.
    let last = files.pop().unwrap();
    assert!(merge(files.clone()).is_err());
    files.push(files[0].clone());
    assert!(merge(files.clone()).is_err());
    files.pop();
    let mut other = last.clone();
    other.settings = "tol 1e-6".into();
    files.push(other);
    let e = merge(files).unwrap_err().to_string();
    assert!(e.contains("different sweep"), "{e}");
}

/// The floor grasp of examples/infeasible-floor.toml (contacts can only push up) with the
/// vertical load uncertain in [-1, 1]: the object is pushed down (feasible) or pulled up
/// (infeasible, the example's own case).
fn floor_with_uncertain_load() -> String {
    example_text("infeasible-floor.toml")
        + "\n[[uncertain]]\nparameter = \"wrench.force.z\"\ninterval = [-1.0, 1.0]\n\
           \n[[uncertain]]\nparameter = \"contact.1.friction\"\nrelative = 0.2\n"
}

#[test]
fn infeasible_vertices_are_counted_listed_and_left_out_of_the_bounds() {
    let b = box_of(&floor_with_uncertain_load());
    let r = sweep(&b, &SweepOptions::default(), false);
    assert_eq!(
        (r.vertex.optimal, r.vertex.infeasible, r.vertex.failed),
        (2, 2, 0)
    );
    let listed: Vec<u64> = r.vertex.infeasible_points.iter().map(|n| n.point).collect();
    // The load parameter is parameter 0 (bit 0): upper end (+1, a pull) at masks 1 and 3,
    // i.e. vertex numbers 1 and 2.
    assert_eq!(listed, [1, 2]);
    for n in &r.vertex.infeasible_points {
        assert_eq!(b.vertex_values(n.point)[0], 1.0);
        assert!(!n.reason.is_empty());
    }
    // Bounds over the two feasible vertices only: the push down of 1 is carried by the four
    // normal forces, p* = 1 at both.
    let s = r.vertex.bounds.as_ref().unwrap();
    assert!((s.objective.lower.value - 1.0).abs() < 1e-7);
    assert!((s.objective.upper.value - 1.0).abs() < 1e-7);
    for p in [s.objective.lower.point, s.objective.upper.point] {
        assert_eq!(b.vertex_values(p)[0], -1.0);
    }
}

#[test]
fn unconverged_vertices_are_neither_feasible_nor_infeasible() {
    let b = example_box("thesis-table-4-1.toml");
    let settings = ipm::Settings {
        max_iter: 2,
        ..ipm::Settings::default()
    };
    let r = uncertainty::run(&b, &settings, &SweepOptions::default(), false, &|_| {}).unwrap();
    assert_eq!(
        (r.vertex.optimal, r.vertex.infeasible, r.vertex.failed),
        (0, 0, 16)
    );
    assert!(r.vertex.bounds.is_none());
    assert_eq!(r.vertex.failed_points.len(), 16);
    assert!(
        r.vertex.failed_points[0]
            .reason
            .contains("did not converge"),
        "{}",
        r.vertex.failed_points[0].reason
    );
    assert!(matches!(r.nominal, uncertainty::Nominal::Failed { .. }));
}

/// examples/three-finger-thumb-slides.toml: p* and the thumb's force are even in the thumb's
/// x and smallest at x = 0, so both vertices give the same values and every interior sample
/// lies below them (values in the example's header: p* 4.392624 at the vertices, 3.924 at 0).
#[test]
fn samples_find_interior_points_below_the_vertex_bounds() {
    let b = example_box("three-finger-thumb-slides.toml");
    let o = SweepOptions {
        samples: 20,
        seed: 1,
        ..SweepOptions::default()
    };
    let r: SweepResult = sweep(&b, &o, true);
    assert_eq!((r.vertex.optimal, r.sample.optimal), (2, 20));
    let v = r.vertex.bounds.as_ref().unwrap();
    let s = r.sample.bounds.as_ref().unwrap();
    assert!((v.objective.lower.value - 4.392624).abs() < 1e-5);
    let found = exceedances(v, s);
    let objective = found
        .iter()
        .find(|e| e.component.is_none())
        .expect("p* below its vertex bounds");
    assert_eq!(objective.side, Side::Below);
    assert!(objective.sample.value < 4.2, "{objective:?}");
    let thumb = found
        .iter()
        .find(|e| e.component == Some(0))
        .expect("the thumb's normal force below its vertex bound");
    assert_eq!(thumb.side, Side::Below);
    assert!(thumb.vertex.value - thumb.sample.value > 0.05, "{thumb:?}");
    // The widened bound is the sample's, and the sample is interior.
    let x = b.interior_values(&uncertainty::sweep::sample_fractions(
        1,
        thumb.sample.point,
        1,
    ))[0];
    assert!(x > -0.02 && x < 0.02);
}

/// Memory does not grow with the vertex count: 64 infeasible vertices (the floor grasp pulled
/// up at every vertex) are all counted, the first `LIST_LIMIT` listed.
#[test]
fn lists_are_bounded_counts_exact() {
    let mut text = example_text("infeasible-floor.toml")
        + "\n[[uncertain]]\nparameter = \"wrench.force.z\"\ninterval = [0.5, 1.0]\n";
    for i in 1..=4 {
        text += &format!("\n[[uncertain]]\nparameter = \"contact.{i}.friction\"\nrelative = 0.2\n");
    }
    text += "\n[[uncertain]]\nparameter = \"wrench.torque.x\"\nabsolute = 0.01\n";
    let b = box_of(&text);
    let o = SweepOptions {
        chunk: 8,
        ..SweepOptions::default()
    };
    let r = sweep(&b, &o, true);
    assert_eq!((r.vertex.infeasible, r.vertex.optimal), (64, 0));
    let listed: Vec<u64> = r.vertex.infeasible_points.iter().map(|n| n.point).collect();
    assert_eq!(
        listed,
        (0..uncertainty::bounds::LIST_LIMIT as u64).collect::<Vec<_>>()
    );
    assert!(r.vertex.bounds.is_none());
}

/// `grasp_at` moves the nominal grasp to a point of the box parameter by parameter
/// (`Grasp::set_parameter`); it must give the grasp built from the spec at that point, for every
/// kind of parameter (positions, friction, torsion, weight, force, torque), at every vertex and
/// at interior points, and a value the parameter may not take must be refused the same way.
#[test]
fn grasp_at_equals_the_grasp_of_the_spec_at_the_point() {
    let mut text = example_text("box-soft-elliptic.toml");
    for (name, interval) in [
        ("contact.1.position.x", "absolute = 0.002"),
        ("contact.2.position.z", "absolute = 0.001"),
        ("contact.3.friction", "relative = 0.2"),
        ("contact.4.torsion", "relative = 0.1"),
        ("contact.2.weight", "interval = [0.5, 2.0]"),
        ("wrench.force.y", "absolute = 0.3"),
        ("wrench.torque.z", "absolute = 0.01"),
    ] {
        text += &format!("\n[[uncertain]]\nparameter = \"{name}\"\n{interval}\n");
    }
    let b = box_of(&text);
    let from_spec =
        |values: &[f64]| grasp_model::Grasp::from_spec(&b.spec_at(values).unwrap()).unwrap();
    for v in 0..b.vertex_count() {
        let values = b.vertex_values(v);
        assert_eq!(
            b.grasp_at(&values).unwrap(),
            from_spec(&values),
            "vertex {v}"
        );
    }
    for t in [0.0, 0.25, 0.5, 1.0] {
        let values = b.interior_values(&vec![t; b.k()]);
        assert_eq!(
            b.grasp_at(&values).unwrap(),
            from_spec(&values),
            "fraction {t}"
        );
    }
    assert_eq!(
        b.grasp_at(&b.nominal_values()).unwrap(),
        b.nominal_grasp().unwrap()
    );
    // Outside the allowed values: the same refusal as the spec's.
    let mut bad = b.nominal_values();
    bad[2] = -0.1; // friction
    let e = b.grasp_at(&bad).unwrap_err().to_string();
    assert!(e.contains("contact.3.friction") && e.contains("> 0"), "{e}");
    assert!(b.spec_at(&bad).is_err());
}
