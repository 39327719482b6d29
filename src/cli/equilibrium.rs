//! `slipcert equilibrium`: every equilibrium on a straight reference with constant slip, its
//! eigenvalues and kind, what the simulator does near it, and (`--critical`) the stability
//! boundary along σ or v_ref.

use std::fmt::Write as _;
use std::process::ExitCode;

use anyhow::bail;
use clap::Args;
use serde_json::json;

use slipcert::analysis::equilibrium::{straight_line, straight_line_all, Equilibrium};
use slipcert::analysis::stability::critical::{Eigenvalue, Parameter};
use slipcert::analysis::stability::{
    confirm, critical, simulate_near, Behaviour, BehaviourConfig, CriticalSearch,
    SimulatedBehaviour,
};
use slipcert::model::Gains;

/// The controller gains (defaults: the paper's).
#[derive(Debug, Clone, Args)]
pub struct GainArgs {
    /// Controller gain k1 (> 0).
    #[arg(long, default_value_t = 1.0, allow_negative_numbers = true)]
    pub k1: f64,
    /// Controller gain k2 (> 0).
    #[arg(long, default_value_t = 22.0, allow_negative_numbers = true)]
    pub k2: f64,
    /// Controller gain k3 (> 0).
    #[arg(long, default_value_t = 0.8, allow_negative_numbers = true)]
    pub k3: f64,
}

impl GainArgs {
    /// Validated gains.
    pub fn gains(&self) -> anyhow::Result<Gains> {
        Ok(Gains::new(self.k1, self.k2, self.k3)?)
    }
}

/// Settings of the confirming simulations.
#[derive(Debug, Clone, Args)]
pub struct SimArgs {
    /// Length (s) of each confirming simulation.
    #[arg(long, default_value_t = 800.0, allow_negative_numbers = true)]
    pub t_end: f64,
    /// Length (s) of the window at its end that is read.
    #[arg(long, default_value_t = 100.0, allow_negative_numbers = true)]
    pub window: f64,
    /// Sampling step (s) in that window.
    #[arg(long, default_value_t = 1e-3, allow_negative_numbers = true)]
    pub step: f64,
}

impl SimArgs {
    /// The simulation settings (validated).
    pub fn config(&self) -> anyhow::Result<BehaviourConfig> {
        let c = BehaviourConfig {
            t_end: self.t_end,
            window: self.window,
            step: self.step,
            ..BehaviourConfig::default()
        };
        c.validate()?;
        Ok(c)
    }
}

/// `--critical`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, clap::ValueEnum)]
pub enum CriticalArg {
    /// σ varies (needs --vref).
    Sigma,
    /// v_ref varies (needs --sigma).
    Vref,
}

/// Arguments of `slipcert equilibrium`.
#[derive(Debug, Clone, Args)]
pub struct EquilibriumArgs {
    /// Reference speed v_ref (> 0) of the straight line.
    #[arg(long, allow_negative_numbers = true)]
    pub vref: Option<f64>,
    /// Constant lateral slip σ.
    #[arg(long, allow_negative_numbers = true)]
    pub sigma: Option<f64>,
    /// Controller gains.
    #[command(flatten)]
    pub gains: GainArgs,
    /// Instead: the stability boundary along σ (at --vref) or v_ref (at --sigma), bisected on
    /// the largest real part, confirmed by simulation on either side.
    #[arg(long, value_enum)]
    pub critical: Option<CriticalArg>,
    /// Scanned interval LO,HI of --critical [default: σ 0,5; v_ref 0.01,5].
    #[arg(long, value_parser = parse_range, allow_negative_numbers = true)]
    pub range: Option<(f64, f64)>,
    /// Scan cells of --critical (sign changes closer than one cell can be missed).
    #[arg(long, default_value_t = 500)]
    pub scan: usize,
    /// Relative offset of the two confirming simulations from the critical value.
    #[arg(long, default_value_t = 0.02, allow_negative_numbers = true)]
    pub offset: f64,
    /// Confirming simulations.
    #[command(flatten)]
    pub sim: SimArgs,
    /// Do not simulate.
    #[arg(long)]
    pub no_simulate: bool,
    /// Print one JSON object.
    #[arg(long)]
    pub json: bool,
}

/// Parses `LO,HI`.
pub fn parse_range(s: &str) -> Result<(f64, f64), String> {
    let parts: Vec<&str> = s.split(',').collect();
    let bad = || format!("{s:?} is not LO,HI (two numbers, LO < HI)");
    if parts.len() != 2 {
        return Err(bad());
    }
    let lo: f64 = parts[0].trim().parse().map_err(|_| bad())?;
    let hi: f64 = parts[1].trim().parse().map_err(|_| bad())?;
    if !(lo.is_finite() && hi.is_finite() && lo < hi) {
        return Err(bad());
    }
    Ok((lo, hi))
}

/// `x` to six significant digits.
pub fn sig6(x: f64) -> String {
    if x == 0.0 || !x.is_finite() {
        return format!("{x}");
    }
    let mag = x.abs().log10().floor() as i32;
    if !(-4..6).contains(&mag) {
        return format!("{x:.5e}");
    }
    let decimals = (5 - mag).max(0) as usize;
    format!("{x:.decimals$}")
}

fn complex_text(z: &Eigenvalue) -> String {
    if z.0.im.abs() > 1e-12 {
        format!("{:+.4}{:+.4}i", z.0.re, z.0.im)
    } else {
        format!("{:+.4}", z.0.re)
    }
}

fn equilibrium_json(q: &Equilibrium) -> serde_json::Value {
    json!({
        "e": [q.e[0], q.e[1], q.e[2]],
        "eigenvalues": q.eigenvalues.map(Eigenvalue),
        "stable": q.stability.is_stable(),
        "kind": q.stability,
        "forward": q.forward(),
        "residual": q.residual,
    })
}

/// One line on what the simulation did.
pub fn behaviour_text(s: &SimulatedBehaviour) -> String {
    let rate = s
        .growth_rate
        .map(|r| format!(", measured growth rate {r:+.3e}/s"))
        .unwrap_or_default();
    match &s.behaviour {
        Behaviour::Settles { distance } => format!("settles (|e - e*| = {distance:.1e} late)"),
        Behaviour::Approaches { distance } => {
            format!("still approaching e* (|e - e*| = {distance:.2e}{rate})")
        }
        Behaviour::Departs { distance } => {
            format!("still departing from e* (|e - e*| = {distance:.2e}{rate})")
        }
        Behaviour::LimitCycle { period, min, max } => format!(
            "limit cycle, period {period:.4} s, e1 in [{:+.4e}, {:+.4e}], e2 in [{:+.4e}, {:+.4e}], e3 in [{:+.4e}, {:+.4e}]",
            min[0], max[0], min[1], max[1], min[2], max[2]
        ),
        Behaviour::SpinsAway { t, e3 } => {
            format!("spins away (e3 = {e3:.3} rad at t = {t:.1} s, beyond 4 pi)")
        }
        Behaviour::Diverges { reason } => format!("diverges: {reason}"),
        Behaviour::Undecided { t, steps } => format!(
            "undecided: the run spent its {steps} integrator steps by t = {t:.3e} s (stiff at this speed); the linear analysis above stands unconfirmed"
        ),
        other => other.name().to_string(),
    }
}

/// Exit 0 (an analysis always answers), or with `--critical` 0 when a boundary lies in the
/// range and 1 when none does.
pub fn run(a: &EquilibriumArgs) -> anyhow::Result<ExitCode> {
    let gains = a.gains.gains()?;
    let sim = a.sim.config()?;
    if let Some(c) = a.critical {
        return run_critical(a, &gains, c, &sim);
    }
    let (Some(v), Some(s)) = (a.vref, a.sigma) else {
        bail!("equilibrium needs --vref and --sigma (or --critical sigma --vref V, --critical vref --sigma S)");
    };
    let all = straight_line_all(&gains, v, s)?;
    let simulated = if a.no_simulate {
        None
    } else {
        Some(simulate_near(&gains, &straight_line(&gains, v, s)?, &sim)?)
    };
    if a.json {
        let v = json!({
            "v_ref": v,
            "sigma": s,
            "gains": [gains.k1(), gains.k2(), gains.k3()],
            "equilibria": all.iter().map(equilibrium_json).collect::<Vec<_>>(),
            "simulation": simulated,
        });
        println!("{v}");
        return Ok(ExitCode::SUCCESS);
    }
    let mut out = String::new();
    let _ = writeln!(
        out,
        "straight line v_ref = {v}, sigma = {s}, gains ({}, {}, {}): {} equilibria with e3 in (-pi, pi]",
        gains.k1(),
        gains.k2(),
        gains.k3(),
        all.len()
    );
    for q in &all {
        let ev = q
            .eigenvalues
            .map(Eigenvalue)
            .iter()
            .map(complex_text)
            .collect::<Vec<_>>()
            .join(", ");
        let _ = writeln!(
            out,
            "  {:<8} e* = [{:+.6e}, {:+.6e}, {:+.6e}]  eigenvalues {ev}: {}",
            if q.forward() { "forward" } else { "backward" },
            q.e[0],
            q.e[1],
            q.e[2],
            q.stability.name()
        );
    }
    if let Some(b) = &simulated {
        let _ = writeln!(
            out,
            "simulation from e* + {:.0e} (forward, {} s at tol {:.0e}, last {} s read): {}",
            b.config.perturbation,
            b.config.t_end,
            b.config.tol,
            b.config.window,
            behaviour_text(b)
        );
    }
    print!("{out}");
    Ok(ExitCode::SUCCESS)
}

fn run_critical(
    a: &EquilibriumArgs,
    gains: &Gains,
    c: CriticalArg,
    sim: &BehaviourConfig,
) -> anyhow::Result<ExitCode> {
    let (parameter, fixed) = match c {
        CriticalArg::Sigma => match a.vref {
            Some(v) => (Parameter::Sigma, v),
            None => bail!("--critical sigma needs --vref"),
        },
        CriticalArg::Vref => match a.sigma {
            Some(s) => (Parameter::VRef, s),
            None => bail!("--critical vref needs --sigma"),
        },
    };
    let mut search = CriticalSearch::new(parameter, fixed);
    if let Some((lo, hi)) = a.range {
        search.lo = lo;
        search.hi = hi;
    }
    search.scan = a.scan;
    let rep = critical(gains, &search)?;
    let confirmation = match (&rep.critical, a.no_simulate) {
        (Some(x), false) => Some(confirm(gains, &search, x, a.offset, sim)?),
        _ => None,
    };
    let (name, other) = match parameter {
        Parameter::Sigma => ("sigma", format!("v_ref = {fixed}")),
        Parameter::VRef => ("v_ref", format!("sigma = {fixed}")),
    };
    if a.json {
        let v = json!({
            "parameter": rep.parameter,
            "fixed": rep.fixed,
            "gains": [gains.k1(), gains.k2(), gains.k3()],
            "range": rep.range,
            "scan": rep.scan,
            "stable_at_lo": rep.stable_at_lo,
            "critical": rep.critical,
            "crossings": rep.crossings,
            "confirmation": confirmation,
        });
        println!("{v}");
    } else {
        let mut out = String::new();
        match &rep.critical {
            Some(x) => {
                let kind = if x.hopf {
                    format!(
                        "Hopf point: eigenvalues ±{}i cross, period {} s",
                        sig6(x.frequency.unwrap_or(f64::NAN)),
                        sig6(x.period.unwrap_or(f64::NAN))
                    )
                } else {
                    "a real eigenvalue crosses 0".to_string()
                };
                let _ = writeln!(
                    out,
                    "critical {name} at {other}: {} ({kind}); stable below, unstable above",
                    sig6(x.value)
                );
            }
            None => {
                let _ = writeln!(
                    out,
                    "no loss of stability for {name} in [{}, {}] at {other} ({} there)",
                    rep.range[0],
                    rep.range[1],
                    if rep.stable_at_lo {
                        "stable at the lower end"
                    } else {
                        "unstable at the lower end"
                    }
                );
            }
        }
        for x in rep
            .crossings
            .iter()
            .filter(|x| Some(*x) != rep.critical.as_ref())
        {
            let _ = writeln!(
                out,
                "  also a crossing at {name} = {} ({:?})",
                sig6(x.value),
                x.direction
            );
        }
        if let Some(k) = &confirmation {
            for (side, s) in [("below", &k.below), ("above", &k.above)] {
                let _ = writeln!(
                    out,
                    "  simulated {side} at {name} = {} ({}): {}",
                    sig6(s.value),
                    if s.stable {
                        "linearly stable"
                    } else {
                        "linearly unstable"
                    },
                    behaviour_text(&s.simulated)
                );
            }
            let _ = writeln!(
                out,
                "  {}",
                if k.confirmed {
                    "the simulation confirms the boundary"
                } else {
                    "the simulation does NOT confirm the boundary (try a larger --offset or a longer --t-end)"
                }
            );
        }
        print!("{out}");
    }
    Ok(if rep.critical.is_some() {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}
