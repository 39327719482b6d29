#!/usr/bin/env bash
# Sharded sweeps with slipcert (stability-map, frontier --map): every shard computes a
# deterministic slice of the map (--shard K/N --out FILE, JSON Lines), `slipcert merge`
# combines them into exactly what the unsharded command prints (byte for byte with --json).
#
# GNU parallel, N shards (as many at a time as parallel runs; add -S host1,host2 to PARALLEL_ARGS
# to spread them over machines that share DIR):
#   examples/sharded_sweep.sh parallel N DIR -- stability-map --nv 400 --ns 400 --simulate
#   -> DIR/shard-K-of-N.jsonl (K = 1..N) and DIR/merged.json
#
# Slurm job array, one shard per task (RAYON_NUM_THREADS follows --cpus-per-task):
#   sbatch --array=1-N --cpus-per-task=2 examples/sharded_sweep.sh slurm N DIR -- frontier --map --nmv 40 --nms 40
#   then, when the array has finished (or: sbatch --dependency=afterok:JOBID ...):
#   examples/sharded_sweep.sh merge DIR --json > DIR/merged.json
#
# Merge only (any slipcert merge flags: --json, --csv FILE, --svg FILE):
#   examples/sharded_sweep.sh merge DIR [flags]
#
# SLIPCERT names the binary (default: slipcert on PATH). Exit codes are slipcert's (2: bad
# input, e.g. a missing shard).
#SBATCH --job-name=slipcert-shard
#SBATCH --output=slipcert-shard-%A_%a.log
set -euo pipefail

SLIPCERT=${SLIPCERT:-slipcert}
usage() {
    echo "usage: $0 parallel N DIR -- ARGS... | $0 slurm N DIR -- ARGS... | $0 merge DIR [FLAGS...]" >&2
    exit 2
}
[ $# -ge 2 ] || usage
mode=$1
shift

shard_args() { # N DIR -- ARGS... : checks N and DIR, leaves the sweep's arguments in ARGS
    n=$1
    dir=$2
    shift 2
    [ "${1:-}" = "--" ] || usage
    shift
    [ $# -ge 1 ] || usage
    case "$n" in '' | *[!0-9]* | 0) echo "N = $n is not a positive integer" >&2; exit 2 ;; esac
    mkdir -p "$dir"
    ARGS=("$@")
}

case "$mode" in
parallel)
    [ $# -ge 4 ] || usage
    shard_args "$@"
    command -v parallel > /dev/null || { echo "GNU parallel is not installed" >&2; exit 2; }
    # -q: the sweep's arguments reach slipcert as given; {} is the shard number
    # shellcheck disable=SC2086
    parallel ${PARALLEL_ARGS:-} --halt now,fail=1 -q "$SLIPCERT" "${ARGS[@]}" --quiet \
        --shard "{}/$n" --out "$dir/shard-{}-of-$n.jsonl" ::: $(seq 1 "$n") > /dev/null
    files=()
    for k in $(seq 1 "$n"); do files+=("$dir/shard-$k-of-$n.jsonl"); done
    "$SLIPCERT" merge "${files[@]}" --json > "$dir/merged.json"
    echo "merged $n shards into $dir/merged.json"
    ;;
slurm)
    [ $# -ge 4 ] || usage
    shard_args "$@"
    k=${SLURM_ARRAY_TASK_ID:?not a Slurm array task: submit with sbatch --array=1-$n}
    export RAYON_NUM_THREADS=${SLURM_CPUS_PER_TASK:-${RAYON_NUM_THREADS:-}}
    [ -n "$RAYON_NUM_THREADS" ] || unset RAYON_NUM_THREADS
    exec "$SLIPCERT" "${ARGS[@]}" --quiet --shard "$k/$n" --out "$dir/shard-$k-of-$n.jsonl"
    ;;
merge)
    dir=$1
    shift
    shopt -s nullglob
    files=("$dir"/shard-*-of-*.jsonl)
    [ ${#files[@]} -gt 0 ] || { echo "no shard files in $dir" >&2; exit 2; }
    exec "$SLIPCERT" merge "${files[@]}" "$@"
    ;;
*) usage ;;
esac
