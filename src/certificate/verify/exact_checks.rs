//! The exact checks every method shares: f64 data read as the rationals they denote, exact
//! symmetry, definiteness by rational LDLᵀ, exact comparisons, and the vertex matrices of a
//! certificate's stated model. Each `check_*` pushes one [`Check`](super::Check) per claim
//! onto the report; none decides anything in floating point.

use super::report::{VerifyError, VerifyReport};
use crate::certificate::format::{rows, Domain, E1Model};
use crate::embedding::e1::{check_intervals_exact, e1_vertices, e1_vertices_exact, E1Domain};
use crate::embedding::{box_corners, distinct, e0_vertex, e0_vertices, Embedding};
use crate::exact::{self, QMat, Q};
use crate::model::{Gains, InvalidValue, ParamBox};

/// How many failing matrix inequalities of one certificate get an eigenvalue bracket in their
/// report (the first one). The bracket is a bisection of exact LDLᵀ factorizations (60
/// halvings) and costs far more than the decision itself; a hostile file with many failing
/// LMIs would otherwise stall `verify`. The others report the failing LDLᵀ pivot only.
pub const MAX_BRACKETS: u32 = 1;

/// The largest entry, in bits (numerator plus denominator), of a matrix that gets an
/// eigenvalue bracket; a larger one reports "bracket not computed".
pub const MAX_BRACKET_BITS: u64 = 4096;

/// `x` as the rational it denotes; a non-finite `x` is malformed input named `name`.
pub(super) fn qf(x: f64, name: &'static str) -> Result<Q, VerifyError> {
    exact::q(x).map_err(|_| InvalidValue::not_finite(name, x).into())
}

/// `x` as the dyadic rational it denotes (for products without a gcd per factor).
pub(super) fn dy(x: f64, name: &'static str) -> Result<exact::Dyadic, VerifyError> {
    exact::Dyadic::from_f64(x).map_err(|_| InvalidValue::not_finite(name, x).into())
}

/// The exact product of f64 values, as a reduced rational (dyadic arithmetic: no gcd per
/// factor).
pub(super) fn product(xs: &[&exact::Dyadic]) -> Q {
    xs.iter()
        .fold(exact::Dyadic::from_integer(1), |acc, x| &acc * *x)
        .to_q()
}

/// The square matrix of `rows` (row `i` is `rows[i]`, of `rows.len()` entries; the caller
/// checks the shape), exactly; a non-finite entry is malformed input named `name`.
pub(super) fn exact_matrix<R: AsRef<[f64]>>(
    rows: &[R],
    name: &'static str,
) -> Result<QMat, VerifyError> {
    let n = rows.len();
    let mut m = QMat::zeros(n, n);
    for (i, row) in rows.iter().enumerate() {
        for (j, x) in row.as_ref().iter().enumerate() {
            m.set(i, j, qf(*x, name)?);
        }
    }
    Ok(m)
}

/// The first entry where `m` (read from `rows`, called `symbol` in the text) is not exactly
/// symmetric, described with the two stated numbers; `None` when it is symmetric.
pub(super) fn asymmetry<R: AsRef<[f64]>>(symbol: &str, m: &QMat, rows: &[R]) -> Option<String> {
    m.first_asymmetry().map(|(i, j)| {
        format!(
            "{symbol}[{i}][{j}] = {} but {symbol}[{j}][{i}] = {}",
            rows[i].as_ref()[j],
            rows[j].as_ref()[i]
        )
    })
}

/// Pushes "`P` is symmetric" for `P` = `m` read from `rows`; returns whether it holds.
pub(super) fn check_symmetric_p<R: AsRef<[f64]>>(
    report: &mut VerifyReport,
    m: &QMat,
    rows: &[R],
) -> bool {
    let failure = asymmetry("P", m, rows);
    let sym = failure.is_none();
    report.push(
        "P is symmetric",
        sym,
        failure.unwrap_or_else(|| "exactly".to_string()),
    );
    sym
}

/// Describes a positive-definiteness test of `m` (claim text given); pushes the check. The
/// first failures (at most [`MAX_BRACKETS`] per report, entries of at most
/// [`MAX_BRACKET_BITS`]) also get a bracket of the smallest eigenvalue.
pub(super) fn check_pd(report: &mut VerifyReport, claim: String, m: &QMat) {
    match exact::check_positive_definite(m) {
        Ok(exact::Definiteness::PositiveDefinite { min_pivot }) => {
            report.push(
                claim,
                true,
                format!("smallest LDLᵀ pivot {}", exact::fmt_q(&min_pivot)),
            );
        }
        Ok(exact::Definiteness::NotPositiveDefinite { index, pivot }) => {
            let bits = m
                .as_slice()
                .iter()
                .map(|x| x.numer().bits() + x.denom().bits())
                .max()
                .unwrap_or(0);
            let how = if report.brackets >= MAX_BRACKETS || bits > MAX_BRACKET_BITS {
                "; eigenvalue bracket not computed (only for the first failing inequality)"
                    .to_string()
            } else {
                report.brackets += 1;
                match exact::min_eigenvalue_bracket(m, 60) {
                    Ok(br) => format!(
                        "; smallest eigenvalue in [{}, {}]",
                        exact::fmt_q(&br.lo),
                        exact::fmt_q(&br.hi)
                    ),
                    Err(_) => String::new(),
                }
            };
            report.push(
                claim,
                false,
                format!(
                    "not positive definite: LDLᵀ pivot {} is {}{how}",
                    index + 1,
                    exact::fmt_q(&pivot)
                ),
            );
        }
        Err(e) => report.push(claim, false, e.to_string()),
    }
}

/// Describes a positive-semidefiniteness test of `m`; pushes the check.
pub(super) fn check_psd(report: &mut VerifyReport, claim: String, m: &QMat) {
    match exact::check_positive_semidefinite(m) {
        Ok(exact::Semidefiniteness::PositiveSemidefinite { rank }) => {
            report.push(claim, true, format!("positive semidefinite, rank {rank}"))
        }
        Ok(exact::Semidefiniteness::NotPositiveSemidefinite { minor, determinant }) => report.push(
            claim,
            false,
            format!(
                "not positive semidefinite: the principal minor on {minor:?} is {}",
                exact::fmt_q(&determinant)
            ),
        ),
        Err(e) => report.push(claim, false, e.to_string()),
    }
}

/// `lhs ≤ rhs` (`<` if `strict`) exactly, reported with the relative gap.
pub(super) fn check_le(report: &mut VerifyReport, claim: &str, lhs: &Q, rhs: &Q, strict: bool) {
    let ok = if strict { lhs < rhs } else { lhs <= rhs };
    let (l, r) = (exact::to_f64(lhs), exact::to_f64(rhs));
    let detail = if ok {
        format!(
            "{} {} {}",
            exact::fmt_q(lhs),
            if strict { "<" } else { "≤" },
            exact::fmt_q(rhs)
        )
    } else {
        let rel = if r != 0.0 {
            (l - r) / r.abs()
        } else {
            f64::INFINITY
        };
        format!(
            "fails: {} > {} (by {:.3e}, relative {:.3e})",
            exact::fmt_q(lhs),
            exact::fmt_q(rhs),
            l - r,
            rel
        )
    };
    report.push(claim, ok, detail);
}

/// `lhs ≤ rhs` (`<` if `strict`) for two f64 data, reported in f64 notation. A comparison of
/// f64 values is the exact comparison of the rationals they denote (no rounding happens), so
/// this is [`check_le`] without the conversion.
pub(super) fn check_le_f64(
    report: &mut VerifyReport,
    claim: &str,
    lhs: f64,
    rhs: f64,
    strict: bool,
) {
    let ok = if strict { lhs < rhs } else { lhs <= rhs };
    let op = if strict { "<" } else { "≤" };
    let detail = if ok {
        format!("{lhs:e} {op} {rhs:e}")
    } else {
        format!("fails: {lhs:e} is not {op} {rhs:e}")
    };
    report.push(claim, ok, detail);
}

/// The vertex sets a certificate's inequalities are checked at: exact (for the LMIs) and
/// f64 (to compare with the listed ones).
pub(super) struct Vertices {
    pub(super) exact: Vec<QMat>,
    pub(super) f64: Vec<nalgebra::Matrix3<f64>>,
}

/// The vertices of the certificate's model. For E1 this first checks, exactly, that the
/// stated parameter intervals contain the parameters' ranges over the stated box domain
/// (pushing one check per interval end); the vertices are then those of the stated intervals.
pub(super) fn model_vertices(
    embedding: Embedding,
    gains: &Gains,
    pbox: &ParamBox,
    domain: &Domain,
    model: Option<&E1Model>,
    report: &mut VerifyReport,
) -> Result<Vertices, VerifyError> {
    match (embedding, model) {
        (Embedding::E0, None) => {
            // the entries are ring expressions in f64 data: dyadic, computed without a gcd
            // per operation and converted to the same reduced rationals
            let k1 = dy(gains.k1(), "k1")?;
            let k2 = dy(gains.k2(), "k2")?;
            let k3 = dy(gains.k3(), "k3")?;
            let corners = box_corners(
                &dy(pbox.mu(), "mu")?,
                &dy(pbox.m_v(), "m_v")?,
                &dy(pbox.m_omega(), "m_omega")?,
                &dy(pbox.m_sigma(), "m_sigma")?,
            );
            Ok(Vertices {
                exact: distinct(
                    corners
                        .iter()
                        .map(|[v, w, s]| {
                            let a = e0_vertex(&k1, &k2, &k3, v, w, s);
                            QMat::from_fn(3, 3, |i, j| a[i][j].to_q())
                        })
                        .collect(),
                ),
                f64: e0_vertices(gains, pbox),
            })
        }
        (Embedding::E0, Some(_)) => Err(VerifyError::Input(
            "an E0 certificate has no E1 model".into(),
        )),
        (Embedding::E1, None) => Err(VerifyError::Input(
            "an E1 certificate needs its model (factorization and intervals)".into(),
        )),
        (Embedding::E1, Some(m)) => {
            let (f, iv) = m.parse().map_err(|e| VerifyError::Input(e.to_string()))?;
            let dom = match domain {
                Domain::Box(d) => E1Domain::Box(*d),
                other => {
                    return Err(VerifyError::Input(format!(
                        "an E1 certificate's domain is a box, not {other:?}"
                    )))
                }
            };
            for c in check_intervals_exact(gains, pbox, &dom, &iv, f) {
                report.push(c.claim, c.passed, c.detail);
            }
            let exact =
                e1_vertices_exact(gains, &iv, f).map_err(|e| VerifyError::Input(e.to_string()))?;
            Ok(Vertices {
                exact,
                f64: e1_vertices(gains, &iv, f),
            })
        }
    }
}

/// Compares the listed (informational) vertices with their f64 recomputation, as sets of
/// exact matrices: the order of the list does not matter, nor `-0.0` against `0.0` (the same
/// rational). Returns, when they match, the index of each listed vertex among the recomputed.
pub(super) fn check_listed_vertices(
    report: &mut VerifyReport,
    f: &[nalgebra::Matrix3<f64>],
    listed: &[[[f64; 3]; 3]],
) -> Option<Vec<usize>> {
    // `x + 0.0` maps -0.0 to 0.0 and leaves every other f64 alone: equal bits ⇔ equal rationals
    let key = |m: [[f64; 3]; 3]| m.map(|r| r.map(|x| (x + 0.0).to_bits()));
    let mut recomputed: Vec<_> = f.iter().map(|a| key(rows(a))).collect();
    let listed_keys: Vec<_> = listed.iter().map(|m| key(*m)).collect();
    let perm: Option<Vec<usize>> = listed_keys
        .iter()
        .map(|l| recomputed.iter().position(|r| r == l))
        .collect();
    recomputed.sort_unstable();
    recomputed.dedup();
    let mut l_sorted = listed_keys.clone();
    l_sorted.sort_unstable();
    l_sorted.dedup();
    let ok = listed.len() == f.len() && l_sorted == recomputed && perm.is_some();
    report.push(
        "listed vertex matrices are those of the stated gains and box",
        ok,
        if ok {
            format!("{} vertices match", f.len())
        } else {
            "the listed vertices differ from the ones recomputed from gains and box".to_string()
        },
    );
    if ok {
        perm
    } else {
        None
    }
}
