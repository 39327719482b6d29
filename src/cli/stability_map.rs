//! `slipcert stability-map`: the forward equilibrium's stability over a (v_ref, σ) grid, the
//! boundary (Hopf) curve, the paper's operating points, and optionally what the simulator does
//! at every unstable grid point.

use std::fmt::Write as _;
use std::path::PathBuf;
use std::process::ExitCode;

use anyhow::Context;
use clap::Args;

use super::equilibrium::{behaviour_text, parse_range, sig6, GainArgs, SimArgs};
use super::io::write_atomic;
use super::shard::{write_shard, Header, MergeArgs, ShardArgs, SHARD_FORMAT};
use slipcert::analysis::equilibrium::Stability;
use slipcert::analysis::stability::critical::Direction;
use slipcert::analysis::stability::map::{assemble, compute_unit, unit_count, MapUnit};
use slipcert::analysis::stability::{stability_map, Axis, Behaviour, MapConfig, StabilityMap};
use slipcert::model::Gains;
use slipcert::plot::map::{render_map, Cells, MapChart, Marker};
use slipcert::plot::Series;

/// Arguments of `slipcert stability-map`.
#[derive(Debug, Clone, Args)]
pub struct StabilityMapArgs {
    /// The v_ref axis LO,HI (LO > 0).
    #[arg(long, value_parser = parse_range, default_value = "0.05,1.2")]
    pub vref: (f64, f64),
    /// The σ axis LO,HI.
    #[arg(long, value_parser = parse_range, default_value = "0,1.2", allow_negative_numbers = true)]
    pub sigma: (f64, f64),
    /// Grid points along v_ref.
    #[arg(long, default_value_t = 100)]
    pub nv: usize,
    /// Grid points along σ.
    #[arg(long, default_value_t = 100)]
    pub ns: usize,
    /// Controller gains.
    #[command(flatten)]
    pub gains: GainArgs,
    /// Simulate every unstable grid point (limit cycle or spin-away; a few ms each).
    #[arg(long)]
    pub simulate: bool,
    /// Confirming simulations (operating points, and grid points with --simulate).
    #[command(flatten)]
    pub sim: SimArgs,
    /// Write every grid point as CSV to this file.
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
    /// Write the map as SVG to this file.
    #[arg(long, value_name = "FILE")]
    pub svg: Option<PathBuf>,
    /// Print one JSON object (the whole map) instead of the summary.
    #[arg(long)]
    pub json: bool,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// Sharding (--shard K/N --out FILE).
    #[command(flatten)]
    pub shard: ShardArgs,
}

/// The CSV of every grid point: `v_ref,sigma,e1,e2,e3,max_re,kind,stable,simulated,period`
/// (the last two empty where not simulated / not a cycle).
pub fn csv(map: &StabilityMap) -> String {
    let mut s = String::from("v_ref,sigma,e1,e2,e3,max_re,kind,stable,simulated,period\n");
    for p in &map.points {
        let kind = serde_json::to_value(p.kind)
            .ok()
            .and_then(|v| v.as_str().map(str::to_string))
            .unwrap_or_default();
        let (sim, period) = match p.simulated.as_ref().map(|b| &b.behaviour) {
            Some(b) => (
                behaviour_key(b).to_string(),
                match b {
                    Behaviour::LimitCycle { period, .. } => period.to_string(),
                    _ => String::new(),
                },
            ),
            None => (String::new(), String::new()),
        };
        let _ = writeln!(
            s,
            "{},{},{},{},{},{},{kind},{},{sim},{period}",
            p.v_ref, p.sigma, p.e[0], p.e[1], p.e[2], p.max_re, p.stable
        );
    }
    s
}

fn behaviour_key(b: &Behaviour) -> &'static str {
    match b {
        Behaviour::Settles { .. } => "settles",
        Behaviour::Approaches { .. } => "approaches",
        Behaviour::LimitCycle { .. } => "limit_cycle",
        Behaviour::Departs { .. } => "departs",
        Behaviour::SpinsAway { .. } => "spins_away",
        Behaviour::Diverges { .. } => "diverges",
        Behaviour::Undecided { .. } => "undecided",
        _ => "unknown",
    }
}

const CLASSES: [(&str, (u8, u8, u8)); 8] = [
    ("stable node", (170, 215, 170)),
    ("stable focus", (205, 235, 205)),
    ("unstable focus", (245, 205, 195)),
    ("saddle / unstable node", (225, 190, 230)),
    ("marginal", (220, 220, 220)),
    ("simulated: limit cycle", (250, 215, 140)),
    ("simulated: spins away", (225, 120, 110)),
    ("simulated: departs, diverges", (200, 160, 160)),
];

fn class(p: &slipcert::analysis::stability::MapPoint) -> usize {
    match p.simulated.as_ref().map(|b| &b.behaviour) {
        Some(Behaviour::LimitCycle { .. }) => return 5,
        Some(Behaviour::SpinsAway { .. }) => return 6,
        Some(Behaviour::Departs { .. } | Behaviour::Diverges { .. }) => return 7,
        _ => {}
    }
    match p.kind {
        Stability::StableNode => 0,
        Stability::StableFocus => 1,
        Stability::UnstableFocus => 2,
        Stability::UnstableNode | Stability::Saddle => 3,
        Stability::Marginal => 4,
    }
}

/// The SVG: cells by kind (by simulated behaviour where simulated), the first loss of stability
/// along σ per v_ref (the Hopf curve), the paper's operating points.
pub fn svg(map: &StabilityMap) -> anyhow::Result<String> {
    let xs = map.v_ref.values();
    let ys = map.sigma.values();
    let class: Vec<usize> = map.points.iter().map(class).collect();
    let mut curve: Vec<(f64, f64)> = Vec::new();
    for b in map
        .boundary
        .iter()
        .filter(|b| b.direction == Direction::LosesStability)
    {
        if curve.last().map(|c| c.0) != Some(b.v_ref) {
            curve.push((b.v_ref, b.sigma));
        }
    }
    let hopf = map.boundary.iter().all(|b| b.hopf);
    let label = if hopf {
        "Hopf curve (first loss of stability)"
    } else {
        "stability boundary (first loss)"
    };
    let title = format!(
        "Stability of the straight-line equilibrium, gains ({}, {}, {})",
        map.gains[0], map.gains[1], map.gains[2]
    );
    let chart = MapChart {
        title: &title,
        x_label: "v_ref (m/s)",
        y_label: "sigma",
        cells: Some(Cells {
            xs: &xs,
            ys: &ys,
            class: &class,
            classes: &CLASSES,
        }),
        series: vec![Series {
            label,
            points: &curve,
            dashed: false,
            color: 3,
        }],
        markers: map
            .operating_points
            .iter()
            .map(|o| Marker {
                x: o.v_ref,
                y: o.sigma,
                label: &o.name,
            })
            .collect(),
    };
    Ok(render_map(&chart)?)
}

pub fn summary(map: &StabilityMap) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "stability map, gains ({}, {}, {}): v_ref in [{}, {}] ({} points) x sigma in [{}, {}] ({} points)",
        map.gains[0], map.gains[1], map.gains[2], map.v_ref.lo, map.v_ref.hi, map.v_ref.n,
        map.sigma.lo, map.sigma.hi, map.sigma.n
    );
    let mut counts = [0usize; CLASSES.len()];
    for p in &map.points {
        counts[class(p)] += 1;
    }
    let parts: Vec<String> = CLASSES
        .iter()
        .zip(counts)
        .filter(|(_, n)| *n > 0)
        .map(|((name, _), n)| format!("{name} {n}"))
        .collect();
    let _ = writeln!(out, "  {}", parts.join(", "));
    let first: Vec<_> = map
        .boundary
        .iter()
        .filter(|b| b.direction == Direction::LosesStability)
        .collect();
    let _ = writeln!(
        out,
        "  boundary: {} crossings ({} Hopf); first loss of stability along sigma:",
        map.boundary.len(),
        map.boundary.iter().filter(|b| b.hopf).count()
    );
    let step = (first.len() / 10).max(1);
    for b in first.iter().step_by(step) {
        let _ = writeln!(
            out,
            "    v_ref = {:<8} sigma_c = {}{}",
            sig6(b.v_ref),
            sig6(b.sigma),
            b.frequency
                .map(|w| format!(
                    "  (Hopf, period {} s)",
                    sig6(2.0 * std::f64::consts::PI / w)
                ))
                .unwrap_or_default()
        );
    }
    let _ = writeln!(out, "  the paper's operating points:");
    for o in &map.operating_points {
        let _ = writeln!(
            out,
            "    {:<4} v_ref = {}, sigma = {}: {} (max Re {:+.4}; critical sigma at this v_ref {}); simulated: {}",
            o.name,
            o.v_ref,
            o.sigma,
            o.kind.name(),
            o.max_re,
            o.critical_sigma.map(sig6).unwrap_or_else(|| "none in [0, 5]".into()),
            behaviour_text(&o.simulated)
        );
    }
    out
}

/// The layout part of a shard header: gains and the map's settings.
#[derive(serde::Serialize, serde::Deserialize)]
struct Layout {
    gains: [f64; 3],
    config: MapConfig,
}

fn output(
    map: &StabilityMap,
    csv_path: Option<&std::path::Path>,
    svg_path: Option<&std::path::Path>,
    json: bool,
) -> anyhow::Result<ExitCode> {
    if let Some(p) = csv_path {
        write_atomic(p, csv(map).as_bytes())?;
    }
    if let Some(p) = svg_path {
        let doc = svg(map).context("stability map SVG")?;
        write_atomic(p, doc.as_bytes())?;
    }
    if json {
        println!("{}", serde_json::to_string(map)?);
    } else {
        print!("{}", summary(map));
    }
    Ok(ExitCode::SUCCESS)
}

/// Exit 0: the map was computed (its content is the answer); with --shard, its units written.
pub fn run(a: &StabilityMapArgs) -> anyhow::Result<ExitCode> {
    let gains = a.gains.gains()?;
    let cfg = MapConfig {
        v_ref: Axis {
            lo: a.vref.0,
            hi: a.vref.1,
            n: a.nv,
        },
        sigma: Axis {
            lo: a.sigma.0,
            hi: a.sigma.1,
            n: a.ns,
        },
        simulate: a.simulate,
        behaviour: a.sim.config()?,
    };
    cfg.validate()?;
    let sharded = a.shard.get(a.json || a.csv.is_some() || a.svg.is_some())?;
    if let Some((shard, path)) = sharded {
        let mine: Vec<usize> = (0..unit_count(&cfg)).filter(|&u| shard.owns(u)).collect();
        let bar = super::progress::bar(a.quiet, mine.len(), "stability map", "units");
        use rayon::prelude::*;
        let units = mine
            .par_iter()
            .map(|&u| {
                let r = compute_unit(&gains, &cfg, u).map(|x| (u, x));
                bar.inc(1);
                r
            })
            .collect::<Result<Vec<_>, _>>()?;
        bar.finish_and_clear();
        let header = Header {
            slipcert_shard: SHARD_FORMAT,
            command: "stability-map".to_string(),
            shard: [shard.k, shard.n],
            units: unit_count(&cfg),
            layout: serde_json::to_value(Layout {
                gains: [gains.k1(), gains.k2(), gains.k3()],
                config: cfg,
            })?,
            settings: serde_json::Value::Null,
        };
        write_shard(path, &header, &units)?;
        println!(
            "stability-map shard {}/{}: {} of {} units written to {}",
            shard.k,
            shard.n,
            units.len(),
            header.units,
            path.display()
        );
        return Ok(ExitCode::SUCCESS);
    }
    let bar = super::progress::bar(a.quiet, unit_count(&cfg), "stability map", "units");
    let tick = || bar.inc(1);
    let map = stability_map(&gains, &cfg, &tick)?;
    bar.finish_and_clear();
    output(&map, a.csv.as_deref(), a.svg.as_deref(), a.json)
}

/// `slipcert merge` of stability-map shards.
pub fn merge(
    h: &Header,
    units: Vec<(usize, serde_json::Value)>,
    a: &MergeArgs,
) -> anyhow::Result<ExitCode> {
    let layout: Layout = serde_json::from_value(h.layout.clone())
        .context("shard header: not a stability-map layout")?;
    let gains = Gains::new(layout.gains[0], layout.gains[1], layout.gains[2])?;
    layout.config.validate()?;
    if h.units != unit_count(&layout.config) {
        anyhow::bail!(
            "shard header: {} units, the layout has {}",
            h.units,
            unit_count(&layout.config)
        );
    }
    let mut parsed = Vec::with_capacity(units.len());
    for (u, v) in units {
        let unit: MapUnit = serde_json::from_value(v)
            .with_context(|| format!("unit {u}: not a stability-map unit"))?;
        let index = match &unit {
            MapUnit::Column { index, .. } => *index,
            MapUnit::OperatingPoints { .. } => layout.config.v_ref.n,
        };
        if index != u {
            anyhow::bail!("unit {u}: its data is unit {index}");
        }
        parsed.push(unit);
    }
    let map = assemble(&gains, &layout.config, parsed)?;
    output(&map, a.csv.as_deref(), a.svg.as_deref(), a.json)
}
