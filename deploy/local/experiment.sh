#!/usr/bin/env bash
# The archipelago experiment of case CN3.6, a thin wrapper around `ascent experiment` with
# examples/experiments/archipelago-cn36.toml (MOEA/D alone, NSGA-II-tabu alone, and the
# MOEA/D + NSGA-II-tabu pair under best/worst, best-kill/fair and random/random migration,
# the thesis's seeds, at equal evaluations):
#
#   deploy/local/experiment.sh [--out DIR] [any `ascent experiment` option]
#
# e.g. `--dry-run`, `--budget 400 --seeds 3176319168` (a quick check), `--coordinator URL`.
# Builds the release binaries (unless ASCENT_BIN_DIR names a directory holding ascent,
# ascent-coordinator and ascent-worker); without --coordinator, `ascent experiment` starts a
# local coordinator and two workers itself and stops them. Default DIR: experiment-cn36/.
# Resumable: stored runs with the same spec hash are not run again. Writes DIR/EXPERIMENT.md,
# DIR/hypervolume.svg (and .png, and hypervolume-bands.csv) and DIR/runs/ (docs/experiments.md).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
out="experiment-cn36"
args=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --out) out="$2"; shift 2 ;;
    -h|--help) sed -n 2,14p "$0"; exit 0 ;;
    *) args+=("$1"); shift ;;
  esac
done
if [[ -n "${ASCENT_BIN_DIR:-}" ]]; then
  bin="$ASCENT_BIN_DIR"
else
  target="${CARGO_TARGET_DIR:-$root/target}"
  (cd "$root" && cargo build --release -p ascent-coordinator -p ascent-worker -p ascent-cli)
  bin="$target/release"
fi
for b in ascent ascent-coordinator ascent-worker; do
  [[ -x "$bin/$b" ]] || { echo "missing $bin/$b" >&2; exit 1; }
done
exec "$bin/ascent" experiment "$root/examples/experiments/archipelago-cn36.toml" --out "$out" "${args[@]}"
