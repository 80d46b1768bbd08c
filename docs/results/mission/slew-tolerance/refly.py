"""Re-fly the portion-3 fronts (docs/results/mission/limiter/<seed>/front.csv) of
examples/jobs/mission.toml with and without the trim slew tolerance (0.1 deg), at the job's
0.2 s step and at a quarter of it, and print the Markdown table of README.md.

    cargo build --release && python3 docs/results/mission/slew-tolerance/refly.py > table.md

ASCENT=path/to/ascent overrides the binary (default target/release/ascent)."""
import csv, json, os, subprocess, tempfile

BIN = os.environ.get('ASCENT', 'target/release/ascent')
JOB = 'examples/jobs/mission.toml'
TMP = tempfile.mkdtemp()


def fly(xf, extra):
    sj = os.path.join(TMP, 's.json')
    subprocess.run([BIN, 'simulate', '--phase', 'mission', '--config', JOB, '--x', xf,
                    '--summary-json', sj] + extra, check=True, capture_output=True)
    return json.load(open(sj))


def att(s):
    return max([v['attitude_deg'] for v in s['untrimmed_intervals']] or [0.0])


print('| seed | member | payload [kg] | apex [km] | untrimmed [s] | slews | largest slew attitude [deg] | feasible, strict | feasible, 0.1 deg | why not (0.1 deg) | 1/4 step: payload [kg] | apex [km] | largest attitude [deg] | feasible, 0.1 deg |')
print('|---|---|---|---|---|---|---|---|---|---|---|---|---|---|')
for seed in ['3176319168', '3747925739']:
    rows = list(csv.DictReader(open(f'docs/results/mission/limiter/{seed}/front.csv')))
    seen = set()
    for i, r in enumerate(rows):
        x = [float(r[f'x{k}']) for k in range(30)]
        if tuple(x) in seen:
            continue
        seen.add(tuple(x))
        xf = os.path.join(TMP, 'x.json')
        json.dump(x, open(xf, 'w'))
        s = fly(xf, [])
        t = fly(xf, ['--trim-slew-tolerance', '0.1'])
        q = fly(xf, ['--trim-slew-tolerance', '0.1', '--dt', '0.05', '--guidance-dt', '0.05'])
        why = '; '.join(t.get('infeasible_reasons') or []) or '-'
        print(f"| {seed} | {i} | {s['payload_kg']:,.0f} | {s['max_alt_m'] / 1e3:.1f} | "
              f"{s['untrimmed_time_s']:.1f} | {len(t['untrimmed_intervals'])} | {att(t):.4f} | "
              f"{s['feasible']} | {t['feasible']} | {why} | {q['payload_kg']:,.0f} | "
              f"{q['max_alt_m'] / 1e3:.1f} | {att(q):.3f} | {q['feasible']} |", flush=True)
