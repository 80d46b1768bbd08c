#!/usr/bin/env bash
# Generates the Python gRPC stubs of package ascent.v1 from proto/ into
# clients/python/ascent_client/_generated/. The stubs are committed, so that
# `pip install clients/python` needs no code generation (clients/python/README.md, "Stubs");
# run this after every change of proto/ and commit the result.
#
#   clients/python/gen.sh           regenerates the stubs in place
#   clients/python/gen.sh --check   regenerates into a temporary directory and fails (exit 1,
#                                   naming the files) when the committed stubs differ
#
# Python: $PYTHON, else <repo>/.venv/bin/python, else python3. Needs grpcio-tools at the
# version pinned in requirements.txt (the generated code names it; another version gives other
# bytes, and --check says so). Deterministic: the same proto and grpcio-tools give the same files.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
check=0
case "${1:-}" in
  --check) check=1 ;;
  "") ;;
  *) echo "usage: $0 [--check]" >&2; exit 2 ;;
esac
py="${PYTHON:-}"
if [[ -z "$py" ]]; then
  if [[ -x "$root/.venv/bin/python" ]]; then py="$root/.venv/bin/python"; else py=python3; fi
fi
proto_root="$root/proto/proto"
out="$here/ascent_client/_generated"
mapfile -t protos < <(cd "$proto_root" && find . -name '*.proto' | sed 's|^\./||' | LC_ALL=C sort)
if [[ ${#protos[@]} -eq 0 ]]; then
  echo "gen.sh: no .proto files under $proto_root" >&2
  exit 1
fi
want_tools="$(sed -nE 's/^grpcio-tools==([^[:space:]#]+).*/\1/p' "$here/requirements.txt")"
have_tools="$("$py" -c 'from importlib.metadata import version; print(version("grpcio-tools"))' 2>/dev/null || true)"
if [[ -z "$have_tools" ]]; then
  echo "gen.sh: $py has no grpcio-tools; run .ci/extras (or pip install -r clients/python/requirements.txt)" >&2
  exit 1
fi
if [[ -n "$want_tools" && "$have_tools" != "$want_tools" ]]; then
  echo "gen.sh: $py has grpcio-tools $have_tools, requirements.txt pins $want_tools; the stubs are made with the pinned one" >&2
  exit 1
fi

tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
gen="$tmp/_generated"
mkdir -p "$gen"
(cd "$proto_root" && "$py" -m grpc_tools.protoc -I . \
  --python_out="$gen" --pyi_out="$gen" --grpc_python_out="$gen" "${protos[@]}")
# Make every generated directory a regular package, and the generated imports relative
# (protoc writes `from ascent.v1 import ascent_pb2`, which would need the directory on sys.path).
find "$gen" -type d -exec touch {}/__init__.py \;
find "$gen" -name '*_pb2_grpc.py' -exec sed -i -E 's/^from ascent\.v1 import /from . import /' {} +

if [[ $check -eq 1 ]]; then
  # Compare every file (the old gen.sh's stamp .proto.sha256 and __pycache__ are not stubs).
  if diff -r -q -x __pycache__ -x .proto.sha256 "$gen" "$out" >"$tmp/diff" 2>&1; then
    echo "gen.sh --check: the committed stubs match ${#protos[@]} proto file(s) (grpcio-tools $have_tools)" >&2
    exit 0
  fi
  sed -e "s|$gen|<generated>|g" -e "s|$root/||g" "$tmp/diff" >&2
  echo "gen.sh --check: the committed stubs in ${out#"$root"/} are stale against proto/; run clients/python/gen.sh and commit the result" >&2
  exit 1
fi

rm -rf "$out"
cp -r "$gen" "$out"
echo "gen.sh: generated $(find "$out" -name '*_pb2*.py' | wc -l) modules from ${#protos[@]} proto file(s) into ${out#"$root"/}" >&2
