//! `slipcert frontier --map`: the admissibility map — per M_v on a grid the largest M_σ of
//! every certificate kind asked for, monotonicity checked, as a table, CSV, JSON and SVG.

use std::fmt::Write as _;
use std::process::ExitCode;

use anyhow::{bail, Context};

use super::super::certify::ObjectiveArg;
use super::super::io::write_atomic;
use super::super::shard::{write_shard, Header, MergeArgs, SHARD_FORMAT};
use super::args::{FrontierArgs, FrontierMethod};
use slipcert::analysis::map::{
    admissibility_map, assemble, compute_unit, ticks, unit_count, AdmissibilityMap, ColumnResult,
    Kind, KindMethod, MapConfig, MapLayout,
};
use slipcert::analysis::stability::Axis;
use slipcert::certificate::ellipsoid::EllipsoidConfig;
use slipcert::certificate::format::Objective;
use slipcert::embedding::Embedding;
use slipcert::plot::map::{render_map, MapChart, Marker};
use slipcert::plot::Series;

fn objective(a: ObjectiveArg) -> Objective {
    match a {
        ObjectiveArg::Norm => Objective::Norm,
        ObjectiveArg::E1 => Objective::E1,
        ObjectiveArg::E2 => Objective::E2,
        ObjectiveArg::E3 => Objective::E3,
    }
}

fn kind_of(m: FrontierMethod, embedding: Embedding) -> Kind {
    Kind {
        method: match m {
            FrontierMethod::Lemma1 => KindMethod::Lemma1,
            FrontierMethod::Ellipsoid => KindMethod::Ellipsoid,
        },
        embedding,
    }
}

/// The map's configuration from the command line.
pub fn config(a: &FrontierArgs) -> anyhow::Result<MapConfig> {
    let (_, pbox) = a.model.model()?;
    let m = &a.map;
    let mut kinds = vec![kind_of(a.method, a.model.embedding.embedding())];
    for &(method, e) in &m.also {
        let k = kind_of(method, e);
        if !kinds.contains(&k) {
            kinds.push(k);
        }
    }
    if let Some(bound) = m.target {
        let mut embeddings: Vec<Embedding> = Vec::new();
        for k in &kinds {
            if !embeddings.contains(&k.embedding) {
                embeddings.push(k.embedding);
            }
        }
        for embedding in embeddings {
            kinds.push(Kind {
                method: KindMethod::Target {
                    objective: objective(m.target_on),
                    bound,
                },
                embedding,
            });
        }
    }
    if a.model.domain.is_none()
        && kinds
            .iter()
            .any(|k| k.method == KindMethod::Lemma1 && k.embedding == Embedding::E1)
    {
        bail!("frontier --map with Lemma 1 on e1 needs --domain (a radius d or a box d1,d2,d3)");
    }
    let max = a.max.unwrap_or(pbox.m_sigma());
    if !(max.is_finite() && max > 0.0) {
        bail!("--max {max} violates the rule max > 0 and finite");
    }
    let (lo, hi) = m.mv_range.unwrap_or((pbox.mu(), pbox.m_v()));
    if m.nms == 0 {
        bail!("--nms 0 violates the rule nms >= 1");
    }
    let lemma1 = slipcert::certificate::Lemma1Config {
        record_time: false,
        ..a.model.config()?
    };
    let cfg = MapConfig {
        mu: pbox.mu(),
        m_omega: pbox.m_omega(),
        m_v: Axis { lo, hi, n: m.nmv },
        m_sigma: Axis {
            lo: max / m.nms as f64,
            hi: max,
            n: m.nms,
        },
        kinds,
        lemma1,
        ellipsoid: EllipsoidConfig {
            record_time: false,
            factorization: a.model.factorization.factorization(),
            ..EllipsoidConfig::default()
        },
        rel_tol: Some(a.tol),
    };
    cfg.validate()?;
    Ok(cfg)
}

/// `m_v`, then `m_sigma_<kind>` per kind (empty where none).
pub fn csv(map: &AdmissibilityMap) -> String {
    let mut s = String::from("m_v");
    for k in &map.kinds {
        let _ = write!(s, ",m_sigma_{}", k.name);
    }
    s.push('\n');
    for i in 0..map.m_v.n {
        let _ = write!(s, "{}", map.m_v.value(i));
        for k in &map.kinds {
            match k.columns[i].m_sigma {
                Some(x) => {
                    let _ = write!(s, ",{x}");
                }
                None => s.push(','),
            }
        }
        s.push('\n');
    }
    s
}

/// The paper's operating points II–V in the (M_v, M_σ) plane.
const PAPER_POINTS: [(&str, f64, f64); 4] = [
    ("II", 0.1 + 0.3 * std::f64::consts::PI, 0.1),
    ("III", 0.1 + 0.3 * std::f64::consts::PI, 0.5),
    ("IV", 0.1 + 0.3 * std::f64::consts::PI, 1.0),
    ("V (straight 0.3)", 0.3, 0.5),
];

/// The SVG: a curve per kind (E0 dashed: local; E1 solid: nonlinear) and the paper's points.
pub fn svg(map: &AdmissibilityMap) -> anyhow::Result<String> {
    let curves: Vec<Vec<(f64, f64)>> = map
        .kinds
        .iter()
        .map(|k| {
            k.columns
                .iter()
                .filter_map(|c| c.m_sigma.map(|s| (c.m_v, s)))
                .collect()
        })
        .collect();
    let labels: Vec<String> = map
        .kinds
        .iter()
        .map(|k| format!("{} ({})", k.name, k.validity))
        .collect();
    let title = format!(
        "Admissibility map: largest M_sigma per M_v (mu = {}, M_omega = {}, gains {}, {}, {})",
        map.mu, map.m_omega, map.gains[0], map.gains[1], map.gains[2]
    );
    let chart = MapChart {
        title: &title,
        x_label: "M_v (m/s)",
        y_label: "M_sigma",
        cells: None,
        series: map
            .kinds
            .iter()
            .zip(&curves)
            .zip(&labels)
            .enumerate()
            .map(|(i, ((k, pts), label))| Series {
                label,
                points: pts,
                dashed: k.kind.embedding == Embedding::E0,
                color: i,
            })
            .collect(),
        markers: PAPER_POINTS
            .iter()
            .map(|&(label, x, y)| Marker { x, y, label })
            .collect(),
    };
    Ok(render_map(&chart)?)
}

pub fn table(map: &AdmissibilityMap) -> String {
    let mut out = String::new();
    let _ = writeln!(
        out,
        "admissibility map, gains ({}, {}, {}), mu = {}, M_omega = {}: M_v {} values in [{}, {}], M_sigma grid {} values in [{}, {}]{}",
        map.gains[0], map.gains[1], map.gains[2], map.mu, map.m_omega, map.m_v.n, map.m_v.lo,
        map.m_v.hi, map.m_sigma.n, map.m_sigma.lo, map.m_sigma.hi,
        map.rel_tol.map(|t| format!(", refined to {t} x max")).unwrap_or_default()
    );
    let _ = write!(out, "  {:<9}", "m_v");
    for k in &map.kinds {
        let _ = write!(
            out,
            " {:>22} {:>10}",
            format!("{} ({})", k.name, k.validity),
            "delta"
        );
    }
    out.push('\n');
    for i in 0..map.m_v.n {
        let _ = write!(out, "  {:<9.4}", map.m_v.value(i));
        for k in &map.kinds {
            let c = &k.columns[i];
            let _ = write!(
                out,
                " {:>22} {:>10}",
                c.m_sigma
                    .map(|x| format!("{x:.5}"))
                    .unwrap_or_else(|| "none".into()),
                c.delta
                    .map(|x| format!("{x:.5}"))
                    .unwrap_or_else(|| "-".into())
            );
        }
        out.push('\n');
    }
    for k in &map.kinds {
        if k.non_monotone.is_empty() {
            let _ = writeln!(
                out,
                "  {}: monotone on all {} probes (checked: no larger box certified where a smaller failed)",
                k.name, k.probes
            );
        } else {
            let _ = writeln!(
                out,
                "  {}: {} NON-MONOTONE points:",
                k.name,
                k.non_monotone.len()
            );
            for n in &k.non_monotone {
                let _ = writeln!(
                    out,
                    "    certified at M_v = {:.4}, M_sigma = {:.5} although M_v = {:.4}, M_sigma = {:.5} is {:?} ({:?})",
                    n.m_v, n.m_sigma, n.smaller.0, n.smaller.1, n.smaller.2, n.along
                );
            }
        }
    }
    out
}

fn output(
    map: &AdmissibilityMap,
    csv_path: Option<&std::path::Path>,
    svg_path: Option<&std::path::Path>,
    json: bool,
) -> anyhow::Result<ExitCode> {
    if let Some(p) = csv_path {
        write_atomic(p, csv(map).as_bytes())?;
    }
    if let Some(p) = svg_path {
        let doc = svg(map).context("admissibility map SVG")?;
        write_atomic(p, doc.as_bytes())?;
    }
    if json {
        println!("{}", serde_json::to_string(map)?);
    } else {
        print!("{}", table(map));
    }
    let any = map
        .kinds
        .iter()
        .any(|k| k.columns.iter().any(|c| c.m_sigma.is_some()));
    Ok(if any {
        ExitCode::SUCCESS
    } else {
        ExitCode::from(1)
    })
}

/// Runs `frontier --map`: exit 0 when some kind has a certificate somewhere on the map, 1 when
/// none does; with --shard, exit 0 once its units are written.
pub fn run(a: &FrontierArgs) -> anyhow::Result<ExitCode> {
    let (gains, _) = a.model.model()?;
    let cfg = config(a)?;
    let m = &a.map;
    let sharded = m.shard.get(a.json || m.csv.is_some() || m.svg.is_some())?;
    if let Some((shard, path)) = sharded {
        let mine: Vec<usize> = (0..unit_count(&cfg)).filter(|&u| shard.owns(u)).collect();
        let bar = super::super::progress::bar(
            m.quiet,
            mine.len() * (cfg.m_sigma.n + 1),
            "admissibility map",
            "probes",
        );
        let tick = || bar.inc(1);
        use rayon::prelude::*;
        let units = mine
            .par_iter()
            .map(|&u| compute_unit(&gains, &cfg, u, &tick).map(|c| (u, c)))
            .collect::<Result<Vec<_>, _>>()?;
        bar.finish_and_clear();
        let header = Header {
            slipcert_shard: SHARD_FORMAT,
            command: "frontier-map".to_string(),
            shard: [shard.k, shard.n],
            units: unit_count(&cfg),
            layout: serde_json::to_value(cfg.layout(&gains))?,
            settings: serde_json::Value::String(format!("{:?} {:?}", cfg.lemma1, cfg.ellipsoid)),
        };
        write_shard(path, &header, &units)?;
        println!(
            "frontier-map shard {}/{}: {} of {} units written to {}",
            shard.k,
            shard.n,
            units.len(),
            header.units,
            path.display()
        );
        return Ok(ExitCode::SUCCESS);
    }
    let bar = super::super::progress::bar(m.quiet, ticks(&cfg), "admissibility map", "probes");
    let tick = || bar.inc(1);
    let map = admissibility_map(&gains, &cfg, &tick)?;
    bar.finish_and_clear();
    output(&map, m.csv.as_deref(), m.svg.as_deref(), a.json)
}

/// `slipcert merge` of frontier-map shards.
pub fn merge(
    h: &Header,
    units: Vec<(usize, serde_json::Value)>,
    a: &MergeArgs,
) -> anyhow::Result<ExitCode> {
    let layout: MapLayout = serde_json::from_value(h.layout.clone())
        .context("shard header: not a frontier-map layout")?;
    if h.units != layout.kinds.len() * layout.m_v.n {
        bail!(
            "shard header: {} units, the layout has {}",
            h.units,
            layout.kinds.len() * layout.m_v.n
        );
    }
    let mut parsed = Vec::with_capacity(units.len());
    for (u, v) in units {
        let c: ColumnResult = serde_json::from_value(v)
            .with_context(|| format!("unit {u}: not a frontier-map column"))?;
        parsed.push((u, c));
    }
    let map = assemble(&layout, parsed)?;
    output(&map, a.csv.as_deref(), a.svg.as_deref(), a.json)
}
