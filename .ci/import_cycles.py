#!/usr/bin/env python3
"""Import cycles between the files of a crate (issue #26): usage `python3 .ci/import_cycles.py CRATE/src`.
For each .rs file in a crate's src, the set of crate modules it names via crate::x / super::x
(and `use crate::{a, b}`), then the strongly connected components (cycles) of that graph."""
import os, re, sys
root = sys.argv[1]
mods = {}
for dp, _, fs in os.walk(root):
    for f in fs:
        if f.endswith('.rs'):
            p = os.path.join(dp, f)
            rel = os.path.relpath(p, root)[:-3]
            name = rel.replace(os.sep, '::')
            if name.endswith('::mod'): name = name[:-5]
            mods[name] = p
def strip(src):
    """Blank out comments, string/char literals (a small lexer; lifetimes are left alone)."""
    out = []; i = 0; n = len(src)
    while i < n:
        c = src[i]
        if src.startswith('//', i):
            j = src.find('\n', i); i = n if j < 0 else j
        elif src.startswith('/*', i):
            d = 0
            while i < n:
                if src.startswith('/*', i): d += 1; i += 2
                elif src.startswith('*/', i): d -= 1; i += 2
                else: i += 1
                if d == 0: break
        elif c == 'r' and re.match(r'r#*"', src[i:i+10]) and (i == 0 or not (src[i-1].isalnum() or src[i-1] == '_')):
            m = re.match(r'r(#*)"', src[i:]); h = m.group(1)
            j = src.find('"' + h, i + len(m.group(0))); i = j + 1 + len(h); out.append('""')
        elif c == '"':
            i += 1
            while i < n and src[i] != '"':
                i += 2 if src[i] == '\\' else 1
            i += 1; out.append('""')
        elif c == "'" and (re.match(r"'(\\.|\\u\{[0-9a-fA-F]+\}|[^\\'])'", src[i:i+12])):
            m = re.match(r"'(\\.|\\u\{[0-9a-fA-F]+\}|[^\\'])'", src[i:i+12]); i += len(m.group(0)); out.append("' '")
        else:
            out.append(c); i += 1
    return ''.join(out)
edges = {}
for name, p in mods.items():
    s = strip(open(p).read())
    targets = set()
    parent = name.rsplit('::', 1)[0] if '::' in name else None
    for m in re.finditer(r'\bcrate::(\{[^}]*\}|[A-Za-z_][A-Za-z0-9_]*(?:::[A-Za-z_][A-Za-z0-9_]*)*)', s):
        g = m.group(1)
        parts = re.findall(r'[A-Za-z_][A-Za-z0-9_]*(?:::[A-Za-z_][A-Za-z0-9_]*)*', g) if g.startswith('{') else [g]
        for q in parts:
            segs = q.split('::')
            # longest prefix that's a module
            for k in range(len(segs), 0, -1):
                c = '::'.join(segs[:k])
                if c in mods: targets.add(c); break
    for m in re.finditer(r'\bsuper::(\{[^}]*\}|[A-Za-z_][A-Za-z0-9_]*)', s):
        g = m.group(1)
        parts = re.findall(r'[A-Za-z_][A-Za-z0-9_]*', g) if g.startswith('{') else [g]
        base = name.rsplit('::',1)[0] if '::' in name else ''
        for q in parts:
            c = (base + '::' + q) if base else q
            if c in mods: targets.add(c)
            elif base and base in mods: targets.add(base)
    # relative paths to child modules (`common::x`, `use self::common`) from a mod.rs / parent
    for m in re.finditer(r'(?<![A-Za-z0-9_:])(?:self::)?([a-z_][a-z0-9_]*)::', s):
        c = (name + '::' + m.group(1)) if name not in ('main', 'lib') else m.group(1)
        if c in mods: targets.add(c)
    targets.discard(name)
    for root_name in ('main', 'lib'):
        targets.discard(root_name)
    edges[name] = targets
# Tarjan
idx = {}; low = {}; st = []; on = set(); sccs = []; i = [0]
sys.setrecursionlimit(10000)
def sc(v):
    idx[v] = low[v] = i[0]; i[0] += 1; st.append(v); on.add(v)
    for w in edges[v]:
        if w not in idx: sc(w); low[v] = min(low[v], low[w])
        elif w in on: low[v] = min(low[v], idx[w])
    if low[v] == idx[v]:
        c = []
        while True:
            w = st.pop(); on.discard(w); c.append(w)
            if w == v: break
        sccs.append(c)
for v in sorted(edges):
    if v not in idx: sc(v)
if '-v' in sys.argv:
    for n in sorted(edges):
        print(f"{n:24} -> {', '.join(sorted(edges[n])) or '-'}")
cyc = [sorted(c) for c in sccs if len(c) > 1]
print(f"{root}: {len(mods)} files, {sum(len(e) for e in edges.values())} edges, {len(cyc)} cycle(s)")
for c in cyc: print("  cycle:", ' <-> '.join(c))
