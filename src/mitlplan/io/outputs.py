"""A solved plan's files in one folder: ``plan.json``, ``trajectories.csv`` and the figures (docs/scenarios.md).

Every file is written atomically (:mod:`mitlplan.io.results`). The folder's ``.mitlplan-outputs.json`` lists the
files the last write put there, so that a later write into the same folder removes the ones it does not write
again (no stale trajectories or figures beside a new ``plan.json``); only files listed there are ever removed.
"""

from __future__ import annotations

import json
import logging
from pathlib import Path

from ..errors import MitlplanError
from .results import check_output_path, write_json_atomic, write_text_atomic

log = logging.getLogger(__name__)

MANIFEST = ".mitlplan-outputs.json"  # the files the last write of outputs put into its folder


def write_outputs(plan, folder: str | Path, *, figures: bool = True, title: str | None = None) -> list[Path]:
    """Write ``plan.json``, ``trajectories.csv`` (when the plan was simulated) and, with ``figures``, the figures,
    the animation and ``report.html`` (:func:`mitlplan.viz.report.write_figures`) into ``folder``.

    Parameters
    ----------
    plan : TeamPlan
        The plan (any status).
    folder : str or Path
        The output folder (created if missing).
    figures : bool, optional
        Also the figures (default True; they take most of the time).
    title : str, optional
        The scenario's name for the report.

    Returns
    -------
    list of Path
        The files written, in order.

    Raises
    ------
    MitlplanError
        When a file cannot be written: ``"FOLDER: cannot write FILE (reason); written before it: ..."``. The
        folder then keeps the files written before, and its record lists them.

    Examples
    --------
    >>> import tempfile
    >>> from mitlplan.abstraction import Region, decompose
    >>> from mitlplan.dynamics import CoupledSystem
    >>> from mitlplan.team.plan import Problem, synthesize
    >>> dec = decompose([(0, 4), (0, 1)], [Region([(3, 4), (0, 1)], "goal")], cell_size=1)
    >>> problem = Problem.build(CoupledSystem(2, [(0, 1)], v_max=10), dec, starts=[(0.5, 0.5), (3.5, 0.5)],
    ...                         services=[{"goal"}, {"goal"}], formulas=["F[0,0.3] goal", "G[0,0.3] goal"],
    ...                         lam=0.5, dt="0.1", horizon=3)
    >>> with tempfile.TemporaryDirectory() as folder:
    ...     [p.name for p in write_outputs(synthesize(problem), folder, figures=False)]
    ['plan.json', 'trajectories.csv']
    """
    check_output_path(folder, folder=True)
    folder = Path(folder)
    written: list[Path] = []
    try:
        written.append(write_json_atomic(folder / "plan.json", plan.to_json()))
        if plan.simulation is not None:
            written.append(write_text_atomic(folder / "trajectories.csv", plan.trajectories_csv()))
        if figures:
            from ..viz.report import write_figures

            figures_written: list = []  # filled as they are written, so that a failure still knows them
            try:
                write_figures(plan, folder, title=title, written=figures_written)
            finally:
                written += [Path(p) for p in figures_written]
        _remove_stale_outputs(folder, {p.name for p in written})
    except OSError as exc:  # the folder keeps only this run's files, and their record (best effort)
        try:
            _remove_stale_outputs(folder, {p.name for p in written})
        except OSError:
            pass
        where = exc.filename or folder
        names = [p.name for p in written]
        if len(names) > 4:
            names = names[:3] + [f"{len(names) - 3} more (the folder's {MANIFEST} lists them)"]
        done = f"; written before it: {', '.join(names)}" if names else ""
        raise MitlplanError(f"{folder}: cannot write {where} ({exc.strerror or exc}){done}") from None
    return written


def _remove_stale_outputs(folder: Path, written: set[str]) -> None:
    """Remove the files the previous write into ``folder`` put there and this one did not, then record this
    write's files. Only files listed in the folder's manifest, written by mitlplan itself, are ever removed."""
    manifest = folder / MANIFEST
    try:
        before = set(json.loads(manifest.read_text(encoding="utf-8")).get("files", []))
    except (OSError, ValueError, AttributeError):
        before = set()
    for name in sorted(before - written):
        path = folder / name
        if Path(name).name == name and path.is_file():  # a plain file name, never a path out of the folder
            path.unlink()
            log.info("removed %s (left by an earlier run)", path)
    write_json_atomic(manifest, {"files": sorted(written)})
