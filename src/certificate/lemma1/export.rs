//! Stage 3 of the Lemma 1 search (back-off, assembly, exact check) and the export of the
//! existence SDP's infeasibility ray as an exactly checked proof.

use nalgebra::Matrix3;

use crate::embedding::{Embedding, VertexModel};
use crate::model::{Gains, InvalidValue, ParamBox};

use super::search::{best_rho, optimal_rho, rho_of, RhoSearch};
use super::{Infeasibility, Lemma1Config, Lemma1Domain, Lemma1Outcome, NoCqlf};
use crate::certificate::error::CertificateError;
use crate::certificate::format::{
    rows, Certificate, Claims, Domain, E1Model, InfeasibilityClaims, Lemma1Claims, Margins,
    RayInfo, SolverInfo,
};

/// What a Lemma 1 search runs on: the vertices, the domain the certificate states, Lemma 1's
/// ball radius and (E1) the model record.
#[derive(Debug, Clone, PartialEq)]
pub(super) struct Setup {
    /// The vertex matrices.
    pub vertices: Vec<Matrix3<f64>>,
    /// E0: the ball `‖e‖ < d`; E1: the box of the model.
    pub domain: Domain,
    /// Lemma 1's ball radius `d` (E1: the largest ball in the box, `min d_i`).
    pub radius: f64,
    /// E1: the factorization and the parameter intervals.
    pub model: Option<E1Model>,
}

/// Validates the domain and builds the [`Setup`] through [`VertexModel`].
pub(super) fn setup(
    gains: &Gains,
    pbox: &ParamBox,
    cfg: &Lemma1Config,
) -> Result<Setup, CertificateError> {
    let positive = |name, x: f64, rule| {
        if x.is_finite() && x > 0.0 {
            Ok(())
        } else {
            Err(InvalidValue::new(name, x, rule))
        }
    };
    let (model, domain, radius) = match (cfg.embedding, cfg.domain) {
        (_, Lemma1Domain::BestRadius) => {
            return Err(InvalidValue::new(
                "domain",
                f64::NAN,
                "a fixed domain (the best radius is searched by best_radius)",
            )
            .into())
        }
        (Embedding::E0, Lemma1Domain::Ball(d)) => {
            positive("domain", d, "domain > 0 and finite")?;
            (VertexModel::E0, Domain::Ball(d), d)
        }
        (Embedding::E0, Lemma1Domain::Box(b)) => {
            return Err(
                InvalidValue::new("domain", b[0], "a box domain needs the E1 embedding").into(),
            )
        }
        (Embedding::E1, dom) => {
            let b = match dom {
                Lemma1Domain::Ball(d) => {
                    positive("domain", d, "domain > 0 and finite")?;
                    [d; 3]
                }
                Lemma1Domain::Box(b) => {
                    for x in b {
                        positive("domain", x, "every d_i > 0 and finite")?;
                    }
                    b
                }
                Lemma1Domain::BestRadius => unreachable!("handled above"),
            };
            (
                VertexModel::E1 {
                    domain: b,
                    factorization: cfg.factorization,
                },
                Domain::Box(b),
                b[0].min(b[1]).min(b[2]),
            )
        }
    };
    let built = model.build(gains, pbox)?;
    Ok(Setup {
        vertices: built.vertices,
        domain,
        radius,
        model: built.record,
    })
}

/// The search at a given domain (a ball or, E1, a box): validation, stages 1–4.
pub(super) fn certify_fixed(
    gains: &Gains,
    pbox: &ParamBox,
    cfg: &Lemma1Config,
) -> Result<Lemma1Outcome, CertificateError> {
    if !(cfg.beta > 0.0 && cfg.beta < 1.0) {
        return Err(InvalidValue::new("beta", cfg.beta, "0 < beta < 1").into());
    }
    let vm = setup(gains, pbox, cfg)?;
    // 1. the largest ρ in one solve; when its P passes the exact check, that is the answer
    let opt = optimal_rho(&vm.vertices)?;
    if opt.rho > 0.0 && opt.rho.is_finite() {
        let info = SolverInfo {
            status: "solved".to_string(),
            iterations: opt.iterations,
            solves: 1,
            solve_time_s: cfg.record_time.then_some(opt.solve_time_s),
        };
        if let Ok(cert) = backed_off(gains, pbox, cfg, &vm, &opt.p, &info) {
            return Ok(Lemma1Outcome::Certified(Box::new(cert)));
        }
    }
    // 2–3. otherwise (no CQLF, solver trouble, or a P that failed the exact check): the
    // existence SDP, its infeasibility proof, and the κ search
    let (p, solves, iterations, time_s) = match best_rho(&vm.vertices, cfg.kappa_steps)? {
        RhoSearch::Found {
            p,
            solves,
            iterations,
            solve_time_s,
            ..
        } => (p, solves, iterations, solve_time_s),
        RhoSearch::NoCqlf { evidence, z } => {
            return Ok(infeasibility_outcome(gains, pbox, cfg, &vm, evidence, &z))
        }
        RhoSearch::Trouble(reason) => return Ok(Lemma1Outcome::Inconclusive { reason }),
    };
    let solver_info = SolverInfo {
        status: "solved".to_string(),
        iterations: iterations + opt.iterations,
        solves: solves + 1,
        solve_time_s: if cfg.record_time {
            Some(time_s + opt.solve_time_s)
        } else {
            None
        },
    };
    match backed_off(gains, pbox, cfg, &vm, &p, &solver_info) {
        Ok(cert) => Ok(Lemma1Outcome::Certified(Box::new(cert))),
        Err(last_failure) => Ok(Lemma1Outcome::Inconclusive {
            reason: format!("no backed-off certificate passed the exact check ({last_failure})"),
        }),
    }
}

/// Stage 4, export with back-off, checked exactly: the margin grows from 1e-9 by factors of
/// ten up to 1e-3 until the certificate passes; `Err` carries the last failed claim.
fn backed_off(
    gains: &Gains,
    pbox: &ParamBox,
    cfg: &Lemma1Config,
    vm: &Setup,
    p: &Matrix3<f64>,
    solver_info: &SolverInfo,
) -> Result<Certificate, String> {
    let mut margin = 1e-9;
    let mut last_failure = String::new();
    while margin <= 1e-3 {
        match export(gains, pbox, cfg, vm, p, margin, solver_info) {
            Some(cert) => {
                let report = crate::certificate::verify::verify_own_export(&cert);
                if report.is_valid() {
                    return Ok(cert);
                }
                last_failure = report.first_failure().unwrap_or_default();
            }
            None => {
                last_failure = "the solution is not a strict Lyapunov function in f64".into();
                break;
            }
        }
        margin *= 10.0;
    }
    Err(last_failure)
}

/// Builds the exported certificate with relative back-off `margin`; `None` when the solution
/// is not strictly feasible even in f64.
fn export(
    gains: &Gains,
    pbox: &ParamBox,
    cfg: &Lemma1Config,
    vm: &Setup,
    p: &Matrix3<f64>,
    margin: f64,
    solver: &SolverInfo,
) -> Option<Certificate> {
    let verts = &vm.vertices;
    let (_, l1, l2, l3) = rho_of(p, verts);
    if !(l1 > 0.0 && l3 > 0.0) {
        return None;
    }
    let c1 = l1 * (1.0 - margin);
    let c2 = l2 * (1.0 + margin);
    let c3 = l3 * (1.0 - margin);
    let c4 = 2.0 * c2;
    let down = |x: f64| x * (1.0 - 8.0 * f64::EPSILON);
    let up = |x: f64| x * (1.0 + 8.0 * f64::EPSILON);
    let rho = down(c3 / c4 * (c1 / c2).sqrt());
    let delta = crate::exact::w_bar_up(pbox.m_v(), pbox.m_sigma());
    let d = vm.radius;
    let beta = cfg.beta;
    let delta_max = down(rho * beta * d);
    let u_b = up(delta / (rho * beta));
    let basin_radius = down((c1 / c2).sqrt() * d);
    // not admissible: Lemma 1 promises no bound and no basin; the file says null
    let admissible = delta < delta_max;
    let decay_rate = down((1.0 - beta) * c3 / (2.0 * c2));
    let lmi_margins: Vec<f64> = verts
        .iter()
        .map(|a| (-(a.transpose() * p + p * a)).symmetric_eigenvalues().min() - c3)
        .collect();
    Some(Certificate::header(
        gains,
        pbox,
        cfg.embedding,
        Claims::Lemma1(Lemma1Claims {
            domain: vm.domain,
            beta,
            p: rows(p),
            c1,
            c2,
            c3,
            c4,
            rho,
            delta,
            delta_max,
            admissible,
            u_b: admissible.then_some(u_b),
            basin_radius: admissible.then_some(basin_radius),
            decay_rate,
            vertices: verts.iter().map(rows).collect(),
            margins: Margins {
                backoff: margin,
                p_eigenvalues: [l1 - c1, c2 - l2],
                lmi: lmi_margins,
            },
            model: vm.model.clone(),
        }),
        solver.clone(),
    ))
}

/// Turns a full-accuracy infeasibility ray into a `lemma1-infeasibility` certificate and
/// checks it exactly: [`Lemma1Outcome::NoCertificate`] when it passes,
/// [`Lemma1Outcome::Inconclusive`] (with the first failed claim) when not.
pub(super) fn infeasibility_outcome(
    gains: &Gains,
    pbox: &ParamBox,
    cfg: &Lemma1Config,
    vm: &Setup,
    evidence: Infeasibility,
    z: &[Matrix3<f64>],
) -> Lemma1Outcome {
    let domain = match vm.domain {
        Domain::Box(b) => Domain::Box(b),
        _ => Domain::Unbounded,
    };
    let certificate = Certificate::header(
        gains,
        pbox,
        cfg.embedding,
        Claims::Lemma1Infeasibility(InfeasibilityClaims {
            domain,
            z: z.iter().map(rows).collect(),
            vertices: vm.vertices.iter().map(rows).collect(),
            ray: RayInfo {
                trace: evidence.trace,
                residual: evidence.residual,
                min_eigenvalue: evidence.min_eigenvalue,
            },
            model: vm.model.clone(),
        }),
        SolverInfo {
            status: evidence.status.to_string(),
            iterations: evidence.iterations,
            solves: 1,
            solve_time_s: cfg.record_time.then_some(evidence.solve_time_s),
        },
    );
    let report = crate::certificate::verify::verify_own_export(&certificate);
    if report.is_valid() {
        Lemma1Outcome::NoCertificate(Box::new(NoCqlf {
            evidence,
            certificate,
        }))
    } else {
        Lemma1Outcome::Inconclusive {
            reason: format!(
                "Clarabel reported infeasibility, but its Farkas ray failed the exact check ({})",
                report.first_failure().unwrap_or_default()
            ),
        }
    }
}
