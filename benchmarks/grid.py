"""Single-agent grid benchmark (issue 3): N x N 4-neighbour grid, unit durations.

Task: G F r1 & G F r2 & G F r3 & F r4 & G !obs (the standard LTL benchmark of multi-robot planners), plus timed
variants. Prints seconds and product states for the exact engine (``search_accepting_run``, ``method="auto"``:
on the fly first, then the dense product of ``mitlplan.wts.dense`` when the search is long; the column "by"
says which answered; "product" is the optimal product-lasso cost before the returned run is shortened) and,
in the same run, for the baseline "explicit product first, then search" (the whole reachable product is built
node by node, then searched). Runs shorter than 1 s are timed three times, both
sides alike, and the fastest is shown.

    python benchmarks/grid.py            # N = 10 20 40 100 200
    python benchmarks/grid.py 10 20 40   # chosen sizes
    python benchmarks/grid.py --automaton-share 10 20   # the automaton's steps' part of the engine's time
"""

from __future__ import annotations

import time
from functools import partial

from mitlplan import WTS, parse_mitl
from mitlplan.automata.alternating import FormulaAutomaton
from mitlplan.wts.search import Budget, WTSView, _Product, lasso_search, search_accepting_run

TASKS = {
    "LTL": "G F r1 & G F r2 & G F r3 & F r4 & G !obs",
    "response": "G (r1 -> F[0,30] r2)",
    "window": "F[10,20] r4 & G[0,50] !obs",
}


def grid(n: int) -> WTS:
    states = [(i, j) for i in range(n) for j in range(n)]
    transitions = []
    for i, j in states:
        for di, dj in ((1, 0), (-1, 0), (0, 1), (0, -1)):
            a, b = i + di, j + dj
            if 0 <= a < n and 0 <= b < n:
                transitions.append(((i, j), (a, b), 1))
    labels = {(0, n - 1): {"r1"}, (n - 1, n - 1): {"r2"}, (n - 1, 0): {"r3"}, (n // 2, n // 2): {"r4"},
              (n // 2, n // 2 - 1): {"obs"}}  # fmt: skip
    return WTS(states=states, initial=[(0, 0)], transitions=transitions, labels=labels)


def explicit_baseline(T: WTS, phi) -> tuple[float, int, object]:
    """Build the whole reachable product explicitly (BFS), then search the stored graph."""
    start = time.perf_counter()
    budget = Budget(None, None)
    scale = 1
    product = _Product(WTSView(T), FormulaAutomaton(phi, scale=scale), scale, budget, T.durations())
    initial = product.initial(breakpoint=True)
    graph: dict = {}
    queue = list(initial)
    seen = set(queue)
    while queue:
        node = queue.pop()
        edges = product.successors(node, breakpoint=True)
        graph[node] = edges
        for nxt, _, _ in edges:
            if nxt not in seen:
                seen.add(nxt)
                queue.append(nxt)
    found = lasso_search(initial, graph.__getitem__, lambda n: not n[2], Budget(None, None))
    return time.perf_counter() - start, len(graph), found


def best_of(run, *, repeats: int = 3, long: float = 1.0):
    """``(seconds, result)``: the fastest of ``repeats`` runs, or of one run when it takes over ``long`` seconds
    (the same rule for the engine and the baseline: short runs are dominated by timer and machine noise)."""
    best, result = None, None
    for _ in range(repeats):
        t0 = time.perf_counter()
        result = run()
        seconds = time.perf_counter() - t0
        best = seconds if best is None else min(best, seconds)
        if seconds > long:
            break
    return best, result


def main(sizes: list[int]) -> None:
    print(f"{'task':<9} {'N':>4} {'cells':>7} | {'engine s':>9} {'states':>9} {'cost':>6} {'product':>7} {'by':>10} | "
          f"{'explicit s':>10} {'states':>9} | {'speed-up':>8}")  # fmt: skip
    for name, text in TASKS.items():
        phi = parse_mitl(text)
        for n in sizes:
            T = grid(n)
            engine_s, result = best_of(partial(search_accepting_run, T, phi, max_states=None))
            cost = "none" if result.run is None else str(result.run.cost)
            product_cost = result.stats.get("product_lasso_cost", "-")
            base_s, (_, base_states, _) = best_of(partial(explicit_baseline, T, phi))
            base = f"{base_s:>10.3f} {base_states:>9}"
            speed = f"{base_s / engine_s:>7.1f}x"
            engine = f"{engine_s:>9.3f} {result.stats['product_states']:>9} {cost:>6} {product_cost:>7}"
            print(f"{name:<9} {n:>4} {n * n:>7} | {engine} {result.stats['method']:>10} | {base} | {speed}",
                  flush=True)  # fmt: skip


def automaton_share(sizes: list[int]) -> None:
    """How much of the engine's time on the ``LTL`` task the automaton's steps take (which the baseline computes
    too): ``_Product._automaton_steps`` timed by a wrapper, fastest of five runs."""
    from mitlplan.wts import search

    plain_steps = search._Product._automaton_steps
    spent = [0.0, 0]

    def timed(self, *args):
        t0 = time.perf_counter()
        out = plain_steps(self, *args)
        spent[0] += time.perf_counter() - t0
        spent[1] += 1
        return out

    phi = parse_mitl(TASKS["LTL"])
    for n in sizes:
        T = grid(n)
        engine, _ = best_of(partial(search_accepting_run, T, phi, max_states=None), repeats=5)
        search._Product._automaton_steps = timed
        try:
            rows = []
            for _ in range(5):
                spent[:] = [0.0, 0]
                t0 = time.perf_counter()
                search_accepting_run(T, phi, max_states=None)
                rows.append((time.perf_counter() - t0, spent[0], spent[1]))
        finally:
            search._Product._automaton_steps = plain_steps
        total, steps, calls = min(rows)
        print(f"LTL N={n}: engine {engine * 1e3:.2f} ms; timed run {total * 1e3:.2f} ms, of which the automaton's "
              f"steps {steps * 1e3:.2f} ms ({calls} calls)")


if __name__ == "__main__":
    import argparse

    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("sizes", nargs="*", type=int, help="grid sizes N (default: 10 20 40 100 200; 10 20 with "
                                                        "--automaton-share)")  # fmt: skip
    ap.add_argument("--automaton-share", action="store_true", help="the automaton's steps' part of the engine's time")
    args = ap.parse_args()
    if args.automaton_share:
        automaton_share(args.sizes or [10, 20])
    else:
        main(args.sizes or [10, 20, 40, 100, 200])
