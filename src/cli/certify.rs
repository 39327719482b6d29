//! `slipcert certify`: search Lemma 1 and/or invariant-ellipsoid certificates for a box and export
//! them; with `--nonlinear`, shell certificates on the true dynamics ([`nonlinear`]).

mod nonlinear;

use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use clap::Args;

use slipcert::certificate::ellipsoid::{
    certify_ellipsoid, EllipsoidConfig, EllipsoidOutcome, Objective,
};
use slipcert::certificate::format::CertificateFile;
use slipcert::certificate::lemma1::{
    certify, Infeasibility, Lemma1Config, Lemma1Domain, Lemma1Outcome,
};
use slipcert::certificate::Certificate;
use slipcert::model::{Gains, ParamBox};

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
    /// Lemma 1's domain: a radius d (‖e‖ < d) or, for --embedding e1, a box d1,d2,d3
    /// [default: 1 for e0; for e1 the radius maximizing ρ(d)·d is searched].
    #[arg(long, allow_negative_numbers = true, value_parser = parse_domain)]
    pub domain: Option<DomainArg>,
    /// Which model of the error dynamics: e0 (linearization: results are local) or e1
    /// (the nonlinear robot on a stated domain).
    #[arg(long, value_enum, default_value_t = EmbeddingArg::E0)]
    pub embedding: EmbeddingArg,
    /// E1 only: how f is written as Ã(θ, e)e (bilinear is the tightest measured; the others
    /// are kept for comparison).
    #[arg(long, value_enum, default_value_t = FactorizationArg::Bilinear)]
    pub factorization: FactorizationArg,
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
    /// Which certificate: Lemma 1 (c1…c4, ρ, u_b), the invariant ellipsoid, or both.
    #[arg(long, value_enum, default_value_t = Method::Lemma1)]
    pub method: Method,
    /// What the ellipsoid is made small in: its radius (norm) or one component.
    #[arg(long, value_enum, default_value_t = ObjectiveArg::Norm)]
    pub objective: ObjectiveArg,
    /// Write the certificate (JSON) to this file.
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
    /// Print one JSON object (the certificate, or why none exists) instead of a summary.
    #[arg(long)]
    pub json: bool,
    /// Leave solve times out (null) so that the same input gives a byte-identical file.
    #[arg(long)]
    pub reproducible: bool,
    /// Shell certificates V = z(e)ᵀPz(e) proven on the true dynamics, one per basis (quartic,
    /// trig, lifted, quadratic); replaces --method. --out writes the one with the smallest ‖e‖
    /// bound.
    #[arg(long)]
    pub nonlinear: bool,
    /// With --nonlinear: rounds of bound shrinking per basis at the box (each an SDP and a
    /// proof) [default: 1]; 0: none (a richer basis that takes no step then holds the
    /// quadratic's own V and is reported as such).
    #[arg(long, value_name = "N")]
    pub shrink: Option<usize>,
    /// With --nonlinear: one line per stage on stderr (walk, steps, shrink, export; times).
    #[arg(long)]
    pub verbose: bool,
}

/// `--domain`: a radius or a box.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DomainArg {
    /// `‖e‖ < d`.
    Radius(f64),
    /// `|e_i| ≤ d_i`.
    Box([f64; 3]),
}

fn parse_domain(s: &str) -> Result<DomainArg, String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    let num = |t: &str| -> Result<f64, String> {
        let x: f64 = t.parse().map_err(|_| format!("'{t}' is not a number"))?;
        if x.is_finite() && x > 0.0 {
            Ok(x)
        } else {
            Err(format!("{x} violates the rule domain > 0 and finite"))
        }
    };
    match parts.as_slice() {
        [d] => Ok(DomainArg::Radius(num(d)?)),
        [a, b, c] => Ok(DomainArg::Box([num(a)?, num(b)?, num(c)?])),
        _ => Err("expected a radius d or a box d1,d2,d3".into()),
    }
}

/// `--embedding`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum EmbeddingArg {
    /// Linearization at e = 0 (local).
    E0,
    /// Exact quasi-LPV factorization on a domain (nonlinear).
    E1,
}

impl EmbeddingArg {
    /// The library's embedding.
    pub fn embedding(self) -> slipcert::embedding::Embedding {
        match self {
            EmbeddingArg::E0 => slipcert::embedding::Embedding::E0,
            EmbeddingArg::E1 => slipcert::embedding::Embedding::E1,
        }
    }
}

/// `--factorization`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum FactorizationArg {
    /// `v·sin e3/e3`, `v·(cos e3 − 1)/e3` kept as products (default).
    Bilinear,
    /// docs/math.md's `p = v s`, `q = v c` as independent parameters.
    Standard,
    /// `k3 e3·e2` of f1 moved to column 3.
    MovedK3,
    /// The same move in both rows (skew turn-rate pair kept).
    MovedK3Skew,
}

impl FactorizationArg {
    /// The library's factorization.
    pub fn factorization(self) -> slipcert::embedding::e1::Factorization {
        use slipcert::embedding::e1::Factorization as F;
        match self {
            FactorizationArg::Bilinear => F::Bilinear,
            FactorizationArg::Standard => F::Standard,
            FactorizationArg::MovedK3 => F::MovedK3,
            FactorizationArg::MovedK3Skew => F::MovedK3Skew,
        }
    }
}

/// `--method`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum Method {
    /// Lemma 1 with a common quadratic Lyapunov function.
    Lemma1,
    /// Smallest invariant attracting ellipsoid.
    Ellipsoid,
    /// Both; the output holds both certificates.
    Both,
}

/// `--objective`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum ObjectiveArg {
    /// Radius of the smallest ball containing the ellipsoid.
    Norm,
    /// Extent along e1.
    E1,
    /// Extent along e2.
    E2,
    /// Extent along e3.
    E3,
}

impl ObjectiveArg {
    fn objective(self) -> Objective {
        match self {
            ObjectiveArg::Norm => Objective::Norm,
            ObjectiveArg::E1 => Objective::E1,
            ObjectiveArg::E2 => Objective::E2,
            ObjectiveArg::E3 => Objective::E3,
        }
    }
}

impl ModelArgs {
    /// The validated gains and box.
    pub fn model(&self) -> anyhow::Result<(Gains, ParamBox)> {
        use super::args::model_value;
        let mv = self.mv.unwrap_or(ParamBox::paper().m_v());
        // the model's own rules first (signs, finiteness, μ ≤ M_v), then the magnitudes
        let gains = Gains::new(self.k1, self.k2, self.k3)?;
        let pbox = ParamBox::new(self.mu, mv, self.momega, self.msigma)?;
        for (name, x) in [
            ("k1", self.k1),
            ("k2", self.k2),
            ("k3", self.k3),
            ("mu", self.mu),
            ("m_v", mv),
            ("m_omega", self.momega),
            ("m_sigma", self.msigma),
        ] {
            model_value(name, x)?;
        }
        Ok((gains, pbox))
    }

    /// The Lemma 1 settings (domain and β; validated by the search). No `--domain` on E1
    /// means "search the radius" ([`Lemma1Domain::BestRadius`]).
    pub fn config(&self) -> anyhow::Result<Lemma1Config> {
        let embedding = self.embedding.embedding();
        let domain = match (self.embedding, self.domain) {
            (EmbeddingArg::E0, None) => Lemma1Domain::Ball(1.0),
            (_, Some(DomainArg::Radius(d))) => Lemma1Domain::Ball(d),
            (EmbeddingArg::E0, Some(DomainArg::Box(_))) => {
                anyhow::bail!("--domain d1,d2,d3 needs --embedding e1 (E0 Lemma 1 takes a radius)")
            }
            (EmbeddingArg::E1, None) => Lemma1Domain::BestRadius,
            (EmbeddingArg::E1, Some(DomainArg::Box(b))) => Lemma1Domain::Box(b),
        };
        Ok(Lemma1Config {
            embedding,
            domain,
            beta: self.beta,
            factorization: self.factorization.factorization(),
            ..Lemma1Config::default()
        })
    }
}

/// What one method produced.
enum Found {
    Cert(Box<Certificate>),
    /// `(JSON reason object, human text, the exactly checked proof that none exists)`
    None(serde_json::Value, String, Option<Box<Certificate>>),
}

/// Runs `certify`: exit 0 when every requested method produced a certificate, 1 when one
/// did not (no certificate exists, none was found, or the search was inconclusive), `Err`
/// for bad input or I/O.
pub fn run(args: &CertifyArgs) -> anyhow::Result<ExitCode> {
    let (gains, pbox) = args.model.model()?;
    if args.nonlinear {
        return nonlinear::run(args, &gains, &pbox);
    }
    let mut found = Vec::new();
    if matches!(args.method, Method::Lemma1 | Method::Both) {
        let cfg = Lemma1Config {
            record_time: !args.reproducible,
            ..args.model.config()?
        };
        let outcome = if cfg.domain == Lemma1Domain::BestRadius {
            let (o, d) = slipcert::certificate::lemma1::best_radius(
                &gains,
                &pbox,
                &cfg,
                slipcert::certificate::lemma1::BEST_RADIUS_STEPS,
            )?;
            if let Some(d) = d {
                if !args.json {
                    eprintln!("note: Lemma 1 on E1: radius d = {d:.4e} maximizes ρ(d)·d (golden section over [1e-3, 3])");
                }
            }
            o
        } else {
            certify(&gains, &pbox, &cfg)?
        };
        found.push(match outcome {
            Lemma1Outcome::Certified(c) => Found::Cert(c),
            Lemma1Outcome::NoCertificate(no) => Found::None(
                no_certificate_json(&no.evidence),
                format!(
                    "Lemma 1: no certificate — no common quadratic Lyapunov function exists for the vertices of this box\n{}",
                    evidence_text(&no.evidence)
                ),
                Some(Box::new(no.certificate)),
            ),
            Lemma1Outcome::Inconclusive { reason } => Found::None(
                serde_json::json!({"method": "lemma1", "status": "inconclusive", "reason": reason}),
                format!("Lemma 1: inconclusive (neither a certificate nor a checked proof that none exists): {reason}"),
                None,
            ),
            other => anyhow::bail!("unknown Lemma 1 outcome {other:?}"),
        });
    }
    if matches!(args.method, Method::Ellipsoid | Method::Both) {
        if args.model.embedding == EmbeddingArg::E1 && args.model.domain.is_some() {
            anyhow::bail!(
                "--domain applies to Lemma 1; the E1 ellipsoid search finds its own domain"
            );
        }
        let cfg = EllipsoidConfig {
            embedding: args.model.embedding.embedding(),
            objective: args.objective.objective(),
            record_time: !args.reproducible,
            factorization: args.model.factorization.factorization(),
            ..EllipsoidConfig::default()
        };
        found.push(match certify_ellipsoid(&gains, &pbox, &cfg)? {
            EllipsoidOutcome::Certified(c) => Found::Cert(c),
            EllipsoidOutcome::NotFound { reason } => Found::None(
                serde_json::json!({"method": "ellipsoid", "status": "not_found", "reason": reason.to_string()}),
                format!("ellipsoid: none found (this is not a proof that none exists):\n{reason}"),
                None,
            ),
            EllipsoidOutcome::Inconclusive { reason } => Found::None(
                serde_json::json!({"method": "ellipsoid", "status": "inconclusive", "reason": reason}),
                format!("ellipsoid: inconclusive (solver failure): {reason}"),
                None,
            ),
            other => anyhow::bail!("unknown ellipsoid outcome {other:?}"),
        });
    }
    let certs: Vec<Certificate> = found
        .iter()
        .filter_map(|f| match f {
            Found::Cert(c) => Some((**c).clone()),
            Found::None(..) => None,
        })
        .collect();
    let all = certs.len() == found.len();
    // --out also holds the exactly checked proofs that no certificate exists
    let written = CertificateFile {
        certificates: found
            .iter()
            .filter_map(|f| match f {
                Found::Cert(c) | Found::None(_, _, Some(c)) => Some((**c).clone()),
                Found::None(_, _, None) => None,
            })
            .collect(),
    };
    let file = CertificateFile {
        certificates: certs,
    };
    if let (Some(path), false) = (&args.out, written.certificates.is_empty()) {
        super::io::write_atomic(path, written.to_json().as_bytes())?;
    }
    if args.json {
        match (found.as_slice(), all) {
            ([Found::Cert(_)], _) | (_, true) => print!("{}", file.to_json()),
            ([Found::None(v, ..)], _) => println!("{v}"),
            _ => {
                let missing: Vec<_> = found
                    .iter()
                    .filter_map(|f| match f {
                        Found::None(v, ..) => Some(v.clone()),
                        Found::Cert(_) => None,
                    })
                    .collect();
                let v = serde_json::json!({
                    "schema": slipcert::certificate::format::SCHEMA,
                    "certificates": file.certificates,
                    "not_found": missing,
                });
                println!("{}", serde_json::to_string_pretty(&v)?);
            }
        }
    } else {
        println!("{}", box_line(&gains, &pbox));
        for f in &found {
            println!();
            match f {
                Found::Cert(c) => print_certificate(c),
                Found::None(_, text, _) => println!("{text}"),
            }
        }
        if let (Some(path), false) = (&args.out, written.certificates.is_empty()) {
            println!();
            println!("written to {}", path.display());
        }
    }
    Ok(if all {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

/// Prints the human summary of any certificate.
pub fn print_certificate(cert: &Certificate) {
    if cert.shell_claims().is_some() {
        nonlinear::print_shell(cert);
    } else if cert.lemma1_claims().is_some() {
        print_summary(cert);
    } else if cert.ellipsoid_claims().is_some() {
        print_ellipsoid(cert);
    } else {
        println!(
            "proof that no Lemma 1 certificate exists, embedding {} ({} vertices)",
            cert.embedding,
            cert.infeasibility_claims().map_or(0, |c| c.z.len())
        );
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
        "reason": "no common quadratic Lyapunov function exists for the vertices of this box (primal infeasibility certificate, checked exactly)",
        "evidence": {
            "solver_status": ev.status,
            "trace": ev.trace,
            "residual": ev.residual,
            "min_eigenvalue": ev.min_eigenvalue,
            "iterations": ev.iterations,
        }
    })
}

fn evidence_text(ev: &Infeasibility) -> String {
    format!(
        "  evidence: Clarabel status {}, Farkas ray Z ⪰ 0 with Σ(A_j Z_j + Z_j A_jᵀ) = Z_0:\n  trace {:.3e}, stationarity residual {:.2e}, smallest eigenvalue {:.2e} (normalized to max |Z| = 1)\n  exact check: passed (Z_j ⪰ 0, Z_0 ⪰ 0, positive trace; write it with --out, re-check with verify)",
        ev.status, ev.trace, ev.residual, ev.min_eigenvalue
    )
}

/// Prints the human summary of an ellipsoid certificate.
pub fn print_ellipsoid(cert: &Certificate) {
    let c = cert.ellipsoid_claims().expect("ellipsoid certificate");
    println!(
        "invariant ellipsoid E = {{eᵀPe ≤ 1}}, embedding {} — validity: {}, domain {}",
        cert.embedding,
        cert.validity,
        domain_text(&c.domain)
    );
    println!("P =");
    for r in &c.p {
        println!("  [{:>13.6e} {:>13.6e} {:>13.6e}]", r[0], r[1], r[2]);
    }
    println!(
        "for |v_ref σ| ≤ w̄ = {:.6e}: V − 1 ≤ (V(t0) − 1)·exp(−α (t − t0)), α = {:.6e}",
        c.w_bar, c.alpha
    );
    println!("ultimate bounds (objective {}):", c.objective);
    println!("  ‖e‖ ≤ {:.6e}", c.radius);
    println!(
        "  |e1| ≤ {:.6e}   |e2| ≤ {:.6e}   |e3| ≤ {:.6e}",
        c.component_bounds[0], c.component_bounds[1], c.component_bounds[2]
    );
    match c.basin_gamma {
        slipcert::certificate::format::Level::Value(g) => {
            println!("basin of attraction eᵀPe ≤ {g:.6e}")
        }
        slipcert::certificate::format::Level::Unbounded(_) => {
            println!("basin of attraction: all e (for the linearization)")
        }
    }
    print_solver(cert);
}

fn print_solver(cert: &Certificate) {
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

/// Prints the human summary of a Lemma 1 certificate.
pub fn print_summary(cert: &Certificate) {
    let c = cert.lemma1_claims().expect("lemma1 certificate");
    println!(
        "Lemma 1 certificate, embedding {} — validity: {}",
        cert.embedding, cert.validity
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
        if c.admissible {
            "yes"
        } else {
            "no (Lemma 1 does not apply with this d and beta)"
        }
    );
    match (c.admissible, c.u_b, c.basin_radius) {
        (true, Some(u_b), Some(basin)) => {
            println!("ultimate bound u_b = {u_b:.6e}");
            println!(
                "basin ‖e(t0)‖ < {basin:.6e}   decay rate gamma = {:.6e}",
                c.decay_rate
            );
        }
        _ => {
            println!(
                "no ultimate bound and no basin for this slip: Lemma 1 does not apply (δ ≥ ρβd)"
            );
            println!(
                "  (δ < ρβd needs d > δ/(ρβ) = {:.6e}; for this linearization any such d may be chosen)",
                c.delta / (c.rho * c.beta)
            );
        }
    }
    print_solver(cert);
}

/// Reads a certificate file holding one certificate or a set (shared with `verify`).
pub fn read_certificates(path: &std::path::Path) -> anyhow::Result<CertificateFile> {
    let text = super::io::read_text_limited(path, slipcert::certificate::format::MAX_FILE_BYTES)?;
    CertificateFile::from_json(&text).with_context(|| format!("{}", path.display()))
}

/// Human description of a domain.
pub fn domain_text(d: &slipcert::certificate::format::Domain) -> String {
    use slipcert::certificate::format::Domain;
    match d {
        Domain::Ball(r) => format!("‖e‖ < d = {r}"),
        Domain::Box([a, b, c]) => format!("|e1| ≤ {a}, |e2| ≤ {b}, |e3| ≤ {c}"),
        Domain::Unbounded => "all e (linearization)".to_string(),
    }
}
