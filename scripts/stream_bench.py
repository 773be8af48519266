#!/usr/bin/env python3
"""A 1 kHz wrench trajectory through `grasp solve --stream` and through `grasp.Solver`.

For each spec (the thesis' Example 2 grasp and a five-finger soft hand) a trajectory of
STEPS wrenches, 1 ms apart, is generated: the spec's own wrench plus a slow sway (0.5 Hz,
15 % of the load's size along x and y) and a faster tremor (7 Hz, 3 %), with torques of the
same shape scaled by 0.02 m. It is then solved

* through `grasp solve SPEC --stream --warm-start on|off`: per step the in-process time the
  binary reports (`solve_us`: update and solve) and the wall time of the whole stream per step
  (the JSON parse and print included);
* through `grasp.Solver(g, warm_start=True|False)` in this Python process, when the package is
  installed: the wall time per `solver.solve(wrench=...)` call;

and the per-step medians, the iterations and how many steps were warm are printed as one
markdown table (docs/performance.md). Timings are of this machine in this run only; compare
within the table.

Usage: scripts/stream_bench.py [--grasp target/release/grasp] [--steps 10000]
"""

import argparse
import json
import math
import statistics
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
SPECS = ["examples/thesis-sdp.toml", "examples/five-finger-soft.toml"]


def spec_wrench(path):
    """The spec's [wrench] (force and torque), read with the package's own parser if present."""
    import tomllib

    with open(ROOT / path, "rb") as f:
        w = tomllib.load(f).get("wrench", {})
    return list(w.get("force", [0.0] * 3)) + list(w.get("torque", [0.0] * 3))


def trajectory(w0, steps):
    size = max(1e-9, max(abs(x) for x in w0[:3]))
    out = []
    for k in range(steps):
        t = k * 1e-3
        sway = 0.15 * size * math.sin(2 * math.pi * 0.5 * t)
        tremor = 0.03 * size * math.sin(2 * math.pi * 7.0 * t)
        d = [sway + tremor, 0.7 * sway - tremor, 0.5 * tremor]
        out.append([w0[0] + d[0], w0[1] + d[1], w0[2] + d[2],
                    w0[3] + 0.02 * d[1], w0[4] - 0.02 * d[0], w0[5] + 0.02 * d[2]])
    return out


def run_stream(binary, spec, wrenches, warm):
    lines = "".join(json.dumps({"wrench": w}) + "\n" for w in wrenches)
    t0 = time.perf_counter()
    p = subprocess.run([binary, "solve", spec, "--stream", "--warm-start", warm],
                       input=lines, capture_output=True, text=True, cwd=ROOT, check=True)
    wall = time.perf_counter() - t0
    answers = [json.loads(l) for l in p.stdout.splitlines()]
    bad = [a for a in answers if a.get("status") != "optimal"]
    if bad:
        sys.exit(f"{spec}: {len(bad)} steps without an optimum, first: {bad[0]}")
    return {
        "solve_us": statistics.median(a["solve_us"] for a in answers),
        "wall_us": wall / len(answers) * 1e6,
        "iterations": statistics.mean(a["total_iterations"] for a in answers),
        "warm": sum(a["start"] == "warm" for a in answers),
        "objectives": [a["objective"] for a in answers],
    }


def run_python(spec, wrenches, warm):
    import numpy as np
    import grasp

    g = grasp.Grasp.from_toml(str(ROOT / spec))
    solver = grasp.Solver(g, warm_start=warm)
    arrays = [np.asarray(w, dtype=float) for w in wrenches]
    times, iters, n_warm, objectives = [], [], 0, []
    for w in arrays:
        t0 = time.perf_counter()
        s = solver.solve(wrench=w)
        times.append((time.perf_counter() - t0) * 1e6)
        if s.status != "optimal":
            sys.exit(f"{spec}: {s.status}")
        iters.append(s.iterations)
        n_warm += s.start == "warm"
        objectives.append(s.objective)
    return {"call_us": statistics.median(times), "iterations": statistics.mean(iters),
            "warm": n_warm, "objectives": objectives}


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--grasp", default=str(ROOT / "target/release/grasp"))
    ap.add_argument("--steps", type=int, default=10000)
    a = ap.parse_args()
    try:
        import grasp  # noqa: F401
        have_python = True
    except ImportError:
        have_python = False
        print("(the grasp Python package is not installed: its column is left out)", file=sys.stderr)
    print(f"{a.steps} steps at 1 kHz per spec; medians per step\n")
    print("| spec | start | `--stream` in-process solve (µs) | `--stream` wall per line (µs) "
          "| `grasp.Solver.solve` per call (µs) | iterations per step | warm steps |")
    print("|---|---|---|---|---|---|---|")
    for spec in SPECS:
        wrenches = trajectory(spec_wrench(spec), a.steps)
        for warm in ["off", "on"]:
            s = run_stream(a.grasp, spec, wrenches, warm)
            py = run_python(spec, wrenches, warm == "on") if have_python else None
            if py:
                worst = max(abs(x - y) / max(1.0, abs(y)) for x, y in zip(py["objectives"], s["objectives"]))
                if worst > 1e-8:
                    sys.exit(f"{spec}: Python and --stream objectives differ by {worst:e}")
            py_col = f"{py['call_us']:.1f}" if py else "—"
            print(f"| {Path(spec).name} | {'warm' if warm == 'on' else 'cold'} | {s['solve_us']:.1f} "
                  f"| {s['wall_us']:.1f} | {py_col} | {s['iterations']:.2f} | {s['warm']} |")


if __name__ == "__main__":
    main()
