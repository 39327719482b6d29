//! End-to-end: small SDPs with closed-form optima solved by Clarabel's PSD triangle
//! cone, whose BLAS/LAPACK calls (n ≥ 4 reaches `dsyevr_`, `dpotrf_`, `dgesdd_`) are
//! served by this crate.
//!
//! Clarabel's `PSDTriangleConeT(n)` holds `svec(X)`: the upper triangle column by
//! column, off-diagonal entries scaled by √2, so `⟨C, X⟩ = svec(C)·svec(X)`.
#![allow(clippy::needless_range_loop)] // index loops read like the matrix formulas

use clarabel::algebra::CscMatrix;
use clarabel::solver::*;
use faer_lapack as _;

/// xorshift64* — seeded test inputs without extra dependencies.
struct Rng(u64);

impl Rng {
    fn new(seed: u64) -> Self {
        Rng(seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1)
    }
    fn uniform(&mut self) -> f64 {
        let mut x = self.0;
        x ^= x >> 12;
        x ^= x << 25;
        x ^= x >> 27;
        self.0 = x;
        (x.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    }
}

type Dense = Vec<Vec<f64>>;

/// Random orthogonal `n × n` (product of Householder reflectors).
fn orthogonal(rng: &mut Rng, n: usize) -> Dense {
    let mut q: Dense = (0..n)
        .map(|i| (0..n).map(|j| f64::from(u8::from(i == j))).collect())
        .collect();
    for _ in 0..n {
        let v: Vec<f64> = (0..n).map(|_| rng.uniform()).collect();
        let vv: f64 = v.iter().map(|x| x * x).sum();
        for row in q.iter_mut() {
            let rv: f64 = row.iter().zip(&v).map(|(a, b)| a * b).sum();
            for (r, vj) in row.iter_mut().zip(&v) {
                *r -= 2.0 * rv * vj / vv;
            }
        }
    }
    q
}

/// `Q·diag(λ)·Qᵀ`.
fn with_spectrum(q: &Dense, lam: &[f64]) -> Dense {
    let n = lam.len();
    (0..n)
        .map(|i| {
            (0..n)
                .map(|j| (0..n).map(|l| q[i][l] * lam[l] * q[j][l]).sum())
                .collect()
        })
        .collect()
}

fn svec(m: &Dense) -> Vec<f64> {
    let n = m.len();
    let mut x = Vec::with_capacity(n * (n + 1) / 2);
    for j in 0..n {
        for i in 0..=j {
            x.push(if i == j {
                m[i][j]
            } else {
                std::f64::consts::SQRT_2 * 0.5 * (m[i][j] + m[j][i])
            });
        }
    }
    x
}

fn smat(x: &[f64], n: usize) -> Dense {
    let mut m = vec![vec![0.0; n]; n];
    let mut k = 0;
    for j in 0..n {
        for i in 0..=j {
            let v = if i == j {
                x[k]
            } else {
                x[k] * std::f64::consts::FRAC_1_SQRT_2
            };
            m[i][j] = v;
            m[j][i] = v;
            k += 1;
        }
    }
    m
}

fn tri(n: usize) -> usize {
    n * (n + 1) / 2
}

/// Index of `X(j, j)` in `svec(X)`.
fn diag_index(j: usize) -> usize {
    tri(j + 1) - 1
}

fn quiet() -> DefaultSettings<f64> {
    // Tighter than the defaults (1e-8) so the 1e-7 objective checks test our numerics,
    // not the stopping rule.
    DefaultSettings {
        verbose: false,
        tol_gap_abs: 1e-10,
        tol_gap_rel: 1e-10,
        tol_feas: 1e-10,
        ..DefaultSettings::default()
    }
}

/// Solves `min Σ_b ⟨C_b, X_b⟩ s.t. Σ_b trace(X_b) = t, X_b ⪰ 0` (one PSD cone per block).
fn solve_trace_problem(blocks: &[Dense], t: f64) -> DefaultSolver<f64> {
    let nvar: usize = blocks.iter().map(|c| tri(c.len())).sum();
    let q: Vec<f64> = blocks.iter().flat_map(svec).collect();
    let (mut rows, mut cols, mut vals) = (vec![], vec![], vec![]);
    // row 0: Σ trace(X_b) = t   (zero cone: s = t − a·x = 0)
    let mut off = 0;
    for c in blocks {
        for j in 0..c.len() {
            rows.push(0);
            cols.push(off + diag_index(j));
            vals.push(1.0);
        }
        off += tri(c.len());
    }
    // rows 1..: s = x ∈ PSD, i.e. A = −I, b = 0
    for k in 0..nvar {
        rows.push(1 + k);
        cols.push(k);
        vals.push(-1.0);
    }
    let a = CscMatrix::new_from_triplets(1 + nvar, nvar, rows, cols, vals);
    let p = CscMatrix::zeros((nvar, nvar));
    let mut b = vec![0.0; 1 + nvar];
    b[0] = t;
    let mut cones = vec![ZeroConeT(1)];
    cones.extend(blocks.iter().map(|c| PSDTriangleConeT(c.len())));
    let mut solver = DefaultSolver::new(&p, &q, &a, &b, &cones, quiet()).expect("valid problem");
    solver.solve();
    solver
}

#[test]
fn min_trace_cx_on_the_spectraplex_is_lambda_min_for_sizes_2_to_8() {
    let mut rng = Rng::new(2024);
    for n in 2..=8 {
        let q = orthogonal(&mut rng, n);
        // λ_min = −1.5 is simple, with a gap of 1 to the rest
        let mut lam: Vec<f64> = (0..n).map(|_| 1.5 * rng.uniform()).collect();
        lam[n / 2] = -2.5;
        let c = with_spectrum(&q, &lam);
        let solver = solve_trace_problem(std::slice::from_ref(&c), 1.0);
        let sol = &solver.solution;
        assert_eq!(sol.status, SolverStatus::Solved, "n={n}");
        assert!(
            (sol.obj_val + 2.5).abs() < 1e-7,
            "n={n}: objective {} != −2.5",
            sol.obj_val
        );
        // the optimum is X = v·vᵀ with v the eigenvector of λ_min: checks the packing
        let x = smat(&sol.x, n);
        let v: Vec<f64> = (0..n).map(|i| q[i][n / 2]).collect();
        let err = (0..n)
            .flat_map(|i| (0..n).map(move |j| (i, j)))
            .map(|(i, j)| (x[i][j] - v[i] * v[j]).abs())
            .fold(0.0, f64::max);
        assert!(err < 1e-5, "n={n}: X differs from vvᵀ by {err}");
    }
}

#[test]
fn two_psd_blocks_of_order_4_and_6_pick_the_smaller_lambda_min() {
    let mut rng = Rng::new(7);
    let (q4, q6) = (orthogonal(&mut rng, 4), orthogonal(&mut rng, 6));
    let c4 = with_spectrum(&q4, &[0.3, -0.8, 1.2, 2.0]);
    let c6 = with_spectrum(&q6, &[1.0, 0.5, -1.7, 0.9, 3.0, -0.2]);
    let solver = solve_trace_problem(&[c4, c6], 1.0);
    assert_eq!(solver.solution.status, SolverStatus::Solved);
    assert!(
        (solver.solution.obj_val + 1.7).abs() < 1e-7,
        "{}",
        solver.solution.obj_val
    );
    // scaling the budget scales the optimum
    let c4 = with_spectrum(&q4, &[0.3, -0.8, 1.2, 2.0]);
    let c6 = with_spectrum(&q6, &[1.0, 0.5, -1.7, 0.9, 3.0, -0.2]);
    let solver = solve_trace_problem(&[c4, c6], 3.0);
    assert_eq!(solver.solution.status, SolverStatus::Solved);
    assert!(
        (solver.solution.obj_val + 5.1).abs() < 1e-6,
        "{}",
        solver.solution.obj_val
    );
}

#[test]
fn negative_trace_budget_is_primal_infeasible() {
    let mut rng = Rng::new(9);
    for n in [4, 6] {
        let c = with_spectrum(&orthogonal(&mut rng, n), &vec![1.0; n]);
        let solver = solve_trace_problem(&[c], -1.0);
        assert_eq!(
            solver.solution.status,
            SolverStatus::PrimalInfeasible,
            "n={n}"
        );
    }
}

/// `min trace(X) s.t. X ⪰ B, X ⪰ 0` has optimum `Σ max(λ_i(B), 0)` at `X = B₊`: a
/// full-rank optimum with two coupled PSD cones.
#[test]
fn min_trace_above_b_is_sum_of_positive_eigenvalues() {
    let mut rng = Rng::new(11);
    for n in [4, 5, 6] {
        let q = orthogonal(&mut rng, n);
        let lam: Vec<f64> = (0..n)
            .map(|i| {
                if i % 2 == 0 {
                    1.0 + i as f64 * 0.5
                } else {
                    -1.0 - i as f64
                }
            })
            .collect();
        let want: f64 = lam.iter().map(|l| l.max(0.0)).sum();
        let bm = with_spectrum(&q, &lam);
        let nv = tri(n);
        let q_obj = {
            let mut q = vec![0.0; nv];
            for j in 0..n {
                q[diag_index(j)] = 1.0;
            }
            q
        };
        // s₁ = x − svec(B) ∈ PSD  (A = −I, b = −svec(B)); s₂ = x ∈ PSD (A = −I, b = 0)
        let (mut rows, mut cols, mut vals) = (vec![], vec![], vec![]);
        for k in 0..nv {
            rows.extend([k, nv + k]);
            cols.extend([k, k]);
            vals.extend([-1.0, -1.0]);
        }
        let a = CscMatrix::new_from_triplets(2 * nv, nv, rows, cols, vals);
        let mut b: Vec<f64> = svec(&bm).iter().map(|v| -v).collect();
        b.extend(vec![0.0; nv]);
        let p = CscMatrix::zeros((nv, nv));
        let cones = [PSDTriangleConeT(n), PSDTriangleConeT(n)];
        let mut solver =
            DefaultSolver::new(&p, &q_obj, &a, &b, &cones, quiet()).expect("valid problem");
        solver.solve();
        assert_eq!(solver.solution.status, SolverStatus::Solved, "n={n}");
        assert!(
            (solver.solution.obj_val - want).abs() < 1e-7,
            "n={n}: {} vs {want}",
            solver.solution.obj_val
        );
        // X = B₊
        let x = smat(&solver.solution.x, n);
        let lam_plus: Vec<f64> = lam.iter().map(|l| l.max(0.0)).collect();
        let bp = with_spectrum(&q, &lam_plus);
        let err = (0..n)
            .flat_map(|i| (0..n).map(move |j| (i, j)))
            .map(|(i, j)| (x[i][j] - bp[i][j]).abs())
            .fold(0.0, f64::max);
        assert!(err < 1e-5, "n={n}: X differs from B₊ by {err}");
    }
}
