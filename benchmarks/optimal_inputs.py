"""Benchmark of the optimal inputs (mitlplan.control.optimal): seconds against the run's length, interior point
(the library's choice) beside the dual simplex, in one process.

Run: ``/work/venv/bin/python benchmarks/optimal_inputs.py [--steps 50 100 200] [--simplex-max 100]``. A star of five
agents on ``[0, 20]^2`` in unit cells, every agent holding its cell, ``dt = 0.2``, two sub-steps. Prints a table;
asserts nothing. Results in ``docs/abstraction.md`` ("Optimal inputs").
"""

from __future__ import annotations

import argparse
import time

import mitlplan.control.optimal as optimal
from mitlplan.abstraction import decompose
from mitlplan.dynamics import CoupledSystem


def timed(steps: int, method: str) -> tuple[float, float, bool]:
    """``(seconds in all, seconds in linprog, ok)`` for one run with the given HiGHS method."""
    system = CoupledSystem(5, [(0, 1), (0, 2), (0, 3), (0, 4)], v_max=10)
    dec = decompose([(0, 20), (0, 20)], cell_size=1)
    plan = [(210, 190, 230, 209, 211)] * (steps + 1)
    x0 = [dec.centre(c) for c in plan[0]]
    original = optimal.linprog
    spent = [0.0]

    def linprog(*args, **kwargs):
        kwargs["method"] = method
        t0 = time.perf_counter()
        try:
            return original(*args, **kwargs)
        finally:
            spent[0] += time.perf_counter() - t0

    optimal.linprog = linprog
    try:
        t0 = time.perf_counter()
        res = optimal.optimal_inputs(system, dec, plan, x0, dt="0.2")
        return time.perf_counter() - t0, spent[0], res.ok
    finally:
        optimal.linprog = original


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__)
    ap.add_argument("--steps", type=int, nargs="*", default=[50, 100, 200])
    ap.add_argument("--simplex-max", type=int, default=100, help="skip the simplex above this many steps")
    args = ap.parse_args()
    print(f"{'steps':>6} {'method':<10} {'seconds':>8} {'linprog s':>9} {'ok':>5}")
    for steps in args.steps:
        for method in ("highs-ipm", "highs-ds"):
            if method == "highs-ds" and steps > args.simplex_max:
                print(f"{steps:>6} {method:<10} {'skipped':>8}")
                continue
            total, lp, ok = timed(steps, method)
            print(f"{steps:>6} {method:<10} {total:>8.2f} {lp:>9.2f} {ok!s:>5}", flush=True)


if __name__ == "__main__":
    main()
