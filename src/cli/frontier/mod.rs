//! `slipcert frontier`: the largest M_σ with a certificate, by bisection; with `--nonlinear`
//! the largest M_σ with a shell certificate proven on the true dynamics, by continuation
//! ([`slipcert::analysis::frontier::shell`]).

mod args;
pub mod map;

pub use args::{FrontierArgs, FrontierMethod, LiftArg, ThenArg};

use std::process::ExitCode;
use std::sync::OnceLock;

use indicatif::{ProgressBar, ProgressStyle};

use slipcert::analysis::frontier::{
    largest_m_sigma, largest_m_sigma_ellipsoid, largest_m_sigma_shell, ShellFrontierConfig,
    ShellFrontierStatus,
};
use slipcert::certificate::basis::Basis;
use slipcert::certificate::format::CertificateFile;
use slipcert::certificate::shell::continuation::{ContinuationOptions, StepRecord};

/// Exit 0 when some M_σ ≥ 0 has a certificate, 1 when not even M_σ = 0 has one.
pub fn run(args: &FrontierArgs) -> anyhow::Result<ExitCode> {
    if args.map.map {
        return map::run(args);
    }
    let (gains, pbox) = args.model.model()?;
    let pbox = match args.vref {
        Some(v) => slipcert::model::ParamBox::new(v, v, 0.0, pbox.m_sigma())
            .map_err(|e| anyhow::anyhow!("--vref {v}: {e}"))?,
        None => pbox,
    };
    let hi = args.max.unwrap_or(pbox.m_sigma());
    if !(hi.is_finite() && hi > 0.0) {
        anyhow::bail!("--max {hi} violates the rule max > 0 and finite");
    }
    super::args::model_value("--max", hi)?;
    if args.nonlinear {
        return run_nonlinear(args, &gains, &pbox, hi);
    }
    if args.map.shard.out.is_some() {
        anyhow::bail!(
            "--out needs --nonlinear (a certificate) or --map --shard K/N (a shard file)"
        );
    }
    if !(args.tol.is_finite() && args.tol > 0.0 && args.tol < 1.0) {
        anyhow::bail!("--tol {} violates the rule 0 < tol < 1", args.tol);
    }
    let f = match args.method {
        FrontierMethod::Lemma1 => {
            let cfg = slipcert::certificate::Lemma1Config {
                record_time: false,
                ..args.model.config()?
            };
            if cfg.domain == slipcert::certificate::Lemma1Domain::BestRadius {
                anyhow::bail!("frontier --method lemma1 --embedding e1 needs --domain");
            }
            largest_m_sigma(&gains, &pbox, &cfg, hi, args.tol)?
        }
        FrontierMethod::Ellipsoid => {
            let cfg = slipcert::certificate::ellipsoid::EllipsoidConfig {
                embedding: args.model.embedding.embedding(),
                record_time: false,
                factorization: args.model.factorization.factorization(),
                ..Default::default()
            };
            largest_m_sigma_ellipsoid(&gains, &pbox, &cfg, hi, args.tol)?
        }
    };
    let validity = args.model.embedding.embedding().validity();
    if args.json {
        let v = serde_json::json!({
            "parameter": "m_sigma",
            "method": match args.method { FrontierMethod::Lemma1 => "lemma1", FrontierMethod::Ellipsoid => "ellipsoid" },
            "embedding": args.model.embedding.embedding().name(),
            "validity": validity,
            "certified": f.certified,
            "refuted": f.refuted,
            "not_found": f.not_found,
            "inconclusive": f.inconclusive,
            "probes": f.probes,
        });
        println!("{v}");
    } else {
        println!(
            "{} on {} ({validity}), box v_ref ∈ [{}, {}], |ω_ref| ≤ {}:",
            match args.method {
                FrontierMethod::Lemma1 => "Lemma 1 certificate",
                FrontierMethod::Ellipsoid => "invariant ellipsoid",
            },
            args.model.embedding.embedding().name(),
            pbox.mu(),
            pbox.m_v(),
            pbox.m_omega()
        );
        match f.certified {
            Some(c) => println!("  certified (exactly verified) up to M_σ = {c:.6}"),
            None => println!("  no certificate even at M_σ = 0"),
        }
        match f.refuted {
            Some(r) => println!(
                "  proven impossible from M_σ = {r:.6} (Farkas certificate checked exactly)"
            ),
            None if args.method == FrontierMethod::Lemma1 => {
                println!("  no infeasibility proven up to M_σ = {hi}")
            }
            None => {}
        }
        if let Some(n) = f.not_found {
            println!("  the search finds none from M_σ = {n:.6} (not a proof that none exists)");
        }
        if !f.inconclusive.is_empty() {
            println!("  solver failures (neither) at M_σ = {:?}", f.inconclusive);
        }
        println!("  {} probes", f.probes);
    }
    Ok(if f.certified.is_some() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

/// The progress line of `frontier --nonlinear` (the continuation reports through a plain
/// function pointer, so the bar lives here).
static BAR: OnceLock<ProgressBar> = OnceLock::new();

/// Whether `--verbose` step lines go to stderr (set once by `run_nonlinear`).
static VERBOSE: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

fn on_step(r: &StepRecord) {
    if VERBOSE.load(std::sync::atomic::Ordering::Relaxed) {
        eprintln!(
            "step M_σ = {:.6} α = {:.4e} ρ = {:.3} samples {}: {}{} cells {} ({:.1} s, SDP {:.1} s)",
            r.m_sigma,
            r.alpha,
            r.rho,
            r.samples,
            r.sdp,
            r.verdict.map(|v| format!(", {v}")).unwrap_or_default(),
            r.cells,
            r.time_s,
            r.sdp_s
        );
    }
    if let Some(bar) = BAR.get() {
        bar.set_message(format!(
            "trying M_σ = {:.5} (α = {:.3}, {}{})",
            r.m_sigma,
            r.alpha,
            r.sdp,
            r.verdict.map(|v| format!(", {v}")).unwrap_or_default()
        ));
        bar.inc(1);
    }
}

fn run_nonlinear(
    args: &FrontierArgs,
    gains: &slipcert::model::Gains,
    pbox: &slipcert::model::ParamBox,
    hi: f64,
) -> anyhow::Result<ExitCode> {
    if args.budget == 0 {
        anyhow::bail!("--budget 0 violates the rule budget >= 1");
    }
    VERBOSE.store(args.verbose, std::sync::atomic::Ordering::Relaxed);
    let bar = if args.map.quiet || args.verbose {
        ProgressBar::hidden()
    } else {
        let bar = ProgressBar::new_spinner();
        if let Ok(style) = ProgressStyle::with_template("{spinner} {elapsed} {pos} steps: {msg}") {
            bar.set_style(style);
        }
        // a quartic step is seconds long: keep the clock moving between steps
        bar.enable_steady_tick(std::time::Duration::from_millis(250));
        bar
    };
    let bar = BAR.get_or_init(|| bar);
    let lift_to = args.lift.basis();
    let then_to = match args.then {
        Some(t) => {
            if t == ThenArg::Sextic && lift_to != Some(Basis::Quartic) {
                anyhow::bail!(
                    "--then sextic violates the rule: the sextic follows the quartic (--lift quartic)"
                );
            }
            t.basis()
        }
        None if lift_to == Some(Basis::Quartic) => Some(Basis::Sextic),
        None => None,
    };
    let cfg = ShellFrontierConfig {
        hi,
        lift_to,
        then_to,
        options: ContinuationOptions {
            max_solves: args.budget,
            progress: Some(on_step),
            ..ContinuationOptions::default()
        },
        ..ShellFrontierConfig::new(hi)
    };
    let run = largest_m_sigma_shell(gains, pbox, &cfg)?;
    bar.finish_and_clear();
    let f = &run.report;
    if let (Some(path), Some(c)) = (&args.map.shard.out, &run.certificate) {
        let file = CertificateFile {
            certificates: vec![(**c).clone()],
        };
        super::io::write_atomic(path, file.to_json().as_bytes())?;
    }
    if args.json {
        let v = serde_json::json!({
            "parameter": "m_sigma",
            "method": "shell",
            "validity": "nonlinear",
            "box": {"mu": pbox.mu(), "m_v": pbox.m_v(), "m_omega": pbox.m_omega()},
            "frontier": f,
            "written": run.certificate.is_some() && args.map.shard.out.is_some(),
        });
        println!("{v}");
    } else {
        println!(
            "shell certificate V = z(e)ᵀPz(e) on the true dynamics (nonlinear), box v_ref ∈ [{}, {}], |ω_ref| ≤ {}, M_σ up to {hi}:",
            pbox.mu(),
            pbox.m_v(),
            pbox.m_omega()
        );
        match &f.proven {
            Some(b) => {
                println!(
                    "  proven (branch and bound) up to M_σ = {:.6}: basis {}, α = {:.4e}, γ_b = {:.4e}",
                    b.m_sigma,
                    b.basis.name(),
                    b.alpha,
                    b.gamma_b
                );
                match (b.radius, b.component_bounds) {
                    (Some(r), Some(c)) => println!(
                        "  bound on {{V ≤ 1}} ∩ R: ‖e‖ ≤ {r:.4e}, |e_i| ≤ [{:.4e}, {:.4e}, {:.4e}]",
                        c[0], c[1], c[2]
                    ),
                    _ => println!(
                        "  no certificate written: {}",
                        b.export_note.as_deref().unwrap_or("export failed")
                    ),
                }
            }
            None => println!("  no M_σ proven: {}", f.reason),
        }
        match f.status {
            ShellFrontierStatus::Reached => println!("  reached the upper end M_σ = {hi}"),
            ShellFrontierStatus::Stalled | ShellFrontierStatus::SolverFailure => {
                let at = f
                    .failed_at
                    .map(|m| format!("; first failing step: M_σ = {m:.6}"))
                    .unwrap_or_default();
                println!(
                    "  none found beyond M_σ = {:.6} (not a proof that none exists){at}: {}",
                    f.proven.as_ref().map_or(0.0, |b| b.m_sigma),
                    f.reason
                );
            }
            ShellFrontierStatus::NoSeed | ShellFrontierStatus::SeedNotProven => {}
        }
        if let Some(m0) = f.seed_m_sigma {
            let stages: Vec<String> = f
                .stages
                .iter()
                .map(|s| {
                    if s.solver_failure {
                        format!(
                            "{} from {:.5}: solver failure after {:.1} s",
                            s.basis.name(),
                            s.from_m_sigma,
                            s.time_s
                        )
                    } else {
                        format!(
                            "{} {:.5} → {:.5} ({} SDPs, {:.1} s)",
                            s.basis.name(),
                            s.from_m_sigma,
                            s.reached_m_sigma,
                            s.solves,
                            s.time_s
                        )
                    }
                })
                .collect();
            println!(
                "  walk: E1 seed at M_σ = {m0}{}{}; {} SDP solves, {:.1} s",
                if stages.is_empty() { "" } else { "; " },
                stages.join("; "),
                f.solves,
                f.time_s
            );
        }
        if let (Some(path), Some(_)) = (&args.map.shard.out, &run.certificate) {
            println!(
                "  written to {} (check it: slipcert verify)",
                path.display()
            );
        }
    }
    Ok(if f.proven.is_some() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
