#!/usr/bin/env python3
"""ridepy against ridematch's matchers on one graph and one request stream, side by side.

ridematch imports the Manhattan OSMnx graph and the NYC taxi requests (nearest node within 500 m, the
largest strongly connected component, parallel links merged by least time) and simulates them with each
matcher. This script then gives ridepy exactly what ridematch ran on:

- the graph: ``ridematch network --links-csv`` (ridematch's node indices, link lengths and free-flow
  seconds), as a ridepy transport space whose distance unit is the second (weights = free-flow times,
  velocity 1);
- the requests: ridematch's own ``requests.csv`` (same ids, nodes, request times, direct times and
  windows: pickup in [e_r, q_r], delivery in [e_r, l_r]);
- the fleet: the start node of every vehicle from ridematch's log (``place`` events).

ridepy runs its brute-force insertion dispatcher (``BruteForceTotalTravelTimeMinimizingDispatcher``) on
its pure-Python components (``SlowSimpleFleetState``, ``VehicleState``). Its C++ graph space
(``ridepy.util.spaces_cython.Graph``) is built on an *undirected* Boost graph, so it would turn every
one-way street into a two-way one; the Python ``DiGraph`` space keeps link directions, and its
all-pairs tables are filled here by scipy's Dijkstra (networkx's Floyd-Warshall, which ridepy calls,
is O(n^3) in Python).

Every indicator in the table is computed here, by the same formulas, from each tool's per-request
pickup and drop-off times and each vehicle's route:

- service rate = requests delivered / requests in the stream;
- wait = pickup time - request time, mean over delivered requests;
- detour = (drop-off time - pickup time) - direct time, mean over delivered requests, the direct time
  being ridematch's frozen shortest-path time (checked equal to ridepy's space.t(o, d));
- km driven = sum of the lengths of the links each vehicle drove (ridematch: its vehicles.csv, from its
  log; ridepy: the vehicle's route through its served stops and the nodes where it was re-routed,
  along the same time-shortest paths, ties broken by length as ridematch's oracle does).

Usage (after benches/peers/run_ridepy.sh has set up the venv and built ridematch):
    python benches/peers/ridepy_nyc.py --start 21:00 --end 21:15 --fleet 200
    python benches/peers/ridepy_nyc.py --selftest     # a hand-made 4 x 4 grid, checked by hand
"""

from __future__ import annotations

import argparse
import csv
import datetime
import json
import os
import platform
import shlex
import subprocess
import sys
import tempfile
import time
import warnings
from dataclasses import dataclass, field
from importlib.metadata import version
from pathlib import Path

import numpy as np
import scipy.sparse
import scipy.sparse.csgraph

from ridepy.data_structures import TransportationRequest
from ridepy.fleet_state import SlowSimpleFleetState
from ridepy.util.dispatchers import BruteForceTotalTravelTimeMinimizingDispatcher
from ridepy.util.spaces import DiGraph
from ridepy.vehicle_state import VehicleState

REPO = Path(__file__).resolve().parents[2]


def shared_data() -> Path:
    """../shared/data/nyc-manhattan-hive beside the clone (for a git worktree: beside the main clone)."""
    beside = REPO.parent / "shared" / "data" / "nyc-manhattan-hive"
    if beside.exists():
        return beside
    common = subprocess.run(
        ["git", "-C", str(REPO), "rev-parse", "--path-format=absolute", "--git-common-dir"],
        capture_output=True, text=True, check=False,
    ).stdout.strip()
    main_clone = Path(common).parent if common else REPO
    return main_clone.parent / "shared" / "data" / "nyc-manhattan-hive"


DATA = shared_data()
MATCHERS = ("gmomatch", "simonetto", "alonso-mora")

# Path weights for the tie-break: time first, then length (metres; a path is far shorter than 10^7 m).
LENGTH_SCALE = 10_000_000


# --------------------------------------------------------------------------------------------------
# The network, as ridematch exports it
# --------------------------------------------------------------------------------------------------


@dataclass
class Network:
    """ridematch's links and the all-pairs tables of its time-shortest paths (ties broken by length)."""

    nodes: int
    links: list  # (from, to, length_m, free_flow_s)
    time_s: np.ndarray = field(repr=False)  # [u, v]: shortest-path time
    length_m: np.ndarray = field(repr=False)  # [u, v]: length of that path
    pred: np.ndarray = field(repr=False)  # [u, v]: the node before v on that path from u
    build_s: float = 0.0


def read_network(links_csv: Path) -> Network:
    with open(links_csv, newline="") as f:
        links = [
            (int(r["from"]), int(r["to"]), int(r["length_m"]), int(r["free_flow_s"]))
            for r in csv.DictReader(f)
        ]
    if len({(a, b) for a, b, _, _ in links}) != len(links):
        raise SystemExit(f"{links_csv}: parallel links (ridematch merges them; the export should not have any)")
    if any(t <= 0 for _, _, _, t in links):
        raise SystemExit(f"{links_csv}: a link of 0 s (the tables below need positive weights)")
    n = 1 + max(max(a, b) for a, b, _, _ in links)
    started = time.perf_counter()
    rows = [a for a, _, _, _ in links]
    cols = [b for _, b, _, _ in links]
    weights = [float(t * LENGTH_SCALE + m) for _, _, m, t in links]
    graph = scipy.sparse.csr_matrix((weights, (rows, cols)), shape=(n, n))
    both, pred = scipy.sparse.csgraph.dijkstra(graph, directed=True, return_predecessors=True)
    if not np.isfinite(both).all():
        raise SystemExit(f"{links_csv}: not strongly connected (ridematch keeps the largest component)")
    time_s = np.floor_divide(both, LENGTH_SCALE)
    length_m = both - time_s * LENGTH_SCALE
    return Network(n, links, time_s, length_m, pred, time.perf_counter() - started)


class RidematchGraph(DiGraph):
    """ridepy's directed graph space on ridematch's links: weights are free-flow seconds and the
    velocity is 1, so ridepy's distances and times are both seconds.

    The space's tables (distances and predecessors) are the ones computed in `read_network` instead of
    networkx's Floyd-Warshall, and `d`, `t` and `interp_dist` read them directly (ridepy's versions
    go through its per-call shape checks and compare node ids with `is`)."""

    def __init__(self, net: Network):
        self._net = net
        super().__init__(
            vertices=range(net.nodes),
            edges=[(a, b) for a, b, _, _ in net.links],
            weights=[float(t) for _, _, _, t in net.links],
            velocity=1,
        )

    def _update_distance_cache(self):
        self._distances = self._net.time_s
        self._predecessors = self._net.pred

    def d(self, u, v):
        try:
            return self._distances[u, v]
        except IndexError:  # columns of nodes from ridepy's analytics
            return self._distances[np.asarray(u, dtype=np.int64), np.asarray(v, dtype=np.int64)]

    def t(self, u, v):
        return self.d(u, v)

    def interp_dist(self, u, v, dist_to_dest):
        """Where a vehicle on its way from u to v, `dist_to_dest` seconds from v, is next at a node:
        that node and the seconds until it gets there (0 if it is at a node now)."""
        if u == v:
            return v, 0
        ahead = v
        while ahead != u:
            behind = int(self._predecessors[u, ahead])
            left_behind = self._distances[behind, v]
            if left_behind == dist_to_dest:
                return behind, 0
            if left_behind > dist_to_dest:
                return ahead, dist_to_dest - self._distances[ahead, v]
            ahead = behind
        return u, 0


class TracedVehicleState(VehicleState):
    """ridepy's pure-Python vehicle, recording the nodes its route is made of: its start, every stop it
    serves, and the node it is at (or next reaches) whenever the dispatcher gives it a new stop list.
    Between two such nodes it drives the space's shortest path."""

    def __init__(self, **kwargs):
        super().__init__(**kwargs)
        self.route = [self.stoplist[0].location]

    def fast_forward_time(self, t):
        served = [
            s.location
            for s in self.stoplist[1:]
            if max(s.estimated_arrival_time, s.time_window_min) <= t
        ]
        events = super().fast_forward_time(t)
        self.route.extend(served)
        return events

    def select_new_stoplist(self):
        self.route.append(self.stoplist[0].location)
        super().select_new_stoplist()


# --------------------------------------------------------------------------------------------------
# Per-request outcomes and the indicators, one definition for both tools
# --------------------------------------------------------------------------------------------------


@dataclass
class Request:
    id: int
    origin: int
    destination: int
    time_s: int  # e_r
    direct_s: int  # H_r
    latest_pickup_s: int  # q_r
    latest_dropoff_s: int  # l_r


@dataclass
class Outcome:
    """One tool's run: per-request pickup and drop-off times, per-vehicle km, wall time."""

    tool: str
    pickup: dict  # request id -> time (s), delivered requests only
    dropoff: dict
    km: list  # per vehicle
    wall_s: float
    own: dict = field(default_factory=dict)  # the tool's own figures, for the cross-check table


def indicators(requests: list, out: Outcome) -> dict:
    served = [r for r in requests if r.id in out.dropoff]
    waits = [out.pickup[r.id] - r.time_s for r in served]
    detours = [out.dropoff[r.id] - out.pickup[r.id] - r.direct_s for r in served]
    return {
        "requests": len(requests),
        "served": len(served),
        "service_rate": len(served) / len(requests) if requests else float("nan"),
        "wait_min": float(np.mean(waits)) / 60 if served else float("nan"),
        "detour_min": float(np.mean(detours)) / 60 if served else float("nan"),
        "km_total": float(sum(out.km)),
        "km_per_vehicle": float(sum(out.km)) / len(out.km),
        "wall_s": out.wall_s,
    }


# --------------------------------------------------------------------------------------------------
# ridematch
# --------------------------------------------------------------------------------------------------


def toml_str(s: str) -> str:
    return json.dumps(s)  # a JSON string is a TOML basic string


def scenario_toml(args, network_spec: str, trips: list | None = None, fleet_nodes: list | None = None) -> str:
    lines = [
        "version = 1",
        'name = "peer-ridepy"',
        f"network = {toml_str(network_spec)}",
        f"seed = {args.seed}",
        f"update_interval_s = {args.delta_s}",
        f"flexibility_min = {args.flexibility_min}",
        "dwell_s = 0",
        "",
        "[demand]",
        f"start = {toml_str(args.start)}",
        f"end = {toml_str(args.end)}",
    ]
    if trips is None:
        lines.append(f"requests_csv = {toml_str(str(Path(args.requests).resolve()))}")
    lines += ["", "[fleet]", f"size = {args.fleet}", f"capacity = {args.capacity}"]
    if fleet_nodes is not None:
        lines.append(f"nodes = {fleet_nodes}")
    lines += ["", "[matcher]", 'algo = "gmomatch"', "", "[traffic]", 'mode = "off"', "background = false"]
    for t in trips or []:
        lines += [
            "",
            "[[demand.trip]]",
            f'time = "{t[0]}"',
            f"origin = {t[1]}",
            f"destination = {t[2]}",
        ]
    return "\n".join(lines) + "\n"


def run(cmd: list, timeout: float | None = None) -> subprocess.CompletedProcess:
    return subprocess.run(cmd, capture_output=True, text=True, timeout=timeout, check=False)


def export_links(binary: Path, network_spec: str, out_csv: Path) -> dict:
    p = run([str(binary), "network", "--network", network_spec, "--links-csv", str(out_csv)])
    if p.returncode != 0:
        raise SystemExit(f"ridematch network failed ({p.returncode}): {p.stderr}")
    return json.loads(p.stdout)


def run_ridematch(binary: Path, scenario: Path, algo: str, out_dir: Path, timeout: float):
    """One simulation; returns (Outcome or None if it timed out, start nodes, requests, summary)."""
    cmd = [str(binary), "simulate", "--scenario", str(scenario), "--algo", algo, "--out", str(out_dir), "--events"]
    started = time.perf_counter()
    try:
        p = run(cmd, timeout=timeout)
    except subprocess.TimeoutExpired:
        return None, None, None, None
    wall = time.perf_counter() - started
    if p.returncode != 0:
        raise SystemExit(f"{' '.join(cmd)} failed ({p.returncode}): {p.stderr}")
    with open(out_dir / "requests.csv", newline="") as f:
        rows = list(csv.DictReader(f))
    requests = sorted(
        (
            Request(
                id=int(r["request"]),
                origin=int(r["origin"]),
                destination=int(r["destination"]),
                time_s=int(r["request_time_s"]),
                direct_s=int(r["direct_s"]),
                latest_pickup_s=int(r["latest_departure_s"]),
                latest_dropoff_s=int(r["latest_arrival_s"]),
            )
            for r in rows
        ),
        key=lambda r: (r.time_s, r.id),
    )
    served = [r for r in rows if r["status"] == "served"]
    with open(out_dir / "vehicles.csv", newline="") as f:
        km = [float(r["km"]) for r in csv.DictReader(f)]
    summary = json.loads((out_dir / "summary.json").read_text())
    starts = {}
    with open(out_dir / "events.jsonl") as f:
        for line in f:
            if line.startswith('{"event":"place"'):
                e = json.loads(line)
                starts[e["vehicle"]] = e["node"]
    # ridematch's own per-request columns, for the cross-check
    own_wait = [float(r["wait_s"]) for r in served]
    own_detour = [float(r["detour_s"]) for r in served]
    out = Outcome(
        tool=f"ridematch {algo}",
        pickup={int(r["request"]): int(r["pickup_s"]) for r in served},
        dropoff={int(r["request"]): int(r["dropoff_s"]) for r in served},
        km=km,
        wall_s=wall,
        own={
            "service_rate": summary["service_rate"],
            "wait_min": summary["wait_min"],
            "detour_min": summary["detour_min"],
            "km_per_vehicle": summary["vkt_km_per_vehicle"],
            "csv_wait_min": float(np.mean(own_wait)) / 60 if served else float("nan"),
            "csv_detour_min": float(np.mean(own_detour)) / 60 if served else float("nan"),
            "expired": summary["requests_expired"],
            "unfinished": summary["requests_unfinished"],
            "end": summary["end"],
            "sim_wall_s": summary["wall_time"]["total_s"],
            "updates_cut": summary["updates_cut"],
            "updates_solver_failure": summary["updates_solver_failure"],
            "late": summary["lateness"],
        },
    )
    return out, starts, requests, summary


# --------------------------------------------------------------------------------------------------
# ridepy
# --------------------------------------------------------------------------------------------------


def run_ridepy(net: Network, requests: list, starts: dict, capacity: int) -> Outcome:
    started = time.perf_counter()
    space = RidematchGraph(net)
    mismatched = [r.id for r in requests if space.t(r.origin, r.destination) != r.direct_s]
    if mismatched:
        raise SystemExit(
            f"ridepy's space and ridematch disagree on the direct time of {len(mismatched)} requests "
            f"(first: {mismatched[:5]}): not the same network"
        )
    stream = [
        TransportationRequest(
            request_id=r.id,
            creation_timestamp=r.time_s,
            origin=r.origin,
            destination=r.destination,
            pickup_timewindow_min=r.time_s,
            pickup_timewindow_max=r.latest_pickup_s,
            delivery_timewindow_min=r.time_s,
            delivery_timewindow_max=r.latest_dropoff_s,
        )
        for r in requests
    ]
    fleet = SlowSimpleFleetState(
        initial_locations=dict(sorted(starts.items())),
        vehicle_state_class=TracedVehicleState,
        space=space,
        dispatcher=BruteForceTotalTravelTimeMinimizingDispatcher(),
        seat_capacities=capacity,
    )
    setup_s = time.perf_counter() - started
    sim_started = time.perf_counter()
    events = list(fleet.simulate(iter(stream)))
    sim_s = time.perf_counter() - sim_started
    pickup, dropoff, rejected, accepted = {}, {}, set(), set()
    for e in events:
        kind = e["event_type"]
        if kind == "PickupEvent":
            pickup[e["request_id"]] = e["timestamp"]
        elif kind == "DeliveryEvent":
            dropoff[e["request_id"]] = e["timestamp"]
        elif kind == "RequestRejectionEvent":
            rejected.add(e["request_id"])
        elif kind == "RequestAcceptanceEvent":
            accepted.add(e["request_id"])
    km = []
    for vid in sorted(fleet.fleet):
        route = fleet.fleet[vid].route
        km.append(sum(float(net.length_m[a, b]) for a, b in zip(route, route[1:])) / 1000)
    late = sum(
        1
        for r in requests
        if r.id in dropoff and (pickup[r.id] > r.latest_pickup_s or dropoff[r.id] > r.latest_dropoff_s)
    )
    if accepted - set(dropoff):
        raise SystemExit(f"ridepy accepted {len(accepted - set(dropoff))} requests it never delivered")
    return Outcome(
        tool="ridepy brute force",
        pickup=pickup,
        dropoff=dropoff,
        km=km,
        wall_s=net.build_s + setup_s + sim_s,
        own={
            "accepted": len(accepted),
            "rejected": len(rejected),
            "late": late,
            "tables_s": net.build_s,
            "setup_s": setup_s,
            "sim_s": sim_s,
            "events": len(events),
            **ridepy_own_analytics(events, space),
        },
    )


def ridepy_own_analytics(events: list, space) -> dict:
    """ridepy's own analytics on its events (waiting time = pickup - submission; rejection ratio), as a
    cross-check of the figures computed here."""
    from ridepy.util.analytics import get_stops_and_requests

    try:
        with warnings.catch_warnings():  # pandas' deprecation notices about ridepy's groupby calls
            warnings.simplefilter("ignore", FutureWarning)
            _, reqs = get_stops_and_requests(events=events, space=space)
    except Exception as e:  # the analytics are a cross-check only; say why they could not run
        return {"analytics_error": f"{type(e).__name__}: {e}"}
    served = reqs[reqs[("serviced", "timestamp_dropoff")].notna()]
    return {
        "analytics_service_rate": len(served) / len(reqs),
        "analytics_wait_min": float(served[("inferred", "waiting_time")].mean()) / 60,
    }


# --------------------------------------------------------------------------------------------------
# Report
# --------------------------------------------------------------------------------------------------


def fmt(x, digits=2):
    return "n/a" if x is None or (isinstance(x, float) and np.isnan(x)) else f"{x:.{digits}f}"


def main_table(rows: list) -> list:
    out = [
        "| tool | requests | served | service rate | mean wait (min) | mean detour (min) | km total | km / vehicle | wall (s) |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for name, ind in rows:
        if ind is None:
            out.append(f"| {name} | did not finish within the time limit | | | | | | | |")
            continue
        out.append(
            f"| {name} | {ind['requests']} | {ind['served']} | {100 * ind['service_rate']:.1f} % | "
            f"{fmt(ind['wait_min'])} | {fmt(ind['detour_min'])} | {ind['km_total']:.1f} | "
            f"{ind['km_per_vehicle']:.2f} | {ind['wall_s']:.1f} |"
        )
    return out


def versions(binary: Path) -> dict:
    rm = run([str(binary), "--version"]).stdout.strip().removeprefix("ridematch ")
    commit = run(["git", "-C", str(REPO), "rev-parse", "--short", "HEAD"]).stdout.strip()
    dirty = run(["git", "-C", str(REPO), "status", "--porcelain", "--untracked-files=no"]).stdout.strip()
    return {
        "ridepy": version("ridepy"),
        "pandas": version("pandas"),
        "numpy": version("numpy"),
        "scipy": version("scipy"),
        "python": platform.python_version(),
        "ridematch": f"{rm} (commit {commit}{', uncommitted changes' if dirty else ''})",
    }


def command_lines() -> list:
    script = Path(sys.argv[0]).resolve()
    try:
        script = script.relative_to(REPO)
    except ValueError:
        pass
    python = " ".join(shlex.quote(str(a)) for a in ["python", script, *sys.argv[1:]])
    wrapper = os.environ.get("RIDEPY_PEER_COMMAND")
    if wrapper:
        return ["Command (from the repository root):", "", "```", wrapper, "```", "", f"which ran `{python}` in its venv."]
    return ["Command (from the repository root):", "", "```", python, "```"]


def machine() -> str:
    cpu = "unknown CPU"
    try:
        for line in Path("/proc/cpuinfo").read_text().splitlines():
            if line.startswith("model name"):
                cpu = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return f"{os.cpu_count()} cores ({cpu}), {platform.system()} {platform.release()}, shared with other work"


def report(args, header: dict, rows: list, ridematch_runs: list, ridepy_out: Outcome, scenario_text: str) -> str:
    v = versions(args.binary)
    rp = ridepy_out.own
    lines = [
        "# ridepy against ridematch on Manhattan (NYC taxi requests, 2014-12-21)",
        "",
        f"Measured {datetime.datetime.now().astimezone().strftime('%Y-%m-%d %H:%M %Z')} on {machine()}.",
        f"Versions: ridepy {v['ridepy']}, pandas {v['pandas']}, numpy {v['numpy']}, scipy {v['scipy']}, "
        f"Python {v['python']}; ridematch {v['ridematch']}.",
        "",
        *command_lines(),
        "",
        f"Input: {header['network']} ({header['nodes']} nodes, {header['links']} links after ridematch's import), "
        f"requests {header['requests_from']} from {args.start} to {args.end}: {header['requests']} requests "
        f"after ridematch's mapping to nodes ({header['import']}); fleet {args.fleet} x capacity {args.capacity}, "
        f"f = {args.flexibility_min} min, Δ = {args.delta_s} s (ridematch only), dwell 0, free-flow times "
        f"(`traffic.mode = \"off\"`), every vehicle of both tools starting at the node ridematch placed it on "
        f"(`fleet.placement = \"demand\"`: drawn with seed {args.seed} in proportion to the window's request "
        "origins).",
        "",
        *main_table(rows),
        "",
        "Wall time is the whole run as measured by this script: for ridematch the `ridematch simulate` process "
        "(loading the graph, its all-pairs oracle, the simulation, writing its files and log); for ridepy "
        f"the all-pairs tables ({rp['tables_s']:.1f} s), the space and fleet ({rp['setup_s']:.1f} s) and the "
        f"simulation ({rp['sim_s']:.1f} s).",
        "",
        "## What differs between the models",
        "",
        "- **Decisions**: ridepy inserts each request into one vehicle's stop list when it is revealed "
        "(online, one request at a time, the cheapest feasible insertion by added drive time over all "
        "vehicles, never revised). ridematch collects requests and calls the matcher every Δ = "
        f"{args.delta_s} s on all open requests and the vehicles' current plans (GMOMatch: assignment, then "
        "merging of vehicles' tours; Simonetto: one new request per vehicle per update; Alonso-Mora: trips "
        "over an RTV graph, reassigning requests not yet picked up).",
        "- **Objectives**: ridepy's dispatcher picks, for the one new request, the vehicle and insertion "
        "positions that add the least drive time (in seconds) to that vehicle's stop list, rejecting only "
        "when nothing is feasible. ridematch's matchers first serve as many of the batch's requests as they "
        "can (GMOMatch's Step 1, Simonetto's assignment and Alonso-Mora's trip ILP: most served, then least "
        "cost), each with its default options; Alonso-Mora runs with `preset=deterministic` (work limits, "
        "no wall-clock limits), as it always does in `ridematch simulate`.",
        "- **Unserved requests**: ridepy rejects a request at once when no vehicle can insert it within both "
        "windows; ridematch leaves it open and it expires at the first update after its latest pickup "
        "q_r, so a request can wait up to Δ before it is even considered, and can be matched at any "
        "update until then.",
        "- **Windows**: the same on both sides: pickup in [e_r, q_r = e_r + f], delivery by "
        "l_r = e_r + H_r + f, with ridematch's frozen H_r (ridepy's own shortest-path time on the same "
        "graph was checked equal for every request).",
        "- **Network and movement**: the same directed links, lengths and free-flow seconds; both move "
        "vehicles along time-shortest paths and re-route from the next node. ridepy's C++ graph space is "
        "undirected (it would make one-way streets two-way), so ridepy runs on its pure-Python "
        "directed-graph components here, with its brute-force dispatcher in Python.",
        f"- **Passengers**: ridepy's pure-Python components count one seat per request; "
        f"{header['multi_passenger_rows']} rows of {header['requests_from']} ask for more than one.",
        "- **Indicators**: computed by this script with the same formulas for both: service rate = delivered "
        "/ requests; wait = pickup - request time; detour = (drop-off - pickup) - H_r; means over delivered "
        "requests; km = lengths of the links driven (ridematch: vehicles.csv; ridepy: its route through "
        "served stops and re-routing nodes along the same time-shortest paths, ties broken by length).",
        "",
        "## Cross-checks",
        "",
        "Each tool's own figures beside the script's:",
        "",
        "| tool | own service rate | own wait (min) | own detour (min) | own km / vehicle | notes |",
        "|---|---|---|---|---|---|",
    ]
    for out, ind in ridematch_runs:
        o = out.own
        late = o["late"]
        lines.append(
            f"| {out.tool} (summary.json) | {100 * o['service_rate']:.1f} % | {fmt(o['wait_min'])} | "
            f"{fmt(o['detour_min'])} | {o['km_per_vehicle']:.2f} | expired {o['expired']}, unfinished "
            f"{o['unfinished']}, end {o['end']}; late pickups {late['late_pickups']}, late drop-offs "
            f"{late['late_dropoffs']}; updates cut {o['updates_cut']}, solver failures "
            f"{o['updates_solver_failure']}; simulation alone {o['sim_wall_s']:.1f} s |"
        )
    if "analytics_error" in rp:
        own = f"ridepy's analytics failed: {rp['analytics_error']}"
        lines.append(f"| ridepy brute force | n/a | n/a | n/a | n/a | {own} |")
    else:
        lines.append(
            f"| ridepy brute force (ridepy.util.analytics) | {100 * rp['analytics_service_rate']:.1f} % | "
            f"{fmt(rp['analytics_wait_min'])} | n/a (relative only) | n/a (its distances are seconds) | "
            f"accepted {rp['accepted']}, rejected {rp['rejected']}, delivered late {rp['late']} |"
        )
    agree = all(
        abs(out.own["wait_min"] - ind["wait_min"]) < 0.01 and abs(out.own["detour_min"] - ind["detour_min"]) < 0.01
        for out, ind in ridematch_runs
        if ind["served"]
    )
    lines += [
        "",
        "ridematch's summary.json means wait and detour over its riders from unrounded log times and its "
        "detour uses the direct time at pickup (equal to H_r with traffic off); this script uses the "
        "whole seconds in requests.csv. "
        + (
            "They agree to 0.01 min on every run above."
            if agree
            else "They differ by more than 0.01 min on at least one run above (see the table)."
        ),
        "",
        "## The scenario ridematch ran",
        "",
        "```toml",
        scenario_text.rstrip(),
        "```",
        "",
    ]
    return "\n".join(lines)


# --------------------------------------------------------------------------------------------------
# Main
# --------------------------------------------------------------------------------------------------


def parse_args(argv=None):
    target = Path(os.environ.get("CARGO_TARGET_DIR", REPO / "target"))
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--network", type=Path, default=DATA / "manhattan_network.json", help="OSMnx node-link JSON")
    p.add_argument("--requests", type=Path, default=DATA / "nyc_20k.csv", help="request CSV with coordinates")
    p.add_argument("--start", default="21:00", help="window start, HH:MM (default 21:00)")
    p.add_argument("--end", default="21:15", help="window end, HH:MM (default 21:15)")
    p.add_argument("--fleet", type=int, default=200)
    p.add_argument("--capacity", type=int, default=4)
    p.add_argument("--flexibility-min", type=float, default=5.0, help="f, minutes")
    p.add_argument("--delta-s", type=int, default=30, help="ridematch's update interval Δ, seconds")
    p.add_argument("--seed", type=int, default=1, help="ridematch's seed (the fleet's start nodes)")
    p.add_argument("--matchers", default=",".join(MATCHERS), help="ridematch matchers, comma-separated")
    p.add_argument("--timeout-s", type=float, default=1800, help="give up on a ridematch run after this long")
    p.add_argument("--binary", type=Path, default=target / "release" / "ridematch")
    p.add_argument("--out", type=Path, default=REPO / "reports" / "cities" / "peer-ridepy.md")
    p.add_argument("--keep", type=Path, help="keep the runs (scenario, links, ridematch folders) here")
    p.add_argument("--selftest", action="store_true", help="a hand-made 4 x 4 grid with results known by hand")
    return p.parse_args(argv)


def compare(args, work: Path, network_spec: str, trips=None, fleet_nodes=None):
    header = export_links(args.binary, network_spec, work / "links.csv")
    net = read_network(work / "links.csv")
    scenario_text = scenario_toml(args, network_spec, trips, fleet_nodes)
    scenario = work / "scenario.toml"
    scenario.write_text(scenario_text)
    rows, ridematch_runs = [], []
    header["import"] = "hand-made trips"
    starts = requests = None
    for algo in [m.strip() for m in args.matchers.split(",") if m.strip()]:
        print(f"ridematch {algo} ...", file=sys.stderr, flush=True)
        out, s, reqs, summary = run_ridematch(args.binary, scenario, algo, work / algo, args.timeout_s)
        if out is None:
            rows.append((f"ridematch {algo}", None))
            continue
        if starts is None:
            starts, requests = s, reqs
        elif s != starts or reqs != requests:
            raise SystemExit(f"ridematch {algo} ran on other start nodes or requests than the first matcher")
        ind = indicators(requests, out)
        rows.append((out.tool, ind))
        ridematch_runs.append((out, ind))
        counts = summary.get("requests_csv")
        if counts:
            header["import"] = (
                f"of the file's {counts['rows']} rows {counts['outside']} lie farther than 500 m from the graph, "
                f"{counts['same_node']} snap to one node, {counts['kept']} are kept, {counts['in_window']} in the window"
            )
    if starts is None:
        raise SystemExit("no ridematch run finished: nothing to give ridepy")
    print(f"ridepy on {len(requests)} requests ...", file=sys.stderr, flush=True)
    rp = run_ridepy(net, requests, starts, args.capacity)
    rows.insert(0, (rp.tool, indicators(requests, rp)))
    header.update(requests=len(requests), requests_from=Path(args.requests).name)
    if trips is None:
        with open(args.requests, newline="") as f:
            header["multi_passenger_rows"] = sum(1 for r in csv.DictReader(f) if int(r["passengers"]) != 1)
    return header, rows, ridematch_runs, rp, scenario_text


SELFTEST_CASES = [
    # (what, trips (time, origin, destination), expected ridepy figures)
    (
        "two trips at the start, 0 -> 15 and 15 -> 0: drive 0 -> 15 (120 s), then back",
        [("08:00:00", 0, 15), ("08:00:00", 15, 0)],
        {"served": 2, "wait_min": 1.0, "detour_min": 0.0, "km_total": 2.4},
    ),
    (
        "0 -> 3 at the start, 12 -> 15 revealed 30 s later, half-way between nodes 1 and 2: re-routed at "
        "node 2, the new trip after the drop-off at 3 (pickup at 180 s, wait 150 s), 0.6 + 1.2 + 0.6 km",
        [("08:00:00", 0, 3), ("08:00:30", 12, 15)],
        {"served": 2, "wait_min": 1.25, "detour_min": 0.0, "km_total": 2.4},
    ),
]


def selftest(args):
    """A 4 x 4 grid (node i * 4 + j, 200 m and 20 s links), one vehicle at node 0: cases whose ridepy
    figures are known by hand; every ridematch matcher must serve every trip."""
    args.fleet, args.capacity, args.start, args.end = 1, 4, "08:00", "08:05"
    args.requests = "hand-made trips"
    for what, trips, want in SELFTEST_CASES:
        with tempfile.TemporaryDirectory() as tmp:
            _, rows, _, _, _ = compare(args, Path(tmp), "grid:4x4", trips, [0])
        print(what)
        print("\n".join(main_table(rows)))
        got = {k: round(rows[0][1][k], 6) for k in want}
        assert got == want, f"ridepy on the hand-made grid: {got}, want {want}"
        for name, ind in rows[1:]:
            assert ind is not None and ind["served"] == len(trips), f"{name}: {ind}"
    print("selftest: ridepy's figures are the hand-computed ones; every ridematch matcher served every trip")


def main(argv=None):
    args = parse_args(argv)
    if not args.binary.exists():
        raise SystemExit(f"{args.binary}: no ridematch binary (cargo build --release, or --binary)")
    if args.selftest:
        return selftest(args)
    network_spec = f"osmnx:{args.network.resolve()}"
    with tempfile.TemporaryDirectory() as tmp:
        work = args.keep or Path(tmp)
        work.mkdir(parents=True, exist_ok=True)
        header, rows, ridematch_runs, rp, scenario_text = compare(args, work, network_spec)
        header["network"] = args.network.name
    print("\n".join(main_table(rows)))
    text = report(args, header, rows, ridematch_runs, rp, scenario_text)
    args.out.parent.mkdir(parents=True, exist_ok=True)
    args.out.write_text(text)
    print(f"written {args.out}", file=sys.stderr)


if __name__ == "__main__":
    main()
