"""Command line: parse arguments, call the library, print. Errors go to stderr with exit status 2."""

from __future__ import annotations

import argparse
import logging
import math
import sys
import warnings
from collections.abc import Callable, Sequence
from pathlib import Path

from .errors import MitlplanError, ScenarioError

log = logging.getLogger("mitlplan")


def _cmd_parse(args: argparse.Namespace) -> int:
    from .exact import format_fraction
    from .logic.ast import atoms, horizon, nnf
    from .logic.parser import parse_mitl

    phi = parse_mitl(args.formula)
    h = horizon(phi)
    print(f"formula:  {phi}")
    print(f"nnf:      {nnf(phi)}")
    print(f"atoms:    {', '.join(sorted(atoms(phi))) or '(none)'}")
    print(f"horizon:  {'unbounded' if h is None else format_fraction(h)}")
    print(f"MITL:     {'yes' if phi.is_mitl() else 'no (punctual intervals)'}")
    return 0


def _read_structured(path: str) -> object:
    file = Path(path)
    if not file.exists():
        raise MitlplanError(f"file {path!r} does not exist")
    from .io.results import load_json, load_yaml, read_text

    text = read_text(file, MitlplanError)
    if file.suffix.lower() in (".yaml", ".yml"):
        import yaml

        try:
            return load_yaml(text, name=path)
        except yaml.YAMLError as exc:
            raise MitlplanError(f"{path}: not valid YAML: {exc}") from None
    try:
        return load_json(text)
    except ValueError as exc:  # json.JSONDecodeError is one
        raise MitlplanError(f"{path}: not valid JSON: {exc}") from None


def _from_file(path: str, read):
    """``read(data)`` of the file's data, its errors prefixed with the file's name (as a scenario's are)."""
    data = _read_structured(path)
    try:
        return read(data)
    except MitlplanError as exc:
        raise MitlplanError(f"{path}: {exc}") from None


def _parse_formula_argument(text: str):
    """The formula argument parsed; a syntax error in what names an existing file says the arguments may be
    swapped (``check`` takes the formula first)."""
    from .errors import MITLSyntaxError
    from .logic.parser import parse_mitl

    try:
        return parse_mitl(text)
    except MITLSyntaxError as exc:
        try:
            a_file = bool(text.strip()) and Path(text).is_file()
        except (OSError, ValueError):  # too long for a file name, a NUL byte: not a file
            a_file = False
        if a_file:
            raise MITLSyntaxError(f"{exc.reason} ({text!r} is a file: the formula comes first, then the file)",
                                  text=exc.text, position=exc.position) from None  # fmt: skip
        raise


def _cmd_check(args: argparse.Namespace) -> int:
    from .errors import warn_user
    from .logic.ast import atoms
    from .logic.parser import glued_operator_hint
    from .logic.semantics import holds
    from .logic.words import TimedWord

    phi = _parse_formula_argument(args.formula)
    word = _from_file(args.wordfile, TimedWord.from_json)
    missing = sorted(atoms(phi) - word.atoms())
    if missing:  # as plan warns for a WTS: often a typo
        warn_user(f"atoms {missing} of the formula label no position of the word (they are always false)"
                  f"{glued_operator_hint(phi, word.atoms())}")  # fmt: skip
    verdict = holds(phi, word, args.position)
    print(f"{'satisfied' if verdict else 'violated'}: {phi} at position {args.position} of {word}")
    return 0 if verdict else 1


def _check_positive_budget(key: str, value) -> None:
    """``--max-states`` and ``--timeout`` must be finite and > 0 when given (as in a scenario's synthesis section,
    docs/scenarios.md); one error naming the option."""
    if value is not None and not (math.isfinite(value) and value > 0):
        kind = "an int" if key == "max_states" else "a finite number of seconds"
        raise ValueError(f"--{key.replace('_', '-')} must be {kind} > 0, got {value!r}")


def _check_horizon_option(value) -> None:
    """``--horizon`` must be a whole number of transitions >= 0 when given."""
    if value is not None and value < 0:
        raise ValueError(f"--horizon must be a whole number of transitions >= 0, got {value}")


def _cmd_plan(args: argparse.Namespace) -> int:
    from .io.results import write_json_atomic
    from .logic.parser import parse_mitl
    from .wts.search import search_accepting_run
    from .wts.wts import WTS

    _check_positive_budget("max_states", args.max_states)
    _check_positive_budget("timeout", args.timeout)
    _check_horizon_option(args.horizon)
    _check_out_file("--json", args.json)
    wts = _from_file(args.wtsfile, WTS.from_dict)
    phi = parse_mitl(args.formula)
    from .errors import SearchBudgetExceeded
    from .io.progress import search_progress

    try:
        with search_progress("searching the product", quiet=args.quiet) as progress:
            result = search_accepting_run(wts, phi, horizon=args.horizon, max_states=args.max_states,
                                          timeout=args.timeout, progress=progress, method=args.method)  # fmt: skip
    except SearchBudgetExceeded as exc:
        # a budget running out is an outcome, as in ``solve``: status "budget_exhausted", exit status 1
        stats = exc.stats
        print(f"budget exhausted: {exc} ({stats.get('product_states', 0)} product states, "
              f"{stats.get('seconds', 0):.3f} s); no run found yet, and none ruled out")  # fmt: skip
        if args.json:
            data = {"status": "budget_exhausted", "reason": str(exc), "stats": stats}
            _write_file("--json", args.json, lambda out: write_json_atomic(out, data))
        return 1
    stats = result.stats
    summary = f"{stats['product_states']} product states, {stats['seconds']:.3f} s, {stats.get('method')} search"
    if result.run is None:
        print(f"infeasible: no run of {args.wtsfile} satisfies {phi} ({summary})")
        if "reason" in stats:
            print(f"  {stats['reason']}")
    else:
        print(f"run satisfying {phi} ({summary}):")
        print(result.run)
    if args.json:
        _write_file("--json", args.json, lambda out: write_json_atomic(out, run_to_json(result)))
    return 0 if result.run is not None else 1


def run_to_json(result) -> dict:
    """The JSON that ``mitlplan plan --json`` writes for a search result: status, statistics, and the run's
    formula, states, exact times (text), labels, loop start, period and cost.

    Examples
    --------
    >>> from mitlplan import WTS, parse_mitl, search_accepting_run
    >>> T = WTS(["a", "b"], ["a"], [("a", "b", "0.5"), ("b", "a", 1)], {"b": {"g"}})
    >>> out = run_to_json(search_accepting_run(T, parse_mitl("G F g")))
    >>> out["states"], out["times"], out["loop_start"], out["period"], out["cost"]
    (['a', 'b'], ['0', '0.5'], 0, '1.5', '1.5')
    """
    from .exact import format_fraction

    run = result.run
    out: dict = {"status": result.status, "stats": result.stats}
    if run is not None:
        out.update(
            formula=str(run.formula),
            states=[s if isinstance(s, (str, int)) and not isinstance(s, bool) else str(s) for s in run.states],
            times=[format_fraction(t) for t in run.times],
            labels=[sorted(run.word.labels_at(k)) for k in range(len(run.states))],
            loop_start=run.loop_start,
            period=None if run.period is None else format_fraction(run.period),
            cost=format_fraction(run.cost),
        )
    return out


PAPER_REPORTED_STEPS = {"a1": 6, "a2": 6, "a3": 5}  # Sec. simulation_results: 6 dt, 6 dt, 5 dt


def _check_out_path(option: str, out: str | None, *, folder: bool) -> None:
    """:func:`mitlplan.io.results.check_output_path` of an output option, before any work is done."""
    from .io.results import check_output_path

    if out is not None:
        try:
            check_output_path(out, folder=folder)
        except MitlplanError as exc:
            raise MitlplanError(f"{option} {exc}") from None


def _check_out_folder(out: str | None) -> None:
    _check_out_path("--out", out, folder=True)


def _check_out_file(option: str, out: str | None) -> None:
    _check_out_path(option, out, folder=False)


def _write_file(option: str, out: str, write) -> None:
    """``write(out)``, an OSError (permissions, a full disk) as one error naming the option."""
    try:
        write(out)
    except OSError as exc:
        raise MitlplanError(f"{option} {out}: cannot write {exc.filename or out} ({exc.strerror or exc})") from None


def _write_outputs(plan, out: str, *, figures: bool, title: str | None = None) -> list[str]:
    """:func:`mitlplan.io.outputs.write_outputs` into ``--out``, its error naming the option."""
    from .io.outputs import write_outputs

    try:
        return [str(p) for p in write_outputs(plan, out, figures=figures, title=title)]
    except MitlplanError as exc:
        raise MitlplanError(f"--out {exc}") from None


def _solve(scenario, args) -> int:
    from .io.progress import search_progress
    from .team.plan import synthesize

    if getattr(args, "figures", False) and not args.out:
        raise MitlplanError("--figures writes into the output folder: give --out DIR as well")
    _check_out_folder(args.out)

    transitions = getattr(args, "transitions", None)
    if transitions is not None:  # --transitions overrides abstraction.transitions
        from .io.scenario import Scenario

        spec = scenario.spec
        scenario = Scenario(spec.model_copy(update={"abstraction": spec.abstraction.model_copy(
            update={"transitions": transitions})}), scenario.source)  # fmt: skip
    with search_progress(f"building {scenario.name}", quiet=args.quiet) as progress:
        problem = scenario.problem(progress=progress)
    options = scenario.synthesis_options()
    for key in ("strategy", "max_states", "timeout", "realisation"):
        value = getattr(args, key, None)
        if key in ("max_states", "timeout"):
            _check_positive_budget(key, value)
        if value is not None:
            options[key] = value
    log.info("solving %s: %d agents, %d cells", scenario.name, len(problem.agents), problem.decomposition.n_cells)
    with search_progress(f"solving {scenario.name}", quiet=args.quiet) as progress:
        try:
            plan = synthesize(problem, progress=progress, **options)
        except ScenarioError as exc:  # the problem cannot be planned so (strategy milp's scope): name the file
            raise ScenarioError(f"{scenario.source}: {exc}") from None
    print(plan.summary())
    if not args.out:
        print("(nothing written: --out DIR writes plan.json and trajectories.csv)", file=sys.stderr)
    else:
        figures = getattr(args, "figures", False)
        for path in _write_outputs(plan, args.out, figures=figures, title=scenario.name):
            print(f"wrote {path}")
        _note_missing_figures(plan, figures)
    if plan.status == "solved" and not plan.verified:
        print("the plan is NOT verified (see the failed checks above): exit status 1")
    return 0 if plan.verified else 1


def _note_missing_figures(plan, figures: bool) -> None:
    """Say which of the figures asked for were not written, and why."""
    if not figures:
        return
    if plan.status != "solved":
        from .viz.report import FIGURES, drawable

        kinds = drawable(plan)
        drawn = ", ".join(kinds)
        missing = ", ".join(kind for kind, _h, _c in FIGURES if kind not in kinds)
        if not kinds:
            print(f"figures: the spatial ones need a 2-D workspace, the others a solved plan (the plan is "
                  f"{plan.status}); report.html written")  # fmt: skip
        else:
            print(f"figures: {drawn} and report.html written; {missing} and the animation need a solved plan (the "
                  f"plan is {plan.status})")  # fmt: skip
    elif plan.problem.decomposition.dim != 2:
        from .viz.report import FIGURES, SPATIAL

        spatial = ", ".join(kind for kind, _h, _c in FIGURES if kind in SPATIAL)
        dim = plan.problem.decomposition.dim
        print(f"figures: {spatial} and the animation need a 2-D workspace (this one has {dim} "
              f"{'axis' if dim == 1 else 'axes'}); the others and report.html written")  # fmt: skip


def _cmd_solve(args: argparse.Namespace) -> int:
    from .io.scenario import load_scenario

    return _solve(load_scenario(args.scenario), args)


def _cmd_demo(args: argparse.Namespace) -> int:
    from .exact import format_fraction
    from .io.scenario import builtin_example, load_scenario
    from .team.plan import synthesize

    _check_out_folder(args.out)
    scenario = load_scenario(builtin_example("paper_acc2017"))
    problem = scenario.problem()
    print("The paper's example (Nikou et al., ACC 2017, Sec. simulation_results): 3 coupled agents, path graph")
    print(f"a1 - a2 - a3, v_max = 10, dt = {format_fraction(problem.dt)}, horizon {problem.horizon} steps, "
          f"lam = {problem.lam}, {problem.decomposition.n_cells} cells (practical mode)\n")  # fmt: skip
    from .io.progress import search_progress

    with search_progress("solving the paper's example", quiet=args.quiet) as progress:
        plan = synthesize(problem, progress=progress, **scenario.synthesis_options())
    print(f"status: {plan.status} ({plan.method}); verified: {plan.verified}")
    print(f"{'agent':<6} {'formula':<20} {'met at':>13} {'paper':>13} {'max |v|/v_max':>14}")

    def at(t) -> str:  # a time and its number of steps
        return f"{format_fraction(t)} s ({format_fraction(t / problem.dt)} dt)"

    for rep in plan.agents:
        met = "-" if rep.met_time is None else at(rep.met_time)
        paper = PAPER_REPORTED_STEPS.get(rep.name)
        paper_text = "-" if paper is None else at(paper * problem.dt)
        print(f"{rep.name:<6} {str(rep.formula):<20} {met:>13} {paper_text:>13} {rep.max_input_ratio:>14.3f}")
    for failure in plan.verification:
        print(f"check failed: {failure}")
    seconds = plan.stats.get("stage_seconds", {})
    stages = ", ".join(f"{name} {value:.3f}" for name, value in seconds.items())
    print(f"\nsearch: {plan.stats.get('product_states')} product states; seconds per stage: {stages}")
    if args.out:
        for path in _write_outputs(plan, args.out, figures=not args.no_figures, title="The paper's example"):
            print(f"wrote {path}")
    return 0 if plan.verified else 1


def _cmd_tba(args: argparse.Namespace) -> int:
    from .automata.export import render_tba

    picture = args.output and Path(args.output).suffix.lower() in (".png", ".svg", ".pdf", ".jpg", ".jpeg")
    if picture and args.format != "dot":
        raise MitlplanError(f"{args.output}: a picture is drawn from the DOT text; use --format dot (the default), "
                            f"or a text file name for --format {args.format}")  # fmt: skip
    if args.max_locations is not None and args.max_locations < 1:
        raise ValueError(f"--max-locations must be a whole number >= 1, got {args.max_locations}")
    _check_out_file("--output", args.output)
    text = render_tba(args.formula, args.format, max_locations=args.max_locations)
    if picture:  # through Graphviz when `dot` is installed; else the .dot file beside it, and how to render it
        from .viz.graphviz import render_dot

        try:
            result = render_dot(text, args.output)
        except RuntimeError as exc:  # Graphviz itself failed (e.g. a format it was built without)
            raise MitlplanError(f"{args.output}: {exc}") from None
        print(result.message)
        return 0
    if args.output:
        from .io.results import write_text_atomic

        _write_file("--output", args.output, lambda out: write_text_atomic(out, text))
        print(f"wrote {args.output}")
    else:
        sys.stdout.write(text)
    return 0


def build_parser() -> argparse.ArgumentParser:
    """The command line's parser: global ``-v``/``-q`` (also accepted after the subcommand) and the subcommands.

    Examples
    --------
    >>> args = build_parser().parse_args(["solve", "scenario.yaml", "--strategy", "centralized", "-q"])
    >>> args.command, args.scenario, args.strategy, args.quiet_after
    ('solve', 'scenario.yaml', 'centralized', True)
    """
    from . import __version__

    parser = argparse.ArgumentParser(prog="mitlplan", description=__doc__)
    parser.add_argument("--version", action="version", version=f"mitlplan {__version__}")
    parser.add_argument("-v", "--verbose", action="count", default=0, help="log the stages (-vv for debug)")
    parser.add_argument("-q", "--quiet", action="store_true", help="no progress bars")
    # the same two options after the command too (mitlplan solve X -q), counted apart and added up in main
    common = argparse.ArgumentParser(add_help=False)
    common.add_argument("-v", "--verbose", dest="verbose_after", action="count", default=0, help="log the stages")
    common.add_argument("-q", "--quiet", dest="quiet_after", action="store_true", help="no progress bars")
    sub = parser.add_subparsers(dest="command", required=True)

    def command(name: str, **kwargs) -> argparse.ArgumentParser:
        return sub.add_parser(name, parents=[common], **kwargs)

    p = command("parse", help="print a formula normalized, its atoms, time horizon, negation normal form and "
                              "whether it is MITL")  # fmt: skip
    p.add_argument("formula")
    p.set_defaults(func=_cmd_parse)

    p = command("check", help="decide whether a timed word (JSON) satisfies a formula")
    p.add_argument("formula")
    p.add_argument("wordfile", help='JSON: {"prefix": [[labels, time], ...], "loop": [...], "period": P}')
    p.add_argument("--position", type=int, default=0, help="the position to evaluate at (default 0)")
    p.set_defaults(func=_cmd_check)

    p = command("plan", help="find a time-optimal run of a WTS (YAML/JSON) satisfying a formula")
    p.add_argument("wtsfile", help="WTS as YAML or JSON: states, initial, transitions, labels")
    p.add_argument("formula")
    p.add_argument("--horizon", type=int, default=None, help="finite run of at most K transitions")
    p.add_argument("--json", default=None, metavar="OUT",
                   help="also write the run as JSON (docs/automata.md, \"Files\"; missing folders are created)")
    p.add_argument("--max-states", type=int, default=2_000_000, help="product states (default 2,000,000)")
    p.add_argument("--timeout", type=float, default=None, help="seconds (default: none)")
    p.add_argument("--method", choices=("auto", "on-the-fly", "dense"), default="auto",
                   help="lasso search: on the fly, dense (vectorised product), or auto (default: on the fly first)")
    p.set_defaults(func=_cmd_plan)

    p = command("tba", help="write the explicit timed Büchi automaton of a formula (boolean combinations of F_I p, "
                            "G_I p, p U_I q, p R_I q, X_I p with propositional p, q)")  # fmt: skip
    p.add_argument("formula")
    p.add_argument("--format", choices=["dot", "tck", "uppaal"], default="dot", help="output format (default: dot)")
    p.add_argument("-o", "--output", default=None,
                   help="file to write (default: standard output; missing folders are created)")
    p.add_argument("--max-locations", type=int, default=None,
                   help="size limit of the construction (default 5,000 locations before merging)")
    p.set_defaults(func=_cmd_tba)

    p = command("solve", help="plan and verify a team scenario (YAML)")
    p.add_argument("scenario")
    p.add_argument("--out", default=None, help="folder for plan.json, trajectories.csv and figures (default: "
                                               "write nothing, print the summary only)")  # fmt: skip
    p.add_argument("--figures", action="store_true", help="also write PNG and SVG figures, an animation and "
                                                          "report.html")  # fmt: skip
    p.add_argument("--strategy", default=None,
                   choices=["auto", "paper", "best_response", "repair", "prioritized", "centralized", "milp"])
    p.add_argument("--max-states", type=int, default=None, help="product states (default: the scenario's)")
    p.add_argument("--timeout", type=float, default=None, help="seconds (default: the scenario's)")
    p.add_argument("--transitions", choices=["paper", "flow"], default=None,
                   help="the abstraction's transitions: the paper's Euler step or the exact flow (practical mode)")
    p.add_argument("--realisation", choices=["auto", "law", "optimal"], default=None,
                   help="closed-loop inputs: the paper's transition law, the optimal inputs, or the law then the "
                        "optimal inputs when the law fails (auto)")  # fmt: skip
    p.set_defaults(func=_cmd_solve)

    p = command("demo", help="solve the built-in example (the paper's three agents) and verify it")
    p.add_argument("--out", default="mitlplan-demo", help="output folder (default: mitlplan-demo)")
    p.add_argument("--no-figures", action="store_true", help="write plan.json and trajectories.csv only")
    p.set_defaults(func=_cmd_demo)
    return parser


def _logs_beside_bars(bars: bool):
    """With progress bars on a terminal, log lines go through tqdm, above the bars instead of into them."""
    if not bars:
        import contextlib

        return contextlib.nullcontext()
    from tqdm.contrib.logging import logging_redirect_tqdm

    return logging_redirect_tqdm()


def main(argv: Sequence[str] | None = None) -> int:
    """The ``mitlplan`` command: run the subcommand of ``argv`` (default ``sys.argv[1:]``) and return its exit status
    (0 found/verified, 1 infeasible/violated/out of budget, 2 bad input); errors go to standard error, one line.

    Examples
    --------
    >>> main(["parse", "F[0,1] a & G b"])
    formula:  F[0,1] a & G b
    nnf:      F[0,1] a & G b
    atoms:    a, b
    horizon:  unbounded
    MITL:     yes
    0
    """
    parser = build_parser()
    args = parser.parse_args(argv)
    args.verbose += args.verbose_after
    args.quiet = args.quiet or args.quiet_after
    level = logging.WARNING - 10 * min(args.verbose, 2)
    logging.basicConfig(level=level, format="%(levelname)s %(name)s: %(message)s")
    from .viz.progress import configure

    configure(quiet=args.quiet)
    func: Callable[[argparse.Namespace], int] = args.func

    def show_warning(message, category, filename, lineno, file=None, line=None) -> None:
        from tqdm import tqdm  # above any progress bar, not into it

        tqdm.write(f"mitlplan {args.command}: warning: {message}", file=sys.stderr)

    from .viz.progress import enabled

    with warnings.catch_warnings(), _logs_beside_bars(enabled()):  # warnings as one line each, no source lines
        warnings.showwarning = show_warning
        try:
            return func(args)
        except BrokenPipeError:  # output piped into a program that stopped reading (e.g. `| head`)
            return 0
        except KeyboardInterrupt:  # Ctrl-C: one line, the shell's status for an interrupt (128 + SIGINT)
            print(f"\nmitlplan {args.command}: interrupted", file=sys.stderr)
            return 130
        except (MitlplanError, ValueError, OSError) as exc:
            print(f"mitlplan {args.command}: error: {exc}", file=sys.stderr)
            return 2
        except MemoryError:  # beyond what the memory check of the searches foresaw (e.g. under a ulimit)
            print(f"mitlplan {args.command}: error: out of memory; give a smaller max_states or a timeout (scenario "
                  "budgets, or --max-states/--timeout)", file=sys.stderr)  # fmt: skip
            return 2
        except RecursionError:  # an input nested beyond what the checks of its reader foresaw
            print(f"mitlplan {args.command}: error: the input is nested too deeply for Python's recursion limit "
                  f"({sys.getrecursionlimit()}); split it up", file=sys.stderr)  # fmt: skip
            return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
