#!/usr/bin/env python3
"""Compare `grasp sdp` (our interior-point solver) with SDPA and Clarabel on SDPLIB 1.2.

Usage (from the repository root, after `cargo build --release`):

    python scripts/sdplib_compare.py --data DIR [--grasp target/release/grasp]
        [--only NAME,NAME] [--timeout 300] [--max-order 650] [--max-m 1200]
        [--out target/sdplib] [--solvers ours,sdpa,clarabel]
        [--reuse-peers FILE] [--resume] [--tol T] [--mem-gb 16]

What it does, per selected instance, one solve at a time:

* ours: `grasp sdp FILE --format json` as a subprocess; its time is the wall time of that
  process (parse included); status, objective and iterations come from its JSON. A panic,
  a non-zero exit without JSON, a signal or the timeout is recorded as such.
* SDPA: sdpa-python (`sdpap.importsdpa` then `sdpap.solve`, default parameters, output
  off), each solve in its own Python subprocess; time = read + `sdpap.solve`'s total.
* Clarabel: the SDPA problem as `min c'x s.t. A x + s = b, s in K`, with
  s = svec(sum_i F_i x_i - F_0) (PSD blocks packed as Clarabel's PSDTriangleConeT wants:
  upper triangle column by column, off-diagonals times sqrt 2; diagonal blocks as
  NonnegativeConeT), default settings (output off), each solve in its own subprocess;
  time = read + build + solve.

Every subprocess (ours too) runs under a RLIMIT_AS of --mem-gb GiB (Clarabel wants more
than 20 GB on gpp250-*) and is killed at --timeout seconds.

Results: OUT/results.json (all raw values), OUT/table.md (the table and the summary), and
OUT/peers.json, the SDPA and Clarabel results, written as they come. `--reuse-peers FILE`
reads SDPA's and Clarabel's results from such a file instead of running them (to rerun only
ours after a solver change; the table then says so). `--resume` keeps what OUT/results.json
and OUT/peers.json already hold and runs only what is missing.

Selection: instances with total block order (sum of |block sizes|) <= --max-order and
m <= --max-m; the excluded ones are printed with the reason. `--only` names instances
explicitly and then bypasses the size filter.

"Solved": status optimal and |obj - ref| / max(1, |ref|) <= tol, where
tol = max(1e-6, h / max(1, |ref|)) and h is half a unit in the last digit SDPLIB
publishes (the published value says no more than that: hinf* give 1-5 digits). For
infp1/infp2 (SDPA's (P) infeasible) and infd1/infd2 (SDPA's (D) infeasible): the solver
certified that infeasibility.

Python dependencies (PyPI):

    python3 -m venv venv-sdplib && venv-sdplib/bin/pip install numpy scipy sdpa-python clarabel
    venv-sdplib/bin/python scripts/sdplib_compare.py --data DIR

SDPLIB 1.2 (B. Borchers, "SDPLIB 1.2, a library of semidefinite programming test
problems", Optimization Methods and Software 11(1):683-690, 1999): the 92 .dat-s files
from Borchers' SDPLIB page (http://euler.nmt.edu/~brian/sdplib/sdplib.html) or a GitHub
copy of it (e.g. the SDPLIB/data/*.dat-s.xz files of nakatamaho/sdpa-gmp; `xz -d` them).
Put them, uncompressed, in DIR. The published optima, m and block structure are in
scripts/sdplib-optima.tsv beside this script.
"""

import argparse
import datetime
import json
import math
import os
import platform
import re
import resource
import signal
import subprocess
import sys
import tempfile
import time

HERE = os.path.dirname(os.path.abspath(__file__))
OPTIMA = os.path.join(HERE, "sdplib-optima.tsv")
PEERS = ("sdpa", "clarabel")
ALL_SOLVERS = ("ours",) + PEERS


# ----------------------------------------------------------------------------------------
# The optima table and the SDPA file header
# ----------------------------------------------------------------------------------------


def sig_digits(text):
    mant = text.lower().split("e")[0].lstrip("+-").replace(".", "").lstrip("0")
    return len(mant)


def half_ulp(text):
    """Half a unit in the last published digit of a number written as text."""
    t = text.lower()
    exp = int(t.split("e")[1]) if "e" in t else 0
    mant = t.split("e")[0].lstrip("+-")
    decimals = len(mant.split(".")[1]) if "." in mant else 0
    return 0.5 * 10.0 ** (exp - decimals)


def read_optima(path=OPTIMA):
    rows = {}
    with open(path) as f:
        header = None
        for line in f:
            if line.startswith("#") or not line.strip():
                continue
            cols = line.rstrip("\n").split("\t")
            if header is None:
                header = cols
                continue
            r = dict(zip(header, cols))
            name = r["name"]
            blocks = [int(b) for b in r["blocks"].split(",")]
            ref_text = r["optimum"].strip()
            note = r["note"]
            expect = "optimal"
            if "primal_infeasible" in note:
                expect = "primal_infeasible"
            elif "dual_infeasible" in note:
                expect = "dual_infeasible"
            ref = float(ref_text) if ref_text else None
            tol = None
            if ref is not None:
                tol = max(1e-6, half_ulp(ref_text) / max(1.0, abs(ref)))
            rows[name] = {
                "name": name,
                "m": int(r["m"]),
                "blocks": blocks,
                "order": int(r["total_order"]),
                "ref": ref,
                "ref_text": ref_text,
                "digits": sig_digits(ref_text) if ref_text else None,
                "tol": tol,
                "expect": expect,
                "note": note,
            }
    return rows


def read_sdpa(path):
    """SDPA sparse format: (m, block sizes, c, entries[k] = (mat, blk, i, j, val)), 0-based."""
    import numpy as np

    with open(path) as f:
        text = f.read()
    lines = text.splitlines()
    k = 0
    while k < len(lines) and (lines[k][:1] in ('"', "*") or not lines[k].strip()):
        k += 1
    clean = lambda s: re.sub(r"[{}(),]", " ", s).split()
    head = []
    while len(head) < 4:
        toks = clean(lines[k])
        k += 1
        if not toks:
            continue
        head.append(toks)
    m = int(float(head[0][0]))
    nb = int(float(head[1][0]))
    sizes = [int(float(t)) for t in head[2]]
    # the block sizes, or c, may spill onto further lines
    while len(sizes) < nb:
        sizes += [int(float(t)) for t in clean(lines[k])]
        k += 1
    c = [float(t) for t in head[3]]
    while len(c) < m:
        c += [float(t) for t in clean(lines[k])]
        k += 1
    rest = re.sub(r"[{}(),]", " ", "\n".join(lines[k:])).split()
    ent = np.array(rest, dtype=float).reshape(-1, 5)
    return m, sizes[:nb], np.array(c[:m]), ent


# ----------------------------------------------------------------------------------------
# Workers: one peer solve in this (sub)process, the result as JSON to a file
# ----------------------------------------------------------------------------------------

# sdpa-python's phasevalue (sdpapinfo) for a file read by importsdpa, in SDPA's own terms
# for the file's (P) and (D) (checked on infp1: dUNBD, infd1: pUNBD).
SDPA_STATUS = {
    "pdOPT": "optimal",
    "dUNBD": "primal_infeasible",
    "pINF_dFEAS": "primal_infeasible",
    "pUNBD": "dual_infeasible",
    "pFEAS_dINF": "dual_infeasible",
    "pdINF": "pd_infeasible",
}


def worker_sdpa(path):
    import sdpap

    t0 = time.perf_counter()
    A, b, c, K, J = sdpap.importsdpa(path)  # flipsign: min -<F0,Y> s.t. <Fi,Y> = ci
    t_read = time.perf_counter() - t0
    x, y, info, tinfo, sinfo = sdpap.solve(A, b, c, K, J, {"print": "no"})
    phase = info["phasevalue"]
    status = SDPA_STATUS.get(phase, phase)
    return {
        "status": status,
        "raw_status": phase,
        "backend_status": sinfo.get("phasevalue"),
        # importsdpa flips signs and swaps sides: the CLP's primal is minus SDPA's (D),
        # its dual minus SDPA's (P). objective = c'x of SDPA's (P), as for ours and Clarabel.
        "objective": -info["dualObj"],
        "objective_dual": -info["primalObj"],
        "iterations": sinfo.get("iteration"),
        "time": t_read + tinfo["total"],
        "time_read": t_read,
        "time_solver": tinfo.get("sdpa"),
        "primal_error": info.get("primalError"),
        "dual_error": info.get("dualError"),
        "version": _version("sdpa-python"),
    }


CLARABEL_STATUS = {
    "Solved": "optimal",
    "PrimalInfeasible": "primal_infeasible",
    "DualInfeasible": "dual_infeasible",
    "AlmostSolved": "almost_optimal",
    "AlmostPrimalInfeasible": "almost_primal_infeasible",
    "AlmostDualInfeasible": "almost_dual_infeasible",
    "MaxIterations": "max_iterations",
    "MaxTime": "max_time",
    "NumericalError": "numerical_error",
    "InsufficientProgress": "insufficient_progress",
}


def sdpa_to_clarabel(m, sizes, c, ent):
    """A, b, cones of min c'x s.t. A x + s = b, s in K, with s = svec(sum F_i x_i - F_0)."""
    import numpy as np
    import scipy.sparse as sp
    import clarabel

    offs, cones, row = [], [], 0
    for s in sizes:
        offs.append(row)
        if s > 0:
            cones.append(clarabel.PSDTriangleConeT(s))
            row += s * (s + 1) // 2
        else:
            cones.append(clarabel.NonnegativeConeT(-s))
            row += -s
    nrows = row
    mat = ent[:, 0].astype(np.int64)
    blk = ent[:, 1].astype(np.int64) - 1
    i = ent[:, 2].astype(np.int64) - 1
    j = ent[:, 3].astype(np.int64) - 1
    v = ent[:, 4].copy()
    lo, hi = np.minimum(i, j), np.maximum(i, j)
    size = np.array(sizes, dtype=np.int64)[blk]
    off = np.array(offs, dtype=np.int64)[blk]
    psd = size > 0
    # upper triangle, column by column: (lo, hi) -> hi (hi + 1) / 2 + lo
    r = np.where(psd, off + hi * (hi + 1) // 2 + lo, off + lo)
    v = np.where(psd & (lo != hi), v * math.sqrt(2.0), v)
    keep = v != 0
    r, mat, v = r[keep], mat[keep], v[keep]
    f0 = mat == 0
    b = np.zeros(nrows)
    np.add.at(b, r[f0], -v[f0])
    A = sp.csc_matrix((-v[~f0], (r[~f0], mat[~f0] - 1)), shape=(nrows, m))
    A.sum_duplicates()
    return A, b, cones


def worker_clarabel(path):
    import numpy as np
    import scipy.sparse as sp
    import clarabel

    t0 = time.perf_counter()
    m, sizes, c, ent = read_sdpa(path)
    A, b, cones = sdpa_to_clarabel(m, sizes, c, ent)
    P = sp.csc_matrix((m, m))
    settings = clarabel.DefaultSettings()
    settings.verbose = False
    t_build = time.perf_counter() - t0
    solver = clarabel.DefaultSolver(P, np.asarray(c, dtype=float), A, b, cones, settings)
    sol = solver.solve()
    t = time.perf_counter() - t0
    raw = str(sol.status).split(".")[-1]
    fin = lambda z: z if z is not None and math.isfinite(z) else None
    return {
        "status": CLARABEL_STATUS.get(raw, raw),
        "raw_status": raw,
        "objective": fin(sol.obj_val),
        "objective_dual": fin(sol.obj_val_dual),
        "iterations": sol.iterations,
        "time": t,
        "time_read": t_build,
        "time_solver": sol.solve_time,
        "primal_residual": fin(sol.r_prim),
        "dual_residual": fin(sol.r_dual),
        "version": _version("clarabel"),
    }


def _version(dist):
    try:
        from importlib.metadata import version

        return version(dist)
    except Exception:
        return None


def worker_main(solver, path, out):
    res = {"sdpa": worker_sdpa, "clarabel": worker_clarabel}[solver](path)
    with open(out, "w") as f:
        json.dump(res, f)


# ----------------------------------------------------------------------------------------
# Running one solve in a subprocess, under a memory limit and a timeout
# ----------------------------------------------------------------------------------------


def run_limited(cmd, timeout, mem_gb, stdout_path, stderr_path):
    """Runs cmd; returns (returncode or None on timeout, wall seconds)."""
    limit = int(mem_gb * (1 << 30))

    def pre():
        os.setsid()
        resource.setrlimit(resource.RLIMIT_AS, (limit, limit))

    with open(stdout_path, "wb") as out, open(stderr_path, "wb") as err:
        t0 = time.perf_counter()
        p = subprocess.Popen(cmd, stdout=out, stderr=err, stdin=subprocess.DEVNULL, preexec_fn=pre)
        try:
            rc = p.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            try:
                os.killpg(p.pid, signal.SIGKILL)
            except ProcessLookupError:
                pass
            p.wait()
            rc = None
        wall = time.perf_counter() - t0
    return rc, wall


def failure_status(rc, stderr):
    if rc is None:
        return "timeout"
    if "memory allocation" in stderr or "MemoryError" in stderr or "bad_alloc" in stderr \
            or "out of memory" in stderr.lower():
        return "out_of_memory"
    if rc == 101 or "panicked" in stderr:
        return "panic"
    if rc < 0:
        try:
            return "signal %s" % signal.Signals(-rc).name
        except ValueError:
            return "signal %d" % -rc
    return "exit %d" % rc


def tail(text, n=400):
    text = text.strip()
    return text[-n:] if len(text) > n else text


def run_ours(grasp, path, args, tmp):
    cmd = [grasp, "sdp", path, "--format", "json"]
    if args.tol is not None:
        cmd += ["--tol", repr(args.tol)]
    so, se = os.path.join(tmp, "ours.out"), os.path.join(tmp, "ours.err")
    rc, wall = run_limited(cmd, args.timeout, args.mem_gb, so, se)
    out = open(so, errors="replace").read()
    err = open(se, errors="replace").read()
    res = {"cmd": " ".join(cmd), "exit": rc, "time": wall}
    parsed = None
    if rc is not None:
        try:
            parsed = json.loads(out)
        except ValueError:
            parsed = None
    if isinstance(parsed, dict) and "status" in parsed:
        res.update({
            "status": parsed.get("status"),
            "raw_status": parsed.get("status"),
            "objective": parsed.get("objective"),
            "iterations": parsed.get("iterations"),
            "gap_rel": parsed.get("gap_rel"),
            "primal_residual": parsed.get("primal_residual"),
            "dual_residual": parsed.get("dual_residual"),
            "json": parsed,
        })
    else:
        res["status"] = failure_status(rc, err)
        res["stdout_tail"] = tail(out)
    if err.strip():
        res["stderr_tail"] = tail(err)
    k = err.find("panicked at")
    if k >= 0:  # the place and the message, before any backtrace
        res["panic"] = " ".join(err[k:].split("\n")[:2]).strip()
    return res


def run_peer(solver, path, args, tmp):
    res_path = os.path.join(tmp, solver + ".json")
    if os.path.exists(res_path):
        os.remove(res_path)
    cmd = [sys.executable, os.path.abspath(__file__), "--worker", solver, path, res_path]
    so, se = os.path.join(tmp, solver + ".out"), os.path.join(tmp, solver + ".err")
    rc, wall = run_limited(cmd, args.timeout, args.mem_gb, so, se)
    err = open(se, errors="replace").read()
    res = None
    if rc == 0 and os.path.exists(res_path):
        try:
            res = json.load(open(res_path))
        except ValueError:
            res = None
    if res is None:
        res = {"status": failure_status(rc, err)}
        if rc is not None and "Traceback" in err:
            res["status"] = "error" if res["status"].startswith("exit") else res["status"]
        res["stderr_tail"] = tail(err)
    res["exit"] = rc
    res["time_process"] = wall
    if rc is None:
        res["time"] = wall
    return res


# ----------------------------------------------------------------------------------------
# Judging and reporting
# ----------------------------------------------------------------------------------------


def judge(inst, res):
    """Adds rel_err and solved to a solver's result dict."""
    if res is None:
        return
    obj = res.get("objective")
    ref = inst["ref"]
    if ref is not None and isinstance(obj, (int, float)) and math.isfinite(obj):
        res["rel_err"] = abs(obj - ref) / max(1.0, abs(ref))
    else:
        res["rel_err"] = None
    st = res.get("status")
    if inst["expect"] == "optimal":
        res["solved"] = st == "optimal" and res["rel_err"] is not None and res["rel_err"] <= inst["tol"]
    else:
        res["solved"] = st == inst["expect"]
    res["certified_infeasible"] = st in ("primal_infeasible", "dual_infeasible")


def fmt_t(t):
    if t is None:
        return "-"
    return "%.2f" % t if t < 100 else "%.0f" % t


def fmt_e(x):
    return "-" if x is None else "%.1e" % x


def cell(inst, res):
    """status, rel err, iterations, time for one solver."""
    if res is None:
        return ["not run", "-", "-", "-"]
    st = res.get("status", "?")
    if res.get("raw_status") and res["raw_status"] != st:
        st = "%s (%s)" % (st, res["raw_status"])
    mark = "**ok** " if res.get("solved") else ""
    it = res.get("iterations")
    return [mark + st, fmt_e(res.get("rel_err")), "-" if it is None else str(it), fmt_t(res.get("time"))]


def ratio(ours, sdpa):
    if not ours or not sdpa:
        return None, ""
    to, ts = ours.get("time"), sdpa.get("time")
    if to is None or ts is None or ts <= 0 or sdpa.get("status") == "timeout":
        return None, ""
    r = to / ts
    s = ("%.1f" % r) if r < 100 else ("%.0f" % r)
    if ours.get("status") == "timeout":
        s = ">" + s
    return r, s


def write_report(args, insts, results, peers_note, excluded, meta):
    os.makedirs(args.out, exist_ok=True)
    with open(os.path.join(args.out, "results.json"), "w") as f:
        json.dump({"meta": meta, "excluded": excluded, "results": results}, f, indent=1)
    solvers = [s for s in ALL_SOLVERS if s in args.solvers_list]
    L = []
    L.append("# SDPLIB 1.2: grasp sdp vs SDPA vs Clarabel\n")
    L.append("Generated %s by scripts/sdplib_compare.py; grasp binary built %s, its checkout's "
             "HEAD %s. %s\n" % (meta["date"], meta.get("grasp_built") or "?",
                                 meta.get("grasp_commit") or "?", peers_note))
    L.append("Rule: **ok** = status optimal and |obj - ref| / max(1, |ref|) <= tol, "
             "tol = max(1e-6, half a unit in the last published digit / max(1, |ref|)); "
             "for infp*/infd*: the expected infeasibility certified. Times in seconds: ours = "
             "wall time of the `grasp sdp` process; SDPA = read + sdpap.solve; Clarabel = "
             "read + build + solve. Timeout %g s, memory limit %g GiB per solve.\n"
             % (args.timeout, args.mem_gb))
    hdr = ["instance", "m", "order", "ref", "tol"]
    for s in solvers:
        hdr += [s + " status", "rel err", "it", "time"]
    if "ours" in solvers and "sdpa" in solvers:
        hdr += ["ours/SDPA"]
    L.append("| " + " | ".join(hdr) + " |")
    L.append("|" + "---|" * len(hdr))
    n = 0
    solved = {s: 0 for s in solvers}
    slow, ratios, compared = 0, [], 0
    for inst in insts:
        name = inst["name"]
        r = results.get(name)
        if r is None:
            continue
        n += 1
        row = [name, str(inst["m"]), str(inst["order"]),
               inst["ref_text"] or inst["expect"], fmt_e(inst["tol"]) if inst["tol"] else "status"]
        for s in solvers:
            res = r.get(s)
            row += cell(inst, res)
            if res and res.get("solved"):
                solved[s] += 1
        if "ours" in solvers and "sdpa" in solvers:
            rv, rs = ratio(r.get("ours"), r.get("sdpa"))
            row.append(rs or "-")
            if rv is not None:
                compared += 1
                ratios.append(rv)
                if rv > 3:
                    slow += 1
        L.append("| " + " | ".join(row) + " |")
    L.append("")
    summ = ", ".join("%s solved %d/%d" % ({"ours": "ours", "sdpa": "SDPA", "clarabel": "Clarabel"}[s],
                                           solved[s], n) for s in solvers)
    L.append("**Summary:** " + summ + ".")
    if ratios:
        ratios.sort()
        med = ratios[len(ratios) // 2] if len(ratios) % 2 else 0.5 * (ratios[len(ratios) // 2 - 1] + ratios[len(ratios) // 2])
        L.append("Time ratio ours/SDPA over %d instances with both times: median %.2f; ours > 3x "
                 "slower than SDPA on %d (a timeout of ours counts with its timeout as its time)."
                 % (compared, med, slow))
    if excluded:
        L.append("")
        L.append("Excluded by the size filter (order <= %d, m <= %d): %s."
                 % (args.max_order, args.max_m,
                    ", ".join("%s (%s)" % (e["name"], e["reason"]) for e in excluded)))
    text = "\n".join(L) + "\n"
    with open(os.path.join(args.out, "table.md"), "w") as f:
        f.write(text)
    return L[-1] if not excluded else summ


def git_commit(path):
    try:
        d = os.path.dirname(os.path.abspath(path))
        out = subprocess.run(["git", "-C", d, "rev-parse", "--short", "HEAD"], capture_output=True,
                             text=True, timeout=10)
        dirty = subprocess.run(["git", "-C", d, "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True, timeout=10)
        if out.returncode == 0:
            return out.stdout.strip() + ("+dirty" if dirty.stdout.strip() else "")
    except Exception:
        pass
    return None


def cost(inst):
    m = inst["m"]
    return m ** 3 + m * sum(abs(b) ** 3 for b in inst["blocks"]) + m * m * sum(
        (abs(b) * (abs(b) + 1) // 2) if b > 0 else -b for b in inst["blocks"])


def main():
    if len(sys.argv) > 1 and sys.argv[1] == "--worker":
        worker_main(sys.argv[2], sys.argv[3], sys.argv[4])
        return 0
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--data", required=True, help="folder with the SDPLIB .dat-s files")
    ap.add_argument("--grasp", default="target/release/grasp", help="the grasp binary")
    ap.add_argument("--only", default="", help="comma-separated instance names (bypasses the size filter)")
    ap.add_argument("--timeout", type=float, default=600.0, help="seconds per solve")
    ap.add_argument("--max-order", type=int, default=650, help="largest total block order")
    ap.add_argument("--max-m", type=int, default=1200, help="largest m")
    ap.add_argument("--out", default="target/sdplib", help="output folder")
    ap.add_argument("--solvers", default="ours,sdpa,clarabel", help="which of ours,sdpa,clarabel")
    ap.add_argument("--reuse-peers", metavar="FILE", help="read SDPA/Clarabel results from FILE, run neither")
    ap.add_argument("--resume", action="store_true", help="keep finished results in OUT, run what is missing")
    ap.add_argument("--tol", type=float, help="pass --tol to grasp sdp")
    ap.add_argument("--mem-gb", type=float, default=16.0, help="address-space limit per solve, GiB")
    ap.add_argument("--optima", default=OPTIMA, help="the optima table")
    args = ap.parse_args()
    args.solvers_list = [s.strip() for s in args.solvers.split(",") if s.strip()]
    for s in args.solvers_list:
        if s not in ALL_SOLVERS:
            ap.error("unknown solver %r" % s)

    table = read_optima(args.optima)
    only = [s.strip() for s in args.only.split(",") if s.strip()]
    for s in only:
        if s not in table:
            ap.error("unknown instance %r" % s)
    insts, excluded = [], []
    for name, inst in sorted(table.items()):
        path = os.path.join(args.data, name + ".dat-s")
        if only:
            if name in only:
                insts.append(inst)
            continue
        why = []
        if inst["order"] > args.max_order:
            why.append("order %d > %d" % (inst["order"], args.max_order))
        if inst["m"] > args.max_m:
            why.append("m %d > %d" % (inst["m"], args.max_m))
        if not os.path.exists(path):
            why.append("no file %s" % path)
        if why:
            excluded.append({"name": name, "m": inst["m"], "order": inst["order"], "reason": ", ".join(why)})
        else:
            insts.append(inst)
    print("selected %d instances: %s" % (len(insts), " ".join(
        "%s(m=%d,n=%d)" % (i["name"], i["m"], i["order"]) for i in insts)), flush=True)
    if excluded:
        print("excluded %d: %s" % (len(excluded), "; ".join("%s: %s" % (e["name"], e["reason"])
                                                            for e in excluded)), flush=True)

    grasp = os.path.abspath(args.grasp)
    run_ours_flag = "ours" in args.solvers_list
    if run_ours_flag and not os.access(grasp, os.X_OK):
        ap.error("no grasp binary at %s (cargo build --release)" % grasp)
    os.makedirs(args.out, exist_ok=True)
    peers_path = os.path.join(args.out, "peers.json")

    # peers: cached or run
    peers = {}
    if args.reuse_peers:
        with open(args.reuse_peers) as f:
            cache = json.load(f)
        peers = cache.get("results", {})
        peers_note = ("SDPA and Clarabel results read from the cache %s (run %s), not rerun."
                      % (os.path.basename(args.reuse_peers), cache.get("meta", {}).get("date", "?")))
        peers_meta = cache.get("meta", {})
    else:
        peers_note = "SDPA and Clarabel run in this same run."
        if args.resume and os.path.exists(peers_path):
            with open(peers_path) as f:
                peers = json.load(f).get("results", {})
            peers_note = "SDPA and Clarabel run by this script (resumed runs, same settings)."
        peers_meta = {
            "date": datetime.datetime.now().isoformat(timespec="seconds"),
            "sdpa_python": _version("sdpa-python"),
            "clarabel": _version("clarabel"),
            "timeout": args.timeout,
            "mem_gb": args.mem_gb,
            "host": platform.node(),
        }
    results = {}
    if args.resume and os.path.exists(os.path.join(args.out, "results.json")):
        with open(os.path.join(args.out, "results.json")) as f:
            results = json.load(f).get("results", {})
    meta = {
        "date": datetime.datetime.now().isoformat(timespec="seconds"),
        "grasp": grasp,
        "grasp_commit": git_commit(grasp) if run_ours_flag else None,
        "grasp_built": (datetime.datetime.fromtimestamp(os.path.getmtime(grasp)).isoformat(timespec="seconds")
                        if run_ours_flag else None),
        "timeout": args.timeout,
        "mem_gb": args.mem_gb,
        "tol": args.tol,
        "solvers": args.solvers_list,
        "peers": peers_note,
        "sdpa_python": peers_meta.get("sdpa_python"),
        "clarabel": peers_meta.get("clarabel"),
        "python": sys.version.split()[0],
    }

    by_cost = sorted(insts, key=cost)
    with tempfile.TemporaryDirectory(prefix="sdplib-") as tmp:
        for k, inst in enumerate(by_cost):
            name = inst["name"]
            path = os.path.abspath(os.path.join(args.data, name + ".dat-s"))
            r = results.setdefault(name, {})
            r["m"], r["order"], r["ref"], r["tol"], r["expect"] = (
                inst["m"], inst["order"], inst["ref"], inst["tol"], inst["expect"])
            line = ["[%d/%d] %s" % (k + 1, len(by_cost), name)]
            for s in args.solvers_list:
                if s == "ours":
                    if not (args.resume and r.get("ours")):
                        r["ours"] = run_ours(grasp, path, args, tmp)
                else:
                    cached = peers.get(name, {}).get(s)
                    if cached is None and not args.reuse_peers:
                        cached = run_peer(s, path, args, tmp)
                        peers.setdefault(name, {})[s] = cached
                        with open(peers_path, "w") as f:
                            json.dump({"meta": peers_meta, "results": peers}, f, indent=1)
                    r[s] = dict(cached) if cached is not None else None
                judge(inst, r.get(s))
                res = r.get(s)
                if res is None:
                    line.append("%s: not cached" % s)
                else:
                    line.append("%s: %s%s %s %ss" % (s, res.get("status"), " ok" if res.get("solved") else "",
                                                     fmt_e(res.get("rel_err")), fmt_t(res.get("time"))))
            print("  ".join(line), flush=True)
            write_report(args, insts, results, peers_note, excluded, meta)
    # results of instances not selected this time are dropped from the report
    results = {k: v for k, v in results.items() if k in {i["name"] for i in insts}}
    last = write_report(args, insts, results, peers_note, excluded, meta)
    with open(os.path.join(args.out, "table.md")) as f:
        for line in f:
            if line.startswith("**Summary:**") or line.startswith("Time ratio"):
                print(line.rstrip())
    print("wrote %s and %s" % (os.path.join(args.out, "table.md"), os.path.join(args.out, "results.json")))
    return 0


if __name__ == "__main__":
    sys.exit(main())
