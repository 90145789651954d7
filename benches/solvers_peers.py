#!/usr/bin/env python3
"""Side-by-side benchmark of ridematch-solvers against its peers, in one run (by hand, not in CI).

Instances (generated with fixed seeds, or taken from shared data):
  dense1000   random dense 1000x1000 assignment, costs uniform in [0, 1000), seed 1 (OR-Library dense format)
  assignp5000 OR-Library sparse assignment instance from ../shared/data/orlib-assign/
  graph10k    random simple graph, 10,000 vertices, 50,000 edges, weights uniform in [1, 1000], seed 42
  graph10k-w3 the same edges with weights uniform in {1, 2, 3} (heavily tied)
  graph10k-w1 the same edges with every weight 1 (maximum cardinality matching)

Peers: scipy.optimize.linear_sum_assignment (dense), scipy.sparse.csgraph.min_weight_full_bipartite_matching
(sparse), networkx.max_weight_matching and, when liblemon-dev and g++ are present, LEMON's MaxWeightedMatching
(networkx on graph10k only: it takes minutes per graph).
Every program times the solve alone (no parsing); the script prints medians and ratios ridematch / peer.

Usage (from the repository root):
  python3 benches/solvers_peers.py [--repeats 5] [--networkx-repeats 1] [--skip-networkx] [--workdir DIR]
                                   [--binary PATH] [--baseline PATH] [--orlib-dir DIR]
--baseline times a second solve_file build (say, from an older commit) on the matching cases too, in the same
run, printed as "ridematch@baseline" rows against the same peer timings.
--orlib-dir is the folder holding assignp5000.txt (default ../shared/data/orlib-assign next to the repository).
--binary times an already built solve_file example (for example one built from an older commit) instead of
building the current one.
Needs: cargo, python3 with scipy and networkx (pip install scipy networkx).
"""
import argparse
import json
import os
import random
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

REPO = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SHARED = os.path.join(os.path.dirname(REPO), "shared", "data", "orlib-assign")

LEMON_CPP = r"""
#include <lemon/smart_graph.h>
#include <lemon/matching.h>
#include <chrono>
#include <cstdio>
#include <vector>
using namespace lemon;
int main(int argc, char** argv) {
  FILE* f = std::fopen(argv[1], "r");
  int n, m;
  if (!f || std::fscanf(f, "%d %d", &n, &m) != 2) return 1;
  SmartGraph g;
  std::vector<SmartGraph::Node> nodes(n);
  for (int i = 0; i < n; ++i) nodes[i] = g.addNode();
  SmartGraph::EdgeMap<long long> w(g);
  for (int k = 0; k < m; ++k) {
    int u, v; long long c;
    if (std::fscanf(f, "%d %d %lld", &u, &v, &c) != 3) return 1;
    w[g.addEdge(nodes[u], nodes[v])] = c;
  }
  auto t0 = std::chrono::steady_clock::now();
  MaxWeightedMatching<SmartGraph, SmartGraph::EdgeMap<long long>> mwm(g, w);
  mwm.run();
  auto t1 = std::chrono::steady_clock::now();
  std::printf("{\"weight\": %lld, \"cardinality\": %d, \"solve_seconds\": %.6f}\n", (long long)mwm.matchingWeight(),
              mwm.matchingSize(), std::chrono::duration<double>(t1 - t0).count());
  return 0;
}
"""


def write_dense(path, n, seed):
    rng = random.Random(seed)
    rows = [[rng.randrange(1000) for _ in range(n)] for _ in range(n)]
    with open(path, "w") as f:
        f.write(f"{n}\n")
        for r in rows:
            f.write(" ".join(map(str, r)) + "\n")


def write_graph(path, n, m, seed, wmax=1000):
    rng = random.Random(seed)
    edges = set()
    while len(edges) < m:
        u, v = rng.randrange(n), rng.randrange(n)
        if u != v:
            edges.add((min(u, v), max(u, v)))
    with open(path, "w") as f:
        f.write(f"{n} {m}\n")
        for u, v in sorted(edges):
            f.write(f"{u} {v} {rng.randint(1, wmax)}\n")


def read_ints(path):
    with open(path) as f:
        return [int(t) for t in f.read().split()]


def run_json(cmd, repeats):
    results = []
    for _ in range(repeats):
        out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
        results.append(json.loads(out.strip().splitlines()[-1]))
    return results


def median_seconds(results):
    return statistics.median(r["solve_seconds"] for r in results)


def time_py(fn, repeats):
    times, value = [], None
    for _ in range(repeats):
        t = time.perf_counter()
        value = fn()
        times.append(time.perf_counter() - t)
    return statistics.median(times), value


def build_ridematch():
    env = dict(os.environ)
    subprocess.run(
        ["cargo", "build", "--release", "-p", "ridematch-solvers", "--example", "solve_file"],
        cwd=REPO, check=True, env=env,
    )
    target = env.get("CARGO_TARGET_DIR", os.path.join(REPO, "target"))
    return os.path.join(target, "release", "examples", "solve_file")


def build_lemon(workdir):
    if shutil.which("g++") is None or not os.path.isdir("/usr/include/lemon"):
        return None
    src = os.path.join(workdir, "lemon_match.cpp")
    exe = os.path.join(workdir, "lemon_match")
    with open(src, "w") as f:
        f.write(LEMON_CPP)
    subprocess.run(["g++", "-O2", "-o", exe, src], check=True)
    return exe


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--networkx-repeats", type=int, default=1)
    ap.add_argument("--skip-networkx", action="store_true")
    ap.add_argument("--workdir", default=None)
    ap.add_argument("--orlib-dir", default=SHARED)
    ap.add_argument("--baseline", default=None, help="a second solve_file binary timed on the matching cases")
    ap.add_argument("--binary", default=None, help="solve_file binary to time instead of building one")
    args = ap.parse_args()
    workdir = args.workdir or tempfile.mkdtemp(prefix="solvers_peers_")
    os.makedirs(workdir, exist_ok=True)

    import numpy as np
    import scipy
    import scipy.sparse
    from scipy.optimize import linear_sum_assignment
    from scipy.sparse.csgraph import min_weight_full_bipartite_matching

    binary = args.binary or build_ridematch()
    dense = os.path.join(workdir, "dense1000.txt")
    write_dense(dense, 1000, seed=1)
    graphs = []
    for name, wmax in [("graph10k", 1000), ("graph10k-w3", 3), ("graph10k-w1", 1)]:
        path = os.path.join(workdir, name + ".txt")
        write_graph(path, 10_000, 50_000, seed=42, wmax=wmax)
        graphs.append((name, path))
    sparse = os.path.join(args.orlib_dir, "assignp5000.txt")
    if not os.path.exists(sparse):
        sys.exit(f"missing {sparse}")
    rows = []

    # Dense assignment.
    rm = run_json([binary, "assign", dense, "orlib-dense"], args.repeats)
    vals = read_ints(dense)
    n = vals[0]
    mat = np.array(vals[1:], dtype=np.int64).reshape(n, n)

    def lsa():
        r, c = linear_sum_assignment(mat)
        return int(mat[r, c].sum())

    t, cost = time_py(lsa, args.repeats)
    rows.append(("dense1000 assignment", "scipy linear_sum_assignment", median_seconds(rm), t,
                 rm[0]["cost"] == cost, "<= 1.0"))

    # Sparse assignment.
    rm = run_json([binary, "assign", sparse, "orlib-sparse"], args.repeats)
    vals = read_ints(sparse)
    n = vals[0]
    tr = np.array(vals[1:], dtype=np.int64).reshape(-1, 3)
    # Keep the cheapest of repeated pairs, as ridematch does.
    order = np.lexsort((tr[:, 2], tr[:, 1], tr[:, 0]))
    tr = tr[order]
    keep = np.ones(len(tr), dtype=bool)
    keep[1:] = (tr[1:, 0] != tr[:-1, 0]) | (tr[1:, 1] != tr[:-1, 1])
    tr = tr[keep]
    bi = scipy.sparse.csr_matrix((tr[:, 2].astype(np.float64), (tr[:, 0] - 1, tr[:, 1] - 1)), shape=(n, n))

    def lapjvsp():
        r, c = min_weight_full_bipartite_matching(bi)
        return int(round(bi[r, c].sum()))

    t, cost = time_py(lapjvsp, args.repeats)
    rows.append(("assignp5000 assignment", "scipy min_weight_full_bipartite_matching", median_seconds(rm), t,
                 rm[0]["cost"] == cost, "<= 1.0"))

    # General matching.
    lemon = build_lemon(workdir)
    for name, graph in graphs:
        print(f"timing {name}", file=sys.stderr, flush=True)
        rm = run_json([binary, "match", graph], args.repeats)
        if lemon:
            lm = run_json([lemon, graph], args.repeats)
            rows.append((f"{name} matching", "LEMON MaxWeightedMatching", median_seconds(rm), median_seconds(lm),
                         rm[0]["weight"] == lm[0]["weight"], "<= 3.0"))
            if args.baseline:
                bm = run_json([args.baseline, "match", graph], args.repeats)
                rows.append((f"{name} matching", "LEMON (ridematch@baseline)", median_seconds(bm),
                             median_seconds(lm), bm[0]["weight"] == lm[0]["weight"], "<= 3.0"))
        if name == "graph10k" and not args.skip_networkx:
            import networkx as nx

            vals = read_ints(graph)
            g = nx.Graph()
            g.add_nodes_from(range(vals[0]))
            e = vals[2:]
            g.add_weighted_edges_from((e[i], e[i + 1], e[i + 2]) for i in range(0, len(e), 3))

            def nxm():
                mt = nx.max_weight_matching(g)
                return sum(g[u][v]["weight"] for u, v in mt)

            t, weight = time_py(nxm, args.networkx_repeats)
            rows.append((f"{name} matching", "networkx max_weight_matching", median_seconds(rm), t,
                         rm[0]["weight"] == weight, "<= 0.02"))

    print(f"\nscipy {scipy.__version__}, numpy {np.__version__}; repeats {args.repeats}; files in {workdir}")
    print(f"{'instance':<24} {'peer':<42} {'ridematch s':>12} {'peer s':>10} {'ratio':>8} {'target':>8} same optimum")
    for inst, peer, ours, theirs, same, target in rows:
        ratio = ours / theirs if theirs > 0 else float("inf")
        print(f"{inst:<24} {peer:<42} {ours:>12.4f} {theirs:>10.4f} {ratio:>8.3f} {target:>8} {same}")


if __name__ == "__main__":
    main()
