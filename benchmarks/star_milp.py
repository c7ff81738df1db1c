"""Do the spread-out stars of ``benchmarks/team.py`` have plans? The integer program of ``strategy="milp"``.

No other strategy of the library finds a plan for ``star6_20x20`` and larger (docs/benchmarks.md, team synthesis),
and the centralized search does not finish. This script decides those instances with
``mitlplan.team.integer.integer_program_synthesis`` (HiGHS through ``scipy.optimize.milp``; docs/automata.md, "Team
synthesis as an integer program"), whose relaxation of ``Post`` contains every transition of the abstraction and
whose runs are checked with the exact ``Post``: "infeasible" proves that the abstraction has no consistent joint run
meeting every task, and a run proves that it has one. Each run is then checked with ``holds`` on every agent's
sampled word and by step 5 (``verify_run``: closed-loop simulation, ``|v| <= v_max``).

``--objective motion`` asks for a run of least total motion instead of the first one found: smoother runs need
less input, and the first run usually fails step 5 at the hub. With ``--limit`` reached first, the best run found
so far ("incumbent").

    python benchmarks/star_milp.py                                   # star4 .. star10 on 20x20, star10 on 50x50
    python benchmarks/star_milp.py star6_20x20 --objective motion --limit 300
    python benchmarks/star_milp.py --transitions flow
"""

from __future__ import annotations

import argparse
import re
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
from team import family  # noqa: E402

from mitlplan.errors import SearchBudgetExceeded  # noqa: E402
from mitlplan.io.scenario import parse_scenario  # noqa: E402
from mitlplan.logic.semantics import holds  # noqa: E402
from mitlplan.logic.words import TimedWord  # noqa: E402
from mitlplan.team.integer import OBJECTIVES, integer_program_synthesis  # noqa: E402
from mitlplan.team.plan import verify_run  # noqa: E402


def decide(name: str, *, transitions: str, lam: float | None, objective: str, limit: float) -> None:
    match = re.fullmatch(r"(star|path|formation)(\d+)_(\d+)x\3", name)
    if not match:
        raise SystemExit(f"star_milp.py: an instance such as star6_20x20, not {name!r}")
    data = family(int(match[2]), match[1], int(match[3]))
    data["abstraction"]["transitions"] = transitions
    if lam is not None:
        data["abstraction"]["lam"] = lam
    problem = parse_scenario(data).problem()
    model = problem.team_model()
    start = time.perf_counter()
    try:
        outcome = integer_program_synthesis(problem, model, timeout=limit, objective=objective)
    except SearchBudgetExceeded as exc:
        print(f"{name:18s} {exc.stats.get('cuts', '-'):>4} undecided: {exc} {time.perf_counter() - start:8.1f}")
        return
    seconds = time.perf_counter() - start
    st = outcome.stats
    if outcome.run is None:
        print(f"{name:18s} {st['cuts']:4d} infeasible: no run {seconds:8.1f}  {st['solves']:6d}")
        return
    run = outcome.run
    satisfied = all(
        holds(agent.formula, TimedWord.finite([(model.label(i, c), k * model.dt) for k, c in enumerate(run.agent(i))]))
        for i, agent in enumerate(problem.agents)
    )
    plan = verify_run(problem, run, method=outcome.method, model=model)
    used = plan.stats.get("realisation", {})
    law, opt = used.get("transition_law_max_ratio"), used.get("optimal_inputs_max_ratio")
    found = "optimal" if st["highs_status"] == 0 else "incumbent"
    law, opt = ("-" if v is None else f"{v:.3f}" for v in (law, opt))
    print(f"{name:18s} {st['cuts']:4d} run ({found:9s}) {seconds:8.1f}  {st['solves']:6d} {str(satisfied):9s} "
          f"{str(plan.verified):8s} {law:>7s} {opt:>7s}")


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("instances", nargs="*", default=["star4_20x20", "star6_20x20", "star8_20x20", "star10_20x20",
                                                     "star10_50x50"])  # fmt: skip
    ap.add_argument("--transitions", default="paper", choices=("paper", "flow"))
    ap.add_argument("--lam", type=float, default=None, help="instead of the family's 0.6")
    ap.add_argument("--objective", default="none", choices=OBJECTIVES)
    ap.add_argument("--limit", type=float, default=300.0, help="seconds per instance")
    args = ap.parse_args()
    print(f"== integer program (strategy 'milp'), transitions {args.transitions}, objective {args.objective}, "
          f"limit {args.limit:g} s; then holds and step 5 (law / optimal inputs: max |v|/v_max)")
    print(f"{'instance':18s} cuts status {'':12s}{'seconds':>8s}  solves formulas verified law max opt max")
    for name in args.instances:
        decide(name, transitions=args.transitions, lam=args.lam, objective=args.objective, limit=args.limit)


if __name__ == "__main__":
    main()
