//! A thin linear-matrix-inequality layer over the Clarabel conic solver.
//!
//! # Problem class
//!
//! Decision variables are real scalars `x ∈ ℝⁿ`, created either one at a time
//! ([`LmiProblem::scalar`]) or as the `n(n+1)/2` entries of a symmetric matrix
//! ([`LmiProblem::symmetric`]). A constraint is a symmetric affine matrix expression
//! `F(x) = F₀ + Σ_v x_v F_v ⪰ 0` ([`MatExpr`]); a 1×1 expression is a scalar inequality.
//! The objective is `minimize cᵀx`.
//!
//! # Mapping to Clarabel
//!
//! Clarabel solves `min ½xᵀPx + qᵀx  s.t.  Ax + s = b, s ∈ K`. Each constraint of order
//! `m ≥ 2` becomes a `PSDTriangleConeT(m)` block with `s = svec(F(x))`, i.e.
//! `b = svec(F₀)` and the column of `x_v` is `−svec(F_v)`. Clarabel's `svec` stores the
//! **upper triangle column by column** — `(0,0), (0,1), (1,1), (0,2), (1,2), (2,2), …` —
//! with off-diagonal entries multiplied by `√2`, so that `⟨svec X, svec Y⟩ = tr(XY)`.
//! Order-1 constraints become one `NonnegativeConeT` row each.
//!
//! Scalar linear inequalities `c + Σ_v a_v x_v ≥ 0` added with [`LmiProblem::linear_geq`]
//! (cheap to build in the thousands: no matrix per term) are placed after all matrix
//! constraints, as one `NonnegativeConeT(k)` block with `b = c` and column entries `−a_v`.
//!
//! Power-cone constraints `x^α y^{1−α} ≥ |z|` (`x, y ≥ 0`) on three scalar variables, added
//! with [`LmiProblem::power_cone`], come last: one `PowerConeT(α)` block each, `s = (x, y, z)`
//! (`b = 0`, column entries `−1`). With them a concave weighted geometric mean of two
//! variables can be maximized in one solve.
//!
//! The sparsity pattern of `A` depends only on *which* variables appear in *which*
//! constraint (coefficients that happen to be zero are stored explicitly), so a problem
//! rebuilt with new numbers and the same structure can be loaded into an existing solver
//! with [`SdpSolver::update`] instead of being set up again.
//!
//! # Outcomes
//!
//! [`SdpSolver::solve`] never fails on a solver outcome: infeasibility and numerical
//! trouble are values of [`SdpStatus`]. `Err` ([`LmiError`]) is reserved for malformed
//! problems (non-symmetric or non-finite data, mismatched structure on update).

use std::collections::BTreeMap;

use clarabel::algebra::CscMatrix;
use clarabel::solver::{
    DefaultSettings, DefaultSettingsBuilder, DefaultSolver, IPSolver, SolverStatus, SupportedConeT,
};
use nalgebra::DMatrix;
use thiserror::Error;

/// A malformed LMI problem or a solver that could not be set up.
#[derive(Debug, Clone, PartialEq, Error)]
#[non_exhaustive]
pub enum LmiError {
    /// A coefficient matrix is not symmetric.
    #[error("constraint {constraint}: coefficient matrix is not symmetric at ({row}, {col})")]
    NotSymmetric {
        /// Index of the constraint.
        constraint: usize,
        /// Row of the offending entry.
        row: usize,
        /// Column of the offending entry.
        col: usize,
    },
    /// A coefficient is NaN or infinite.
    #[error("constraint {constraint}: coefficient {value} is not finite")]
    NotFinite {
        /// Index of the constraint (`usize::MAX` for the objective).
        constraint: usize,
        /// The offending value.
        value: f64,
    },
    /// Matrix dimensions do not agree.
    #[error("dimension mismatch: {0}")]
    Dimension(String),
    /// [`SdpSolver::update`] was given a problem of another structure.
    #[error("updated problem has a different structure ({0})")]
    StructureChanged(&'static str),
    /// A power cone's exponent is not in `(0, 1)`.
    #[error("power cone {index}: exponent {alpha} is not in (0, 1)")]
    PowerExponent {
        /// Index of the power cone (in the order added).
        index: usize,
        /// The offending exponent.
        alpha: f64,
    },
    /// Clarabel rejected the problem data or settings.
    #[error("Clarabel setup failed: {0}")]
    Setup(String),
}

/// Handle of a scalar decision variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub struct ScalarVar(usize);

impl ScalarVar {
    /// Index of the variable in the solution vector.
    pub fn index(&self) -> usize {
        self.0
    }
}

/// Handle of a symmetric `n×n` matrix variable, stored as its upper triangle
/// (`n(n+1)/2` consecutive scalar variables, row-major over `i ≤ j`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct SymVar {
    offset: usize,
    n: usize,
}

impl SymVar {
    /// Order of the matrix.
    pub fn order(&self) -> usize {
        self.n
    }

    /// Scalar variable holding entry `(i, j)` (= entry `(j, i)`).
    #[track_caller]
    pub fn entry(&self, i: usize, j: usize) -> ScalarVar {
        assert!(
            i < self.n && j < self.n,
            "entry ({i}, {j}) of an order-{} matrix",
            self.n
        );
        let (i, j) = if i <= j { (i, j) } else { (j, i) };
        ScalarVar(self.offset + upper_index(self.n, i, j))
    }
}

/// Row-major index of `(i, j)`, `i ≤ j`, in the upper triangle of an order-`n` matrix.
fn upper_index(n: usize, i: usize, j: usize) -> usize {
    // entries in rows 0..i: Σ_{r<i} (n − r) = i n − i(i−1)/2
    i * n - i * i.saturating_sub(1) / 2 + (j - i)
}

/// A symmetric affine matrix expression `F₀ + Σ_v x_v F_v`.
///
/// Terms are kept per variable in a `BTreeMap`, so the structure (which variables appear)
/// is deterministic and independent of the numerical values.
#[derive(Debug, Clone, PartialEq)]
pub struct MatExpr {
    n: usize,
    constant: DMatrix<f64>,
    terms: BTreeMap<ScalarVar, DMatrix<f64>>,
}

impl MatExpr {
    /// The zero expression of order `n`.
    pub fn zeros(n: usize) -> Self {
        MatExpr {
            n,
            constant: DMatrix::zeros(n, n),
            terms: BTreeMap::new(),
        }
    }

    /// A constant matrix (must be square; symmetry is checked when the constraint is added).
    #[track_caller]
    pub fn constant(m: DMatrix<f64>) -> Self {
        assert!(m.is_square(), "constant must be square");
        MatExpr {
            n: m.nrows(),
            constant: m,
            terms: BTreeMap::new(),
        }
    }

    /// `c·I` of order `n`.
    pub fn identity(n: usize, c: f64) -> Self {
        MatExpr::constant(DMatrix::identity(n, n) * c)
    }

    /// The matrix variable itself, `X = Σ_{i≤j} x_ij (E_ij + E_ji)/(1 + δ_ij)`.
    pub fn sym(x: &SymVar) -> Self {
        let n = x.n;
        let mut e = MatExpr::zeros(n);
        for i in 0..n {
            for j in i..n {
                let mut m = DMatrix::zeros(n, n);
                m[(i, j)] = 1.0;
                m[(j, i)] = 1.0;
                e.terms.insert(x.entry(i, j), m);
            }
        }
        e
    }

    /// `x·M` for a scalar variable `x` and a constant symmetric matrix `M`.
    #[track_caller]
    pub fn scalar_times(x: ScalarVar, m: DMatrix<f64>) -> Self {
        assert!(m.is_square(), "coefficient must be square");
        let mut e = MatExpr::zeros(m.nrows());
        e.terms.insert(x, m);
        e
    }

    /// Order of the expression.
    pub fn order(&self) -> usize {
        self.n
    }

    /// Sum of two expressions of the same order.
    #[track_caller]
    pub fn plus(mut self, other: &MatExpr) -> Self {
        assert_eq!(self.n, other.n, "orders differ");
        self.constant += &other.constant;
        for (v, m) in &other.terms {
            self.terms
                .entry(*v)
                .and_modify(|t| *t += m)
                .or_insert_with(|| m.clone());
        }
        self
    }

    /// `c·F(x)`.
    pub fn scaled(mut self, c: f64) -> Self {
        self.constant *= c;
        for m in self.terms.values_mut() {
            *m *= c;
        }
        self
    }

    /// Applies the linear map `X ↦ AᵀX + XA` to every coefficient (a Lyapunov operator).
    #[track_caller]
    pub fn lyapunov(mut self, a: &DMatrix<f64>) -> Self {
        assert_eq!(
            (a.nrows(), a.ncols()),
            (self.n, self.n),
            "A must be {0}×{0}",
            self.n
        );
        let f = |m: &DMatrix<f64>| a.transpose() * m + m * a;
        self.constant = f(&self.constant);
        for m in self.terms.values_mut() {
            *m = f(m);
        }
        self
    }

    /// This expression placed as the diagonal block starting at `(at, at)` of an order-`n`
    /// zero expression.
    #[track_caller]
    pub fn embed(&self, n: usize, at: usize) -> MatExpr {
        assert!(
            at + self.n <= n,
            "block of order {} at {at} does not fit in {n}",
            self.n
        );
        let place = |m: &DMatrix<f64>| {
            let mut out = DMatrix::zeros(n, n);
            out.view_mut((at, at), (self.n, self.n)).copy_from(m);
            out
        };
        MatExpr {
            n,
            constant: place(&self.constant),
            terms: self.terms.iter().map(|(v, m)| (*v, place(m))).collect(),
        }
    }

    /// The order-`(n+k)` expression with `X·B` in rows `0..n`, columns `n..n+k`, its transpose
    /// below the diagonal and zeros elsewhere (`X = self` of order `n`, `B` of size `n×k`).
    #[track_caller]
    pub fn off_diagonal(&self, b: &DMatrix<f64>) -> MatExpr {
        let (n, k) = (self.n, b.ncols());
        assert_eq!(b.nrows(), n, "B must have {n} rows");
        let place = |xb: DMatrix<f64>| {
            let mut out = DMatrix::zeros(n + k, n + k);
            out.view_mut((0, n), (n, k)).copy_from(&xb);
            out.view_mut((n, 0), (k, n)).copy_from(&xb.transpose());
            out
        };
        MatExpr {
            n: n + k,
            constant: place(&self.constant * b),
            terms: self.terms.iter().map(|(v, m)| (*v, place(m * b))).collect(),
        }
    }

    /// The symmetric block matrix `[[T, X·B], [BᵀX, Z]]` with `T = top_left` and `X = self`
    /// (order `n`), `B` of size `n×k` and `Z` of order `k` — the shape of S-procedure LMIs.
    #[track_caller]
    pub fn bordered(&self, top_left: &MatExpr, b: &DMatrix<f64>, z: &MatExpr) -> MatExpr {
        assert_eq!(
            top_left.n, self.n,
            "top-left block must have order {}",
            self.n
        );
        let n = self.n + z.n;
        top_left
            .embed(n, 0)
            .plus(&self.off_diagonal(b))
            .plus(&z.embed(n, self.n))
    }

    /// `[[X, X·B], [BᵀX, Z]]` with `X = self`: [`MatExpr::bordered`] with `T = X`.
    #[track_caller]
    pub fn block2(&self, b: &DMatrix<f64>, z: &MatExpr) -> MatExpr {
        self.bordered(self, b, z)
    }

    /// Value of the expression at `x`.
    pub fn eval(&self, x: &[f64]) -> DMatrix<f64> {
        let mut m = self.constant.clone();
        for (v, c) in &self.terms {
            m += c * x[v.0];
        }
        m
    }
}

/// An LMI problem under construction: variables, constraints `F(x) ⪰ 0`, objective `min cᵀx`.
#[derive(Debug, Clone, Default)]
pub struct LmiProblem {
    n_vars: usize,
    constraints: Vec<MatExpr>,
    linear: Vec<LinearRow>,
    power: Vec<(f64, [ScalarVar; 3])>,
    objective: BTreeMap<ScalarVar, f64>,
}

/// One scalar inequality `constant + Σ_v a_v x_v ≥ 0` (see [`LmiProblem::linear_geq`]).
#[derive(Debug, Clone, PartialEq)]
pub struct LinearRow {
    /// The constant `c`.
    pub constant: f64,
    /// The terms `(x_v, a_v)`, variables strictly increasing.
    pub terms: Vec<(ScalarVar, f64)>,
}

impl LinearRow {
    /// Value of `c + Σ a_v x_v` at `x`.
    pub fn eval(&self, x: &[f64]) -> f64 {
        self.constant + self.terms.iter().map(|(v, a)| a * x[v.0]).sum::<f64>()
    }
}

impl LmiProblem {
    /// An empty problem.
    pub fn new() -> Self {
        Self::default()
    }

    /// A new scalar variable.
    pub fn scalar(&mut self) -> ScalarVar {
        self.n_vars += 1;
        ScalarVar(self.n_vars - 1)
    }

    /// A new symmetric `n×n` matrix variable.
    pub fn symmetric(&mut self, n: usize) -> SymVar {
        let v = SymVar {
            offset: self.n_vars,
            n,
        };
        self.n_vars += n * (n + 1) / 2;
        v
    }

    /// Number of scalar variables.
    pub fn n_vars(&self) -> usize {
        self.n_vars
    }

    /// Adds the constraint `F(x) ⪰ 0`.
    pub fn psd(&mut self, f: MatExpr) -> &mut Self {
        self.constraints.push(f);
        self
    }

    /// Adds the constraint `F(x) ⪯ 0`.
    pub fn nsd(&mut self, f: MatExpr) -> &mut Self {
        self.constraints.push(f.scaled(-1.0));
        self
    }

    /// Adds the scalar constraint `constant + Σ a_v x_v ≥ 0`. Repeated variables are summed;
    /// the structure (which variables appear) is what is given, zeros included. These rows
    /// come after every matrix constraint in the compiled problem (module docs).
    pub fn linear_geq(&mut self, constant: f64, terms: &[(ScalarVar, f64)]) -> &mut Self {
        let mut t: Vec<(ScalarVar, f64)> = terms.to_vec();
        t.sort_by_key(|(v, _)| *v);
        t.dedup_by(|b, a| {
            if a.0 == b.0 {
                a.1 += b.1;
                true
            } else {
                false
            }
        });
        self.linear.push(LinearRow { constant, terms: t });
        self
    }

    /// Adds `(x, y, z)` in the power cone `x^α y^{1−α} ≥ |z|`, `x, y ≥ 0` (`0 < α < 1`,
    /// checked by [`LmiProblem::compile`]). Power cones come after every other constraint in
    /// the compiled problem (module docs).
    pub fn power_cone(
        &mut self,
        alpha: f64,
        x: ScalarVar,
        y: ScalarVar,
        z: ScalarVar,
    ) -> &mut Self {
        self.power.push((alpha, [x, y, z]));
        self
    }

    /// The linear rows added with [`LmiProblem::linear_geq`], in order.
    pub fn linear_rows(&self) -> &[LinearRow] {
        &self.linear
    }

    /// Adds `coef·x` to the objective (which is minimized).
    pub fn minimize_term(&mut self, x: ScalarVar, coef: f64) -> &mut Self {
        *self.objective.entry(x).or_insert(0.0) += coef;
        self
    }

    /// The constraints, in the order they were added.
    pub fn constraints(&self) -> &[MatExpr] {
        &self.constraints
    }

    /// Validates the data and translates it to Clarabel's conic form.
    pub fn compile(&self) -> Result<Compiled, LmiError> {
        let mut cones = Vec::with_capacity(self.constraints.len());
        let mut b = Vec::new();
        // column-wise lists of (row, value)
        let mut cols: Vec<Vec<(usize, f64)>> = vec![Vec::new(); self.n_vars];
        let mut row0 = 0;
        for (ci, f) in self.constraints.iter().enumerate() {
            check_symmetric(ci, &f.constant)?;
            for (v, m) in &f.terms {
                if v.0 >= self.n_vars {
                    return Err(LmiError::Dimension(format!(
                        "constraint {ci} uses variable {} of {}",
                        v.0, self.n_vars
                    )));
                }
                check_symmetric(ci, m)?;
            }
            let n = f.n;
            let len = n * (n + 1) / 2;
            svec_into(&f.constant, &mut b);
            for (v, m) in &f.terms {
                let mut s = Vec::with_capacity(len);
                svec_into(m, &mut s);
                cols[v.0].extend(s.iter().enumerate().map(|(k, val)| (row0 + k, -val)));
            }
            cones.push(if n == 1 {
                SupportedConeT::NonnegativeConeT(1)
            } else {
                SupportedConeT::PSDTriangleConeT(n)
            });
            row0 += len;
        }
        for (li, r) in self.linear.iter().enumerate() {
            let ci = self.constraints.len() + li;
            if !r.constant.is_finite() {
                return Err(LmiError::NotFinite {
                    constraint: ci,
                    value: r.constant,
                });
            }
            b.push(r.constant);
            for &(v, a) in &r.terms {
                if v.0 >= self.n_vars {
                    return Err(LmiError::Dimension(format!(
                        "linear row {li} uses variable {} of {}",
                        v.0, self.n_vars
                    )));
                }
                if !a.is_finite() {
                    return Err(LmiError::NotFinite {
                        constraint: ci,
                        value: a,
                    });
                }
                cols[v.0].push((row0 + li, -a));
            }
        }
        if !self.linear.is_empty() {
            cones.push(SupportedConeT::NonnegativeConeT(self.linear.len()));
        }
        let mut m = row0 + self.linear.len();
        for (k, (alpha, vars)) in self.power.iter().enumerate() {
            if !(*alpha > 0.0 && *alpha < 1.0) {
                return Err(LmiError::PowerExponent {
                    index: k,
                    alpha: *alpha,
                });
            }
            for (r, v) in vars.iter().enumerate() {
                if v.0 >= self.n_vars {
                    return Err(LmiError::Dimension(format!(
                        "power cone {k} uses variable {} of {}",
                        v.0, self.n_vars
                    )));
                }
                b.push(0.0);
                cols[v.0].push((m + r, -1.0));
            }
            cones.push(SupportedConeT::PowerConeT(*alpha));
            m += 3;
        }
        let mut colptr = Vec::with_capacity(self.n_vars + 1);
        let mut rowval = Vec::new();
        let mut nzval = Vec::new();
        colptr.push(0);
        for col in &cols {
            // rows within one column are increasing: constraints are appended in order
            for &(r, v) in col {
                rowval.push(r);
                nzval.push(v);
            }
            colptr.push(rowval.len());
        }
        let mut q = vec![0.0; self.n_vars];
        for (v, c) in &self.objective {
            if !c.is_finite() {
                return Err(LmiError::NotFinite {
                    constraint: usize::MAX,
                    value: *c,
                });
            }
            q[v.0] = *c;
        }
        Ok(Compiled {
            a: CscMatrix::new(m, self.n_vars, colptr, rowval, nzval),
            b,
            q,
            cones,
        })
    }
}

fn check_symmetric(ci: usize, m: &DMatrix<f64>) -> Result<(), LmiError> {
    let n = m.nrows();
    for i in 0..n {
        for j in 0..n {
            let v = m[(i, j)];
            if !v.is_finite() {
                return Err(LmiError::NotFinite {
                    constraint: ci,
                    value: v,
                });
            }
            if j > i && v != m[(j, i)] {
                // tolerate rounding-level asymmetry from products such as AᵀX + XA
                let scale = v.abs().max(m[(j, i)].abs()).max(f64::MIN_POSITIVE);
                if (v - m[(j, i)]).abs() > 8.0 * f64::EPSILON * scale {
                    return Err(LmiError::NotSymmetric {
                        constraint: ci,
                        row: i,
                        col: j,
                    });
                }
            }
        }
    }
    Ok(())
}

/// Appends Clarabel's `svec(M)`: upper triangle column by column, off-diagonals ×√2
/// (the symmetrized value `(M_ij + M_ji)/√2` is used).
pub(crate) fn svec_into(m: &DMatrix<f64>, out: &mut Vec<f64>) {
    let n = m.nrows();
    for col in 0..n {
        for row in 0..=col {
            out.push(if row == col {
                m[(row, col)]
            } else {
                (m[(row, col)] + m[(col, row)]) * std::f64::consts::FRAC_1_SQRT_2
            });
        }
    }
}

/// Inverse of [`svec_into`] for one block of order `n`.
pub(crate) fn smat(n: usize, s: &[f64]) -> DMatrix<f64> {
    let mut m = DMatrix::zeros(n, n);
    let mut k = 0;
    for col in 0..n {
        for row in 0..=col {
            if row == col {
                m[(row, col)] = s[k];
            } else {
                let v = s[k] * std::f64::consts::FRAC_1_SQRT_2;
                m[(row, col)] = v;
                m[(col, row)] = v;
            }
            k += 1;
        }
    }
    m
}

/// A problem in Clarabel's conic form (`P = 0`).
#[derive(Debug, Clone)]
pub struct Compiled {
    a: CscMatrix<f64>,
    b: Vec<f64>,
    q: Vec<f64>,
    cones: Vec<SupportedConeT<f64>>,
}

impl Compiled {
    /// Number of constraint rows (total cone dimension).
    pub fn rows(&self) -> usize {
        self.a.m
    }
    /// Number of scalar variables.
    pub fn cols(&self) -> usize {
        self.a.n
    }
    /// Number of stored entries of `A` (explicit zeros included).
    pub fn nnz(&self) -> usize {
        self.a.nzval.len()
    }
}

/// How a solve ended. Outcomes, not errors.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
#[non_exhaustive]
pub enum SdpStatus {
    /// An optimal point was found (`reduced_accuracy`: Clarabel's `AlmostSolved`).
    Solved {
        /// Clarabel reported reduced accuracy.
        reduced_accuracy: bool,
    },
    /// The constraints cannot be satisfied; Clarabel returned a certificate of primal
    /// infeasibility (a dual ray), available in [`SdpOutcome::z`].
    PrimalInfeasible {
        /// Clarabel reported reduced accuracy.
        reduced_accuracy: bool,
    },
    /// The objective is unbounded below (certificate of dual infeasibility in `x`).
    DualInfeasible {
        /// Clarabel reported reduced accuracy.
        reduced_accuracy: bool,
    },
    /// The solver stopped without an answer (iteration/time limit, numerical error,
    /// insufficient progress). Neither feasibility nor infeasibility is established.
    NumericalTrouble {
        /// Clarabel's status, as it names it.
        reason: &'static str,
    },
}

impl SdpStatus {
    fn from_clarabel(s: SolverStatus) -> Self {
        use SolverStatus as S;
        match s {
            S::Solved => SdpStatus::Solved {
                reduced_accuracy: false,
            },
            S::AlmostSolved => SdpStatus::Solved {
                reduced_accuracy: true,
            },
            S::PrimalInfeasible => SdpStatus::PrimalInfeasible {
                reduced_accuracy: false,
            },
            S::AlmostPrimalInfeasible => SdpStatus::PrimalInfeasible {
                reduced_accuracy: true,
            },
            S::DualInfeasible => SdpStatus::DualInfeasible {
                reduced_accuracy: false,
            },
            S::AlmostDualInfeasible => SdpStatus::DualInfeasible {
                reduced_accuracy: true,
            },
            S::MaxIterations => SdpStatus::NumericalTrouble {
                reason: "MaxIterations",
            },
            S::MaxTime => SdpStatus::NumericalTrouble { reason: "MaxTime" },
            S::NumericalError => SdpStatus::NumericalTrouble {
                reason: "NumericalError",
            },
            S::InsufficientProgress => SdpStatus::NumericalTrouble {
                reason: "InsufficientProgress",
            },
            S::Unsolved => SdpStatus::NumericalTrouble { reason: "Unsolved" },
            S::CallbackTerminated => SdpStatus::NumericalTrouble {
                reason: "CallbackTerminated",
            },
        }
    }

    /// Short lowercase name used in reports and JSON (`solved`, `almost_solved`,
    /// `primal_infeasible`, …, or Clarabel's status for numerical trouble).
    pub fn name(&self) -> &'static str {
        match *self {
            SdpStatus::Solved {
                reduced_accuracy: false,
            } => "solved",
            SdpStatus::Solved {
                reduced_accuracy: true,
            } => "almost_solved",
            SdpStatus::PrimalInfeasible {
                reduced_accuracy: false,
            } => "primal_infeasible",
            SdpStatus::PrimalInfeasible {
                reduced_accuracy: true,
            } => "almost_primal_infeasible",
            SdpStatus::DualInfeasible {
                reduced_accuracy: false,
            } => "dual_infeasible",
            SdpStatus::DualInfeasible {
                reduced_accuracy: true,
            } => "almost_dual_infeasible",
            SdpStatus::NumericalTrouble { reason } => reason,
        }
    }

    /// Whether an (approximately) optimal point is available.
    pub fn is_solved(&self) -> bool {
        matches!(self, SdpStatus::Solved { .. })
    }
}

/// The result of one solve.
#[derive(Debug, Clone)]
pub struct SdpOutcome {
    /// How the solve ended.
    pub status: SdpStatus,
    /// Primal point (meaningful when solved).
    pub x: Vec<f64>,
    /// Dual variables, one `svec` block per constraint (for infeasible problems: the
    /// certificate of infeasibility, normalized as Clarabel returns it).
    pub z: Vec<f64>,
    /// Primal objective value.
    pub objective: f64,
    /// Interior-point iterations.
    pub iterations: u32,
    /// Clarabel's reported solve time in seconds.
    pub solve_time_s: f64,
}

impl SdpOutcome {
    /// Value of a scalar variable.
    pub fn value(&self, v: ScalarVar) -> f64 {
        self.x[v.0]
    }

    /// Value of a symmetric matrix variable.
    pub fn sym_value(&self, v: &SymVar) -> DMatrix<f64> {
        let mut m = DMatrix::zeros(v.n, v.n);
        for i in 0..v.n {
            for j in i..v.n {
                let x = self.x[v.entry(i, j).0];
                m[(i, j)] = x;
                m[(j, i)] = x;
            }
        }
        m
    }

    /// The dual block of constraint `k` as a symmetric matrix (`problem` supplies the orders).
    pub fn dual_block(&self, problem: &LmiProblem, k: usize) -> DMatrix<f64> {
        let mut off = 0;
        for c in &problem.constraints[..k] {
            off += c.n * (c.n + 1) / 2;
        }
        let n = problem.constraints[k].n;
        smat(n, &self.z[off..off + n * (n + 1) / 2])
    }
}

/// Solver settings used throughout: quiet, no presolve or chordal decomposition (so that
/// data updates are always allowed), explicit zeros kept.
pub fn default_settings() -> DefaultSettings<f64> {
    DefaultSettingsBuilder::default()
        .verbose(false)
        .presolve_enable(false)
        .chordal_decomposition_enable(false)
        .input_sparse_dropzeros(false)
        .max_iter(200)
        .build()
        .expect("static Clarabel settings are valid")
}

/// A Clarabel solver holding one problem structure; data can be replaced between solves.
pub struct SdpSolver {
    solver: DefaultSolver<f64>,
    colptr: Vec<usize>,
    rowval: Vec<usize>,
    cones: Vec<SupportedConeT<f64>>,
}

impl std::fmt::Debug for SdpSolver {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SdpSolver")
            .field("rows", &self.rowval.len())
            .field("cols", &(self.colptr.len() - 1))
            .finish()
    }
}

impl SdpSolver {
    /// Sets up Clarabel for a compiled problem (with [`default_settings`]).
    pub fn new(problem: &Compiled) -> Result<Self, LmiError> {
        Self::with_settings(problem, default_settings())
    }

    /// Sets up Clarabel for a compiled problem with other settings (start from
    /// [`default_settings`]: presolve and chordal decomposition must stay off for
    /// [`SdpSolver::update`]).
    pub fn with_settings(
        problem: &Compiled,
        settings: DefaultSettings<f64>,
    ) -> Result<Self, LmiError> {
        let n = problem.cols();
        let p = CscMatrix::zeros((n, n));
        let solver = DefaultSolver::new(
            &p,
            &problem.q,
            &problem.a,
            &problem.b,
            &problem.cones,
            settings,
        )
        .map_err(|e| LmiError::Setup(e.to_string()))?;
        Ok(SdpSolver {
            solver,
            colptr: problem.a.colptr.clone(),
            rowval: problem.a.rowval.clone(),
            cones: problem.cones.clone(),
        })
    }

    /// Replaces `A`, `b` and `q` by those of `problem`, which must have the same structure
    /// (cones, sparsity pattern) as the one the solver was created with.
    pub fn update(&mut self, problem: &Compiled) -> Result<(), LmiError> {
        if problem.cones != self.cones {
            return Err(LmiError::StructureChanged("cones"));
        }
        if problem.a.colptr != self.colptr || problem.a.rowval != self.rowval {
            return Err(LmiError::StructureChanged("sparsity pattern of A"));
        }
        let map = |e: clarabel::solver::DataUpdateError| LmiError::Setup(e.to_string());
        self.solver.update_A(&problem.a.nzval).map_err(map)?;
        self.solver.update_b(&problem.b).map_err(map)?;
        self.solver.update_q(&problem.q).map_err(map)?;
        Ok(())
    }

    /// Solves the current problem.
    pub fn solve(&mut self) -> SdpOutcome {
        self.solver.solve();
        let s = &self.solver.solution;
        SdpOutcome {
            status: SdpStatus::from_clarabel(s.status),
            x: s.x.clone(),
            z: s.z.clone(),
            objective: s.obj_val,
            iterations: s.iterations,
            solve_time_s: s.solve_time,
        }
    }
}

/// Compiles and solves a problem once.
pub fn solve(problem: &LmiProblem) -> Result<SdpOutcome, LmiError> {
    let c = problem.compile()?;
    Ok(SdpSolver::new(&c)?.solve())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Seeded xorshift for reproducible test matrices.
    struct Rng(u64);
    impl Rng {
        fn next(&mut self) -> f64 {
            self.0 ^= self.0 << 13;
            self.0 ^= self.0 >> 7;
            self.0 ^= self.0 << 17;
            (self.0 >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
        }
        fn sym(&mut self, n: usize) -> DMatrix<f64> {
            let m = DMatrix::from_fn(n, n, |_, _| self.next());
            (&m + m.transpose()) * 0.5
        }
    }

    #[test]
    fn sym_entries_are_distinct_and_symmetric() {
        let mut p = LmiProblem::new();
        let _a = p.scalar();
        let x = p.symmetric(4);
        let mut seen = std::collections::BTreeSet::new();
        for i in 0..4 {
            for j in i..4 {
                assert_eq!(x.entry(i, j), x.entry(j, i));
                assert!(seen.insert(x.entry(i, j).index()));
            }
        }
        assert_eq!(seen.len(), 10);
        assert_eq!(*seen.iter().next().unwrap(), 1);
        assert_eq!(*seen.iter().last().unwrap(), 10);
        assert_eq!(p.n_vars(), 11);
    }

    #[test]
    fn svec_roundtrip_and_inner_product() {
        let mut r = Rng(7);
        for n in 1..7 {
            let (a, b) = (r.sym(n), r.sym(n));
            let (mut sa, mut sb) = (Vec::new(), Vec::new());
            svec_into(&a, &mut sa);
            svec_into(&b, &mut sb);
            assert_eq!(sa.len(), n * (n + 1) / 2);
            let ip: f64 = sa.iter().zip(&sb).map(|(x, y)| x * y).sum();
            assert!((ip - (&a * &b).trace()).abs() < 1e-12);
            assert!((smat(n, &sa) - &a).abs().max() < 1e-15);
        }
    }

    /// max t s.t. C − tI ⪰ 0 has the optimum t* = λ_min(C); an off-diagonal scaling error
    /// in the svec convention would give another value.
    #[test]
    fn largest_shift_equals_smallest_eigenvalue() {
        let mut r = Rng(11);
        for n in 2..=8 {
            let c = r.sym(n);
            let mut p = LmiProblem::new();
            let t = p.scalar();
            p.psd(
                MatExpr::constant(c.clone())
                    .plus(&MatExpr::scalar_times(t, -DMatrix::identity(n, n))),
            );
            p.minimize_term(t, -1.0);
            let out = solve(&p).unwrap();
            assert!(out.status.is_solved(), "n = {n}: {:?}", out.status);
            let lmin = c.symmetric_eigenvalues().min();
            assert!(
                (out.value(t) - lmin).abs() < 1e-7,
                "n = {n}: {} vs {lmin}",
                out.value(t)
            );
        }
    }

    /// Linear rows give the same optimum as the equivalent 1×1 matrix constraints, and
    /// repeated variables in one row are summed.
    #[test]
    fn linear_rows_match_order_one_constraints() {
        let c = DMatrix::from_row_slice(3, 3, &[2.0, 1.0, 0.0, 1.0, 2.0, 1.0, 0.0, 1.0, 2.0]);
        let lmin = c.symmetric_eigenvalues().min();
        let build = |linear: bool| {
            let mut p = LmiProblem::new();
            let t = p.scalar();
            let u = p.scalar();
            p.psd(
                MatExpr::constant(c.clone())
                    .plus(&MatExpr::scalar_times(t, -DMatrix::identity(3, 3))),
            );
            // t + u ≤ lmin − 0.25 and u ≥ 0.5 (so t ≤ lmin − 0.75)
            if linear {
                p.linear_geq(lmin - 0.25, &[(t, -0.5), (u, -1.0), (t, -0.5)]);
                p.linear_geq(-0.5, &[(u, 1.0)]);
            } else {
                p.psd(
                    MatExpr::scalar_times(t, -DMatrix::identity(1, 1))
                        .plus(&MatExpr::scalar_times(u, -DMatrix::identity(1, 1)))
                        .plus(&MatExpr::identity(1, lmin - 0.25)),
                );
                p.psd(
                    MatExpr::scalar_times(u, DMatrix::identity(1, 1))
                        .plus(&MatExpr::identity(1, -0.5)),
                );
            }
            p.minimize_term(t, -1.0);
            let out = solve(&p).unwrap();
            assert!(out.status.is_solved(), "{:?}", out.status);
            assert_eq!(p.linear_rows().len(), if linear { 2 } else { 0 });
            if linear {
                assert_eq!(p.linear_rows()[0].terms.len(), 2);
                assert!(p.linear_rows()[0].eval(&out.x) > -1e-7);
            }
            out.value(t)
        };
        let (a, b) = (build(true), build(false));
        assert!((a - (lmin - 0.75)).abs() < 1e-7, "{a}");
        assert!((a - b).abs() < 1e-7);
    }

    /// min tr X s.t. AᵀX + XA + Q ⪯ 0 is attained at the Lyapunov solution
    /// AᵀX + XA + Q = 0 (the least solution in the PSD order), computed here by Kronecker.
    #[test]
    fn minimal_trace_lyapunov_matches_the_lyapunov_equation() {
        let a = DMatrix::from_row_slice(3, 3, &[-1.0, 0.7, 0.0, -0.9, 0.0, 0.6, 0.0, -13.2, -0.8]);
        let q = DMatrix::from_row_slice(3, 3, &[2.0, 0.3, 0.0, 0.3, 1.0, 0.1, 0.0, 0.1, 0.5]);
        let mut p = LmiProblem::new();
        let x = p.symmetric(3);
        let lyap = MatExpr::sym(&x)
            .lyapunov(&a)
            .plus(&MatExpr::constant(q.clone()));
        p.nsd(lyap);
        for i in 0..3 {
            p.minimize_term(x.entry(i, i), 1.0);
        }
        let out = solve(&p).unwrap();
        assert!(out.status.is_solved(), "{:?}", out.status);
        // (I ⊗ Aᵀ + Aᵀ ⊗ I) vec X = −vec Q
        let id = DMatrix::<f64>::identity(3, 3);
        let k = id.kronecker(&a.transpose()) + a.transpose().kronecker(&id);
        let vq = DMatrix::from_column_slice(9, 1, (-&q).as_slice());
        let vx = k.lu().solve(&vq).unwrap();
        let xl = DMatrix::from_column_slice(3, 3, vx.as_slice());
        let xs = out.sym_value(&x);
        assert!(
            (&xs - &xl).abs().max() < 1e-5 * xl.abs().max(),
            "{xs} vs {xl}"
        );
        assert!((out.objective - xl.trace()).abs() < 1e-6 * xl.trace());
    }

    #[test]
    fn infeasible_twins_are_reported_as_infeasible() {
        // C − tI ⪰ 0 and t ≥ λ_min(C) + 1
        let c = DMatrix::from_row_slice(3, 3, &[2.0, 1.0, 0.0, 1.0, 2.0, 1.0, 0.0, 1.0, 2.0]);
        let lmin = c.symmetric_eigenvalues().min();
        let mut p = LmiProblem::new();
        let t = p.scalar();
        p.psd(MatExpr::constant(c).plus(&MatExpr::scalar_times(t, -DMatrix::identity(3, 3))));
        p.psd(
            MatExpr::scalar_times(t, DMatrix::identity(1, 1))
                .plus(&MatExpr::identity(1, -(lmin + 1.0))),
        );
        let out = solve(&p).unwrap();
        assert!(
            matches!(out.status, SdpStatus::PrimalInfeasible { .. }),
            "{:?}",
            out.status
        );

        // an unstable A has no X ⪰ I with AᵀX + XA ⪯ −I
        let a = DMatrix::from_row_slice(3, 3, &[0.1, 1.0, 0.0, -1.0, 0.1, 0.0, 0.0, 0.0, -1.0]);
        let mut p = LmiProblem::new();
        let x = p.symmetric(3);
        p.psd(MatExpr::sym(&x).plus(&MatExpr::identity(3, -1.0)));
        p.nsd(
            MatExpr::sym(&x)
                .lyapunov(&a)
                .plus(&MatExpr::identity(3, 1.0)),
        );
        let out = solve(&p).unwrap();
        assert!(
            matches!(out.status, SdpStatus::PrimalInfeasible { .. }),
            "{:?}",
            out.status
        );
    }

    #[test]
    fn block2_assembles_the_s_procedure_shape() {
        let mut p = LmiProblem::new();
        let x = p.symmetric(2);
        let a = p.scalar();
        let b = DMatrix::from_column_slice(2, 1, &[0.0, 1.0]);
        let z = MatExpr::scalar_times(a, DMatrix::from_element(1, 1, -1.0));
        let m = MatExpr::sym(&x).block2(&b, &z);
        let vals = [1.0, 2.0, 3.0, 5.0]; // x00, x01, x11, a
        let v = m.eval(&vals);
        let expect = DMatrix::from_row_slice(3, 3, &[1.0, 2.0, 2.0, 2.0, 3.0, 3.0, 2.0, 3.0, -5.0]);
        assert_eq!(v, expect);
    }

    #[test]
    fn update_gives_the_same_answer_as_a_fresh_setup() {
        let build = |shift: f64| {
            let c = DMatrix::from_row_slice(3, 3, &[2.0, 1.0, 0.5, 1.0, 3.0, 0.2, 0.5, 0.2, 1.0])
                + DMatrix::identity(3, 3) * shift;
            let mut p = LmiProblem::new();
            let t = p.scalar();
            p.psd(
                MatExpr::constant(c.clone())
                    .plus(&MatExpr::scalar_times(t, -DMatrix::identity(3, 3))),
            );
            p.minimize_term(t, -1.0);
            (p, t, c.symmetric_eigenvalues().min())
        };
        let (p0, t, _) = build(0.0);
        let mut s = SdpSolver::new(&p0.compile().unwrap()).unwrap();
        let _ = s.solve();
        let (p1, _, l1) = build(0.75);
        s.update(&p1.compile().unwrap()).unwrap();
        let out = s.solve();
        assert!(out.status.is_solved());
        assert!((out.value(t) - l1).abs() < 1e-7);
        // a problem with another structure is refused
        let mut p2 = LmiProblem::new();
        let t2 = p2.scalar();
        p2.psd(MatExpr::scalar_times(t2, DMatrix::identity(2, 2)));
        assert!(matches!(
            s.update(&p2.compile().unwrap()),
            Err(LmiError::StructureChanged(_))
        ));
    }

    /// max z s.t. x^{2/3} y^{1/3} ≥ |z|, x + y ≤ 3 has the optimum x = 2, y = 1, z = 2^{2/3}
    /// (the weighted AM–GM equality case); swapping the roles of x and y in the cone, or a
    /// wrong sign in its rows, gives another answer. An exponent outside (0, 1) is an error.
    #[test]
    fn power_cone_maximizes_a_weighted_geometric_mean() {
        let mut p = LmiProblem::new();
        let (x, y, z) = (p.scalar(), p.scalar(), p.scalar());
        p.psd(
            MatExpr::identity(2, 3.0)
                .plus(&MatExpr::scalar_times(x, -DMatrix::identity(2, 2)))
                .plus(&MatExpr::scalar_times(y, -DMatrix::identity(2, 2))),
        );
        p.power_cone(2.0 / 3.0, x, y, z);
        p.minimize_term(z, -1.0);
        let out = solve(&p).unwrap();
        assert!(out.status.is_solved(), "{:?}", out.status);
        let (vx, vy, vz) = (out.value(x), out.value(y), out.value(z));
        // the optimum is flat (z is off by the square of the point's error): the point to 1e-3
        assert!(
            (vx - 2.0).abs() < 1e-3 && (vy - 1.0).abs() < 1e-3,
            "{vx} {vy}"
        );
        assert!((vz - 4f64.cbrt()).abs() < 1e-7, "{vz}");
        p.power_cone(1.0, x, y, z);
        assert!(matches!(
            p.compile(),
            Err(LmiError::PowerExponent { index: 1, .. })
        ));
    }

    #[test]
    fn non_symmetric_and_non_finite_data_are_errors() {
        let mut p = LmiProblem::new();
        let t = p.scalar();
        p.psd(MatExpr::scalar_times(
            t,
            DMatrix::from_row_slice(2, 2, &[1.0, 2.0, 0.0, 1.0]),
        ));
        assert!(matches!(
            p.compile(),
            Err(LmiError::NotSymmetric {
                constraint: 0,
                row: 0,
                col: 1
            })
        ));
        let mut p = LmiProblem::new();
        let t = p.scalar();
        p.psd(MatExpr::scalar_times(
            t,
            DMatrix::from_element(1, 1, f64::NAN),
        ));
        assert!(matches!(p.compile(), Err(LmiError::NotFinite { .. })));
    }
}
