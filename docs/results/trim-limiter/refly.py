#!/usr/bin/env python3
"""Re-fly stored best individuals without and with the trim-aware alpha limiter (issue #23 A).

For every run directory under the given roots that has a result.json with a verification of
its best individual (docs/results/v2/runs/*, the thesis catalogue under fitness version 2) and
every mission best.json given with --mission, this flies the stored best vector twice with
`ascent simulate --summary-json` (the run's own problem; once as stored, once with
`--trim-limiter RESERVE`) and prints a Markdown table: untrimmed time, peak residual moment,
fuel, q_max, Qdot_max, n_a max, final altitude and feasibility, each without / with the
limiter.

    python3 docs/results/trim-limiter/refly.py --ascent target/release/ascent \
        --reserve 1.0 docs/results/v2/runs > docs/results/trim-limiter/table.md
"""
import argparse
import json
import os
import subprocess
import sys
import tempfile


def toml_value(v):
    if isinstance(v, bool):
        return "true" if v else "false"
    if isinstance(v, (int, float)):
        return repr(float(v)) if isinstance(v, float) else str(v)
    if isinstance(v, str):
        return json.dumps(v)
    if isinstance(v, list):
        return "[" + ", ".join(toml_value(x) for x in v) + "]"
    if isinstance(v, dict):
        return "{ " + ", ".join(f"{k} = {toml_value(x)}" for k, x in v.items()) + " }"
    raise TypeError(type(v))


def ascent_toml(ascent):
    """The [problem.ascent] table as a job file's problem section (inline sub-tables)."""
    lines = ["[problem.ascent]"]
    for k, v in ascent.items():
        lines.append(f"{k} = {toml_value(v)}")
    return "\n".join(lines) + "\n"


def fly(exe, cfg_path, x, phase, reserve):
    """x: a decision vector, or the path of a file `--x` reads (a best.json)."""
    with tempfile.TemporaryDirectory() as d:
        sp = os.path.join(d, "s.json")
        if isinstance(x, str):
            xp = x
        else:
            xp = os.path.join(d, "x.json")
            with open(xp, "w") as f:
                json.dump(x, f)
        cmd = [exe, "simulate", "--phase", phase, "--config", cfg_path, "--x", xp, "--summary-json", sp]
        if reserve is not None:
            cmd += ["--trim-limiter", str(reserve)]
        r = subprocess.run(cmd, capture_output=True, text=True)
        if r.returncode != 0:
            sys.exit(f"{' '.join(cmd)} failed: {r.stderr.strip()}")
        with open(sp) as f:
            return json.load(f)


def fmt(a, b, f, scale=1.0):
    def one(v):
        return "-" if v is None else f.format(v * scale)
    return f"{one(a)} / {one(b)}"


def row(name, s0, s1):
    return "| " + " | ".join([
        name,
        fmt(s0["untrimmed_time_s"], s1["untrimmed_time_s"], "{:.1f}"),
        fmt(s0["max_residual_moment_nm"], s1["max_residual_moment_nm"], "{:.3f}", 1e-6),
        fmt(s0["fuel_kg"], s1["fuel_kg"], "{:,.0f}"),
        fmt(s0["max_q_pa"], s1["max_q_pa"], "{:.1f}", 1e-3),
        fmt(s0["max_qdot_w_m2"], s1["max_qdot_w_m2"], "{:.2f}", 1e-6),
        fmt(s0["max_axial_g"], s1["max_axial_g"], "{:.3f}"),
        fmt(s0["final_alt_m"], s1["final_alt_m"], "{:.1f}", 1e-3),
        f"{'yes' if s0['feasible'] else 'no'} / {'yes' if s1['feasible'] else 'no'}",
        "; ".join(s1.get("infeasible_reasons") or []) or "-",
    ]) + " |"


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("roots", nargs="*", help="directories holding run directories with result.json")
    ap.add_argument("--ascent", default="target/release/ascent")
    ap.add_argument("--reserve", type=float, default=1.0)
    ap.add_argument("--only", action="append", default=[], metavar="NAME",
                    help="only run directories with this exact name (repeatable)")
    ap.add_argument("--mission", nargs=2, action="append", default=[], metavar=("JOB", "BEST_JSON"),
                    help="also re-fly a mission best.json under its job file")
    a = ap.parse_args()
    print("| run | untrimmed [s] | max residual [MN m] | fuel [kg] | max q [kPa] | max Qdot [MW/m^2] "
          "| max n_a [g] | final h [km] | feasible | why not, with the limiter |")
    print("|---|---|---|---|---|---|---|---|---|---|")
    for root in a.roots:
        for name in sorted(os.listdir(root)):
            if a.only and name not in a.only:
                continue
            p = os.path.join(root, name, "result.json")
            if not os.path.exists(p):
                continue
            d = json.load(open(p))
            best = [v for v in d.get("verification") or [] if v.get("role") == "best"]
            label = name
            if not best and d.get("individuals"):
                # Runs before fitness version 2 carry no verification: their lowest-f1 member.
                best = [min(d["individuals"], key=lambda m: m["f"][0])]
                label = f"{name} (lowest f1, fitness v{d.get('fitness_version') or 1})"
            ascent = d.get("spec", {}).get("problem", {}).get("ascent")
            if not best or ascent is None:
                continue
            with tempfile.NamedTemporaryFile("w", suffix=".toml", delete=False) as f:
                f.write(ascent_toml(ascent))
                cfg = f.name
            try:
                phase = ascent.get("phase", "acceleration")
                s0 = fly(a.ascent, cfg, best[0]["x"], phase, None)
                s1 = fly(a.ascent, cfg, best[0]["x"], phase, a.reserve)
            finally:
                os.unlink(cfg)
            print(row(label, s0, s1), flush=True)
    for job, bj in a.mission:
        s0 = fly(a.ascent, job, bj, "mission", None)
        s1 = fly(a.ascent, job, bj, "mission", a.reserve)
        print(row(bj, s0, s1), flush=True)


if __name__ == "__main__":
    main()
