//! Sharded sweeps: `--shard K/N --out FILE` computes a deterministic slice of a map's units
//! (unit `u` belongs to shard `u mod N + 1`) and writes it as JSON Lines; `slipcert merge
//! FILE…` combines the shards into exactly what the unsharded command prints (byte for byte
//! with `--json`).
//!
//! A shard file: line 1 the header `{"slipcert_shard": 1, "command": …, "shard": [K, N],
//! "units": U, "layout": …, "settings": …}`, then one line `{"u": u, "data": …}` per unit of
//! the shard, by increasing `u`. `merge` refuses files of different commands, layouts,
//! settings or N, a shard given twice, and a missing shard or unit, naming the file.

use std::path::{Path, PathBuf};

use anyhow::{bail, Context};
use clap::Args;
use serde::{Deserialize, Serialize};

use super::io::write_atomic;

/// The shard file format version.
pub const SHARD_FORMAT: u32 = 1;

/// Largest N of `--shard K/N`.
pub const MAX_SHARDS: usize = 100_000;

/// `K/N`, 1 ≤ K ≤ N.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Shard {
    /// 1-based index.
    pub k: usize,
    /// Number of shards.
    pub n: usize,
}

impl Shard {
    /// Whether unit `u` belongs to this shard.
    pub fn owns(&self, u: usize) -> bool {
        u % self.n + 1 == self.k
    }
}

/// Parses `K/N`.
pub fn parse_shard(s: &str) -> Result<Shard, String> {
    let bad = || format!("{s:?} is not K/N with 1 <= K <= N <= {MAX_SHARDS}");
    let (k, n) = s.split_once('/').ok_or_else(bad)?;
    let k: usize = k.trim().parse().map_err(|_| bad())?;
    let n: usize = n.trim().parse().map_err(|_| bad())?;
    if k == 0 || k > n || n > MAX_SHARDS {
        return Err(bad());
    }
    Ok(Shard { k, n })
}

/// The header line of a shard file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Header {
    /// [`SHARD_FORMAT`].
    pub slipcert_shard: u32,
    /// `stability-map` or `frontier-map`.
    pub command: String,
    /// `[K, N]`.
    pub shard: [usize; 2],
    /// Units of the whole map.
    pub units: usize,
    /// What the map is laid out on (what `merge` needs).
    pub layout: serde_json::Value,
    /// The remaining settings (compared, not used, by `merge`).
    pub settings: serde_json::Value,
}

#[derive(Serialize, Deserialize)]
struct Line<T> {
    u: usize,
    data: T,
}

/// Writes a shard file: the header, then `(u, unit)` lines.
pub fn write_shard<T: Serialize>(
    path: &Path,
    header: &Header,
    units: &[(usize, T)],
) -> anyhow::Result<()> {
    let mut text = serde_json::to_string(header)?;
    text.push('\n');
    for (u, data) in units {
        text.push_str(&serde_json::to_string(&Line { u: *u, data })?);
        text.push('\n');
    }
    write_atomic(path, text.as_bytes())
}

/// `--shard` and `--out` of a sweep command.
#[derive(Debug, Clone, Args)]
pub struct ShardArgs {
    /// Compute only shard K of N (units u with u mod N = K − 1) and write it to --out as
    /// JSON Lines; combine the shards with `slipcert merge`.
    #[arg(long, value_parser = parse_shard)]
    pub shard: Option<Shard>,
    /// The shard file (with --shard); for `frontier --nonlinear`, the last proven certificate.
    #[arg(long, value_name = "FILE")]
    pub out: Option<PathBuf>,
}

impl ShardArgs {
    /// The shard and its file, or `None` for an unsharded run; refuses one without the other
    /// and the unsharded outputs next to --shard.
    pub fn get(&self, other_outputs: bool) -> anyhow::Result<Option<(Shard, &Path)>> {
        match (self.shard, &self.out) {
            (None, None) => Ok(None),
            (Some(_), None) => bail!("--shard needs --out FILE"),
            (None, Some(_)) => bail!("--out needs --shard K/N"),
            (Some(_), Some(_)) if other_outputs => {
                bail!("--shard writes only --out: --json, --csv and --svg belong to slipcert merge")
            }
            (Some(s), Some(p)) => Ok(Some((s, p.as_path()))),
        }
    }
}

/// Arguments of `slipcert merge`.
#[derive(Debug, Clone, Args)]
pub struct MergeArgs {
    /// The shard files (all N of one sharded run, any order).
    #[arg(required = true, value_name = "FILE")]
    pub files: Vec<PathBuf>,
    /// Print one JSON object (byte for byte the unsharded --json).
    #[arg(long)]
    pub json: bool,
    /// Write the CSV of the merged map.
    #[arg(long, value_name = "FILE")]
    pub csv: Option<PathBuf>,
    /// Write the SVG of the merged map.
    #[arg(long, value_name = "FILE")]
    pub svg: Option<PathBuf>,
}

/// Reads the shard files: the common header and every unit's JSON, checked (module docs).
pub fn read_all(files: &[PathBuf]) -> anyhow::Result<(Header, Vec<(usize, serde_json::Value)>)> {
    let mut first: Option<Header> = None;
    let mut seen_shards: Vec<Option<PathBuf>> = Vec::new();
    let mut units: Vec<(usize, serde_json::Value)> = Vec::new();
    let mut owner: Vec<Option<usize>> = Vec::new();
    for (fi, path) in files.iter().enumerate() {
        let text = std::fs::read_to_string(path)
            .with_context(|| format!("cannot read {}", path.display()))?;
        let mut lines = text.lines();
        let head = lines
            .next()
            .with_context(|| format!("{}: empty, not a shard file", path.display()))?;
        let h: Header = serde_json::from_str(head)
            .with_context(|| format!("{}: line 1 is not a shard header", path.display()))?;
        if h.slipcert_shard != SHARD_FORMAT {
            bail!(
                "{}: shard format {} (this slipcert reads {SHARD_FORMAT})",
                path.display(),
                h.slipcert_shard
            );
        }
        let [k, n] = h.shard;
        if k == 0 || k > n || n > MAX_SHARDS || h.units > 100_000_000 {
            bail!(
                "{}: shard {k}/{n} violates the rule 1 <= K <= N <= {MAX_SHARDS}",
                path.display()
            );
        }
        match &first {
            None => {
                seen_shards = vec![None; n];
                owner = vec![None; h.units];
                first = Some(h.clone());
            }
            Some(f) => {
                if (f.command.as_str(), f.shard[1], f.units) != (h.command.as_str(), n, h.units)
                    || f.layout != h.layout
                    || f.settings != h.settings
                {
                    bail!(
                        "{}: not a shard of the same run as {} (command, N, layout or settings differ)",
                        path.display(),
                        files[0].display()
                    );
                }
            }
        }
        if let Some(prev) = &seen_shards[k - 1] {
            bail!(
                "{}: shard {k}/{n} was already given by {}",
                path.display(),
                prev.display()
            );
        }
        seen_shards[k - 1] = Some(path.clone());
        let shard = Shard { k, n };
        for (li, line) in lines.enumerate() {
            if line.trim().is_empty() {
                continue;
            }
            let l: Line<serde_json::Value> = serde_json::from_str(line)
                .with_context(|| format!("{} line {}: not a unit line", path.display(), li + 2))?;
            if l.u >= owner.len() || !shard.owns(l.u) {
                bail!(
                    "{} line {}: unit {} does not belong to shard {k}/{n}",
                    path.display(),
                    li + 2,
                    l.u
                );
            }
            if owner[l.u].is_some() {
                bail!(
                    "{} line {}: unit {} appears twice",
                    path.display(),
                    li + 2,
                    l.u
                );
            }
            owner[l.u] = Some(fi);
            units.push((l.u, l.data));
        }
    }
    let h = first.context("no shard files")?;
    if let Some(k) = seen_shards.iter().position(Option::is_none) {
        bail!("shard {}/{} is missing", k + 1, h.shard[1]);
    }
    if let Some(u) = owner.iter().position(Option::is_none) {
        bail!(
            "unit {u} is missing (shard {}/{} is incomplete)",
            u % h.shard[1] + 1,
            h.shard[1]
        );
    }
    Ok((h, units))
}
