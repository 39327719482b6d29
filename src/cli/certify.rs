//! `slipcert certify`: search a Lemma 1 certificate for a box and export it.

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use clap::Args;

use crate::certificate::lemma1::{certify, Infeasibility, Lemma1Config, Lemma1Outcome};
use crate::certificate::Certificate;
use crate::model::{Gains, ParamBox};

/// Gains, parameter box and Lemma 1 settings shared by the certificate commands. Defaults:
/// the paper's gains and the box of its reference trajectory (18).
#[derive(Debug, Clone, Args)]
pub struct ModelArgs {
    /// Controller gain k1 (> 0).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub k1: f64,
    /// Controller gain k2 (> 0).
    #[arg(long, default_value_t = 22.0, allow_negative_numbers = true)]
    pub k2: f64,
    /// Controller gain k3 (> 0).
    #[arg(long, default_value_t = 0.8, allow_negative_numbers = true)]
    pub k3: f64,
    /// Lower bound μ of v_ref (0 < μ ≤ M_v).
    #[arg(long, default_value_t = 0.1, allow_negative_numbers = true)]
    pub mu: f64,
    /// Upper bound M_v of v_ref [default: 0.1 + 0.3π ≈ 1.0425, the peak of (18)].
    #[arg(long, allow_negative_numbers = true)]
    pub mv: Option<f64>,
    /// Bound M_ω of |ω_ref| (≥ 0).
    #[arg(long, default_value_t = 0.7, allow_negative_numbers = true)]
    pub momega: f64,
    /// Bound M_σ of |σ| (≥ 0).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub msigma: f64,
    /// Radius d of Lemma 1's domain ‖e‖ < d (> 0).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub domain: f64,
    /// Lemma 1's β (0 < β < 1).
    #[arg(long, default_value_t = 0.9, allow_negative_numbers = true)]
    pub beta: f64,
}

/// Arguments of `slipcert certify`.
#[derive(Debug, Clone, Args)]
pub struct CertifyArgs {
    /// Gains, box, domain and β.
    #[command(flatten)]
    pub model: ModelArgs,
    /// Write the certificate (JSON) to this file.
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Print one JSON object (the certificate, or why none exists) instead of a summary.
    #[arg(long)]
    pub json: bool,
    /// Leave solve times out (null) so that the same input gives a byte-identical file.
    #[arg(long)]
    pub reproducible: bool,
}

impl ModelArgs {
    /// The validated gains and box.
    pub fn model(&self) -> anyhow::Result<(Gains, ParamBox)> {
        let gains = Gains::new(self.k1, self.k2, self.k3)?;
        let mv = self.mv.unwrap_or(ParamBox::paper().m_v());
        let pbox = ParamBox::new(self.mu, mv, self.momega, self.msigma)?;
        Ok((gains, pbox))
    }

    /// The Lemma 1 settings (domain and β; validated by the search).
    pub fn config(&self) -> Lemma1Config {
        Lemma1Config {
            domain: self.domain,
            beta: self.beta,
            ..Lemma1Config::default()
        }
    }
}

/// Runs `certify`: exit 0 with a certificate, 1 when none exists (or the search was
/// inconclusive), `Err` for bad input or I/O.
pub fn run(args: &CertifyArgs) -> anyhow::Result<ExitCode> {
    let (gains, pbox) = args.model.model()?;
    let cfg = Lemma1Config {
        record_time: !args.reproducible,
        ..args.model.config()
    };
    let outcome = certify(&gains, &pbox, &cfg)?;
    match outcome {
        Lemma1Outcome::Certified(cert) => {
            if let Some(path) = &args.out {
                super::io::write_atomic(path, cert.to_json().as_bytes())?;
            }
            if args.json {
                print!("{}", cert.to_json());
            } else {
                print_summary(&cert);
                if let Some(path) = &args.out {
                    println!("certificate written to {}", path.display());
                }
            }
            Ok(ExitCode::SUCCESS)
        }
        Lemma1Outcome::NoCertificate(ev) => {
            if args.json {
                println!("{}", no_certificate_json(&ev));
            } else {
                println!("{}", box_line(&gains, &pbox));
                println!("no certificate: no common quadratic Lyapunov function exists for the E0 vertices of this box");
                print_evidence(&ev);
            }
            Ok(ExitCode::from(1))
        }
        Lemma1Outcome::Inconclusive { reason } => {
            if args.json {
                let v = serde_json::json!({"status": "inconclusive", "reason": reason});
                println!("{v}");
            } else {
                println!("{}", box_line(&gains, &pbox));
                println!("inconclusive (solver failure, not infeasibility): {reason}");
            }
            Ok(ExitCode::from(1))
        }
    }
}

fn box_line(g: &Gains, b: &ParamBox) -> String {
    format!(
        "gains k1 = {}, k2 = {}, k3 = {};  box v_ref ∈ [{}, {}], |ω_ref| ≤ {}, |σ| ≤ {}",
        g.k1(),
        g.k2(),
        g.k3(),
        b.mu(),
        b.m_v(),
        b.m_omega(),
        b.m_sigma()
    )
}

/// The JSON object printed when no certificate exists.
pub fn no_certificate_json(ev: &Infeasibility) -> serde_json::Value {
    serde_json::json!({
        "status": "no_certificate",
        "reason": "no common quadratic Lyapunov function exists for the E0 vertices of this box (primal infeasibility certificate)",
        "evidence": {
            "solver_status": ev.status,
            "trace": ev.trace,
            "residual": ev.residual,
            "min_eigenvalue": ev.min_eigenvalue,
            "iterations": ev.iterations,
        }
    })
}

fn print_evidence(ev: &Infeasibility) {
    println!(
        "  evidence: Clarabel status {}, Farkas ray Z ⪰ 0 with Σ(A_j Z_j + Z_j A_jᵀ) = Z_0:",
        ev.status
    );
    println!(
        "  trace {:.3e}, stationarity residual {:.2e}, smallest eigenvalue {:.2e} (normalized to max |Z| = 1)",
        ev.trace, ev.residual, ev.min_eigenvalue
    );
}

/// Prints the human summary of a Lemma 1 certificate.
pub fn print_summary(cert: &Certificate) {
    let c = cert.lemma1_claims().expect("lemma1 certificate");
    let g = &cert.gains;
    let b = &cert.param_box;
    println!(
        "Lemma 1 certificate, embedding {} — validity: {} (linearization at e = 0)",
        cert.embedding, cert.validity
    );
    println!(
        "gains k1 = {}, k2 = {}, k3 = {};  box v_ref ∈ [{}, {}], |ω_ref| ≤ {}, |σ| ≤ {}",
        g.k1, g.k2, g.k3, b.mu, b.m_v, b.m_omega, b.m_sigma
    );
    println!("V = eᵀPe with P =");
    for r in &c.p {
        println!("  [{:>13.6e} {:>13.6e} {:>13.6e}]", r[0], r[1], r[2]);
    }
    println!(
        "c1 = {:.6e}  c2 = {:.6e}  c3 = {:.6e}  c4 = {:.6e}",
        c.c1, c.c2, c.c3, c.c4
    );
    println!("rho = (c3/c4)·sqrt(c1/c2) = {:.6e}", c.rho);
    println!("domain {}, beta = {}", domain_text(&c.domain), c.beta);
    println!(
        "delta = M_v·M_σ = {:.6e}   delta_max = rho·beta·d = {:.6e}   admissible: {}",
        c.delta,
        c.delta_max,
        if c.admissible { "yes" } else { "no (Lemma 1 does not apply with this d and beta)" }
    );
    println!("ultimate bound u_b = {:.6e}", c.u_b);
    if !c.admissible {
        println!(
            "  (δ < ρβd needs d > u_b = {:.6e}; for this linearization any such d may be chosen)",
            c.u_b
        );
    }
    println!("basin ‖e(t0)‖ < {:.6e}   decay rate gamma = {:.6e}", c.basin_radius, c.decay_rate);
    println!(
        "solver: {} SDP solves, {} iterations{}",
        cert.solver.solves,
        cert.solver.iterations,
        cert.solver
            .solve_time_s
            .map(|t| format!(", {:.2} ms", t * 1e3))
            .unwrap_or_default()
    );
    println!("exact check: passed (all matrix inequalities and derived numbers)");
}

/// Reads a certificate file (shared with `verify`).
pub fn read_certificate(path: &std::path::Path) -> anyhow::Result<Certificate> {
    let text = std::fs::read_to_string(path).with_context(|| format!("cannot read {}", path.display()))?;
    Certificate::from_json(&text).with_context(|| format!("{}", path.display()))
}

/// Human description of a domain.
pub fn domain_text(d: &crate::certificate::file::Domain) -> String {
    use crate::certificate::file::Domain;
    match d {
        Domain::Ball(r) => format!("‖e‖ < d = {r}"),
        Domain::Box([a, b, c]) => format!("|e1| ≤ {a}, |e2| ≤ {b}, |e3| ≤ {c}"),
        Domain::Unbounded => "all e (linearization)".to_string(),
    }
}
