//! `slipcert merge`: the shard files of one sharded sweep ([`super::shard`]) assembled into
//! exactly the unsharded command's output, by the command that wrote them.

use std::process::ExitCode;

use anyhow::bail;

use super::shard::{read_all, MergeArgs};

/// `slipcert merge`: exit codes as the unsharded command.
pub fn run(a: &MergeArgs) -> anyhow::Result<ExitCode> {
    let (h, units) = read_all(&a.files)?;
    match h.command.as_str() {
        "stability-map" => super::stability_map::merge(&h, units, a),
        "frontier-map" => super::frontier::map::merge(&h, units, a),
        other => bail!("{}: unknown shard command {other:?}", a.files[0].display()),
    }
}
