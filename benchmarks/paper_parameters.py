"""The documented search for the practical parameters of the paper's example (docs/paper-example.md).

Run: ``/work/venv/bin/python benchmarks/paper_parameters.py [--timeout 20]``; ``--certified`` prints what the
theorems demand (``check_parameters`` / ``abstraction_bounds``) instead, ``--certified-run LAM`` also attempts the
certified problem (edge_laplacian bound, R = 30) with a 60 s search budget (run it under ``timeout``).

For every ``cell_size`` x ``lam`` the scenario ``examples/paper_acc2017.yaml`` is solved (practical mode, dt = 0.2,
horizon 11, strategy ``auto``) with a per-run time limit; combinations that exceed it are reported as
``budget_exhausted`` and skipped. The table gives status, whether the plan is verified (consistency, formulas,
landing, ``|v_i| <= v_max``), which closed-loop realisation was used (``law``: the paper's transition law; ``opt``:
the optimal inputs, used when the law fails), ``max |v_i|/v_max`` per agent for it, the law's largest ratio, met
times, seconds and product states.
"""

from __future__ import annotations

import argparse
import copy
import time
from pathlib import Path

import yaml

from mitlplan.exact import format_fraction
from mitlplan.io.scenario import parse_scenario
from mitlplan.team.plan import synthesize

EXAMPLE = Path(__file__).resolve().parents[1] / "examples" / "paper_acc2017.yaml"


def run(base: dict, cell_size: float, lam: float, timeout: float, strategy: str) -> dict:
    data = copy.deepcopy(base)
    data["abstraction"].update(cell_size=cell_size, lam=lam)
    problem = parse_scenario(data, source=f"cell_size={cell_size}, lam={lam}").problem()
    t0 = time.perf_counter()
    plan = synthesize(problem, strategy=strategy, timeout=timeout, max_states=5_000_000)
    seconds = time.perf_counter() - t0
    return {
        "cells": problem.decomposition.n_cells,
        "status": plan.status,
        "method": plan.method,
        "verified": plan.verified,
        "ratios": [a.max_input_ratio for a in plan.agents],
        "met": [None if a.met_time is None else format_fraction(a.met_time) for a in plan.agents],
        "seconds": seconds,
        "states": plan.stats.get("product_states"),
        "failures": list(plan.verification),
        "law": plan.stats.get("realisation", {}).get("transition_law_max_ratio"),
        "by": {"transition law": "law", "optimal inputs": "opt"}.get(
            plan.stats.get("realisation", {}).get("used"), "-"
        ),
    }


def certified(run_lam: float | None) -> None:
    import math
    from fractions import Fraction

    from mitlplan.dynamics import CoupledSystem
    from mitlplan.dynamics.bounds import abstraction_bounds, check_parameters

    s = CoupledSystem(3, [(0, 1), (1, 2)], v_max=10)
    print(f"lambda_2 {s.lambda2:.6g}, K_2 {s.K2:.6g}, ||D^T|| {s.incidence_norm:.6g}")
    starts = [[-6, 0], [0, 6], [6, 0]]  # the paper's start points: ||D^T x0|| = 12
    print(check_parameters(s, R=10, lam=0.6, dmax=math.sqrt(2), dt=0.2, x0=starts))
    for bound, R in (("theorem1", 120.001), ("edge_laplacian", 30.0)):
        for lam in (0.0, 0.3, 0.6):
            b = abstraction_bounds(s, R, lam, bound=bound)
            dmax, dt = b.suggest()
            lo, hi = b.dt_interval(dmax)
            side = dmax / math.sqrt(2)
            n = math.ceil(20 / side) ** 2
            print(
                f"{bound:<15} R={R:<8g} lam={lam:<4g} M={b.M:.4g} L={b.L:g} dmax_max={b.dmax_max:.4g} "
                f"dmax={dmax:.4g} dt={dt} in [{lo:.4g},{hi:.4g}] cells/agent={n} joint={n**3:.3g} "
                f"steps(1.8 s)={math.ceil(Fraction(18, 10) / dt)} radius/side={lam * 10 * float(dt) / side:.3g}"
            )
    if run_lam is None:
        return
    b = abstraction_bounds(s, 30, run_lam, bound="edge_laplacian")
    dmax, dt = b.suggest()
    data = yaml.safe_load(EXAMPLE.read_text(encoding="utf-8"))
    data["abstraction"] = {"lam": run_lam, "dmax": dmax, "dt": str(dt), "mode": "certified", "R": 30,
                           "bound": "edge_laplacian"}  # fmt: skip
    data["horizon"] = math.ceil(Fraction(18, 10) / dt)
    t0 = time.perf_counter()
    problem = parse_scenario(data).problem()
    print(
        f"certified run: dmax {dmax:.5g}, dt {dt}, horizon {data['horizon']}, "
        f"cells {problem.decomposition.n_cells}, build {time.perf_counter() - t0:.1f} s",
        flush=True,
    )
    print(problem.parameter_report(), flush=True)
    t0 = time.perf_counter()
    plan = synthesize(problem, strategy="auto", timeout=60)
    print(f"{time.perf_counter() - t0:.1f} s\n{plan.summary()}\n{plan.message[:2000]}", flush=True)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--cell-sizes", type=float, nargs="+", default=[2, 1.5, 1, 0.8])
    ap.add_argument("--lams", type=float, nargs="+", default=[0.3, 0.4, 0.5, 0.6, 0.7, 0.8])
    ap.add_argument("--timeout", type=float, default=20.0, help="seconds of search per combination")
    ap.add_argument("--strategy", default="auto")
    ap.add_argument("--certified", action="store_true", help="print the certified-mode parameters instead")
    ap.add_argument("--certified-run", type=float, default=None, metavar="LAM", help="also attempt a certified run")
    args = ap.parse_args()
    if args.certified or args.certified_run is not None:
        certified(args.certified_run)
        return
    base = yaml.safe_load(EXAMPLE.read_text(encoding="utf-8"))
    head = (
        f"{'cell':>5} {'cells':>5} {'lam':>4} {'status':<16} {'verif':<5} {'by':<4} {'max|v|/v_max (a1,a2,a3)':<24} "
        f"{'law max':>7} {'met (a1,a2,a3) s':<18} {'seconds':>8} {'states':>8}"
    )
    print(head)
    print("-" * len(head))
    for cs in args.cell_sizes:
        for lam in args.lams:
            r = run(base, cs, lam, args.timeout, args.strategy)
            ratios = ",".join(f"{x:.3f}" for x in r["ratios"]) or "-"
            met = ",".join("-" if m is None else m for m in r["met"]) or "-"
            states = "-" if r["states"] is None else str(r["states"])
            print(
                f"{cs:>5g} {r['cells']:>5} {lam:>4g} {r['status']:<16} {str(r['verified']):<5} {r['by']:<4} "
                f"{ratios:<24} "
                f"{'-' if r['law'] is None else format(r['law'], '.3f'):>7} {met:<18} {r['seconds']:>8.2f} {states:>8}",
                flush=True,
            )
            for f in r["failures"][:2]:
                print(f"      check failed: {f[:110]}", flush=True)


if __name__ == "__main__":
    main()
