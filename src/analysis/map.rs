//! Admissibility maps: for fixed gains, `μ` and `M_ω`, the frontier in the `(M_v, M_σ)` plane
//! of every certificate kind asked for (docs/math.md §3, §4).
//!
//! The box is `Θ(M_v, M_σ) = [μ, M_v] × [−M_ω, M_ω] × [−M_σ, M_σ]`. A kind ([`Kind`]) is a
//! method on an embedding:
//!
//! - [`KindMethod::Lemma1`]: a Lemma 1 certificate that makes `M_v·M_σ` admissible for its
//!   domain (`M_v M_σ < ρβd`); no CQLF (a checked Farkas proof) is a refutation;
//! - [`KindMethod::Ellipsoid`]: an invariant attracting ellipsoid (on E0 refuted, with a checked
//!   proof, where no CQLF of the box's vertices exists — an invariant ellipsoid is one);
//! - [`KindMethod::Target`]: an ellipsoid whose bound (the norm or one component, the
//!   objective the search minimizes) stays below a target.
//!
//! Every certificate counted passed the crate's exact check. For each kind the whole grid
//! `M_v × M_σ` is probed; per `M_v` the frontier is the largest grid `M_σ` up to which every
//! probe is certified, refined by bisection up to the next grid value ([`MapConfig::rel_tol`]).
//! Theory says certificate existence is monotone (a certificate for a box is one for every
//! sub-box, and the box grows with `M_v` and with `M_σ`); the searches are not exact
//! optimizers, so this is **checked, not assumed**: every certified probe above a failed one in
//! the same column, and every certified probe at `(M_v', M_σ')` with a failed one at
//! `(M_v, M_σ)`, `M_v < M_v'`, `M_σ ≤ M_σ'` (a larger box certified where a smaller one is not),
//! is reported as a [`NonMonotone`] point. Inconclusive probes (solver failures) are listed as
//! such and never count as failures in that check. Probes run in parallel and are collected in
//! grid order: the result does not depend on the thread count.

use rayon::prelude::*;
use serde::{Deserialize, Serialize};

use crate::analysis::stability::Axis;
use crate::certificate::ellipsoid::{certify_ellipsoid, EllipsoidConfig, EllipsoidOutcome};
use crate::certificate::format::Objective;
use crate::certificate::{certify, Certificate, CertificateError, Lemma1Config, Lemma1Outcome};
use crate::embedding::Embedding;
use crate::model::{Gains, InvalidValue, ParamBox};

/// Largest number of probes of one map (kinds × grid points).
pub const MAX_PROBES: usize = 1_000_000;

/// The method of a certificate kind.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "method", rename_all = "snake_case")]
pub enum KindMethod {
    /// Lemma 1, admissible for `M_v M_σ`.
    Lemma1,
    /// An invariant ellipsoid (bound minimized in the norm).
    Ellipsoid,
    /// An invariant ellipsoid with its bound in `objective` at most `bound`.
    Target {
        /// What is bounded (and minimized).
        objective: Objective,
        /// The target.
        bound: f64,
    },
}

/// A certificate kind: a method on an embedding.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Kind {
    /// The method.
    #[serde(flatten)]
    pub method: KindMethod,
    /// The embedding (E0: local, E1: nonlinear).
    pub embedding: Embedding,
}

impl Kind {
    /// `lemma1_e0`, `ellipsoid_e1`, `target_e0`, …: the CSV column is `m_sigma_<name>`.
    pub fn name(&self) -> String {
        let m = match self.method {
            KindMethod::Lemma1 => "lemma1",
            KindMethod::Ellipsoid => "ellipsoid",
            KindMethod::Target { .. } => "target",
        };
        format!("{m}_{}", self.embedding.name())
    }
}

/// Settings of [`admissibility_map`].
#[derive(Debug, Clone, PartialEq)]
pub struct MapConfig {
    /// `μ`, the lower end of `v_ref` (fixed).
    pub mu: f64,
    /// `M_ω` (fixed).
    pub m_omega: f64,
    /// The `M_v` grid (increasing, `lo ≥ μ`).
    pub m_v: Axis,
    /// The `M_σ` grid (`lo > 0`).
    pub m_sigma: Axis,
    /// The kinds, in output order.
    pub kinds: Vec<Kind>,
    /// Lemma 1 settings (the embedding is each kind's).
    pub lemma1: Lemma1Config,
    /// Ellipsoid settings (embedding and objective are each kind's).
    pub ellipsoid: EllipsoidConfig,
    /// Refine each frontier by bisection to `rel_tol · M_σ,max` (`None`: grid resolution).
    pub rel_tol: Option<f64>,
}

impl MapConfig {
    /// Checks the rules: `0 < μ ≤ M_v,lo`, `M_ω ≥ 0`, `M_σ,lo > 0`, finite increasing axes, at
    /// least one kind, targets finite and positive, `0 < rel_tol < 1`, at most [`MAX_PROBES`]
    /// probes. Lemma 1 on E1 needs a stated domain (not the radius search).
    pub fn validate(&self) -> Result<(), InvalidValue> {
        ParamBox::new(self.mu, self.m_v.lo, self.m_omega, self.m_sigma.lo)?;
        for (name, a) in [("m_v axis", &self.m_v), ("m_sigma axis", &self.m_sigma)] {
            for v in [a.lo, a.hi] {
                if !v.is_finite() {
                    return Err(InvalidValue::not_finite(name, v));
                }
            }
            if a.n == 0 {
                return Err(InvalidValue::new(name, 0.0, "at least one grid point"));
            }
            if a.n > 1 && a.hi <= a.lo {
                return Err(InvalidValue::new(name, a.hi, "lo < hi"));
            }
        }
        if self.m_sigma.lo <= 0.0 {
            return Err(InvalidValue::new(
                "m_sigma axis",
                self.m_sigma.lo,
                "m_sigma > 0 on the grid",
            ));
        }
        if self.kinds.is_empty() {
            return Err(InvalidValue::new("kinds", 0.0, "at least one kind"));
        }
        for k in &self.kinds {
            if let KindMethod::Target { bound, .. } = k.method {
                if !(bound.is_finite() && bound > 0.0) {
                    return Err(InvalidValue::new("target", bound, "target > 0 and finite"));
                }
            }
            if k.method == KindMethod::Lemma1
                && k.embedding == Embedding::E1
                && self.lemma1.domain == crate::certificate::Lemma1Domain::BestRadius
            {
                return Err(InvalidValue::new(
                    "domain",
                    f64::NAN,
                    "Lemma 1 on E1 in a map needs a stated domain",
                ));
            }
        }
        if let Some(t) = self.rel_tol {
            if !(t > 0.0 && t < 1.0) {
                return Err(InvalidValue::new("rel_tol", t, "0 < rel_tol < 1"));
            }
        }
        let probes = self
            .kinds
            .len()
            .saturating_mul(self.m_v.n)
            .saturating_mul(self.m_sigma.n);
        if probes > MAX_PROBES {
            return Err(InvalidValue::new(
                "probes",
                probes as f64,
                "at most 1000000 probes (kinds x grid points)",
            ));
        }
        Ok(())
    }
}

/// What one probe found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
#[non_exhaustive]
pub enum Status {
    /// A certificate of the kind, exactly verified.
    Certified,
    /// None exists: no CQLF of the E0 vertices (a checked Farkas proof) — which rules out a
    /// Lemma 1 certificate and, on E0, every invariant ellipsoid (each is a CQLF).
    Refuted,
    /// The search found none (not a proof): no ellipsoid, Lemma 1 not admissible, bound
    /// above the target.
    NotFound,
    /// The solver failed: neither.
    Inconclusive,
}

/// One probe.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ProbeResult {
    /// The `M_σ` probed.
    pub m_sigma: f64,
    /// What it found.
    pub status: Status,
}

/// The frontier at one `M_v`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ColumnResult {
    /// `M_v`.
    pub m_v: f64,
    /// The largest `M_σ` up to which every probe is certified (`None`: not even the first).
    pub m_sigma: Option<f64>,
    /// `M_v · M_σ` at that frontier: the largest product δ certified at this `M_v`.
    pub delta: Option<f64>,
    /// The smallest probed `M_σ` above the frontier that failed, and how.
    pub first_failure: Option<ProbeResult>,
    /// The grid probes, by increasing `M_σ`.
    pub grid: Vec<Status>,
    /// The refinement probes, in order made.
    pub refinement: Vec<ProbeResult>,
    /// The certificate at the frontier (exactly verified; not serialized).
    #[serde(skip)]
    pub certificate: Option<Box<Certificate>>,
}

/// Which way monotonicity failed.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Along {
    /// A certified `M_σ` above a failed one at the same `M_v`.
    MSigma,
    /// A certified larger box (larger `M_v`, `M_σ` at least as large) where a smaller failed.
    MV,
}

/// A probe that breaks the monotonicity theory predicts.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NonMonotone {
    /// `M_v` of the certified probe.
    pub m_v: f64,
    /// Its `M_σ`.
    pub m_sigma: f64,
    /// Which way.
    pub along: Along,
    /// The failed smaller box `(M_v, M_σ)` and how it failed.
    pub smaller: (f64, f64, Status),
}

/// The map of one kind.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct KindMap {
    /// [`Kind::name`].
    pub name: String,
    /// The kind.
    pub kind: Kind,
    /// `local` (E0) or `nonlinear` (E1).
    pub validity: String,
    /// One frontier per `M_v`.
    pub columns: Vec<ColumnResult>,
    /// Every monotonicity violation found (module docs).
    pub non_monotone: Vec<NonMonotone>,
    /// Probes made (grid and refinement).
    pub probes: usize,
}

/// The admissibility map.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AdmissibilityMap {
    /// Gains `[k1, k2, k3]`.
    pub gains: [f64; 3],
    /// `μ`.
    pub mu: f64,
    /// `M_ω`.
    pub m_omega: f64,
    /// The `M_v` grid.
    pub m_v: Axis,
    /// The `M_σ` grid.
    pub m_sigma: Axis,
    /// The refinement tolerance.
    pub rel_tol: Option<f64>,
    /// One map per kind.
    pub kinds: Vec<KindMap>,
}

/// One probe of `kind` at `(M_v, M_σ)`; the certificate when certified.
pub fn probe(
    gains: &Gains,
    cfg: &MapConfig,
    kind: &Kind,
    m_v: f64,
    m_sigma: f64,
) -> Result<(Status, Option<Box<Certificate>>), CertificateError> {
    let pbox = ParamBox::new(cfg.mu, m_v, cfg.m_omega, m_sigma)?;
    Ok(match kind.method {
        KindMethod::Lemma1 => {
            let c = Lemma1Config {
                embedding: kind.embedding,
                record_time: false,
                ..cfg.lemma1
            };
            match certify(gains, &pbox, &c)? {
                Lemma1Outcome::Certified(cert) => {
                    if cert.lemma1_claims().is_some_and(|l| l.admissible) {
                        (Status::Certified, Some(cert))
                    } else {
                        (Status::NotFound, None)
                    }
                }
                Lemma1Outcome::NoCertificate(_) => (Status::Refuted, None),
                Lemma1Outcome::Inconclusive { .. } => (Status::Inconclusive, None),
            }
        }
        KindMethod::Ellipsoid | KindMethod::Target { .. } => {
            // An invariant ellipsoid satisfies AᵀP + PA ≺ −αP at every vertex: it is a CQLF of
            // the same vertices. On E0 (vertices fixed by the box) the existence SDP's checked
            // Farkas proof that no CQLF exists refutes every ellipsoid, for the price of one
            // solve instead of the whole α search.
            if kind.embedding == Embedding::E0 {
                let c = Lemma1Config {
                    embedding: Embedding::E0,
                    domain: crate::certificate::Lemma1Domain::Ball(1.0),
                    kappa_steps: 0,
                    record_time: false,
                    ..cfg.lemma1
                };
                if let Lemma1Outcome::NoCertificate(_) = certify(gains, &pbox, &c)? {
                    return Ok((Status::Refuted, None));
                }
            }
            let (objective, bound) = match kind.method {
                KindMethod::Target { objective, bound } => (objective, Some(bound)),
                _ => (Objective::Norm, None),
            };
            let c = EllipsoidConfig {
                embedding: kind.embedding,
                objective,
                record_time: false,
                ..cfg.ellipsoid
            };
            match certify_ellipsoid(gains, &pbox, &c)? {
                EllipsoidOutcome::Certified(cert) => {
                    let within = match (bound, cert.ellipsoid_claims()) {
                        (None, _) => true,
                        (Some(b), Some(e)) => {
                            let value = match objective.index() {
                                None => e.radius,
                                Some(i) => e.component_bounds[i],
                            };
                            value <= b
                        }
                        (Some(_), None) => false,
                    };
                    if within {
                        (Status::Certified, Some(cert))
                    } else {
                        (Status::NotFound, None)
                    }
                }
                EllipsoidOutcome::NotFound { .. } => (Status::NotFound, None),
                EllipsoidOutcome::Inconclusive { .. } => (Status::Inconclusive, None),
            }
        }
    })
}

/// Number of progress ticks [`admissibility_map`] makes: one per grid probe and one per
/// refined column.
pub fn ticks(cfg: &MapConfig) -> usize {
    cfg.kinds.len() * cfg.m_v.n * (cfg.m_sigma.n + 1)
}

type Probed = (Status, Option<Box<Certificate>>);

/// What a map is laid out on: everything [`assemble`] needs besides the columns (the solver
/// settings only matter to [`compute_unit`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MapLayout {
    /// Gains `[k1, k2, k3]`.
    pub gains: [f64; 3],
    /// `μ`.
    pub mu: f64,
    /// `M_ω`.
    pub m_omega: f64,
    /// The `M_v` grid.
    pub m_v: Axis,
    /// The `M_σ` grid.
    pub m_sigma: Axis,
    /// The refinement tolerance.
    pub rel_tol: Option<f64>,
    /// The kinds.
    pub kinds: Vec<Kind>,
}

impl MapConfig {
    /// The layout of this map for `gains`.
    pub fn layout(&self, gains: &Gains) -> MapLayout {
        MapLayout {
            gains: [gains.k1(), gains.k2(), gains.k3()],
            mu: self.mu,
            m_omega: self.m_omega,
            m_v: self.m_v,
            m_sigma: self.m_sigma,
            rel_tol: self.rel_tol,
            kinds: self.kinds.clone(),
        }
    }
}

/// Number of independently computable units of the map: one per (kind, `M_v`) column, unit
/// `k·n_v + i` being column `i` of kind `k`. A sharded run computes a subset on each machine.
pub fn unit_count(cfg: &MapConfig) -> usize {
    cfg.kinds.len() * cfg.m_v.n
}

/// Computes unit `u` (module docs; [`unit_count`]): the column's grid probes (in parallel),
/// then its refinement. `progress` is called once per grid probe and once at the end.
pub fn compute_unit(
    gains: &Gains,
    cfg: &MapConfig,
    u: usize,
    progress: &(dyn Fn() + Sync),
) -> Result<ColumnResult, CertificateError> {
    cfg.validate()?;
    if u >= unit_count(cfg) {
        return Err(InvalidValue::new("unit", u as f64, "unit < unit_count").into());
    }
    let (k, i) = (u / cfg.m_v.n, u % cfg.m_v.n);
    let kind = &cfg.kinds[k];
    let m_v = cfg.m_v.value(i);
    let probes: Vec<Probed> = (0..cfg.m_sigma.n)
        .into_par_iter()
        .map(|j| {
            let r = probe(gains, cfg, kind, m_v, cfg.m_sigma.value(j));
            progress();
            r
        })
        .collect::<Result<_, _>>()?;
    let c = refine_column(gains, cfg, kind, m_v, probes);
    progress();
    c
}

/// Why columns do not make a map.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum AssembleError {
    /// A unit is missing.
    #[error("unit {0} is missing")]
    Missing(usize),
    /// A unit appears twice.
    #[error("unit {0} appears twice")]
    Duplicate(usize),
    /// A unit past the end, or a column that does not fit the layout.
    #[error("unit {0} does not belong to this map")]
    Foreign(usize),
}

/// The map from all its units `(u, column)` (any order, each exactly once); the monotonicity
/// check runs here, on all columns together.
pub fn assemble(
    layout: &MapLayout,
    units: Vec<(usize, ColumnResult)>,
) -> Result<AdmissibilityMap, AssembleError> {
    let nv = layout.m_v.n;
    let n = layout.kinds.len() * nv;
    let mut slots: Vec<Option<ColumnResult>> = vec![None; n];
    for (u, c) in units {
        if u >= n || c.grid.len() != layout.m_sigma.n || c.m_v != layout.m_v.value(u % nv) {
            return Err(AssembleError::Foreign(u));
        }
        if slots[u].is_some() {
            return Err(AssembleError::Duplicate(u));
        }
        slots[u] = Some(c);
    }
    let mut columns = Vec::with_capacity(n);
    for (u, slot) in slots.into_iter().enumerate() {
        columns.push(slot.ok_or(AssembleError::Missing(u))?);
    }
    let mut columns = columns.into_iter();
    let kinds = layout
        .kinds
        .iter()
        .map(|kind| {
            let cols: Vec<ColumnResult> = columns.by_ref().take(nv).collect();
            let probes = cols.iter().map(|c| c.grid.len() + c.refinement.len()).sum();
            KindMap {
                name: kind.name(),
                kind: *kind,
                validity: kind.embedding.validity().name().to_string(),
                non_monotone: non_monotone(&layout.m_sigma, &cols),
                columns: cols,
                probes,
            }
        })
        .collect();
    Ok(AdmissibilityMap {
        gains: layout.gains,
        mu: layout.mu,
        m_omega: layout.m_omega,
        m_v: layout.m_v,
        m_sigma: layout.m_sigma,
        rel_tol: layout.rel_tol,
        kinds,
    })
}

/// The admissibility map of `cfg` (module docs): every unit in parallel, assembled.
/// `progress` is called [`ticks`] times.
pub fn admissibility_map(
    gains: &Gains,
    cfg: &MapConfig,
    progress: &(dyn Fn() + Sync),
) -> Result<AdmissibilityMap, CertificateError> {
    cfg.validate()?;
    let units = (0..unit_count(cfg))
        .into_par_iter()
        .map(|u| compute_unit(gains, cfg, u, progress).map(|c| (u, c)))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(assemble(&cfg.layout(gains), units).expect("every unit computed once"))
}

fn refine_column(
    gains: &Gains,
    cfg: &MapConfig,
    kind: &Kind,
    m_v: f64,
    probes: Vec<Probed>,
) -> Result<ColumnResult, CertificateError> {
    let ns = probes.len();
    let statuses: Vec<Status> = probes.iter().map(|p| p.0).collect();
    let prefix = statuses
        .iter()
        .take_while(|s| **s == Status::Certified)
        .count();
    let mut certificate = None;
    let mut best: Option<f64> = None;
    let mut first_failure = None;
    let mut probes = probes;
    if prefix > 0 {
        best = Some(cfg.m_sigma.value(prefix - 1));
        certificate = probes[prefix - 1].1.take();
    }
    let mut refinement = Vec::new();
    if prefix < ns {
        let hi_fail = cfg.m_sigma.value(prefix);
        first_failure = Some(ProbeResult {
            m_sigma: hi_fail,
            status: statuses[prefix],
        });
        if let Some(tol) = cfg.rel_tol {
            let mut a = best.unwrap_or(0.0);
            let mut b = hi_fail;
            while b - a > tol * cfg.m_sigma.hi {
                let m = 0.5 * (a + b);
                if !(a < m && m < b) {
                    break;
                }
                let (status, cert) = probe(gains, cfg, kind, m_v, m)?;
                refinement.push(ProbeResult { m_sigma: m, status });
                if status == Status::Certified {
                    a = m;
                    best = Some(m);
                    certificate = cert;
                } else {
                    b = m;
                    first_failure = Some(ProbeResult { m_sigma: m, status });
                }
            }
        }
    }
    Ok(ColumnResult {
        m_v,
        m_sigma: best,
        delta: best.map(|s| m_v * s),
        first_failure,
        grid: statuses,
        refinement,
        certificate,
    })
}

/// Every probe of the columns (grid and refinement) as `(M_σ, status)`.
fn all_probes(m_sigma: &Axis, c: &ColumnResult) -> Vec<(f64, Status)> {
    let mut v: Vec<(f64, Status)> = c
        .grid
        .iter()
        .enumerate()
        .map(|(j, s)| (m_sigma.value(j), *s))
        .collect();
    v.extend(c.refinement.iter().map(|p| (p.m_sigma, p.status)));
    v
}

fn failed(s: Status) -> bool {
    matches!(s, Status::Refuted | Status::NotFound)
}

fn non_monotone(m_sigma: &Axis, cols: &[ColumnResult]) -> Vec<NonMonotone> {
    let probes: Vec<Vec<(f64, Status)>> = cols.iter().map(|c| all_probes(m_sigma, c)).collect();
    let mut out = Vec::new();
    for (i, col) in cols.iter().enumerate() {
        for &(s, st) in &probes[i] {
            if st != Status::Certified {
                continue;
            }
            // the smallest failed box this certified one contains: same column first
            let same = probes[i]
                .iter()
                .filter(|p| failed(p.1) && p.0 < s)
                .min_by(|a, b| a.0.total_cmp(&b.0));
            if let Some(&(fs, fst)) = same {
                out.push(NonMonotone {
                    m_v: col.m_v,
                    m_sigma: s,
                    along: Along::MSigma,
                    smaller: (col.m_v, fs, fst),
                });
                continue;
            }
            let earlier = (0..i).find_map(|k| {
                probes[k]
                    .iter()
                    .filter(|p| failed(p.1) && p.0 <= s)
                    .min_by(|a, b| a.0.total_cmp(&b.0))
                    .map(|p| (cols[k].m_v, p.0, p.1))
            });
            if let Some(smaller) = earlier {
                out.push(NonMonotone {
                    m_v: col.m_v,
                    m_sigma: s,
                    along: Along::MV,
                    smaller,
                });
            }
        }
    }
    out.sort_by(|a, b| {
        a.m_v
            .total_cmp(&b.m_v)
            .then(a.m_sigma.total_cmp(&b.m_sigma))
    });
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::certificate::verify::verify;

    fn cfg(kinds: Vec<Kind>, nv: usize, ns: usize, rel_tol: Option<f64>) -> MapConfig {
        MapConfig {
            mu: 0.1,
            m_omega: 0.7,
            m_v: Axis {
                lo: 0.3,
                hi: 1.0425,
                n: nv,
            },
            m_sigma: Axis {
                lo: 0.5 / ns as f64,
                hi: 0.5,
                n: ns,
            },
            kinds,
            lemma1: Lemma1Config {
                kappa_steps: 6,
                ..Lemma1Config::default()
            },
            ellipsoid: EllipsoidConfig::default(),
            rel_tol,
        }
    }

    const LEMMA1_E0: Kind = Kind {
        method: KindMethod::Lemma1,
        embedding: Embedding::E0,
    };
    const ELLIPSOID_E0: Kind = Kind {
        method: KindMethod::Ellipsoid,
        embedding: Embedding::E0,
    };

    #[test]
    fn frontiers_shrink_with_m_v_and_every_frontier_certificate_verifies() {
        let c = cfg(vec![LEMMA1_E0, ELLIPSOID_E0], 4, 5, Some(0.02));
        let m = admissibility_map(&Gains::PAPER, &c, &|| {}).unwrap();
        assert_eq!(m.kinds.len(), 2);
        for k in &m.kinds {
            // theory: a larger box has no more certificates — and here the searches agree
            assert!(
                k.non_monotone.is_empty(),
                "{}: {:?}",
                k.name,
                k.non_monotone
            );
            let f: Vec<Option<f64>> = k.columns.iter().map(|c| c.m_sigma).collect();
            for w in f.windows(2) {
                let (a, b) = (w[0].unwrap_or(0.0), w[1].unwrap_or(0.0));
                assert!(b <= a + 0.02 * 0.5, "{}: {f:?}", k.name);
            }
            for col in &k.columns {
                match (col.m_sigma, &col.certificate) {
                    (Some(s), Some(cert)) => {
                        let text = cert.to_json();
                        let back = Certificate::from_json(&text).unwrap();
                        assert!(verify(&back).unwrap().is_valid());
                        assert_eq!((cert.param_box.m_v, cert.param_box.m_sigma), (col.m_v, s));
                        assert_eq!(col.delta, Some(col.m_v * s));
                    }
                    (None, None) => {}
                    other => panic!("frontier and certificate disagree: {other:?}"),
                }
                // the refined frontier sits within the tolerance of a failed probe
                if let (Some(s), Some(f)) = (col.m_sigma, col.first_failure) {
                    assert!(f.m_sigma > s && f.m_sigma - s <= 0.02 * 0.5 + 1e-15);
                }
            }
        }
        // Lemma 1 (admissible) is the harder kind: its frontier lies below the ellipsoid's
        let (l, e) = (&m.kinds[0], &m.kinds[1]);
        for (a, b) in l.columns.iter().zip(&e.columns) {
            assert!(a.m_sigma.unwrap_or(0.0) <= b.m_sigma.unwrap_or(0.0) + 0.01);
        }
    }

    #[test]
    fn a_non_monotone_probe_is_reported_not_hidden() {
        let c = cfg(vec![LEMMA1_E0], 3, 4, None);
        let mut cols: Vec<ColumnResult> = (0..3)
            .map(|i| ColumnResult {
                m_v: c.m_v.value(i),
                m_sigma: None,
                delta: None,
                first_failure: None,
                grid: vec![Status::Certified; 4],
                refinement: Vec::new(),
                certificate: None,
            })
            .collect();
        assert!(non_monotone(&c.m_sigma, &cols).is_empty());
        cols[0].grid[2] = Status::NotFound; // certified at 0.5 above a failure at 0.375
        cols[1].grid[3] = Status::Inconclusive; // not a failure
        let nm = non_monotone(&c.m_sigma, &cols);
        let at: Vec<(f64, f64, Along)> = nm.iter().map(|n| (n.m_v, n.m_sigma, n.along)).collect();
        // column 0: 0.5 above the failure; columns 1, 2: the larger box at 0.375 and 0.5
        assert_eq!(
            at,
            [
                (c.m_v.value(0), 0.5, Along::MSigma),
                (c.m_v.value(1), 0.375, Along::MV),
                (c.m_v.value(2), 0.375, Along::MV),
                (c.m_v.value(2), 0.5, Along::MV),
            ]
        );
    }

    #[test]
    fn same_result_on_one_thread_and_bad_settings_refused() {
        let c = cfg(vec![LEMMA1_E0], 2, 3, Some(0.05));
        let a = admissibility_map(&Gains::PAPER, &c, &|| {}).unwrap();
        let one = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .unwrap();
        let b = one.install(|| admissibility_map(&Gains::PAPER, &c, &|| {}).unwrap());
        assert_eq!(
            serde_json::to_string(&a).unwrap(),
            serde_json::to_string(&b).unwrap()
        );
        let mut bad = c.clone();
        bad.m_sigma.lo = 0.0;
        assert_eq!(
            admissibility_map(&Gains::PAPER, &bad, &|| {})
                .unwrap_err()
                .to_string(),
            "m_sigma axis = 0 violates the rule m_sigma > 0 on the grid"
        );
        let mut bad = c;
        bad.m_v.lo = 0.05;
        assert!(admissibility_map(&Gains::PAPER, &bad, &|| {}).is_err());
    }
}
