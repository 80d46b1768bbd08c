"""Offline checks of the Kubernetes manifests (no cluster needed).

* Schema: every manifest, as written (base/) and as rendered by kustomize (base and
  overlays/laptop), validated strictly (unknown fields refused) with kubernetes-validate against
  the API schemas of Kubernetes 1.27 (gRPC probes are GA since 1.27) and of the newest version
  the package ships.
* Consistency: selectors match pod labels; the Services, the HPA and the PDB point at objects
  that exist; probes use the health service names the servers register (tonic-health:
  ascent.v1.Coordinator, ascent.v1.Evaluator; checked live in
  clients/python/tests/test_reflection.py) on the container's port; and every command-line flag
  in the manifests is one the binary's `--help` lists (binaries from ASCENT_BIN_DIR, default
  <repo>/target/release).

Rendering uses `kubectl kustomize` or `kustomize build`; without either the rendered-manifest
tests are skipped (the as-written ones still run).
"""

from __future__ import annotations

import copy
import functools
import os
import re
import shutil
import subprocess
from pathlib import Path

import pytest
import yaml
import kubernetes_validate
from kubernetes_validate.utils import latest_version

HERE = Path(__file__).resolve().parent
REPO = HERE.parent.parent
VERSIONS = ["1.27.0", latest_version()]
KUSTOMIZATIONS = ["base", "overlays/laptop"]


def bin_dir() -> Path:
    if os.environ.get("ASCENT_BIN_DIR"):
        return Path(os.environ["ASCENT_BIN_DIR"])
    return Path(os.environ.get("CARGO_TARGET_DIR") or REPO / "target") / "release"


def render(kdir: str) -> list[dict]:
    return copy.deepcopy(_render(kdir))


@functools.lru_cache(maxsize=None)
def _render(kdir: str) -> list[dict]:
    if shutil.which("kubectl"):
        cmd = ["kubectl", "kustomize", str(HERE / kdir)]
    elif shutil.which("kustomize"):
        cmd = ["kustomize", "build", str(HERE / kdir)]
    else:
        pytest.skip("neither kubectl nor kustomize is installed: cannot render kustomizations")
    r = subprocess.run(cmd, capture_output=True, text=True, timeout=120)
    assert r.returncode == 0, r.stderr
    return [d for d in yaml.safe_load_all(r.stdout) if d]


def base_files() -> list[Path]:
    k = yaml.safe_load((HERE / "base" / "kustomization.yaml").read_text())
    return [HERE / "base" / f for f in k["resources"]]


def validate(doc: dict, version: str) -> None:
    try:
        kubernetes_validate.validate(doc, version, strict=True)
    except kubernetes_validate.ValidationError as e:
        name = f"{doc.get('kind')}/{doc.get('metadata', {}).get('name')}"
        raise AssertionError(
            f"{name} (Kubernetes {version}): {e.message} at {list(e.path)}"
        ) from None


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("path", base_files(), ids=lambda p: p.name)
def test_base_file_is_valid(path, version):
    docs = [d for d in yaml.safe_load_all(path.read_text()) if d]
    assert docs
    for d in docs:
        validate(d, version)


@pytest.mark.parametrize("version", VERSIONS)
@pytest.mark.parametrize("kdir", KUSTOMIZATIONS)
def test_rendered_is_valid(kdir, version):
    for d in render(kdir):
        validate(d, version)


def by_kind(docs: list[dict]) -> dict[tuple[str, str], dict]:
    return {(d["kind"], d["metadata"]["name"]): d for d in docs}


def containers(docs: list[dict]):
    for d in docs:
        if d["kind"] in ("Deployment", "StatefulSet"):
            for c in d["spec"]["template"]["spec"]["containers"]:
                yield d, c


def help_text(binary: str) -> str:
    exe = bin_dir() / binary
    assert exe.is_file(), f"{exe} missing: build the binaries or set ASCENT_BIN_DIR"
    return subprocess.run([str(exe), "--help"], capture_output=True, text=True, timeout=30).stdout


def help_flags(binary: str) -> set[str]:
    return set(re.findall(r"--[a-z][a-z0-9-]*", help_text(binary)))


@pytest.mark.parametrize("kdir", KUSTOMIZATIONS)
def test_objects_are_consistent(kdir):
    docs = render(kdir)
    objs = by_kind(docs)
    coord = objs[("StatefulSet", "ascent-coordinator")]
    worker = objs[("Deployment", "ascent-worker")]
    for wl in (coord, worker):
        sel = wl["spec"]["selector"]["matchLabels"]
        labels = wl["spec"]["template"]["metadata"]["labels"]
        assert sel.items() <= labels.items()
    # Services select the coordinator pods; the StatefulSet's governing service is headless.
    for name in ("ascent-coordinator", "ascent-coordinator-headless"):
        svc = objs[("Service", name)]
        assert (
            svc["spec"]["selector"].items()
            <= coord["spec"]["template"]["metadata"]["labels"].items()
        )
    assert objs[("Service", coord["spec"]["serviceName"])]["spec"]["clusterIP"] == "None"
    # The PVC template is mounted.
    vct = {v["metadata"]["name"] for v in coord["spec"]["volumeClaimTemplates"]}
    mounts = {m["name"] for m in coord["spec"]["template"]["spec"]["containers"][0]["volumeMounts"]}
    assert mounts == vct | {"tokens"}
    # HPA and PDB target the workers.
    hpa = objs[("HorizontalPodAutoscaler", "ascent-worker")]
    assert hpa["spec"]["scaleTargetRef"] == {
        "apiVersion": "apps/v1",
        "kind": "Deployment",
        "name": "ascent-worker",
    }
    assert 1 <= hpa["spec"]["minReplicas"] <= hpa["spec"]["maxReplicas"]
    pdb = objs[("PodDisruptionBudget", "ascent-worker")]
    assert pdb["spec"]["selector"]["matchLabels"] == worker["spec"]["selector"]["matchLabels"]
    # The workers register with the coordinator Service on its port.
    (wc,) = worker["spec"]["template"]["spec"]["containers"]
    args = dict(a.split("=", 1) for a in wc["args"])
    port = objs[("Service", "ascent-coordinator")]["spec"]["ports"][0]["port"]
    assert args["--coordinator"] == f"http://ascent-coordinator:{port}"
    # They advertise their pod IP, taken from the downward API.
    env = {e["name"]: e for e in wc["env"]}
    assert args["--advertise"] == f"http://$(POD_IP):{wc['ports'][0]['containerPort']}"
    assert env["POD_IP"]["valueFrom"]["fieldRef"]["fieldPath"] == "status.podIP"
    assert env["WORKER_THREADS"]["valueFrom"]["resourceFieldRef"]["resource"] == "limits.cpu"
    # Probes: gRPC health of the served service, on the container port.
    health = {"coordinator": "ascent.v1.Coordinator", "worker": "ascent.v1.Evaluator"}
    for _, c in containers(docs):
        cport = c["ports"][0]["containerPort"]
        for probe in ("readinessProbe", "livenessProbe"):
            assert c[probe]["grpc"] == {"port": cport, "service": health[c["name"]]}, (
                c["name"],
                probe,
            )
        assert c["securityContext"]["allowPrivilegeEscalation"] is False
        assert c["securityContext"]["readOnlyRootFilesystem"] is True
        assert "limits" in c["resources"] and "memory" in c["resources"]["limits"]
    # Tokens: the Secret holds both; the coordinator mounts both, a worker only its own, and
    # each is read through the *_FILE variable the binary documents (never a value in env or
    # args).
    secret = objs[("Secret", "ascent-tokens")]
    assert set(secret["stringData"]) == {"client-token", "worker-token"}
    want = {
        "coordinator": {
            "ASCENT_CLIENT_TOKEN_FILE": "client-token",
            "ASCENT_WORKER_TOKEN_FILE": "worker-token",
        },
        "worker": {"ASCENT_WORKER_TOKEN_FILE": "worker-token"},
    }
    for wl, c in containers(docs):
        pod = wl["spec"]["template"]["spec"]
        (vol,) = [v for v in pod["volumes"] if "secret" in v]
        assert vol["secret"]["secretName"] == "ascent-tokens"
        keys = {i["key"]: i["path"] for i in vol["secret"]["items"]}
        assert set(keys) == set(want[c["name"]].values()), (c["name"], keys)
        (mount,) = [m for m in c["volumeMounts"] if m["name"] == vol["name"]]
        assert mount["readOnly"] is True
        env = {e["name"]: e for e in c["env"]}
        helptext = help_text(Path(c["command"][0]).name)
        for var, key in want[c["name"]].items():
            assert env[var]["value"] == f"{mount['mountPath']}/{keys[key]}", var
            assert f"[env: {var}=" in helptext, f"{c['name']} does not read {var}"
        # The files are readable by the pod's group only (fsGroup), not by others.
        assert vol["secret"]["defaultMode"] & 0o007 == 0
        assert pod["securityContext"]["fsGroup"] == pod["securityContext"]["runAsGroup"]
        assert not any(n.endswith("_TOKEN") for n in env), env
        assert not any("token" in a and "token-file" not in a for a in c["args"]), c["args"]


@pytest.mark.parametrize("kdir", KUSTOMIZATIONS)
def test_flags_exist_in_the_binaries(kdir):
    for _, c in containers(render(kdir)):
        binary = Path(c["command"][0]).name
        known = help_flags(binary)
        for a in c["args"]:
            flag = a.split("=", 1)[0]
            assert flag in known, f"{binary} has no flag {flag} (--help lists {sorted(known)})"


def test_laptop_overlay():
    docs = render("overlays/laptop")
    objs = by_kind(docs)
    assert objs[("Deployment", "ascent-worker")]["spec"]["replicas"] == 1
    assert objs[("StatefulSet", "ascent-coordinator")]["spec"]["replicas"] == 1
    assert objs[("HorizontalPodAutoscaler", "ascent-worker")]["spec"]["minReplicas"] == 1
    vct = objs[("StatefulSet", "ascent-coordinator")]["spec"]["volumeClaimTemplates"][0]
    assert vct["spec"]["resources"]["requests"]["storage"] == "1Gi"
    for d in docs:
        if d["kind"] != "Namespace":
            assert d["metadata"]["namespace"] == "ascent", d["metadata"]["name"]
    for _, c in containers(docs):
        assert c["image"] == "ascent:dev"
