#!/usr/bin/env python3
"""Tune the normal knee's ligament slack lengths (reference strains).

Developer tool, not part of the product or its tests.

A candidate tissue file is the shipped one with a per-parameter shift added to
the `reference_strain` of every element (bundle level and both `split`
elements) of selected `[[ligament]]` bundles; the file is otherwise kept
byte-identical.  Each candidate is run through `knee statics` (90 -> 0 deg by
`--step`), the quasi-static path is scored (see `score()`), and a
derivative-free optimiser (Nelder-Mead by default, or Powell) minimises the
score starting from zero shifts.

Every evaluation is appended to a CSV log (parameters, score, terms, how far
the sweep got).  The log doubles as a cache: re-running with the same log
replays the optimiser deterministically and answers evaluations already done
from the log, so an interrupted run resumes where it stopped.

Usage (from the repository root):
    python3 knee-models/tune/calibrate.py --knee /path/to/knee \
        --log knee-models/tune/calibrate_log.csv --maxfev 300
    python3 knee-models/tune/calibrate.py --eval ACL_AM=0.05 PCL_PM=-0.03   # one point
Requires numpy and scipy: `pip install -r knee-models/tune/requirements.txt`.
"""
from __future__ import annotations

import argparse
import csv
import math
import os
import re
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent
REPO = HERE.parent.parent
BASE_TISSUES = REPO / "knee-models" / "data" / "tissues" / "normal.toml"

# parameter -> bundles it shifts
PARAMS: dict[str, list[str]] = {
    "ACL_AM": ["ACL_AM"],
    "ACL_PL": ["ACL_PL"],
    "PCL_AL": ["PCL_AL"],
    "PCL_PM": ["PCL_PM"],
    "sMCL": ["sMCL"],
    "pMCL": ["pMCL"],
    "LCL": ["LCL"],
    "MPFL": ["MPFL_sup", "MPFL_mid", "MPFL_inf"],
    "LPFL": ["LPFL_sup", "LPFL_mid", "LPFL_inf"],
    "PT": ["PT_lateral", "PT_medial"],
}
PARAMS["dMCL"] = ["dMCL"]  # available via --params, not in the default set
BOUND = 0.15

FLEXIONS = list(range(90, -1, -10))

# ---------------------------------------------------------------- tissue file

_RS = re.compile(r"(reference_strain\s*=\s*)(-?[0-9.eE+-]+)")


def shifted_tissues(text: str, bundle_shift: dict[str, float]) -> str:
    """Add bundle_shift[name] to every reference_strain of bundle `name`."""
    # split into [[ligament]] blocks: each block runs to the next table header
    out = []
    pos = 0
    headers = [m.start() for m in re.finditer(r"(?m)^\[", text)] + [len(text)]
    seen = set()
    for a, b in zip(headers[:-1], headers[1:]):
        out.append(text[pos:a])
        block = text[a:b]
        pos = b
        if block.startswith("[[ligament]]"):
            m = re.search(r'(?m)^name\s*=\s*"([^"]+)"', block)
            name = m.group(1) if m else None
            s = bundle_shift.get(name, 0.0)
            if name in bundle_shift:
                seen.add(name)
            if s != 0.0:
                def rep(mm):
                    v = float(mm.group(2)) + s
                    return f"{mm.group(1)}{v:.6f}"
                block, n = _RS.subn(rep, block)
                assert n == 3, (name, n)
        out.append(block)
    out.append(text[pos:])
    missing = set(bundle_shift) - seen
    assert not missing, f"bundles not found: {missing}"
    return "".join(out)


def bundle_shifts(names: list[str], x) -> dict[str, float]:
    d: dict[str, float] = {}
    for n, v in zip(names, x):
        for b in PARAMS[n]:
            d[b] = d.get(b, 0.0) + float(v)
    return d


# ---------------------------------------------------------------- running

def run_statics(knee: str, tissues: Path, out: Path, step: int, timeout: float,
                extra: list[str]) -> tuple[list[dict], int, str]:
    cmd = [knee, "statics", "--tissues", str(tissues), "--step", str(step),
           "--out", str(out)] + extra
    rc = 0
    err = ""
    try:
        p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
        rc = p.returncode
        err = p.stderr.strip().splitlines()[-1] if p.stderr.strip() else ""
    except subprocess.TimeoutExpired:
        rc = -9
        err = "timeout"
    rows = []
    f = out / "statics.csv"
    if f.exists():
        with open(f) as fh:
            for r in csv.DictReader(fh):
                rows.append({k: float(v) for k, v in r.items() if v not in ("", None)})
    return rows, rc, err


# ---------------------------------------------------------------- objective

LIG_LIMIT = {  # BW, above which a squared penalty applies
    "MCL": 0.5, "LCL": 0.2, "ACL": 0.3, "PCL": 0.3, "MPFL": 0.1, "LPFL": 0.1,
}
DISLOCATED = {"patella_ml_mm": 10.0, "patella_tilt_deg": 30.0,
              "tibia_rotation_deg": 20.0, "tibia_adduction_deg": 10.0}
MISS_PENALTY = 100.0   # per 10 deg not reached
ROW_CAP = 40.0         # a reached row never costs more than this (< MISS_PENALTY)
REG_WEIGHT = 1.0       # sum (shift/0.05)^2 * REG_WEIGHT * 0.1


def rot_band(f: float) -> tuple[float, float]:
    """Physiological internal rotation band (deg) for non-weight-bearing extension."""
    lo = 5.0 * f / 90.0          # 5 at 90, 0 at 0
    hi = 5.0 + 10.0 * f / 90.0   # 15 at 90, 5 at 0
    return lo, hi


def out_of(v, lo, hi):
    return max(0.0, lo - v, v - hi)


def score(rows: list[dict], x: np.ndarray, step: int) -> tuple[float, dict]:
    t = {k: 0.0 for k in ("miss", "contact", "rotation", "ap", "patella",
                          "ligament", "quad", "reg")}
    want = list(range(90, -1, -step))
    got = [r for r in rows if int(round(r["flexion_deg"])) in want]
    # A row in a grossly dislocated state (patella off the trochlea, tibia
    # subluxed) counts as not reached: the first sweeps found such branches
    # (patella ML 14-20 mm, tilt > 50 deg, tibia 25 deg internal / 15 deg
    # abducted) that reach further than the physiological path.
    for i, r in enumerate(got):
        if (abs(r["patella_ml_mm"]) > DISLOCATED["patella_ml_mm"]
                or abs(r["patella_tilt_deg"]) > DISLOCATED["patella_tilt_deg"]
                or abs(r["tibia_rotation_deg"]) > DISLOCATED["tibia_rotation_deg"]
                or abs(r["tibia_adduction_deg"]) > DISLOCATED["tibia_adduction_deg"]):
            got = got[:i]
            break
    n_miss = len(want) - len(got)
    t["miss"] = MISS_PENALTY * n_miss * (10.0 / step)
    scale = step / 10.0  # per-row terms per 10 deg
    for r in got:
        f = r["flexion_deg"]
        row = {k: 0.0 for k in ("contact", "rotation", "patella", "ligament")}
        for c in ("tf_medial_bw", "tf_lateral_bw", "pf_medial_bw", "pf_lateral_bw"):
            row["contact"] += 10.0 * (max(0.0, 0.02 - r[c]) / 0.02) ** 2
        lo, hi = rot_band(f)
        rot = r["tibia_rotation_deg"]
        row["rotation"] += (out_of(rot, lo, hi) / 2.0) ** 2
        row["rotation"] += (max(0.0, abs(rot) - 15.0) / 1.0) ** 2
        row["patella"] += (max(0.0, abs(r["patella_ml_mm"]) - 4.0) / 1.0) ** 2
        row["patella"] += (max(0.0, abs(r["patella_tilt_deg"]) - 10.0) / 2.0) ** 2
        for g, lim in LIG_LIMIT.items():
            if g == "ACL" and f <= 0.5:
                lim = 0.15
            row["ligament"] += (max(0.0, r[f"lig_{g}_bw"] - lim) / 0.1) ** 2
        tot = sum(row.values())
        capf = ROW_CAP * math.tanh(tot / ROW_CAP) / tot if tot > 0 else 1.0
        for k, v in row.items():
            t[k] += v * capf * scale
    # anterior motion of both TF contacts, medial more than lateral
    if len(got) >= 2:
        a, b = got[0], got[-1]
        dmed = b["ap_medial_mm"] - a["ap_medial_mm"]
        dlat = b["ap_lateral_mm"] - a["ap_lateral_mm"]
        t["ap"] += (max(0.0, 1.0 - dlat) / 2.0) ** 2          # lateral anterior >= 1 mm
        t["ap"] += (max(0.0, 2.0 - dmed) / 2.0) ** 2          # medial anterior >= 2 mm
        t["ap"] += (max(0.0, dlat + 1.0 - dmed) / 2.0) ** 2   # medial > lateral by 1 mm
        # monotone: penalise posterior steps
        for p, q in zip(got[:-1], got[1:]):
            for c in ("ap_medial_mm", "ap_lateral_mm"):
                t["ap"] += 0.25 * (max(0.0, p[c] - q[c] - 0.5) / 1.0) ** 2
    last = got[-1] if got else None
    if last is not None and last["flexion_deg"] <= 0.5:
        t["quad"] += (out_of(last["quad_total_bw"], 0.5, 1.5) / 0.1) ** 2
    t["reg"] = REG_WEIGHT * 0.1 * float(np.sum((np.asarray(x) / 0.05) ** 2))
    return sum(t.values()), t


# ---------------------------------------------------------------- driver

class Evaluator:
    def __init__(self, args, names):
        self.args = args
        self.names = names
        self.base = BASE_TISSUES.read_text()
        self.log = Path(args.log)
        self.cache: dict[tuple, tuple[float, dict, int]] = {}
        self.best = (math.inf, None)
        self.n = 0
        self.work = Path(tempfile.mkdtemp(prefix="calib-"))
        self.fields = (["eval", "time_s", "wall_s"] + names +
                       ["score", "reached_deg", "rows", "rc", "miss", "contact",
                        "rotation", "ap", "patella", "ligament", "quad", "reg", "error"])
        if self.log.exists():
            with open(self.log) as fh:
                for r in csv.DictReader(fh):
                    if any(n not in r for n in names):
                        continue
                    key = self.key([float(r[n]) for n in names])
                    terms = {k: float(r[k]) for k in self.fields[len(names) + 7:-1]}
                    self.cache[key] = (float(r["score"]), terms, int(r["rows"]))
                    self.n = max(self.n, int(r["eval"]))
                    if float(r["score"]) < self.best[0]:
                        self.best = (float(r["score"]), [float(r[n]) for n in names])
            print(f"resumed {len(self.cache)} cached evaluations from {self.log}", flush=True)
        else:
            self.log.parent.mkdir(parents=True, exist_ok=True)
            with open(self.log, "w", newline="") as fh:
                csv.writer(fh).writerow(self.fields)

    @staticmethod
    def key(x):
        return tuple(round(float(v), 6) for v in x)

    def tissues_for(self, x) -> str:
        return shifted_tissues(self.base, bundle_shifts(self.names, x))

    def __call__(self, x):
        x = np.clip(np.asarray(x, float), -BOUND, BOUND)
        k = self.key(x)
        if k in self.cache:
            return self.cache[k][0]
        t0 = time.time()
        tf = self.work / "cand.toml"
        tf.write_text(self.tissues_for(x))
        out = self.work / "out"
        if (out / "statics.csv").exists():
            (out / "statics.csv").unlink()
        rows, rc, err = run_statics(self.args.knee, tf, out, self.args.step,
                                    self.args.timeout, self.args.extra)
        s, terms = score(rows, x, self.args.step)
        self.n += 1
        reached = rows[-1]["flexion_deg"] if rows else float("nan")
        self.cache[k] = (s, terms, len(rows))
        with open(self.log, "a", newline="") as fh:
            csv.writer(fh).writerow(
                [self.n, f"{time.time():.0f}", f"{time.time() - t0:.1f}"] +
                [f"{v:.6f}" for v in x] +
                [f"{s:.4f}", reached, len(rows), rc] +
                [f"{terms[c]:.4f}" for c in self.fields[len(self.names) + 7:-1]] +
                [err.replace(",", ";")[:200]])
        mark = ""
        if s < self.best[0]:
            self.best = (s, list(x))
            mark = " *"
        print(f"[{self.n:4d}] {s:9.3f} reached {reached:5.1f} "
              + " ".join(f"{n}={v:+.3f}" for n, v in zip(self.names, x) if abs(v) > 5e-4)
              + f"  ({time.time() - t0:.1f}s){mark}", flush=True)
        return s


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--knee", default=os.environ.get("KNEE", str(REPO / "target" / "release" / "knee")))
    ap.add_argument("--log", default=str(HERE / "calibrate_log.csv"))
    ap.add_argument("--best-out", default=str(HERE / "best_tissues.toml"))
    ap.add_argument("--params", default=",".join(p for p in PARAMS if p != "dMCL"))
    ap.add_argument("--step", type=int, default=10)
    ap.add_argument("--timeout", type=float, default=180.0)
    ap.add_argument("--method", default="Nelder-Mead", choices=["Nelder-Mead", "Powell"])
    ap.add_argument("--maxfev", type=int, default=300)
    ap.add_argument("--simplex-step", type=float, default=0.04)
    ap.add_argument("--start", nargs="*", default=[], help="NAME=VALUE starting shifts (default 0)")
    ap.add_argument("--eval", nargs="*", default=None, help="evaluate one point NAME=VALUE ... and exit")
    ap.add_argument("--write-best", action="store_true", help="write the log's best point's tissue file and exit")
    ap.add_argument("--extra", nargs="*", default=[], help="extra args passed to knee statics")
    args = ap.parse_args()
    names = [p for p in args.params.split(",") if p]
    for n in names:
        assert n in PARAMS, n

    def parse(kvs):
        x = np.zeros(len(names))
        for kv in kvs:
            k, v = kv.split("=")
            x[names.index(k)] = float(v)
        return x

    ev = Evaluator(args, names)
    if args.write_best:
        s, xb = ev.best
        print(f"best logged score {s:.4f}: " + " ".join(f"{n}={v:+.4f}" for n, v in zip(names, xb)))
        print("terms", ev.cache[ev.key(xb)][1])
        Path(args.best_out).write_text(ev.tissues_for(np.asarray(xb)))
        print("wrote", args.best_out)
        return
    if args.eval is not None:
        x = parse(args.eval)
        s = ev(x)
        print(s, ev.cache[ev.key(np.clip(x, -BOUND, BOUND))][1])
        return
    x0 = parse(args.start)
    ev(x0)
    try:
        if args.method == "Nelder-Mead":
            sim = [x0]
            for i in range(len(names)):
                e = x0.copy()
                e[i] += args.simplex_step if x0[i] + args.simplex_step <= BOUND else -args.simplex_step
                sim.append(e)
            from scipy.optimize import minimize
            res = minimize(ev, x0, method="Nelder-Mead",
                           bounds=[(-BOUND, BOUND)] * len(names),
                           options={"initial_simplex": np.array(sim), "maxfev": args.maxfev,
                                    "xatol": 2e-3, "fatol": 1e-2, "adaptive": True})
        else:
            from scipy.optimize import minimize
            res = minimize(ev, x0, method="Powell", bounds=[(-BOUND, BOUND)] * len(names),
                           options={"maxfev": args.maxfev, "xtol": 2e-3, "ftol": 1e-3})
        print(res.message)
    except KeyboardInterrupt:
        print("interrupted")
    s, xb = ev.best
    print(f"best score {s:.4f}: " + " ".join(f"{n}={v:+.4f}" for n, v in zip(names, xb)))
    print("terms", ev.cache[ev.key(xb)][1])
    Path(args.best_out).write_text(ev.tissues_for(np.asarray(xb)))
    print("wrote", args.best_out)


if __name__ == "__main__":
    main()
