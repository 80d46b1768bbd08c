"""Packaging (issue #29): the committed gRPC stubs are current, and ``pip install
clients/python`` works in a fresh virtual environment with no other step: the package imports
from site-packages, talks to a real coordinator and worker, and pulls in neither pygmo, numpy
nor matplotlib (the ``pygmo`` and ``plot`` extras)."""

from __future__ import annotations

import json
import os
import subprocess
import sys

from conftest import CLIENT_DIR


def test_committed_stubs_match_the_proto():
    """``gen.sh --check`` regenerates the stubs from proto/ with the pinned grpcio-tools into a
    temporary directory and compares every file with ascent_client/_generated."""
    r = subprocess.run(
        ["bash", str(CLIENT_DIR / "gen.sh"), "--check"],
        env={**os.environ, "PYTHON": sys.executable},
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 0, r.stdout + r.stderr
    assert "match" in r.stderr, r.stderr


# Run by the fresh venv's Python from a directory without the sources (argv[1]: coordinator).
FRESH_SCRIPT = r"""
import importlib.metadata as md
import importlib.util
import json
import sys

import ascent_client
from ascent_client import AscentClient, front, pb, pb_grpc

out = {"file": ascent_client.__file__, "stub": pb_grpc.EvaluatorStub.__name__}
with AscentClient(sys.argv[1]) as c:
    c.wait_ready(10)
    out["workers"] = len(c.wait_for_workers(1, timeout_s=20))
    job = {
        "name": "fresh-venv",
        "seed": 7,
        "problem": {"benchmark": {"name": "zdt1", "dim": 30}},
        "archipelago": {"islands": [{"algorithm": "nsga2", "population": 8}]},
        "stop": {"generations": 2},
    }
    res = c.wait(c.submit(job), timeout_s=60)
    out["state"] = res.state == pb.JOB_STATE_SUCCEEDED
    out["evaluations"] = res.evaluations
    out["front"] = len(front(res))
meta = md.metadata("ascent-client")
out["extras"] = sorted(meta.get_all("Provides-Extra") or [])
out["requires"] = sorted(meta.get_all("Requires-Dist") or [])
out["absent"] = [m for m in ("pygmo", "numpy", "matplotlib") if importlib.util.find_spec(m) is None]
try:
    import ascent_client.pygmo_bridge  # noqa: F401
    out["bridge"] = "imported"
except ImportError as e:
    out["bridge"] = str(e)
print(json.dumps(out))
"""


def test_pip_install_into_a_fresh_venv(tmp_path, cluster):
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True, timeout=120)
    py = str(venv / "bin" / "python")
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    env["PIP_DISABLE_PIP_VERSION_CHECK"] = "1"
    r = subprocess.run(
        [py, "-m", "pip", "install", "--quiet", str(CLIENT_DIR)],
        env=env,
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert r.returncode == 0, f"pip install failed:\n{r.stdout}\n{r.stderr}"
    r = subprocess.run(
        [py, "-c", FRESH_SCRIPT, cluster.coordinator.url],
        cwd=tmp_path,
        env=env,
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 0, r.stdout + r.stderr
    out = json.loads(r.stdout.strip().splitlines()[-1])
    # Imported from the venv, not from the source tree.
    assert out["file"].startswith(str(venv)), out["file"]
    assert "site-packages" in out["file"]
    assert out["stub"] == "EvaluatorStub"
    # A real job: ZDT1, NSGA-II population 8, 2 generations = 8 x (2 + 1) evaluations.
    assert out["workers"] >= 1
    assert out["state"] is True
    assert out["evaluations"] == 24
    assert out["front"] >= 1
    # pygmo and plotting are optional extras, not installed by the plain install.
    assert out["extras"] == ["plot", "pygmo", "test"]
    assert any(r.startswith("pygmo") and 'extra == "pygmo"' in r for r in out["requires"])
    assert any(r.startswith("matplotlib") and 'extra == "plot"' in r for r in out["requires"])
    assert out["absent"] == ["pygmo", "numpy", "matplotlib"]
    assert "pip install 'ascent-client[pygmo]'" in out["bridge"], out["bridge"]
