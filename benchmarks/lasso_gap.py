"""How far the returned lassos are from the cheapest lasso of the WTS (docs/automata.md, "What is minimised").

The engine minimises ``tau(entry) + period`` over lassos of the *product*, shortens the run it found, and then,
on small systems, enumerates the system's cheaper lassos (:mod:`mitlplan.wts.cheapest`). This script draws
random small WTS and formulas (seeded), plans with ``find_accepting_run``, and compares the cost with the
cheapest lasso of at most ``--max-len`` states found by enumerating every lasso of the WTS and judging it with
``holds``. It prints how many feasible cases cost more, and the largest gaps. ``--product-only`` turns the
enumeration off, to show what it adds.

    python benchmarks/lasso_gap.py                 # 600 cases, seed 0
    python benchmarks/lasso_gap.py --product-only  # without the enumeration
    python benchmarks/lasso_gap.py --cases 2000 --seed 1
    python benchmarks/lasso_gap.py --stretch 4     # interval endpoints four times as long
"""

from __future__ import annotations

import argparse
import itertools
import random
import warnings
from fractions import Fraction

from mitlplan import WTS, SearchBudgetExceeded, find_accepting_run, holds
from mitlplan.logic import ast
from mitlplan.wts import cheapest

ATOMS = ["p", "q"]
DURATIONS = [Fraction(1, 2), Fraction(1), Fraction(3, 2), Fraction(2)]


def random_interval(rng: random.Random, stretch: int = 1) -> ast.Interval:
    """A random interval; its endpoints are multiplied by ``stretch`` (--stretch: longer windows, costlier lassos)."""
    lo = Fraction(rng.randint(0, 6), 2) * stretch
    hi = lo + Fraction(rng.randint(1, 6), 2) * stretch
    kind = rng.choice(["closed", "open", "ropen", "punctual", "unbounded"])
    return {"closed": ast.Interval(lo, hi, True, True), "open": ast.Interval(lo, hi, False, False),
            "ropen": ast.Interval(lo, hi, True, False), "punctual": ast.Interval(lo, lo, True, True),
            "unbounded": ast.Interval(lo, None, True, False)}[kind]  # fmt: skip


def random_formula(rng: random.Random, leaves: int, stretch: int = 1) -> ast.Formula:
    if leaves <= 1:
        return rng.choice([ast.Atom(a) for a in ATOMS] + [ast.TRUE])
    kind = rng.choice(["not", "and", "or", "F", "G", "U", "R", "X"])
    if kind in ("not", "F", "G", "X"):
        arg = random_formula(rng, leaves - 1, stretch)
        return ast.Not(arg) if kind == "not" else {"F": ast.Eventually, "G": ast.Always, "X": ast.Next}[kind](
            random_interval(rng, stretch), arg)  # fmt: skip
    split = rng.randint(1, leaves - 1)
    left, right = random_formula(rng, split, stretch), random_formula(rng, leaves - split, stretch)
    if kind in ("and", "or"):
        return (ast.And if kind == "and" else ast.Or)(left, right)
    return (ast.Until if kind == "U" else ast.Release)(random_interval(rng, stretch), left, right)


def random_wts(rng: random.Random) -> WTS:
    states = [f"s{i}" for i in range(rng.randint(1, 4))]
    transitions = [(s, t, rng.choice(DURATIONS)) for s in states for t in states if rng.random() < 1 / 3]
    labels = {s: set(rng.sample(ATOMS, rng.randint(0, 2))) for s in states}
    return WTS(states=states, initial=[states[0]], transitions=transitions, labels=labels)


def cheapest_lasso(T: WTS, phi: ast.Formula, max_len: int) -> Fraction | None:
    best = None
    for length in range(1, max_len + 1):
        for states in itertools.product(T.states, repeat=length):
            if states[0] not in T.initial or any(
                not any(t.target == b for t in T.successors(a)) for a, b in zip(states, states[1:], strict=False)
            ):
                continue
            for loop_start in range(length):
                if not any(t.target == states[loop_start] for t in T.successors(states[-1])):
                    continue
                word = T.word(list(states), loop_start=loop_start)
                if holds(phi, word):
                    cost = word.loop[0][1] + word.period
                    best = cost if best is None or cost < best else best
    return best


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=600)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--max-len", type=int, default=5)
    parser.add_argument("--product-only", action="store_true", help="no enumeration of the system's lassos")
    parser.add_argument("--stretch", type=int, default=1, help="multiply the formulas' interval endpoints")
    parser.add_argument("--timeout", type=float, default=20.0, help="seconds per search (then it is skipped)")
    args = parser.parse_args()
    if args.product_only:
        cheapest.MAX_STATES = 0
    enumerated = 0
    rng = random.Random(args.seed)
    feasible = worse = exhausted = 0
    gaps = []
    for _ in range(args.cases):
        T, phi = random_wts(rng), random_formula(rng, rng.randint(1, 5), args.stretch)
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            try:
                run = find_accepting_run(T, phi, timeout=args.timeout)
            except SearchBudgetExceeded:
                exhausted += 1
                continue
        if run is None:
            continue
        feasible += 1
        enumerated += run.stats["lasso_optimal_over"] == "system"
        best = cheapest_lasso(T, phi, args.max_len)
        if best is not None and run.cost > best:
            worse += 1
            gaps.append((run.cost - best, str(phi), run.cost, best))
    print(f"{args.cases} cases, {feasible} feasible; returned lasso costlier than the cheapest lasso of "
          f"<= {args.max_len} states in {worse} ({100 * worse / max(feasible, 1):.1f}%); "
          f"the system's lassos enumerated in {enumerated}; {exhausted} over the {args.timeout:g} s budget")
    for _gap, text, cost, best in sorted(gaps, reverse=True)[:8]:
        print(f"  {text:<50} returned {cost}  cheapest {best}")


if __name__ == "__main__":
    main()
