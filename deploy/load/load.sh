#!/usr/bin/env bash
# Load benchmarks of issue 7 ("Faults" item 6). Starts its own coordinator and two workers on
# loopback (ports ASCENT_LOAD_PORT, default 50371, and the two next ones), runs
#   (a) fairness: 20 small ZDT1 jobs submitted at once, 2 workers (per-job completion time,
#       generations/s, longest progress gap, coordinator peak RSS);
#   (b) watchers: 1,000 GetJob/WatchJob clients against a running evaluation job
#       (evaluations/s without, with and after the clients, and the ratio);
# prints the figures, and stops the processes it started (by pid). No pass/fail on timing.
#
#   deploy/load/load.sh [fairness|watchers|all]     (default all)
#
# Environment: ASCENT_BIN (binaries; default $CARGO_TARGET_DIR/release or target/release; built
# if missing), ASCENT_LOAD_PORT, ASCENT_LOAD_CLIENTS (default 1000), ASCENT_LOAD_WINDOW_S
# (default 20), ASCENT_LOAD_POLL_S (GetJob interval per poller, default 1),
# ASCENT_LOAD_PROBLEMS (watched job's problem(s), default "ascent zdt1"),
# ASCENT_LOAD_CONNECTIONS (0 = one connection per client, default "0 1": also all clients
# multiplexed over one HTTP/2 connection), ASCENT_WORKER_THREADS (default 1).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
bin="${ASCENT_BIN:-${CARGO_TARGET_DIR:-$root/target}/release}"
port="${ASCENT_LOAD_PORT:-50371}"
clients="${ASCENT_LOAD_CLIENTS:-1000}"
window="${ASCENT_LOAD_WINDOW_S:-20}"
poll="${ASCENT_LOAD_POLL_S:-1}"
problems="${ASCENT_LOAD_PROBLEMS:-ascent zdt1}"
connections="${ASCENT_LOAD_CONNECTIONS:-0 1}"
threads="${ASCENT_WORKER_THREADS:-1}"
what="${1:-all}"
state="$(mktemp -d -t ascent-load.XXXXXX)"
pids=()

cleanup() {
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  sleep 0.5
  for p in "${pids[@]}"; do kill -KILL "$p" 2>/dev/null || true; done
  rm -rf "$state"
}
trap cleanup EXIT

if [[ ! -x "$bin/ascent-coordinator" || ! -x "$bin/ascent-worker" || ! -x "$bin/ascent-load" ]]; then
  echo "building release binaries into $bin ..." >&2
  (cd "$root" && cargo build --release -p ascent-coordinator -p ascent-worker \
    -p ascent-e2e --bin ascent-coordinator --bin ascent-worker --bin ascent-load)
fi

wait_port() { # port
  for _ in $(seq 1 200); do
    if (exec 3<>"/dev/tcp/127.0.0.1/$1") 2>/dev/null; then return 0; fi
    sleep 0.1
  done
  echo "nothing listens on 127.0.0.1:$1" >&2
  return 1
}

# The file-descriptor limit must cover 1,000 client connections here and 1,000 in the
# coordinator.
ulimit -n "$(ulimit -Hn)" 2>/dev/null || true

start_cluster() { # tag
  local dir="$state/$1"
  mkdir -p "$dir/runs"
  "$bin/ascent-coordinator" --listen "127.0.0.1:$port" --run-dir "$dir/runs" \
    >"$dir/coordinator.log" 2>&1 &
  coord_pid=$!
  pids+=("$coord_pid")
  wait_port "$port"
  for i in 1 2; do
    "$bin/ascent-worker" --listen "127.0.0.1:$((port + i))" --coordinator "http://127.0.0.1:$port" \
      --threads "$threads" >"$dir/worker-$i.log" 2>&1 &
    pids+=("$!")
    wait_port "$((port + i))"
  done
  sleep 1 # registration
}

stop_cluster() {
  for p in "${pids[@]}"; do kill -TERM "$p" 2>/dev/null || true; done
  for p in "${pids[@]}"; do wait "$p" 2>/dev/null || true; done
  pids=()
}

echo "# Ascent load benchmarks ($(date -u +%FT%TZ), $(nproc) cores, load average $(cut -d' ' -f1-3 /proc/loadavg))"
echo "# binaries: $bin; worker threads: $threads"
if [[ "$what" == all || "$what" == fairness ]]; then
  echo
  echo "## (a) 20 jobs at once, 2 workers"
  start_cluster fairness
  "$bin/ascent-load" fairness --coordinator "http://127.0.0.1:$port" --jobs 20 --pid "$coord_pid" ||
    echo "fairness scenario failed (exit $?)"
  stop_cluster
fi
if [[ "$what" == all || "$what" == watchers ]]; then
  for prob in $problems; do
    for conns in $connections; do
      echo
      echo "## (b) $clients GetJob/WatchJob clients, watched job: $prob, connections: $conns (0 = one per client)"
      start_cluster "watch-$prob-$conns"
      "$bin/ascent-load" watchers --coordinator "http://127.0.0.1:$port" --clients "$clients" \
        --poll-interval-s "$poll" --window-s "$window" --connections "$conns" --problem "$prob" \
        --pid "$coord_pid" || echo "watchers scenario failed (exit $?)"
      stop_cluster
    done
  done
fi
