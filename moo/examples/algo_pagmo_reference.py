"""PaGMO reference figures quoted in coordinator/README.md (section Algorithms).

Not part of the build: it needs `pip install pygmo` (2.20.0 was used). Usage:
    python3 algo_pagmo_reference.py time     # evolve time, ZDT1 30 vars, pop 100, 250 gens
    python3 algo_pagmo_reference.py quality  # HV over seeds 1..10, the README benchmarks
    python3 algo_pagmo_reference.py small    # IGD at n = 24 and 100 (thesis section 6.4.1)
PaGMO's hypervolume of the final population (it has no external archive); reference points as
in the Rust tests: (11, 11) for ZDT, (1.1, 1.1, 1.1) for DTLZ2.
"""
import pygmo as pg, time, sys, numpy as np
def hv(f, r):
    return pg.hypervolume(f).compute(r)
def nd(f):
    idx = pg.non_dominated_front_2d(f) if f.shape[1]==2 else pg.fast_non_dominated_sorting(f)[0][0]
    return f[idx]
def runs(prob, algo_f, pop, gens, seeds):
    out=[]; times=[]
    for s in seeds:
        p = pg.population(prob, pop, seed=s)
        a = pg.algorithm(algo_f(gens, s))
        t=time.perf_counter(); p = a.evolve(p); times.append(time.perf_counter()-t)
        out.append(p.get_f())
    return out, times
ns = lambda g,s: pg.nsga2(gen=g, seed=s)
mo = lambda g,s: pg.moead(gen=g, seed=s)
cases = [("zdt1", pg.zdt(1,30), [11,11]), ("zdt2", pg.zdt(2,30), [11,11]), ("zdt3", pg.zdt(3,30), [11,11]),
         ("zdt4", pg.zdt(4,10), [11,11]), ("zdt6", pg.zdt(6,10), [11,11]), ("dtlz2", pg.dtlz(2, 12, 3), [1.1,1.1,1.1])]
if sys.argv[1] == "quality":
    for name, prob, r in cases:
        for an, af in [("nsga2", ns), ("moead", mo)]:
            pop = 100 if name != "dtlz2" else (104 if an=="nsga2" else 105)
            fs, _ = runs(prob, af, pop, 250, range(1, 11))
            hvs = [hv(f[np.all(f < np.array(r), axis=1)], r) if np.any(np.all(f < np.array(r), axis=1)) else 0.0 for f in fs]
            print(f"{name} {an} pop {pop}: HV mean {np.mean(hvs):.5f} min {np.min(hvs):.5f}", flush=True)
elif sys.argv[1] == "time":
    prob = pg.zdt(1, 30)
    for an, af in [("nsga2", ns), ("moead", mo)]:
        _, ts = runs(prob, af, 100, 250, range(1, 8))
        ts.sort()
        print(f"pagmo {an}: best {ts[0]:.4f} s median {ts[3]:.4f} s (evolve incl. evaluation)")
elif sys.argv[1] == "small":
    prob = pg.zdt(1, 30)
    front = np.array([[x, 1-np.sqrt(x)] for x in np.linspace(0,1,1000)])
    def igd(f):
        return np.mean([np.min(np.linalg.norm(f - r, axis=1)) for r in front])
    for an, af in [("nsga2", ns), ("moead", mo)]:
        for n, gl in [(24, [50,100,300,500,2000]), (100, [50,100,300,500])]:
            res = []
            for g in gl:
                vals = []
                for s in range(1, 6):
                    p = pg.population(prob, n, seed=s)
                    p = pg.algorithm(af(g, s)).evolve(p)
                    vals.append(igd(p.get_f()))
                res.append(f"IGD@{g} {np.mean(vals):.4f}")
            print(f"pagmo {an} n={n}: " + "  ".join(res), flush=True)
