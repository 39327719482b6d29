//! `slipcert frontier`: the largest M_σ with a certificate, by bisection; with `--nonlinear`
//! the largest M_σ with a shell certificate proven on the true dynamics, by continuation
//! ([`slipcert::analysis::frontier::shell`]).

mod args;
pub mod map;

pub use args::{FrontierArgs, FrontierMethod, LiftArg};

use std::process::ExitCode;

use indicatif::{ProgressBar, ProgressStyle};

use slipcert::analysis::frontier::{largest_m_sigma, largest_m_sigma_ellipsoid};
use slipcert::certificate::basis::Basis;
use slipcert::certificate::format::CertificateFile;
use slipcert::certificate::shell::{
    certify_nonlinear, Event, NonlinearPlan, SearchError, StageReport, StepRecord, WalkStatus,
};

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

/// The `--verbose` line of one attempted step.
fn step_line(r: &StepRecord) -> String {
    format!(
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
    )
}

/// The walk's classes as one line (`quadratic 0.03 → 0.06 (12 SDPs, 3.1 s); …`).
fn stages_line(stages: &[StageReport]) -> String {
    stages
        .iter()
        .map(|s| {
            format!(
                "{} {:.5} → {:.5} ({} SDPs, {:.1} s)",
                s.basis.name(),
                s.from_m_sigma,
                s.reached_m_sigma,
                s.solves,
                s.time_s
            )
        })
        .collect::<Vec<_>>()
        .join("; ")
}

/// The plan of `frontier --nonlinear` from its flags; a rule broken is named by its flag.
fn plan_of(args: &FrontierArgs, hi: f64) -> anyhow::Result<NonlinearPlan> {
    let lift_to = args.lift.basis();
    let then_to = match args.then {
        Some(t) => t.basis(),
        None if lift_to == Some(Basis::Quartic) => Some(Basis::Sextic),
        None => None,
    };
    let mut plan = NonlinearPlan::frontier_with(hi, lift_to, then_to).map_err(|e| {
        anyhow::anyhow!(
            "--lift {} --then {}: {e}",
            lift_to.map_or("none", |b| b.name()),
            then_to.map_or("none", |b| b.name())
        )
    })?;
    plan.budget = args.budget;
    if let Some(t) = args.time_limit {
        plan.time_limit = Some(
            std::time::Duration::try_from_secs_f64(t)
                .ok()
                .filter(|d| !d.is_zero())
                .ok_or_else(|| {
                    anyhow::anyhow!("--time-limit {t} violates the rule time limit > 0 seconds")
                })?,
        );
    }
    plan.validate().map_err(|e| match e {
        SearchError::Option {
            name: "budget",
            value,
            rule,
        } => {
            anyhow::anyhow!("--budget {value} violates the rule {rule}")
        }
        e => anyhow::anyhow!("{e}"),
    })?;
    Ok(plan)
}

fn run_nonlinear(
    args: &FrontierArgs,
    gains: &slipcert::model::Gains,
    pbox: &slipcert::model::ParamBox,
    hi: f64,
) -> anyhow::Result<ExitCode> {
    let plan = plan_of(args, hi)?;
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
    let verbose = args.verbose;
    let observer = |e: &Event<'_>| {
        if let Event::Step { record: r, .. } = e {
            if verbose {
                eprintln!("{}", step_line(r));
            }
            bar.set_message(format!(
                "trying M_σ = {:.5} (α = {:.3}, {}{})",
                r.m_sigma,
                r.alpha,
                r.sdp,
                r.verdict.map(|v| format!(", {v}")).unwrap_or_default()
            ));
            bar.inc(1);
        }
    };
    let out = certify_nonlinear(gains, pbox, &plan, observer)?;
    bar.finish_and_clear();
    let f = &out.walk;
    let certificate = match &out.walk_certificate {
        Some(Ok(c)) => Some(c),
        _ => None,
    };
    if let (Some(path), Some(c)) = (&args.map.shard.out, certificate) {
        let file = CertificateFile {
            certificates: vec![(**c).clone()],
        };
        super::io::write_atomic(path, file.to_json().as_bytes())?;
    }
    let proven = f.best.as_ref().map(|b| {
        let claims = certificate.and_then(|c| c.shell_claims());
        serde_json::json!({
            "m_sigma": b.m_sigma(),
            "basis": b.candidate.basis,
            "alpha": b.candidate.alpha,
            "gamma_b": b.candidate.gamma_b,
            "region": b.report.region,
            "radius": claims.map(|s| s.radius),
            "component_bounds": claims.map(|s| s.component_bounds),
            "cells": b.report.cells,
            "margin": b.report.margin,
            "export_note": match &out.walk_certificate {
                Some(Err(why)) => Some(why.to_string()),
                _ => None,
            },
        })
    });
    if args.json {
        let v = serde_json::json!({
            "parameter": "m_sigma",
            "method": "shell",
            "validity": "nonlinear",
            "box": {"mu": pbox.mu(), "m_v": pbox.m_v(), "m_omega": pbox.m_omega()},
            // the answer in the shape of `frontier`'s: the largest M_σ certified (its file
            // passes verify), where the search found none (not a proof), no refutation
            "certified": certificate.and(f.best.as_ref()).map(|b| b.m_sigma()),
            "refuted": null,
            "not_found": f.failed_at,
            "frontier": {
                "hi": hi,
                "status": f.status,
                "seed_m_sigma": f.seed_m_sigma,
                "proven": proven,
                "failed_at": f.failed_at,
                "reason": f.stop.to_string(),
                "stop": f.stop,
                "stages": f.stages,
                "solves": out.solves,
                "time_s": out.time_s,
            },
            "written": certificate.is_some() && args.map.shard.out.is_some(),
        });
        println!("{v}");
    } else {
        println!(
            "shell certificate V = z(e)ᵀPz(e) on the true dynamics (nonlinear), box v_ref ∈ [{}, {}], |ω_ref| ≤ {}, M_σ up to {hi}:",
            pbox.mu(),
            pbox.m_v(),
            pbox.m_omega()
        );
        match &f.best {
            Some(b) => {
                println!(
                    "  proven (branch and bound) up to M_σ = {:.6}: basis {}, α = {:.4e}, γ_b = {:.4e}",
                    b.m_sigma(),
                    b.candidate.basis.name(),
                    b.candidate.alpha,
                    b.candidate.gamma_b
                );
                match (
                    certificate.and_then(|c| c.shell_claims()),
                    &out.walk_certificate,
                ) {
                    (Some(s), _) => println!(
                        "  bound on {{V ≤ 1}} ∩ R: ‖e‖ ≤ {:.4e}, |e_i| ≤ [{:.4e}, {:.4e}, {:.4e}]",
                        s.radius,
                        s.component_bounds[0],
                        s.component_bounds[1],
                        s.component_bounds[2]
                    ),
                    (None, Some(Err(why))) => println!("  no certificate written: {why}"),
                    (None, _) => println!("  no certificate written: export failed"),
                }
            }
            None => println!("  no M_σ proven: {}", f.stop),
        }
        match f.status {
            WalkStatus::Reached => println!("  reached the upper end M_σ = {hi}"),
            WalkStatus::Stalled => {
                let at = f
                    .failed_at
                    .map(|m| format!("; first failing step: M_σ = {m:.6}"))
                    .unwrap_or_default();
                println!(
                    "  none found beyond M_σ = {:.6} (not a proof that none exists){at}: {}",
                    f.best.as_ref().map_or(0.0, |b| b.m_sigma()),
                    f.stop
                );
            }
            WalkStatus::NoSeed | WalkStatus::SeedNotProven => {}
        }
        if let Some(m0) = f.seed_m_sigma {
            let stages = stages_line(&f.stages);
            println!(
                "  walk: E1 seed at M_σ = {m0}{}{stages}; {} SDP solves, {:.1} s",
                if stages.is_empty() { "" } else { "; " },
                out.solves,
                out.time_s
            );
        }
        if let (Some(path), Some(_)) = (&args.map.shard.out, certificate) {
            println!(
                "  written to {} (check it: slipcert verify)",
                path.display()
            );
        }
    }
    Ok(if f.best.is_some() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
