//! `slipcert frontier`: the largest M_σ with a certificate, by bisection.

use std::process::ExitCode;

use clap::Args;

use super::certify::ModelArgs;
use slipcert::analysis::frontier::{largest_m_sigma, largest_m_sigma_ellipsoid};

/// Arguments of `slipcert frontier`.
#[derive(Debug, Clone, Args)]
pub struct FrontierArgs {
    /// Gains and box (its M_σ is the upper end of the search unless --max is given).
    #[command(flatten)]
    pub model: ModelArgs,
    /// Upper end of the M_σ search interval [default: the box's M_σ].
    #[arg(long, allow_negative_numbers = true, value_parser = super::args::parse_positive)]
    pub max: Option<f64>,
    /// Which certificate must exist: Lemma 1 (existence is decided: infeasibility is a
    /// proof) or the invariant ellipsoid (a failed search is not a proof).
    #[arg(long, value_enum, default_value_t = FrontierMethod::Lemma1)]
    pub method: FrontierMethod,
    /// Relative width of the final bracket.
    #[arg(long, default_value_t = 1e-3, allow_negative_numbers = true, value_parser = super::args::parse_positive)]
    pub tol: f64,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
    /// The admissibility map (--map and its flags).
    #[command(flatten)]
    pub map: super::frontier_map::MapArgs,
}

/// `--method` of `frontier`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum FrontierMethod {
    /// Lemma 1 (common quadratic Lyapunov function).
    Lemma1,
    /// Invariant ellipsoid.
    Ellipsoid,
}

/// Exit 0 when some M_σ ≥ 0 has a certificate, 1 when not even M_σ = 0 has one.
pub fn run(args: &FrontierArgs) -> anyhow::Result<ExitCode> {
    if args.map.map {
        return super::frontier_map::run(args);
    }
    let (gains, pbox) = args.model.model()?;
    let hi = args.max.unwrap_or(pbox.m_sigma());
    if !(hi.is_finite() && hi > 0.0) {
        anyhow::bail!("--max {hi} violates the rule max > 0 and finite");
    }
    super::args::model_value("--max", hi)?;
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
