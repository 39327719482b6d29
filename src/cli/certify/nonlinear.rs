//! `slipcert certify --nonlinear`: shell certificates `V = z(e)ᵀPz(e)` proven on the true
//! dynamics (docs/math.md §9), one attempt per basis, strongest first (quartic, trig, lifted,
//! quadratic).
//!
//! Candidate source (the search of `shell::continuation`): the E1 invariant ellipsoid of the
//! box is a quadratic shell candidate valid on the true dynamics (its vertex inequality holds on
//! a domain box containing its basin level set); when E1 certifies nothing on the box, the
//! seed is the E1 ellipsoid of the box with `M_σ` halved (up to 10 times) and the homotopy in
//! `M_σ` ([`continuation`]) carries the proven quadratic to the requested box. The lifted and
//! quartic attempts start from that proven quadratic written in their basis ([`lift`]); every
//! basis then gets `--shrink` rounds of bound shrinking ([`shrink`]). The trig basis has no seed
//! (a quadratic in `e` is not a function of `sin e3`, `1 − cos e3`): reported as none found.
//! Each proven candidate is exported ([`export`]: bounds, rounding, full re-verification).
//! "None found" is never "none exists".

use std::process::ExitCode;

use slipcert::certificate::format::CertificateFile;
use slipcert::certificate::shell::continuation::{
    continuation, e1_seed, lift, prove, shrink, ContinuationOptions, Proven,
};
use slipcert::certificate::shell::{export, Basis, ShellExport};
use slipcert::certificate::Certificate;
use slipcert::model::{Gains, ParamBox};

use super::CertifyArgs;

/// The bases in the order tried and reported (strongest first).
pub const ORDER: [Basis; 4] = [Basis::Quartic, Basis::Trig, Basis::Lifted, Basis::Quadratic];

/// What one basis gave.
#[derive(Debug, Clone)]
pub enum KindOutcome {
    /// A certificate, proven and re-verified.
    Certified(Box<Certificate>),
    /// No candidate was proven (not a proof that none exists).
    NoneFound(String),
    /// A candidate could not be decided or written (budget).
    Inconclusive(String),
}

/// The proven quadratic on `pbox`: E1 seed on the box, or on a box with `M_σ` halved and
/// continued to `pbox`. `Err(reason)` when none.
fn quadratic(gains: &Gains, pbox: &ParamBox, opts: &ContinuationOptions) -> Result<Proven, String> {
    let mut m = pbox.m_sigma();
    for _ in 0..=10 {
        let sbox = pbox.with_m_sigma(m).map_err(|e| e.to_string())?;
        let seed = match e1_seed(gains, &sbox) {
            Ok(Some(s)) => s,
            Ok(None) => {
                m *= 0.5;
                continue;
            }
            Err(e) => return Err(format!("seed: {e}")),
        };
        let start = match prove(&seed, &opts.bnb) {
            Ok(Some(p)) => p,
            Ok(None) => return Err(format!("the E1 seed at M_σ = {m} was not proven")),
            Err(e) => return Err(e.to_string()),
        };
        if m >= pbox.m_sigma() {
            return Ok(start);
        }
        let res = continuation(&start, pbox.m_sigma(), opts).map_err(|e| e.to_string())?;
        return if res.reached {
            Ok(res.best)
        } else {
            Err(format!(
                "continuation from M_σ = {m} reached only M_σ = {}: {}",
                res.best.candidate.pbox.m_sigma(),
                res.reason
            ))
        };
    }
    Err("E1 certifies no ellipsoid down to M_σ / 1024".into())
}

/// Runs the attempts and returns them in [`ORDER`].
pub fn attempts(
    gains: &Gains,
    pbox: &ParamBox,
    shrink_rounds: usize,
    reproducible: bool,
) -> Vec<(Basis, KindOutcome)> {
    let opts = ContinuationOptions::default();
    let quad = quadratic(gains, pbox, &opts);
    ORDER
        .iter()
        .map(|&basis| {
            let out = (|| {
                let q = quad
                    .as_ref()
                    .map_err(|r| KindOutcome::NoneFound(r.clone()))?;
                let start = if basis == Basis::Quadratic {
                    q.clone()
                } else {
                    let c = lift(&q.candidate, basis)
                        .map_err(|e| KindOutcome::NoneFound(format!("no seed: {e}")))?;
                    match prove(&c, &opts.bnb) {
                        Ok(Some(p)) => p,
                        Ok(None) => {
                            return Err(KindOutcome::NoneFound(
                                "the lifted quadratic was not proven".into(),
                            ))
                        }
                        Err(e) => return Err(KindOutcome::NoneFound(e.to_string())),
                    }
                };
                let best = if shrink_rounds > 0 {
                    match shrink(&start, 0.0, shrink_rounds, &opts) {
                        Ok(r) => r.best,
                        Err(_) => start,
                    }
                } else {
                    start
                };
                match export(&best.candidate, &opts.bnb) {
                    Ok(ShellExport::Certified(mut c)) => {
                        if reproducible {
                            if let slipcert::certificate::format::Claims::Shell(s) = &mut c.claims {
                                s.proof.time_s = None;
                            }
                        }
                        Ok(c)
                    }
                    Ok(ShellExport::Refuted(x)) => Err(KindOutcome::NoneFound(format!(
                        "the candidate was refuted at e = {:?}",
                        x.e
                    ))),
                    Ok(ShellExport::Inconclusive(why)) => Err(KindOutcome::Inconclusive(why)),
                    Err(e) => Err(KindOutcome::Inconclusive(e.to_string())),
                }
            })();
            (
                basis,
                match out {
                    Ok(c) => KindOutcome::Certified(c),
                    Err(o) => o,
                },
            )
        })
        .collect()
}

fn shell(c: &Certificate) -> &slipcert::certificate::format::ShellClaims {
    c.shell_claims().expect("a shell certificate")
}

/// Prints the human summary of a shell certificate.
pub fn print_shell(cert: &Certificate) {
    let c = shell(cert);
    println!(
        "shell certificate V = z(e)ᵀPz(e), basis {} ({}×{}), embedding {} — validity: {}",
        c.basis.name(),
        c.basis.dim(),
        c.basis.dim(),
        cert.embedding,
        cert.validity
    );
    println!(
        "psi = ∇V·(f + Bw) + α (V − 1) ≤ 0 on {{1 ≤ V ≤ γ_b}} ∩ R: α = {:.6e}, γ_b = {:.6e}, w̄ = {:.6e}",
        c.alpha, c.gamma_b, c.w_bar
    );
    println!(
        "region R: |e1| ≤ {:.6e}, |e2| ≤ {:.6e}, |e3| ≤ {:.6e} (V > γ_b on ∂R)",
        c.region[0], c.region[1], c.region[2]
    );
    println!("ultimate bounds ({{V ≤ 1}} ∩ R):");
    println!("  ‖e‖ ≤ {:.6e}", c.radius);
    println!(
        "  |e1| ≤ {:.6e}   |e2| ≤ {:.6e}   |e3| ≤ {:.6e}",
        c.component_bounds[0], c.component_bounds[1], c.component_bounds[2]
    );
    println!(
        "proof: {} cells (faces {}, bounds {}), certified margin {:.3e}{}",
        c.proof.cells,
        c.proof.region_cells,
        c.proof.bound_cells,
        c.proof.margin,
        c.proof
            .time_s
            .map(|t| format!(", {t:.2} s"))
            .unwrap_or_default()
    );
    println!("re-check: passed (verify re-proves it by branch and bound)");
}

/// `certify --nonlinear`: exit 0 if any basis certified, 1 otherwise. `--out` writes the
/// certificate with the smallest `‖e‖` bound (on a tie the simpler basis).
pub fn run(args: &CertifyArgs, gains: &Gains, pbox: &ParamBox) -> anyhow::Result<ExitCode> {
    if pbox.delta() <= 0.0 {
        anyhow::bail!("--nonlinear needs M_v·M_σ > 0 (without slip the error converges to 0)");
    }
    let res = attempts(gains, pbox, args.shrink, args.reproducible);
    // the smallest ‖e‖ bound; on a tie the simpler basis (a lifted quadratic is the same V)
    let best = res
        .iter()
        .rev()
        .filter_map(|(_, o)| match o {
            KindOutcome::Certified(c) => Some(c),
            _ => None,
        })
        .fold(None::<&Box<Certificate>>, |acc, c| match acc {
            Some(a) if shell(a).radius <= shell(c).radius => Some(a),
            _ => Some(c),
        });
    if let (Some(path), Some(c)) = (&args.out, best) {
        let file = CertificateFile {
            certificates: vec![(**c).clone()],
        };
        super::super::io::write_atomic(path, file.to_json().as_bytes())?;
    }
    if args.json {
        let kinds: Vec<_> = res
            .iter()
            .map(|(b, o)| match o {
                KindOutcome::Certified(c) => serde_json::json!({
                    "basis": b.name(), "status": "certified", "radius": shell(c).radius,
                    "component_bounds": shell(c).component_bounds, "alpha": shell(c).alpha,
                    "gamma_b": shell(c).gamma_b}),
                KindOutcome::NoneFound(r) => {
                    serde_json::json!({"basis": b.name(), "status": "none_found", "reason": r})
                }
                KindOutcome::Inconclusive(r) => {
                    serde_json::json!({"basis": b.name(), "status": "inconclusive", "reason": r})
                }
            })
            .collect();
        let v = serde_json::json!({"kinds": kinds, "best": best.map(|c| &**c)});
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        println!("{}", super::box_line(gains, pbox));
        println!("nonlinear (shell) certificates, strongest basis first:");
        for (b, o) in &res {
            match o {
                KindOutcome::Certified(c) => {
                    let s = shell(c);
                    // without --shrink a richer basis holds the quadratic's own V (its lift)
                    let lifted = if args.shrink == 0 && *b != Basis::Quadratic {
                        "; the quadratic's V written in this basis (--shrink N to improve it)"
                    } else {
                        ""
                    };
                    println!(
                        "  {:<9} certified: ‖e‖ ≤ {:.6e}, |e_i| ≤ [{:.6e}, {:.6e}, {:.6e}] (α = {:.4e}, γ_b = {:.4e}{lifted})",
                        b.name(),
                        s.radius,
                        s.component_bounds[0],
                        s.component_bounds[1],
                        s.component_bounds[2],
                        s.alpha,
                        s.gamma_b
                    );
                }
                KindOutcome::NoneFound(r) => {
                    println!(
                        "  {:<9} none found (not a proof that none exists): {r}",
                        b.name()
                    )
                }
                KindOutcome::Inconclusive(r) => println!("  {:<9} inconclusive: {r}", b.name()),
            }
        }
        if let Some(c) = best {
            println!();
            println!("best:");
            print_shell(c);
            if let Some(path) = &args.out {
                println!();
                println!("written to {}", path.display());
            }
        }
    }
    Ok(if best.is_some() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
