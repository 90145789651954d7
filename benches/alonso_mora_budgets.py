#!/usr/bin/env python3
"""Alonso-Mora's anytime trade-off at paper scale: per-update time and cost against the per-vehicle RTV
budget (`rtv_time_budget_s`), medians of repeated CLI runs on one generated batch, all in one run.

    python3 benches/alonso_mora_budgets.py [--repeats 5] [--capacity 4] [--budgets 0.2,0.002,...] [--bin PATH]

Builds nothing: it calls `target/release/ridematch` (run `cargo build --release` first), or `--bin`
(for example a `--features highs` build). The batch is
the benchmark's paper-scale case (`downtown`, 290 vehicles, half en route, 46 new requests, seed 11).
"""
import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
BIN = os.path.join(ROOT, "target", "release", "ridematch")


def run(args):
    done = subprocess.run([BIN, *args], capture_output=True, text=True)
    if done.returncode != 0:
        sys.exit(f"ridematch {' '.join(args)} failed: {done.stderr.strip()}")


def main():
    global BIN
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--capacity", type=int, default=4)
    ap.add_argument("--budgets", default="0.2,0.01,0.002,0.001,0.0005,0.0003,0.0002")
    ap.add_argument("--bin", default=None, help="the ridematch binary (default: target/release/ridematch)")
    a = ap.parse_args()
    BIN = a.bin or BIN
    if not os.path.exists(BIN):
        sys.exit(f"{BIN} is missing: run `cargo build --release` first")
    with tempfile.TemporaryDirectory() as tmp:
        batch = os.path.join(tmp, "batch.json")
        run(["generate", "batch", "--vehicles", "290", "--requests", "46", "--capacity", str(a.capacity),
             "--enroute", "0.5", "--network", "downtown", "--seed", "11", "--out", batch])
        print("| rtv_time_budget_s | update (rv + rtv + ilp), median | rv / rtv / ilp, medians | trips, median "
              "| served | cost (delay, s), median [min–max] | ILP proven |")
        print("|---|---|---|---|---|---|---|")
        for budget in a.budgets.split(","):
            rows = []
            for _ in range(a.repeats):
                out = os.path.join(tmp, "sol.json")
                run(["solve", "--instance", batch, "--algo", "alonso-mora", "--set", f"rtv_time_budget_s={budget}",
                     "--out", out])
                with open(out) as f:
                    d = json.load(f)
                if not d.get("verified", False):
                    sys.exit("a solution failed the checker")
                am = d["details"]["alonso_mora"]
                t = am["timing_s"]
                rows.append((t["rv"] + t["rtv"] + t["ilp"], t["rv"], t["rtv"], t["ilp"], am["trips"],
                             am["ilp"]["served"], am["ilp"]["cost"], am["ilp"]["proven_optimal"]))
            med = lambda k: statistics.median(r[k] for r in rows)
            costs = [r[6] for r in rows]
            served = sorted({r[5] for r in rows})
            proven = sum(r[7] for r in rows)
            print(f"| {budget} | {med(0) * 1000:.0f} ms | {med(1) * 1000:.0f} / {med(2) * 1000:.0f} / "
                  f"{med(3) * 1000:.0f} ms | {med(4):,.0f} | {'/'.join(map(str, served))} | "
                  f"{med(6):,.0f} [{min(costs):,}–{max(costs):,}] | {proven}/{len(rows)} |", flush=True)


if __name__ == "__main__":
    main()
