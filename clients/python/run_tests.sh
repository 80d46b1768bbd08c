#!/usr/bin/env bash
# Runs, with the venv's Python (.ci/extras makes it):
#   clients/python/tests   the client end to end against a real coordinator and two workers,
#                          server reflection without stubs, the committed stubs against proto/
#                          (gen.sh --check), `pip install clients/python` into a fresh venv, and
#                          the pygmo bridge against real workers (pygmo's NSGA-II on ZDT1)
#   deploy/k8s             Kubernetes manifests (schemas, cross-references, flags)
#   deploy/systemd         systemd units (systemd-analyze verify/security, flags)
# Binaries: $ASCENT_BIN_DIR if set; otherwise `cargo build --release -p ascent-coordinator -p
# ascent-worker` (a no-op when up to date) into ${CARGO_TARGET_DIR:-target}/release.
# Exit status: pytest's (non-zero on any failure); the last line is pytest's summary.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
py="${PYTHON:-$root/.venv/bin/python}"
if [[ ! -x "$py" ]]; then
  echo "run_tests.sh: $py not found; run .ci/extras first (creates .venv)" >&2
  exit 1
fi
if [[ -z "${ASCENT_BIN_DIR:-}" ]]; then
  (cd "$root" && cargo build --release --quiet -p ascent-coordinator -p ascent-worker)
  export ASCENT_BIN_DIR="${CARGO_TARGET_DIR:-$root/target}/release"
fi
cd "$root"
exec "$py" -m pytest -q -p no:cacheprovider clients/python/tests deploy/k8s deploy/systemd "$@"
