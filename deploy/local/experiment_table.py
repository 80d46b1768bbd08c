#!/usr/bin/env python3
"""Summarises the archipelago experiment written by deploy/local/experiment.sh.

    experiment_table.py DIR > DIR/EXPERIMENT.md

Reads DIR/<config>-<seed>/result.json (and events.jsonl when present), prints a Markdown table
(configuration, seed, union hypervolume with its reference point, feasible individuals in the
final populations, mean island diversity, wall time), a table of the mean union hypervolume and
feasible count against generations per configuration, and writes DIR/<config>-<seed>/history.csv
(generation, union hypervolume, feasible, mean island diversity).

The summary table per configuration gives, over its seeds: the final union hypervolume (mean,
min, max), the union hypervolume at equal evaluations (the generation at which every
configuration has used as many evaluations as the smallest-budget one after its last
generation: a pair of islands of 100 spends 200 evaluations per generation, so its generation
250 compares with a single island's 500), the evaluations to first reach each hypervolume level
of LEVELS (mean over the seeds that reach it, and how many do), feasible individuals, diversity
and wall time.
"""
import json
import os
import sys


def load(path):
    with open(path) as f:
        return json.load(f)


def events(run):
    path = os.path.join(run, "events.jsonl")
    out = []
    if os.path.exists(path):
        with open(path) as f:
            for line in f:
                line = line.strip()
                if line:
                    out.append(json.loads(line))
    return out


def mean(xs):
    xs = [x for x in xs if x is not None]
    return sum(xs) / len(xs) if xs else None


def fmt(x, spec=".6g"):
    return "–" if x is None else format(x, spec)


# Union hypervolume levels for "evaluations to reach" (reference point [1, 10] of the
# experiment's job files; random initial populations score 2-4, converged fronts ~9.8).
LEVELS = (9.0, 9.5, 9.7)


def evaluations_at(row, g):
    """Evaluations spent after generation g: the initial population plus one per individual and
    generation (the coordinator's count)."""
    return row["population"] * (g + 1)


def first_reaching(row, level):
    for g in sorted(row["hist"]):
        hv = row["hist"][g].get("hv")
        if hv is not None and hv >= level:
            return g
    return None


def value_at_or_before(row, g):
    """Union hypervolume at generation g (or the last recorded generation before it)."""
    best = None
    for h in sorted(row["hist"]):
        if h > g:
            break
        if row["hist"][h].get("hv") is not None:
            best = row["hist"][h]["hv"]
    return best


def summary(rows, configs):
    """Per-configuration summary over seeds (see the module docstring)."""
    budget = min(
        evaluations_at(row, row["r"]["generations"]) for row in rows
    )
    print("\n## Summary per configuration (over its seeds)\n")
    print(
        f"Equal budget = {budget} evaluations (the smallest total of any configuration). "
        "Evaluations to reach a level: mean over the seeds that reach it, with how many do.\n"
    )
    head = (
        "| configuration | seeds | evaluations per generation | final union HV mean (min-max) "
        f"| union HV at {budget} evaluations | "
        + " | ".join(f"evaluations to HV {lv}" for lv in LEVELS)
        + " | feasible (final, mean) | mean island diversity "
        "| per island: final HV / diversity | wall time mean (s) |"
    )
    print(head)
    print("|---" * (9 + len(LEVELS)) + "|")
    for c in configs:
        rs = [row for row in rows if row["config"] == c]
        finals = [row["r"]["hypervolume"] for row in rs]
        at_budget = []
        for row in rs:
            g = budget // row["population"] - 1
            at_budget.append(value_at_or_before(row, g))
        reach = []
        for lv in LEVELS:
            es = [
                evaluations_at(row, g)
                for row in rs
                if (g := first_reaching(row, lv)) is not None
            ]
            reach.append(
                f"{fmt(mean(es), '.0f')} ({len(es)}/{len(rs)})" if es else f"not reached (0/{len(rs)})"
            )
        per_island = []
        for k in range(max(len(row["r"].get("islands", [])) for row in rs)):
            isl = [row["r"]["islands"][k] for row in rs if len(row["r"].get("islands", [])) > k]
            per_island.append(
                f"{k}: {fmt(mean([i.get('hypervolume') for i in isl]), '.4f')} / "
                f"{fmt(mean([i.get('diversity') for i in isl]), '.4g')}"
            )
        print(
            f"| {c} | {len(rs)} | {rs[0]['population']} | {fmt(mean(finals), '.4f')} "
            f"({fmt(min(finals), '.4f')}-{fmt(max(finals), '.4f')}) "
            f"| {fmt(mean(at_budget), '.4f')} | " + " | ".join(reach) + " "
            f"| {fmt(mean([row['feasible'] for row in rs]), '.1f')} "
            f"| {fmt(mean([row['diversity'] for row in rs]), '.4g')} "
            f"| {'; '.join(per_island) or '–'} "
            f"| {fmt(mean([row['r']['wall_time_s'] for row in rs]), '.0f')} |"
        )


def main():
    if len(sys.argv) != 2:
        sys.exit("usage: experiment_table.py DIR")
    root = sys.argv[1]
    rows = []
    for name in sorted(os.listdir(root)):
        run = os.path.join(root, name)
        res = os.path.join(run, "result.json")
        if not os.path.isfile(res):
            continue
        config, _, seed = name.rpartition("-")
        r = load(res)
        islands = r.get("islands")
        if islands:
            feasible = sum(i["feasible"] for i in islands)
            diversity = mean([i.get("diversity") for i in islands])
        else:  # result.json from before the per-island fields: count from populations.json
            pops = load(os.path.join(run, "populations.json"))
            feasible = sum(sum(1 for i in p["individuals"] if i["feasible"]) for p in pops)
            diversity = None
            islands = [{"population": len(p["individuals"])} for p in pops]
        hist = {}
        for h in r.get("hypervolume_history", []):
            hist.setdefault(h["generation"], {})["hv"] = h["union"]
        for e in events(run):
            g = hist.setdefault(e["generation"], {})
            g.setdefault("hv", e.get("hypervolume"))
            g["feasible"] = e.get("feasible")
            g["diversity"] = mean([i.get("diversity") for i in e.get("islands", [])])
        with open(os.path.join(run, "history.csv"), "w") as f:
            f.write("generation,union_hypervolume,feasible,mean_island_diversity\n")
            for g in sorted(hist):
                v = hist[g]
                f.write(
                    f"{g},{fmt(v.get('hv'), '.9g')},"
                    f"{'' if v.get('feasible') is None else v['feasible']},"
                    f"{'' if v.get('diversity') is None else format(v['diversity'], '.9g')}\n"
                )
        rows.append(
            dict(config=config, seed=seed, r=r, population=sum(i["population"] for i in islands), feasible=feasible, diversity=diversity, hist=hist)
        )

    print("# Archipelago experiment, case CN3.6 (acceleration phase)\n")
    print("Objectives: " + ", ".join(f"`{o}`" for o in (rows[0]["r"]["objectives"] if rows else [])))
    print(
        "\nUnion hypervolume of the final non-dominated set against the fixed reference point; "
        "feasible = feasible individuals in the final populations (all islands); diversity = mean "
        "over islands of the mean crowding distance of each island's non-dominated set.\n"
    )
    print(
        "| configuration | seed | generations | union hypervolume | reference point "
        "| feasible / population | mean island diversity | migrations | migrants accepted / offered "
        "| wall time (s) |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|")
    for row in rows:
        r = row["r"]
        pop = row["population"]
        print(
            f"| {row['config']} | {row['seed']} | {r['generations']} | {fmt(r['hypervolume'])} "
            f"| [{', '.join(fmt(x, '.4g') for x in r['reference_point'])}] "
            f"| {row['feasible']} / {pop} | {fmt(row['diversity'], '.4g')} "
            f"| {len(r.get('migrations', []))} "
            f"| {sum(m.get('accepted', 0) for m in r.get('migrations', []))} / "
            f"{sum(m.get('offered', 0) for m in r.get('migrations', []))} "
            f"| {r['wall_time_s']:.1f} |"
        )

    configs = sorted({row["config"] for row in rows})
    if rows:
        summary(rows, configs)
    gens = sorted({g for row in rows for g in row["hist"]})
    if gens:
        last = gens[-1]
        marks = sorted({g for g in gens if g in (1, last) or g % max(1, last // 10) == 0})
        print("\n## Mean over seeds against generations: union hypervolume (feasible)\n")
        print("| generation | " + " | ".join(configs) + " |")
        print("|---|" + "---|" * len(configs))
        for g in marks:
            cells = []
            for c in configs:
                vs = [row["hist"].get(g, {}) for row in rows if row["config"] == c]
                hv = mean([v.get("hv") for v in vs])
                fe = mean([v.get("feasible") for v in vs])
                cells.append(f"{fmt(hv, '.4g')} ({fmt(fe, '.0f')})")
            print(f"| {g} | " + " | ".join(cells) + " |")
        print("\nPer run: `<configuration>-<seed>/history.csv`.")


if __name__ == "__main__":
    main()
