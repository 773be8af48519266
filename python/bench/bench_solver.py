"""Per-call cost of grasp.Solver.solve next to the Rust call it wraps, in one run.

    python python/bench/bench_solver.py [SPEC] [--repeat N]

For the spec (default examples/thesis-lp.toml) it times, in the same process:

* rust:   Solver._time_rust, the work of one solve() timed inside Rust (set the wrench,
          solve, verify) with the GIL released, no Python call around it;
* python: solver.solve(wrench=w) called from Python (arguments read, GIL released and
          taken again, the Solution built), the same wrench every call;
* grasp.solve(g) for comparison (a new solver's storage per call);

and, when the grasp CLI is built (target/release/grasp or $GRASP_BIN), the timing of
`grasp solve SPEC --repeat N --format json` (which also builds the grasp from the spec in
each solve). Medians and minima of N calls, and the Python overhead as the difference of
medians and as a ratio. Numbers are for this machine and this run only.
"""

import argparse
import json
import os
import statistics
import subprocess
import time
from pathlib import Path

import numpy as np

import grasp

ROOT = Path(__file__).resolve().parents[2]


def summary(seconds):
    us = [s * 1e6 for s in seconds]
    return statistics.median(us), min(us)


def time_python(call, n):
    out = []
    for _ in range(n):
        t = time.perf_counter()
        call()
        out.append(time.perf_counter() - t)
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("spec", nargs="?", default=str(ROOT / "examples" / "thesis-lp.toml"))
    ap.add_argument("--repeat", type=int, default=20000)
    ap.add_argument("--rounds", type=int, default=3, help="alternating rounds of rust/python")
    a = ap.parse_args()

    g = grasp.Grasp.from_toml(a.spec)
    solver = grasp.Solver(g)
    w = np.array(g.wrench)
    assert solver.solve(wrench=w).ok
    # Warm-up, then alternate so that both see the same machine state.
    solver._time_rust(min(a.repeat, 2000), w)
    time_python(lambda: solver.solve(wrench=w), min(a.repeat, 2000))
    rust, python = [], []
    for _ in range(a.rounds):
        rust += solver._time_rust(a.repeat, w)
        python += time_python(lambda: solver.solve(wrench=w), a.repeat)
    function = time_python(lambda: grasp.solve(g), max(a.repeat // 10, 100))

    rm, rmin = summary(rust)
    pm, pmin = summary(python)
    fm, fmin = summary(function)
    print(f"spec: {a.spec}  ({g.model}, {g.num_contacts} contacts); {a.rounds} x {a.repeat} calls each")
    print(f"rust   Solver (in-process, Rust timer)    median {rm:8.2f} us   min {rmin:8.2f} us")
    print(f"python solver.solve(wrench=w)              median {pm:8.2f} us   min {pmin:8.2f} us")
    print(f"python grasp.solve(g)                      median {fm:8.2f} us   min {fmin:8.2f} us")
    print(f"overhead of solver.solve over the Rust call: {pm - rm:+.2f} us median "
          f"({pmin - rmin:+.2f} us min), ratio {pm / rm:.3f}")

    binary = Path(os.environ.get("GRASP_BIN", ROOT / "target" / "release" / "grasp"))
    if binary.exists():
        n = min(a.repeat, 20000)
        p = subprocess.run([str(binary), "solve", a.spec, "--repeat", str(n), "--format", "json"],
                           capture_output=True, text=True, check=False)
        if p.stdout:
            t = json.loads(p.stdout).get("timing", {})
            print(f"cli    grasp solve --repeat {n} (incl. spec -> grasp)  median "
                  f"{t.get('median_us', float('nan')):8.2f} us   min {t.get('min_us', float('nan')):8.2f} us"
                  f"   (python/cli median ratio {pm / t.get('median_us', float('nan')):.3f})")


if __name__ == "__main__":
    main()
