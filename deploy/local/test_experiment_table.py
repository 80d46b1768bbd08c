"""deploy/local/experiment_table.py on hand-made result files: the per-run table, the summary's
equal-budget hypervolume (a two-island configuration compared at half the generations), the
evaluations to reach each level, and history.csv."""
import json
import os
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))


def write_run(root, name, populations, history, wall):
    d = os.path.join(root, name)
    os.makedirs(d)
    r = {
        "generations": max(g for g, _ in history),
        "hypervolume": history[-1][1],
        "reference_point": [1.0, 10.0],
        "objectives": ["f1", "f2"],
        "islands": [
            {"population": p, "feasible": 1, "diversity": 0.5 + k, "hypervolume": history[-1][1] - k}
            for k, p in enumerate(populations)
        ],
        "hypervolume_history": [{"generation": g, "union": hv} for g, hv in history],
        "migrations": [],
        "wall_time_s": wall,
    }
    with open(os.path.join(d, "result.json"), "w") as f:
        json.dump(r, f)


def test_summary_compares_at_equal_evaluations(tmp_path):
    root = str(tmp_path)
    # single: 100 per generation, 4 generations -> budget 500 evaluations.
    write_run(root, "single-1", [100], [(0, 1.0), (1, 9.0), (2, 9.5), (3, 9.6), (4, 9.6)], 10.0)
    write_run(root, "single-2", [100], [(0, 1.0), (1, 2.0), (2, 9.0), (3, 9.2), (4, 9.4)], 30.0)
    # pair: 200 per generation; at 500 evaluations it is at generation 500 // 200 - 1 = 1.
    write_run(root, "pair-1", [100, 100], [(0, 3.0), (1, 9.1), (2, 9.7), (3, 9.9), (4, 9.9)], 50.0)
    out = subprocess.run(
        [sys.executable, os.path.join(HERE, "experiment_table.py"), root],
        check=True,
        capture_output=True,
        text=True,
    ).stdout
    rows = {
        line.split("|")[1].strip(): [c.strip() for c in line.split("|")[1:-1]]
        for line in out.splitlines()
        if line.startswith("| ") and "evaluations" not in line and "configuration" not in line
        and line.split("|")[2].strip().isdigit() and len(line.split("|")) > 13
    }
    assert "Equal budget = 500 evaluations" in out
    single, pair = rows["single"], rows["pair"]
    assert single[1] == "2" and single[2] == "100"
    assert single[3] == "9.5000 (9.4000-9.6000)"
    assert single[4] == "9.5000"  # generation 4 of both seeds: (9.6 + 9.4) / 2
    # HV 9.0: seed 1 at generation 1 (200 evaluations), seed 2 at generation 2 (300).
    assert single[5] == "250 (2/2)"
    # HV 9.5: only seed 1, at generation 2 (300 evaluations).
    assert single[6] == "300 (1/2)"
    assert single[7] == "not reached (0/2)"
    assert single[10] == "0: 9.5000 / 0.5"
    assert single[11] == "20"  # mean wall time
    assert pair[2] == "200"
    assert pair[4] == "9.1000"  # generation 1 of the pair
    assert pair[5] == "400 (1/1)"  # HV 9.1 >= 9.0 at generation 1: 2 x 200 evaluations
    assert pair[7] == "600 (1/1)"  # HV 9.7 at generation 2
    assert pair[10] == "0: 9.9000 / 0.5; 1: 8.9000 / 1.5"
    with open(os.path.join(root, "pair-1", "history.csv")) as f:
        lines = f.read().splitlines()
    assert lines[0] == "generation,union_hypervolume,feasible,mean_island_diversity"
    assert lines[2] == "1,9.1,,"
