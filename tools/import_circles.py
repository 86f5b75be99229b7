#!/usr/bin/env python3
"""File-level import graph of one crate (module paths through crate:: and super::) and its cycles:
`python3 tools/import_circles.py sph-core/src` prints each circle of files that import each other
(a child room reading its parent is not counted) and exits 1 when there is one."""
import re, sys, os
root = sys.argv[1]  # e.g. sph-core/src
files = {}
for dp, _, fs in os.walk(root):
    for f in fs:
        if f.endswith('.rs'):
            p = os.path.join(dp, f)
            rel = os.path.relpath(p, root)[:-3]
            parts = rel.split(os.sep)
            if parts[-1] in ('mod', 'lib', 'main'): parts = parts[:-1]
            files['::'.join(parts)] = p
def resolve(path):
    # longest module prefix that is a file
    segs = path.split('::')
    for i in range(len(segs), 0, -1):
        m = '::'.join(segs[:i])
        if m in files: return m
    return None
edges = {m: set() for m in files}
for m, p in files.items():
    src = open(p).read()
    src = re.sub(r'#\[cfg\(test\)\]\s*mod tests\s*\{.*', '', src, flags=re.S)
    for mm in re.finditer(r'\b(crate|super)((?:::\w+)+)', src):
        kind, rest = mm.group(1), mm.group(2)[2:]
        if kind == 'super':
            base = m.split('::')[:-1] if not p.endswith('mod.rs') else m.split('::')[:-1]
            full = '::'.join([x for x in base if x] + [rest])
        else:
            full = rest
        # braces: use crate::{a, b}
        t = resolve(full)
        if t and t != m and not m.startswith(t + '::') and t != '': edges[m].add(t)
    for mm in re.finditer(r'\buse (crate|super)::\{([^;]*)\}', src, flags=re.S):
        kind = mm.group(1)
        base = [] if kind == 'crate' else m.split('::')[:-1]
        for item in re.split(r',\s*', mm.group(2)):
            item = item.strip().split('::')[0].strip('{} \n')
            if not item: continue
            t = resolve('::'.join([x for x in base if x] + [item]))
            if t and t != m and not m.startswith(t + '::'): edges[m].add(t)
# cycles via Tarjan
idx, low, st, on, out, c = {}, {}, [], set(), [], [0]
def sc(v):
    idx[v] = low[v] = c[0]; c[0] += 1; st.append(v); on.add(v)
    for w in edges[v]:
        if w not in idx: sc(w); low[v] = min(low[v], low[w])
        elif w in on: low[v] = min(low[v], idx[w])
    if low[v] == idx[v]:
        comp = []
        while True:
            w = st.pop(); on.discard(w); comp.append(w)
            if w == v: break
        if len(comp) > 1: out.append(comp)
sys.setrecursionlimit(10000)
for v in edges:
    if v not in idx: sc(v)
for comp in out:
    print('cycle:', sorted(comp))
    for a in comp:
        print('   ', a, '->', sorted(e for e in edges[a] if e in comp))
sys.exit(1 if out else 0)
