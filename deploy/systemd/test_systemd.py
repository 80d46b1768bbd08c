"""Checks of the systemd units with systemd's own tools (no running systemd needed):
`systemd-analyze verify` (unknown keys, bad values, ExecStart executable; any warning fails the
test) and `systemd-analyze security --offline=yes` (exposure score, 0 = fully hardened, 10 =
unprotected; these units score about 1.4, and we require at most 2.0 so that a removed
hardening option is noticed). ExecStart's /usr/local/bin is pointed at the built binaries
(ASCENT_BIN_DIR, default <repo>/target/release) so that verify can check them."""

from __future__ import annotations

import os
import re
import shutil
import signal
import subprocess
from pathlib import Path

import pytest

HERE = Path(__file__).resolve().parent
REPO = HERE.parent.parent
UNITS = {
    "ascent-coordinator.service": "ascent-coordinator.service",
    "ascent-worker@.service": "ascent-worker@50061.service",
}

pytestmark = pytest.mark.skipif(
    shutil.which("systemd-analyze") is None, reason="systemd-analyze is not installed"
)


def bin_dir() -> Path:
    if os.environ.get("ASCENT_BIN_DIR"):
        return Path(os.environ["ASCENT_BIN_DIR"])
    return Path(os.environ.get("CARGO_TARGET_DIR") or REPO / "target") / "release"


@pytest.fixture(scope="module")
def unit_dir(tmp_path_factory):
    d = tmp_path_factory.mktemp("units")
    for src, dst in UNITS.items():
        text = (HERE / src).read_text().replace("/usr/local/bin/", f"{bin_dir()}/")
        (d / dst).write_text(text)
    return d


@pytest.mark.parametrize("unit", sorted(UNITS.values()))
def test_verify_is_clean(unit_dir, unit):
    exe = bin_dir() / unit.split("@")[0].removesuffix(".service")
    assert exe.is_file(), f"{exe} missing: build the binaries or set ASCENT_BIN_DIR"
    r = subprocess.run(
        ["systemd-analyze", "verify", str(unit_dir / unit)],
        capture_output=True,
        text=True,
        timeout=60,
    )
    out = (r.stdout + r.stderr).strip()
    assert r.returncode == 0 and out == "", out


@pytest.mark.parametrize("unit", sorted(UNITS.values()))
def test_security_exposure_is_low(unit_dir, unit):
    r = subprocess.run(
        ["systemd-analyze", "security", "--offline=yes", "--no-pager", str(unit_dir / unit)],
        capture_output=True,
        text=True,
        timeout=60,
    )
    m = re.search(r"Overall exposure level for \S+: ([0-9.]+)", r.stdout + r.stderr)
    assert m, r.stdout + r.stderr
    assert float(m.group(1)) <= 2.0, r.stdout


TOKENS = {
    "ascent-coordinator.service": {
        "client-token": "ASCENT_CLIENT_TOKEN_FILE",
        "worker-token": "ASCENT_WORKER_TOKEN_FILE",
    },
    "ascent-worker@.service": {"worker-token": "ASCENT_WORKER_TOKEN_FILE"},
}


def test_tokens_are_handed_over_as_credentials():
    """Every token the binary takes (`--help` shows `--*-token-file [env: ASCENT_*_TOKEN_FILE=]`)
    is a LoadCredential= of the unit, passed as the matching *_FILE variable pointing into the
    credentials directory (%d = $CREDENTIALS_DIRECTORY); no token value is in the unit, nor a
    flag that would take one."""
    for src, creds in TOKENS.items():
        exe = bin_dir() / src.split("@")[0].removesuffix(".service")
        helptext = subprocess.run(
            [str(exe), "--help"], capture_output=True, text=True, timeout=30
        ).stdout
        text = (HERE / src).read_text()
        loaded = dict(re.findall(r"^LoadCredential=([a-z-]+):(\S+)$", text, re.M))
        assert set(loaded) == set(creds), (src, loaded)
        envs = dict(re.findall(r"^Environment=(ASCENT_[A-Z_]+)=(.*)$", text, re.M))
        for cred, var in creds.items():
            assert loaded[cred].startswith("/etc/ascent/"), loaded[cred]
            assert envs.get(var) == f"%d/{cred}", (src, var, envs.get(var))
            assert f"[env: {var}=" in helptext, f"{exe.name} does not read {var}"
            flag = "--" + var.removeprefix("ASCENT_").removesuffix("_FILE").lower().replace("_", "-")
            assert f"{flag}-file <PATH>" in helptext, f"{exe.name}: no {flag}-file"
        # Token values never appear in the unit: no ASCENT_*_TOKEN= value, no token flag.
        assert not any(v.endswith("_TOKEN") for v in envs), envs
        assert not re.search(r"--[a-z-]*token(?!-file)", text), src
        # The coordinator's worker-token and each worker's are the same file.
    assert loaded["worker-token"] == "/etc/ascent/worker-token"


def test_flags_and_environment_exist_in_the_binaries():
    """Every flag in ExecStart is one `--help` lists, and every Environment= variable marked as
    read by the binary is one its `--help` names as `[env: NAME=]`."""
    own = {
        "ASCENT_COORDINATOR_ARGS",
        "ASCENT_WORKER_ARGS",
        "ASCENT_WORKER_HOST",
        "ASCENT_ADVERTISE_HOST",
    }  # expanded by systemd in ExecStart, not read by the binary
    for src in UNITS:
        exe = bin_dir() / src.split("@")[0].removesuffix(".service")
        helptext = subprocess.run(
            [str(exe), "--help"], capture_output=True, text=True, timeout=30
        ).stdout
        text = (HERE / src).read_text()
        (exec_start,) = re.findall(r"^ExecStart=(.*)$", text, re.M)
        for flag in re.findall(r"(?<!\S)--[a-z][a-z0-9-]*", exec_start):
            assert re.search(rf"^\s+{flag} ", helptext, re.M), f"{src}: no flag {flag}"
        for name in re.findall(r"^Environment=(ASCENT_[A-Z_]+)=", text, re.M):
            if name not in own:
                assert f"[env: {name}=" in helptext, f"{src}: {exe.name} does not read {name}"
            else:
                assert f"${name}" in exec_start or f"${{{name}}}" in exec_start, name


def _expand_syscall_group(group: str) -> set[str]:
    out = subprocess.run(
        ["systemd-analyze", "syscall-filter", group], capture_output=True, text=True, timeout=30
    ).stdout
    names: set[str] = set()
    for line in out.splitlines()[1:]:
        t = line.strip()
        if t.startswith("@"):
            names |= _expand_syscall_group(t)
        elif t and not t.startswith("#"):
            names.add(t)
    return names


@pytest.mark.skipif(shutil.which("strace") is None, reason="strace is not installed")
def test_syscalls_of_a_real_run_pass_the_filter(tmp_path):
    """SystemCallFilter=@system-service ~@privileged @resources kills a process that makes any
    other system call (SIGSYS). Run a coordinator and a worker under `strace -f` through a ZDT1
    job, a job of the thesis's ascent problem, and a SIGTERM shutdown (worker deregisters), and
    check that every system call they made is allowed by the units' filter."""
    import sys

    sys.path.insert(0, str(REPO / "clients" / "python"))
    from ascent_client import AscentClient, pb

    allowed = (
        _expand_syscall_group("@system-service")
        - _expand_syscall_group("@privileged")
        - _expand_syscall_group("@resources")
    )
    assert {"read", "write", "epoll_wait", "futex"} <= allowed and "setuid" not in allowed

    procs = []

    def start(name: str, *args: str) -> tuple[subprocess.Popen, str]:
        trace = tmp_path / f"{name}.trace"
        p = subprocess.Popen(
            [
                "strace",
                "-f",
                "-qq",
                "-o",
                str(trace),
                str(bin_dir() / name),
                *args,
                "--print-address",
            ],
            stdout=subprocess.PIPE,
            stderr=subprocess.DEVNULL,
            stdin=subprocess.DEVNULL,
        )
        procs.append((p, trace))
        line = p.stdout.readline().decode().strip()
        assert line.startswith("listening on "), line
        return p, line.removeprefix("listening on ")

    try:
        _, caddr = start(
            "ascent-coordinator", "--listen", "127.0.0.1:0", "--run-dir", str(tmp_path / "runs")
        )
        start(
            "ascent-worker",
            "--listen",
            "127.0.0.1:0",
            "--coordinator",
            f"http://{caddr}",
            "--threads",
            "2",
        )
        with AscentClient(f"http://{caddr}") as c:
            c.wait_for_workers(1, timeout_s=30)
            jobs = REPO / "examples" / "jobs"
            for job, pop in (("zdt1-nsga2.toml", 24), ("acceleration-moead.toml", 24)):
                res = c.wait(c.submit(jobs / job, generations=1, population=pop), timeout_s=300)
                assert res.state == pb.JOB_STATE_SUCCEEDED
    finally:
        # SIGTERM to the traced server (strace itself ignores it), worker first: it
        # deregisters and drains; strace exits with the server's status.
        for p, _ in reversed(procs):
            kids = Path(f"/proc/{p.pid}/task/{p.pid}/children").read_text().split()
            for k in kids:
                os.kill(int(k), signal.SIGTERM)
            try:
                p.wait(timeout=30)
            except subprocess.TimeoutExpired:
                for k in kids:
                    os.kill(int(k), signal.SIGKILL)
                p.wait(timeout=30)
    for p, trace in procs:
        assert p.returncode == 0
        used = set(re.findall(r"^\d+ +([a-z_0-9]+)\(", trace.read_text(), re.M))
        assert {"epoll_wait", "accept4"} <= used, "strace recorded nothing useful"
        assert used <= allowed, (
            f"{trace.stem}: system calls outside the filter: {sorted(used - allowed)}"
        )
    # ProtectSystem=strict (and readOnlyRootFilesystem in Kubernetes): the worker writes no
    # file at all, the coordinator only under its run directory (StateDirectory).
    runs = str(tmp_path / "runs")
    for _, trace in procs:
        text = trace.read_text()
        written = re.findall(r'openat\(\w+, "([^"]+)", [^)]*(?:O_WRONLY|O_RDWR|O_CREAT)', text)
        written += re.findall(r'mkdir(?:at)?\((?:\w+, )?"([^"]+)"', text)
        if trace.stem == "ascent-worker":
            assert written == [], written
        else:
            assert written and all(w.startswith(runs) for w in written), written
