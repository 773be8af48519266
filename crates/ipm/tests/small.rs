//! Hand-made LPs and SDPs with known answers, degenerate ones included, and the grasp world's
//! hard case built directly as an SDP. Each reference value says where it comes from.

use ipm::{ConicProblem, Settings, Status, Variant};

fn solve(p: &ConicProblem) -> ipm::Solution {
    ipm::solve(p, &Settings::default()).expect("valid problem")
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1.0)
}

/// min -x0 - x1 s.t. x0 + 2x1 <= 4, 3x0 + x1 <= 6, x >= 0. Vertex (8/5, 6/5), value -14/5
/// (by hand: the two constraints are tight).
fn unique_vertex_lp() -> ConicProblem {
    let mut p = ConicProblem::new(vec![-1.0, -1.0]);
    p.push_inequalities(
        &[
            vec![1.0, 2.0],
            vec![3.0, 1.0],
            vec![-1.0, 0.0],
            vec![0.0, -1.0],
        ],
        &[4.0, 6.0, 0.0, 0.0],
    );
    p
}

#[test]
fn lp_unique_vertex() {
    let p = unique_vertex_lp();
    let s = solve(&p);
    assert_eq!(s.status, Status::Optimal);
    assert!(rel(s.info.primal_objective, -2.8) < 1e-9);
    assert!(
        (s.x[0] - 1.6).abs() < 1e-7 && (s.x[1] - 1.2).abs() < 1e-7,
        "{:?}",
        s.x
    );
}

/// min x0 + x1 s.t. x0 + x1 >= 1, x >= 0: the whole edge x0 + x1 = 1 is optimal (non-unique
/// minimiser, value 1 by hand); a path-following method returns a point in the middle of it.
#[test]
fn lp_non_unique_optimum() {
    let mut p = ConicProblem::new(vec![1.0, 1.0]);
    p.push_inequalities(
        &[vec![-1.0, -1.0], vec![-1.0, 0.0], vec![0.0, -1.0]],
        &[-1.0, 0.0, 0.0],
    );
    let s = solve(&p);
    assert_eq!(s.status, Status::Optimal);
    // Stopped at gap 5e-10 and primal residual 9e-10 (tolerance 1e-9): the objective of a
    // point that infeasible is within about their sum of the optimum.
    assert!(rel(s.info.primal_objective, 1.0) < 2e-9);
    assert!(
        s.x[0] > 0.1 && s.x[1] > 0.1,
        "interior of the optimal face: {:?}",
        s.x
    );
}

/// Equality-constrained standard form: min x0 + 2x1 + 3x2 s.t. x0 + x1 + x2 = 1, x >= 0:
/// optimum x = e0, value 1 (by hand).
#[test]
fn lp_standard_form_with_equality() {
    let mut p = ConicProblem::new(vec![1.0, 2.0, 3.0]);
    p.push_equalities(&[vec![1.0, 1.0, 1.0]], &[1.0]);
    p.push_inequalities(
        &[
            vec![-1.0, 0.0, 0.0],
            vec![0.0, -1.0, 0.0],
            vec![0.0, 0.0, -1.0],
        ],
        &[0.0; 3],
    );
    let s = solve(&p);
    assert_eq!(s.status, Status::Optimal);
    assert!(rel(s.info.primal_objective, 1.0) < 1e-9);
}

/// x0 >= 1 and x0 <= -1: primal infeasible; the certificate z >= 0 has A'z = 0, b'z = -1.
#[test]
fn lp_infeasible_with_certificate() {
    let mut p = ConicProblem::new(vec![1.0]);
    p.push_inequalities(&[vec![-1.0], vec![1.0]], &[-1.0, -1.0]);
    let s = solve(&p);
    assert_eq!(s.status, Status::PrimalInfeasible);
    let z = &s.z[0];
    assert!(z.iter().all(|&v| v >= -1e-12));
    assert!((-z[0] + z[1]).abs() < 1e-9, "A'z = 0");
    assert!((-z[0] - z[1] + 1.0).abs() < 1e-9, "b'z = -1");
}

/// min -x0 s.t. x0 - x1 <= 1, x >= 0: unbounded along (1, 1); the certificate has A x <= 0
/// and q'x = -1.
#[test]
fn lp_unbounded_with_certificate() {
    let mut p = ConicProblem::new(vec![-1.0, 0.0]);
    p.push_inequalities(
        &[vec![1.0, -1.0], vec![-1.0, 0.0], vec![0.0, -1.0]],
        &[1.0, 0.0, 0.0],
    );
    let s = solve(&p);
    assert_eq!(s.status, Status::DualInfeasible);
    let x = &s.x;
    assert!((x[0] - 1.0).abs() < 1e-9, "q'x = -1");
    assert!(
        x[0] - x[1] <= 1e-9 && x[0] >= -1e-9 && x[1] >= -1e-9,
        "A x in -K: {x:?}"
    );
}

/// An optimum at the apex of a cone: min t s.t. [[t, x], [x, t]] ⪰ 0, x = 0 forced by an
/// equality: the only feasible points have t >= 0, optimum t = 0 at the apex (by hand).
#[test]
fn sdp_apex_optimum() {
    // variables (t, x); LMI B − t A_t − x A_x with A_t = −I, A_x = −[[0,1],[1,0]].
    let mut p = ConicProblem::new(vec![1.0, 0.0]);
    p.push_equalities(&[vec![0.0, 1.0]], &[0.0]);
    p.push_lmi(
        2,
        &[0.0; 4],
        &[vec![-1.0, 0.0, 0.0, -1.0], vec![0.0, -1.0, -1.0, 0.0]],
    );
    let s = solve(&p);
    assert_eq!(s.status, Status::Optimal);
    assert!(
        s.info.primal_objective.abs() < 1e-8,
        "{}",
        s.info.primal_objective
    );
}

/// Largest eigenvalue as an SDP: min t s.t. t I − C ⪰ 0 gives λ_max(C); C = [[2,1],[1,2]] has
/// λ_max = 3 (by hand).
#[test]
fn sdp_max_eigenvalue() {
    let mut p = ConicProblem::new(vec![1.0]);
    // B − t A_t with B = −C, A_t = −I.
    p.push_lmi(2, &[-2.0, -1.0, -1.0, -2.0], &[vec![-1.0, 0.0, 0.0, -1.0]]);
    let s = solve(&p);
    assert_eq!(s.status, Status::Optimal);
    assert!(rel(s.info.primal_objective, 3.0) < 1e-9);
}

/// Mehrotra's step fraction on an LP (docs/ipm.md §5): the last steps go to `1 − σ` of the
/// boundary, past `γ = 0.99`, with either Newton system; an SDP keeps `γ`
/// (Example 2, below).
#[test]
fn lp_end_game_steps_past_gamma() {
    let p = unique_vertex_lp();
    for kkt in [ipm::KktMethod::Auto, ipm::KktMethod::Dense] {
        let st = Settings {
            kkt,
            ..Settings::default()
        };
        let s = ipm::solve(&p, &st).unwrap();
        assert_eq!(s.status, Status::Optimal, "{kkt:?}");
        assert!(
            s.info.step.0 > 0.999,
            "{kkt:?}: last step {:?}",
            s.info.step
        );
    }
    let s = solve(&example2());
    assert_eq!(s.status, Status::Optimal);
    assert!(s.info.step.0 <= 0.99, "SDP: last step {:?}", s.info.step);
}

/// On 1×1 PSD blocks the SDP is an LP: the same LP as `lp_unique_vertex` with every row as a
/// 1×1 LMI must give the same answer.
#[test]
fn sdp_with_1x1_blocks_is_the_lp() {
    let mut p = ConicProblem::new(vec![-1.0, -1.0]);
    for (row, b) in [
        ([1.0, 2.0], 4.0),
        ([3.0, 1.0], 6.0),
        ([-1.0, 0.0], 0.0),
        ([0.0, -1.0], 0.0),
    ] {
        p.push_lmi(1, &[b], &[vec![row[0]], vec![row[1]]]);
    }
    let s = solve(&p);
    assert_eq!(s.status, Status::Optimal);
    assert!(rel(s.info.primal_objective, -2.8) < 1e-9);
}

/// An infeasible LMI: [[x, 1], [1, -x]] ⪰ 0 needs x >= 0 and -x >= 0 and -x² - 1 >= 0.
#[test]
fn sdp_infeasible() {
    let mut p = ConicProblem::new(vec![0.0]);
    // B − x A with B = [[0,1],[1,0]], A = −[[1,0],[0,−1]].
    p.push_lmi(2, &[0.0, 1.0, 1.0, 0.0], &[vec![-1.0, 0.0, 0.0, 1.0]]);
    let s = solve(&p);
    assert_eq!(s.status, Status::PrimalInfeasible);
}

/// Thesis Example 2 (docs/theory.md §10) built directly as an SDP: 16 variables c, equality
/// W c = −f_ext with the corrected wrench, four 4×4 elliptic LMIs (4.4). Two blocks sit at
/// their apex at the optimum. Reference p* = 6.3964687 (docs/theory.md §11: Clarabel, SCS, CVXOPT
/// agree; the reference table gives 6.396468736).
fn example2() -> ConicProblem {
    let (a, b) = ([0.1, 0.15, 0.05, 0.065], 0.02);
    let pos = [
        [-a[0], -b, 0.0],
        [a[1], -b, 0.0],
        [a[2], b, 0.0],
        [-a[3], b, 0.0],
    ];
    let nrm = [
        [0.0, 1.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, -1.0, 0.0],
        [0.0, -1.0, 0.0],
    ];
    let (t1, t2) = ([1.0, 0.0, 0.0], [0.0, 0.0, 1.0]);
    let cross = |p: [f64; 3], d: [f64; 3]| {
        [
            p[1] * d[2] - p[2] * d[1],
            p[2] * d[0] - p[0] * d[2],
            p[0] * d[1] - p[1] * d[0],
        ]
    };
    let mut w = vec![vec![0.0; 16]; 6];
    for i in 0..4 {
        let s = -1.0; // torsion about the outward normal, the book's W (docs/theory.md §2)
        let cols: [[f64; 6]; 4] = [
            {
                let m = cross(pos[i], nrm[i]);
                [nrm[i][0], nrm[i][1], nrm[i][2], m[0], m[1], m[2]]
            },
            {
                let m = cross(pos[i], t1);
                [t1[0], t1[1], t1[2], m[0], m[1], m[2]]
            },
            {
                let m = cross(pos[i], t2);
                [t2[0], t2[1], t2[2], m[0], m[1], m[2]]
            },
            [0.0, 0.0, 0.0, s * nrm[i][0], s * nrm[i][1], s * nrm[i][2]],
        ];
        for (k, col) in cols.iter().enumerate() {
            for r in 0..6 {
                w[r][4 * i + k] = col[r];
            }
        }
    }
    let f_ext = [1.0, 1.0, -1.0, 0.0, 0.5, 0.5];
    let mut q = vec![0.0; 16];
    for i in 0..4 {
        q[4 * i] = 1.0;
    }
    let mut p = ConicProblem::new(q);
    let rhs: Vec<f64> = f_ext.iter().map(|v| -v).collect();
    p.push_equalities(&w, &rhs);
    let (al, be) = (1.0 / 0.4f64.sqrt(), 1.0 / 0.2f64.sqrt().sqrt());
    for i in 0..4 {
        // P_i(c) = c1 I + al c2 (e0 e3' + e3 e0') + al c3 (e1 e3' + e3 e1') + be c4 (e2 e3' + e3 e2')
        let mut mats = vec![vec![0.0; 16]; 16];
        let at = |r: usize, c: usize| r + 4 * c;
        for k in 0..4 {
            mats[4 * i][at(k, k)] = -1.0;
        }
        for (comp, (row, f)) in [(1, (0, al)), (2, (1, al)), (3, (2, be))] {
            mats[4 * i + comp][at(row, 3)] = -f;
            mats[4 * i + comp][at(3, row)] = -f;
        }
        p.push_lmi(4, &[0.0; 16], &mats);
    }
    p
}

#[test]
fn example2_sdp_reaches_the_true_optimum() {
    let s = solve(&example2());
    assert_eq!(s.status, Status::Optimal);
    assert!(
        rel(s.info.primal_objective, 6.396468736) < 1e-7,
        "{}",
        s.info.primal_objective
    );
    // fingers 2 and 4 at the apex (docs/theory.md §10)
    for i in [1, 3] {
        assert!(
            s.x[4 * i].abs() < 1e-6,
            "finger {} normal force {}",
            i + 1,
            s.x[4 * i]
        );
    }
}

#[test]
fn example2_sdp_basic_variant_also_converges() {
    let st = Settings {
        variant: Variant::Basic { sigma: 0.3 },
        gamma: 0.9,
        max_iter: 500,
        ..Settings::default()
    };
    let s = ipm::solve(&example2(), &st).unwrap();
    assert_eq!(s.status, Status::Optimal, "{:?}", s.info);
    assert!(rel(s.info.primal_objective, 6.396468736) < 1e-7);
}

#[test]
fn settings_are_validated() {
    let p = example2();
    let bad = Settings {
        gamma: 1.5,
        ..Settings::default()
    };
    assert!(ipm::solve(&p, &bad).is_err());
    let bad = Settings {
        tol_gap_rel: f64::NAN,
        ..Settings::default()
    };
    assert!(ipm::solve(&p, &bad).is_err());
}

/// SOC: min t s.t. ‖(3, 4)‖ ≤ t (t − ‖u‖ ≥ 0 with u fixed): optimum 5 (by hand).
#[test]
fn soc_norm_minimisation() {
    // x = (t, u1, u2); SOC on (t, u1, u2): b − A x with A = −I; equalities u = (3, 4).
    let mut p = ConicProblem::new(vec![1.0, 0.0, 0.0]);
    p.push_equalities(&[vec![0.0, 1.0, 0.0], vec![0.0, 0.0, 1.0]], &[3.0, 4.0]);
    p.push_soc(
        &[
            vec![-1.0, 0.0, 0.0],
            vec![0.0, -1.0, 0.0],
            vec![0.0, 0.0, -1.0],
        ],
        &[0.0; 3],
    );
    let s = solve(&p);
    assert_eq!(s.status, Status::Optimal);
    assert!(
        rel(s.info.primal_objective, 5.0) < 1e-9,
        "{}",
        s.info.primal_objective
    );
}

/// Example 2 with each 4×4 elliptic LMI written as the equivalent SOC
/// (c1, c2/sqrt(mu), c3/sqrt(mu), c4/sqrt(mu_t)) (docs/theory.md §3, §4): same optimum 6.3964687.
#[test]
fn example2_as_socp_matches_the_sdp() {
    let sdp = example2();
    let mut p = ConicProblem::new(sdp.q.clone());
    p.blocks.push(sdp.blocks[0].clone()); // W c = −f_ext
    let (al, be) = (1.0 / 0.4f64.sqrt(), 1.0 / 0.2f64.sqrt().sqrt());
    for i in 0..4 {
        let mut rows = vec![vec![0.0; 16]; 4];
        rows[0][4 * i] = -1.0;
        rows[1][4 * i + 1] = -al;
        rows[2][4 * i + 2] = -al;
        rows[3][4 * i + 3] = -be;
        p.push_soc(&rows, &[0.0; 4]);
    }
    let s = solve(&p);
    assert_eq!(s.status, Status::Optimal);
    assert!(
        rel(s.info.primal_objective, 6.396468736) < 1e-8,
        "{}",
        s.info.primal_objective
    );
}

/// SOC blocks around an empty one (and empty orthant blocks): the iteration merges
/// consecutive cone blocks into runs, and an empty block must neither join its neighbours'
/// batch nor shift it. min x0 + x1 with (x0, 1) and (x1, 2) in SOC(2): p* = 3 (by hand).
#[test]
fn soc_blocks_around_empty_blocks() {
    use ipm::{Block, ConeKind, Entry};
    let soc = |var: usize, u: f64| Block {
        kind: ConeKind::Soc,
        dim: 2,
        b: vec![0.0, u],
        a: vec![Entry {
            row: 0,
            col: 0,
            var,
            val: -1.0,
        }],
    };
    let empty = |kind| Block {
        kind,
        dim: 0,
        b: vec![],
        a: vec![],
    };
    let mut p = ConicProblem::new(vec![1.0, 1.0]);
    p.blocks = vec![
        soc(0, 1.0),
        empty(ConeKind::Soc),
        soc(1, 2.0),
        empty(ConeKind::NonNeg),
    ];
    let sol = solve(&p);
    assert_eq!(sol.status, Status::Optimal);
    assert!(
        rel(sol.info.primal_objective, 3.0) < 1e-7,
        "{}",
        sol.info.primal_objective
    );
    assert!(rel(sol.x[1], 2.0) < 1e-6, "{:?}", sol.x);
    // the same path as without the empty blocks
    let mut q = p.clone();
    q.blocks.retain(|b| b.dim > 0);
    let plain = solve(&q);
    assert_eq!(sol.info.iterations, plain.info.iterations);
    assert!((sol.info.primal_objective - plain.info.primal_objective).abs() < 1e-12);
}
