#!/usr/bin/env bash
# The archipelago experiment of case CN3.6 (acceleration phase, alpha-phi at 6 nodes, n = 100
# per island, 500 generations, the thesis seeds): MOEA/D alone, NSGA-II-tabu alone and a
# MOEA/D + NSGA-II-tabu pair with best/worst, best-kill/fair and random/random migration.
#
#   deploy/local/experiment.sh [--out DIR] [--generations N] [--seeds "S1 S2 .."] [--jobs "NAME .."]
#
# Builds the release binaries (unless ASCENT_BIN_DIR names a directory holding ascent,
# ascent-coordinator and ascent-worker), starts a coordinator and two workers with
# deploy/local/start.sh on their own ports, submits every configuration x seed with
# `ascent submit FILE --seed S --wait --json --out DIR/<config>-<seed>`, stops the processes
# and writes DIR/EXPERIMENT.md (deploy/local/experiment_table.py) and DIR/hypervolume.svg
# (`ascent plot hypervolume`, mean over seeds per configuration). Default DIR:
# experiment-cn36/. Resumable: configurations whose result DIR/<config>-<seed>/result.json is
# stored are skipped, so rerunning the same command completes an interrupted experiment. Job files: examples/jobs/experiments/archipelago-cn36/.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
jobs_dir="$root/examples/jobs/experiments/archipelago-cn36"
out="experiment-cn36"
generations=""
seeds="3176319168 3747925739 1501949093"
configs="moead nsga2-tabu pair-best-worst pair-bestkill-fair pair-random-random"
while [[ $# -gt 0 ]]; do
  case "$1" in
    --out) out="$2"; shift 2 ;;
    --generations) generations="$2"; shift 2 ;;
    --seeds) seeds="$2"; shift 2 ;;
    --jobs) configs="$2"; shift 2 ;;
    -h|--help) sed -n 2,15p "$0"; exit 0 ;;
    *) echo "unknown argument $1 (see --help)" >&2; exit 2 ;;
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

mkdir -p "$out"
out="$(cd "$out" && pwd)"
port="${ASCENT_PORT:-50151}"
export ASCENT_PORT="$port" ASCENT_WORKER_PORTS="${ASCENT_WORKER_PORTS:-50161 50162}"
export ASCENT_STATE="$out/state" ASCENT_BIN="$bin"
"$here/start.sh" start
trap '"$here/start.sh" stop >/dev/null' EXIT
export ASCENT_COORDINATOR="http://127.0.0.1:$port"

extra=()
[[ -n "$generations" ]] && extra=(--generations "$generations")
for c in $configs; do
  for s in $seeds; do
    dir="$out/$c-$s"
    # Resumable: a configuration x seed whose result is already stored is not run again (delete
    # DIR/<config>-<seed>/ to rerun it), so a long experiment can be completed over several runs.
    if [[ -s "$dir/result.json" && -s "$out/$c-$s.json" ]]; then
      echo "$(date -u +%H:%M:%S) $c seed $s: stored result kept ($dir)" >&2
      continue
    fi
    echo "$(date -u +%H:%M:%S) $c seed $s -> $dir" >&2
    "$bin/ascent" submit "$jobs_dir/$c.toml" --seed "$s" "${extra[@]}" --wait --json \
      --out "$dir" >"$out/$c-$s.json"
    # The coordinator's run directory holds events.jsonl (feasibility against generations).
    rd="$(python3 -c 'import json,sys; print(json.load(open(sys.argv[1])).get("run_dir",""))' "$dir/result.json")"
    [[ -n "$rd" && -f "$rd/events.jsonl" ]] && cp "$rd/events.jsonl" "$dir/events.jsonl"
  done
done
python3 "$here/experiment_table.py" "$out" >"$out/EXPERIMENT.md"
echo "wrote $out/EXPERIMENT.md" >&2
# Figure: union hypervolume against generation, mean over the seeds of each configuration
# (reference point [1, 10], the one every job file of the experiment sets).
series=()
for c in $configs; do
  files=""
  for s in $seeds; do
    [[ -f "$out/$c-$s/history.csv" ]] && files+="${files:+,}$out/$c-$s/history.csv"
  done
  [[ -n "$files" ]] && series+=(--series "$c=$files")
done
if [[ ${#series[@]} -gt 0 ]]; then
  "$bin/ascent" plot hypervolume "${series[@]}" --reference-point 1,10 \
    --title "CN3.6 archipelago experiment: union hypervolume" \
    --out "$out/hypervolume.svg" --csv-out "$out/hypervolume-mean.csv"
fi
