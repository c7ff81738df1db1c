"""Scenario files (YAML): schema, loading, validation with errors that name the path of the bad value.

See ``docs/scenarios.md`` for every key. Unknown keys are rejected (pydantic ``extra="forbid"``).
"""

from __future__ import annotations

import numbers
import os
from collections.abc import Mapping
from decimal import Decimal
from fractions import Fraction
from pathlib import Path
from typing import Annotated, Any, Literal

import yaml
from pydantic import (
    BaseModel,
    BeforeValidator,
    ConfigDict,
    Discriminator,
    Field,
    Tag,
    ValidationError,
    field_validator,
    model_validator,
)
from pydantic_core import InitErrorDetails, PydanticCustomError

from ..errors import MitlplanError, ScenarioError, short_repr
from ..exact import to_fraction, whole_number
from .results import load_yaml, read_text


def _number(value: object) -> object:
    """A number, or a text that reads as one (PyYAML reads ``1e1`` as text); never ``true``/``false``."""
    if isinstance(value, str):
        try:
            return float(value)
        except ValueError:
            pass
    if isinstance(value, bool) or not isinstance(value, numbers.Real | Decimal):
        raise ValueError(f"expected a number, got {value!r}")
    if isinstance(value, numbers.Integral):
        return int(value)
    return value if isinstance(value, float) else float(value)  # Fraction, Decimal, numpy floats


def _count(value: object) -> object:
    if isinstance(value, str) and value.strip().lstrip("+").isdigit():
        return int(value)
    if whole_number(value) is None:
        raise ValueError(f"expected a whole number, got {value!r}")
    return int(value)


Number = Annotated[int | float, BeforeValidator(_number)]
Real = Annotated[float, BeforeValidator(_number)]
Count = Annotated[int, BeforeValidator(_count)]
Point = list[Number]
Interval1D = Annotated[list[Number], Field(min_length=2, max_length=2)]

# A key that takes one of several forms is a union chosen by the value's type (a discriminated union), so a bad
# value gets the errors of the form it was written in, not one per form; the forms' tags start with _FORM, and
# _format_errors leaves them out of the path.
_FORM = "form:"


def _cell_size_form(value: object) -> str | None:
    if isinstance(value, list | tuple):
        return _FORM + "per axis"
    number = isinstance(value, numbers.Real | Decimal | str) and not isinstance(value, bool)
    return _FORM + "number" if number else None


def _workspace_form(value: object) -> str | None:
    if isinstance(value, list | tuple):
        return _FORM + "box"
    return _FORM + "polygon" if isinstance(value, dict) and set(value) == {"polygon"} else None


CellSize = Annotated[
    Annotated[Number, Tag(_FORM + "number")] | Annotated[list[Number], Tag(_FORM + "per axis")],
    Discriminator(_cell_size_form, custom_error_type="cell_size_form",
                  custom_error_message="expected a number or a list of numbers (one per axis)"),
]  # fmt: skip
Workspace = Annotated[
    Annotated[list[Interval1D], Tag(_FORM + "box")]
    | Annotated[dict[Literal["polygon"], list[Point]], Tag(_FORM + "polygon")],
    Discriminator(_workspace_form),
]

MAX_NAME = 100  # most characters of an agent's name


class _Strict(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True)


class RegionSpec(_Strict):
    """A labelled region: a box ``[[xmin, xmax], [ymin, ymax]]`` or a polygon ``[[x, y], ...]``.

    Attributes
    ----------
    name : str or None
        An optional name.
    box : list or None
        ``[[xmin, xmax], [ymin, ymax], ...]``.
    polygon : list or None
        ``[[x, y], ...]`` (2-D only).
    services : list of str
        The services offered.

    Examples
    --------
    >>> RegionSpec(box=[[0, 1], [0, 1]], services=["goal"]).services
    ['goal']
    >>> try:
    ...     RegionSpec(services=["goal"])
    ... except ValueError as exc:
    ...     print("give exactly one of 'box' or 'polygon'" in str(exc))
    True
    """

    name: str | None = None
    box: list[Interval1D] | None = None
    polygon: list[Point] | None = None

    @field_validator("box", mode="before")
    @classmethod
    def _box_of_pairs(cls, value):
        if value is None or isinstance(value, list | tuple) and all(
                isinstance(v, list | tuple) and len(v) == 2 for v in value):  # fmt: skip
            return value
        raise ValueError(f"a box is one [lo, hi] pair per axis, e.g. [[0, 2], [0, 1]], got {value!r}")
    services: list[str] = Field(default_factory=list)

    @model_validator(mode="after")
    def _one_shape(self):
        if (self.box is None) == (self.polygon is None):
            raise ValueError("give exactly one of 'box' or 'polygon'")
        return self


class AgentSpec(_Strict):
    """An agent of a scenario: ``name``, ``start`` point, ``services`` and MITL ``formula`` (text).

    Examples
    --------
    >>> AgentSpec(name="a", start=[0, 1], services=["goal"], formula="F[0,2] goal").formula
    'F[0,2] goal'
    """
    name: str
    start: Point
    services: list[str]
    formula: str

    @field_validator("name")
    @classmethod
    def _printable_name(cls, value: str) -> str:
        if not value.strip() or not value.isprintable():
            raise ValueError(f"an agent name must be non-empty printable text, got {short_repr(value)}")
        if len(value) > MAX_NAME:  # names go into every figure's titles and legends, and every table
            raise ValueError(f"an agent name has at most {MAX_NAME} characters, got {len(value)}: "
                             f"{short_repr(value)}")  # fmt: skip
        return value

    @field_validator("services")
    @classmethod
    def _atom_services(cls, value: list[str]) -> list[str]:
        from ..logic.ast import is_atom_name

        for service in value:
            if not is_atom_name(service):
                raise ValueError(f"service {service!r} is not an atom name a formula can use "
                                 "([a-z_][A-Za-z0-9_]*, not a keyword)")  # fmt: skip
        return value


class AbstractionSpec(_Strict):
    """The abstraction's parameters: ``lam``, exact ``dt``, the grid (``cell_size`` or ``dmax``), mode, R, bound.

    ``dt`` is stored as exact text (``"1/10"``); at least one of ``cell_size`` and ``dmax`` is required.

    Examples
    --------
    >>> AbstractionSpec(lam=0.5, dt=0.1, cell_size=1).dt, AbstractionSpec(lam=0, dt="1/3", dmax=1).mode
    ('1/10', 'practical')
    >>> try:
    ...     AbstractionSpec(lam=0.5, dt="0.1")
    ... except ValueError as exc:
    ...     print("give 'cell_size'" in str(exc))
    True
    """
    lam: Real = Field(ge=0, lt=1, allow_inf_nan=False,
                      description="share of v_max left for the free part of the transition law")  # fmt: skip
    dt: str  # exact text ("1/10"), written by _exact_dt from a number or a text
    cell_size: CellSize | None = None
    dmax: Number | None = None
    mode: Literal["certified", "practical"] = "practical"
    R: Number | None = Field(default=None, gt=0, allow_inf_nan=False)
    bound: Literal["theorem1", "edge_laplacian"] = "theorem1"
    transitions: Literal["paper", "flow"] = "paper"

    @field_validator("dt", mode="before")
    @classmethod
    def _exact_dt(cls, value):
        if isinstance(value, bool) or not isinstance(value, numbers.Real | Decimal | str):
            raise ValueError(f"dt must be a number or an exact text such as \"1/10\", got {value!r}")
        try:
            dt = to_fraction(value, what="dt", allow_negative=True)
        except MitlplanError as exc:
            raise ValueError(str(exc)) from None
        if dt <= 0:
            raise ValueError(f"dt must be > 0, got {value!r}")
        return str(dt)

    @model_validator(mode="after")
    def _grid(self):
        if self.cell_size is None and self.dmax is None:
            raise ValueError("give 'cell_size' (grid box side) or 'dmax' (largest cell diameter)")
        if self.transitions == "flow" and self.mode == "certified":
            raise ValueError("transitions 'flow' needs mode 'practical' (the certificates hold for 'paper' only)")
        return self


class SynthesisSpec(_Strict):
    """The synthesis options of a scenario (``strategy``, budgets, and the paper strategy's limits).

    Examples
    --------
    >>> SynthesisSpec().model_dump()
    {'strategy': 'auto', 'max_states': 2000000, 'timeout': None, 'runs_per_agent': 20, 'max_combinations': 2000, \
'realisation': 'auto'}
    """
    strategy: Literal["auto", "paper", "best_response", "repair", "prioritized", "centralized", "milp"] = "auto"
    max_states: Count | None = Field(default=2_000_000, gt=0)
    timeout: Real | None = Field(default=None, gt=0, allow_inf_nan=False)
    runs_per_agent: Count = Field(default=20, gt=0)
    max_combinations: Count = Field(default=2000, gt=0)
    realisation: Literal["auto", "law", "optimal"] = "auto"


class ScenarioSpec(_Strict):
    """The whole scenario file, validated (see ``docs/scenarios.md``); unknown keys are rejected.

    Examples
    --------
    >>> data = {"name": "tiny", "workspace": [[0, 4], [0, 1]],
    ...         "regions": [{"name": "g", "box": [[3, 4], [0, 1]], "services": ["goal"]}],
    ...         "agents": [{"name": "a", "start": [0.5, 0.5], "services": ["goal"], "formula": "F[0,0.3] goal"},
    ...                    {"name": "b", "start": [3.5, 0.5], "services": ["goal"], "formula": "G[0,0.3] goal"}],
    ...         "edges": [["a", "b"]], "v_max": 10, "abstraction": {"lam": 0.5, "dt": "0.1", "cell_size": 1},
    ...         "horizon": 3}
    >>> spec = ScenarioSpec.model_validate(data)
    >>> spec.name, [a.name for a in spec.agents], spec.abstraction.dt, spec.horizon
    ('tiny', ['a', 'b'], '1/10', 3)
    """
    name: str = "scenario"
    description: str = ""
    workspace: Workspace
    regions: list[RegionSpec] = Field(default_factory=list)
    agents: list[AgentSpec]
    edges: list[Annotated[list[str], Field(min_length=2, max_length=2)]] = Field(default_factory=list)
    v_max: Real = Field(gt=0, allow_inf_nan=False)
    abstraction: AbstractionSpec
    horizon: Count | None = Field(default=None, ge=0)
    synthesis: SynthesisSpec = Field(default_factory=SynthesisSpec)

    @field_validator("workspace", mode="before")
    @classmethod
    def _one_workspace_form(cls, value):
        if isinstance(value, dict) and set(value) == {"polygon"} or isinstance(value, list | tuple):
            return value
        raise ValueError(f"workspace must be a box [[xmin, xmax], [ymin, ymax], ...] or {{polygon: [[x, y], ...]}}, "
                         f"got {value!r}")  # fmt: skip

    @model_validator(mode="after")
    def _names(self):
        names = [a.name for a in self.agents]
        if len(names) < 2:
            _invalid(("agents",), self.agents, f"a team needs at least two agents, got {len(names)} (a single agent "
                     "has no coupling: plan it with mitlplan plan on a WTS)")  # fmt: skip
        twice = sorted({n for n in names if names.count(n) > 1})
        if twice:
            _invalid(("agents",), names, f"agent names must be unique, got {', '.join(map(repr, twice))} more than "
                     "once")  # fmt: skip
        for k, (a, b) in enumerate(self.edges):
            for end in (a, b):
                if end not in names:
                    _invalid(("edges", k), [a, b], f"names {end!r}, which is not an agent ({', '.join(names)})")
        return self


def _invalid(loc: tuple, value: object, message: str):
    """Raise a validation error at ``loc`` (a check of the whole scenario that belongs to one of its keys)."""
    detail = InitErrorDetails(type=PydanticCustomError("scenario", "{message}", {"message": message}), loc=loc,
                              input=value)  # fmt: skip
    raise ValidationError.from_exception_data("ScenarioSpec", [detail])


def _polygon(points: list):
    """A shapely polygon from the ``polygon:`` key's vertices (never read as a box, whatever their number)."""
    from shapely.geometry import Polygon

    bad = next((k for k, p in enumerate(points) if len(p) != 2), None)
    if bad is not None:
        raise ValueError(f"vertex {bad} of the polygon, {points[bad]!r}, is not a point [x, y]")
    if len(points) < 3:
        raise ValueError(f"a polygon needs >= 3 vertices [x, y], got {points!r}")
    return Polygon([tuple(float(c) for c in p) for p in points])


def _format_errors(exc: ValidationError, source: str, data: dict | None = None) -> str:
    """One line per error, ``path: message``; under ``agents`` the path names the agent (``agents.r2.start``, as the
    problem's own errors do) when the file gives it a name of its own, else its position (``agents.1``)."""
    agents = (data or {}).get("agents")
    names = [a.get("name") if isinstance(a, dict) else None for a in (agents if isinstance(agents, list) else [])]
    unique = {k: n for k, n in enumerate(names)  # a name that reads as one part of a dotted path, and only once
              if isinstance(n, str) and n and n == n.strip() and n.isprintable() and not n.isdigit() and "." not in n
              and names.count(n) == 1}  # fmt: skip
    lines = []
    for err in exc.errors():
        loc = tuple(p for p in err["loc"] if not (isinstance(p, str) and p.startswith(_FORM)))
        if len(loc) > 2 and loc[0] == "agents" and loc[1] in unique and loc[2] != "name":
            loc = ("agents", unique[loc[1]], *loc[2:])
        path = ".".join(str(p) for p in loc) or "(top level)"
        msg = err["msg"].removeprefix("Value error, ")
        if err["type"] == "extra_forbidden":
            msg = "unknown key (not part of the scenario format; see docs/scenarios.md)"
        elif err["type"] not in ("missing", "value_error", "scenario") and "input" in err and "got " not in msg:
            # pydantic's own messages: name the value, as the scenario's own checks do
            msg += f", got {short_repr(err['input'])}"
        lines.append(f"  {path}: {msg}")
    if isinstance(data, dict) and {"states", "transitions"} <= data.keys() and "workspace" not in data:
        lines.append("  (this looks like a weighted transition system, which `mitlplan plan FILE FORMULA` plans; a "
                     "scenario has a workspace, regions and agents: docs/scenarios.md)")
    return f"{source}: invalid scenario\n" + "\n".join(lines)


class Scenario:
    """A validated scenario: the raw spec plus the :class:`~mitlplan.team.plan.Problem` it describes.

    Parameters
    ----------
    spec : ScenarioSpec
        The validated data.
    source : str, optional
        Where it came from (for messages).

    Examples
    --------
    >>> data = {"name": "tiny", "workspace": [[0, 4], [0, 1]],
    ...         "regions": [{"name": "g", "box": [[3, 4], [0, 1]], "services": ["goal"]}],
    ...         "agents": [{"name": "a", "start": [0.5, 0.5], "services": ["goal"], "formula": "F[0,0.3] goal"},
    ...                    {"name": "b", "start": [3.5, 0.5], "services": ["goal"], "formula": "G[0,0.3] goal"}],
    ...         "edges": [["a", "b"]], "v_max": 10, "abstraction": {"lam": 0.5, "dt": "0.1", "cell_size": 1},
    ...         "horizon": 3}
    >>> s = Scenario(ScenarioSpec.model_validate(data), "tiny.yaml")
    >>> s.name, s.source, s.problem().start_cells()
    ('tiny', 'tiny.yaml', (0, 3))
    """

    def __init__(self, spec: ScenarioSpec, source: str = "<scenario>") -> None:
        self.spec = spec
        self.source = source

    @property
    def name(self) -> str:
        """The scenario's name.

        Returns
        -------
        str
            ``spec.name``.

        Examples
        --------
        >>> data = {"name": "tiny", "workspace": [[0, 4], [0, 1]],
        ...         "regions": [{"name": "g", "box": [[3, 4], [0, 1]], "services": ["goal"]}],
        ...         "agents": [{"name": "a", "start": [0.5, 0.5], "services": ["goal"], "formula": "F[0,0.3] goal"},
        ...                    {"name": "b", "start": [3.5, 0.5], "services": ["goal"], "formula": "G[0,0.3] goal"}],
        ...         "edges": [["a", "b"]], "v_max": 10, "abstraction": {"lam": 0.5, "dt": "0.1", "cell_size": 1},
        ...         "horizon": 3}
        >>> parse_scenario(data).name
        'tiny'
        """
        return self.spec.name

    def problem(self, *, progress=None):
        """Build the coupled system, the decomposition and the problem (errors name the scenario path).

        Parameters
        ----------
        progress : callable, optional
            Passed to :func:`~mitlplan.abstraction.decomposition.decompose` (progress of the cell construction).

        Returns
        -------
        Problem
            The planning problem.

        Raises
        ------
        ScenarioError
            If a part of the scenario is invalid (the message names the file and the key).

        Examples
        --------
        >>> data = {"name": "tiny", "workspace": [[0, 4], [0, 1]],
        ...         "regions": [{"name": "g", "box": [[3, 4], [0, 1]], "services": ["goal"]}],
        ...         "agents": [{"name": "a", "start": [0.5, 0.5], "services": ["goal"], "formula": "F[0,0.3] goal"},
        ...                    {"name": "b", "start": [3.5, 0.5], "services": ["goal"], "formula": "G[0,0.3] goal"}],
        ...         "edges": [["a", "b"]], "v_max": 10, "abstraction": {"lam": 0.5, "dt": "0.1", "cell_size": 1},
        ...         "horizon": 3}
        >>> problem = parse_scenario(data).problem()
        >>> problem.names, problem.decomposition.n_cells, str(problem.dt)
        (('a', 'b'), 4, '1/10')
        >>> broken = [{**data["agents"][0], "formula": "F[0,0.3] ("}, data["agents"][1]]
        >>> bad = parse_scenario({**data, "agents": broken}, source="bad.yaml")
        >>> try:
        ...     bad.problem()
        ... except ScenarioError as exc:
        ...     print(str(exc).splitlines()[0][:50])
        bad.yaml: agents.a.formula: unexpected end of form
        """
        from ..abstraction.decomposition import Box, Region, decompose
        from ..dynamics.coupled import CoupledSystem
        from ..logic.parser import parse_mitl
        from ..team.plan import AgentTask, Problem

        spec = self.spec
        names = [a.name for a in spec.agents]
        where = "workspace"
        try:
            workspace: Any = (Box(spec.workspace) if isinstance(spec.workspace, list) else
                              _polygon(spec.workspace["polygon"]))  # fmt: skip
            regions = []
            for k, r in enumerate(spec.regions):
                where = f"regions.{k}"
                shape = Box(r.box) if r.box is not None else _polygon(r.polygon)
                regions.append(Region(shape, r.services, name=r.name))
            where = "abstraction"
            ab = spec.abstraction
            dec = decompose(workspace, regions, dmax=ab.dmax, cell_size=ab.cell_size, progress=progress)
            dim = len(spec.workspace) if isinstance(spec.workspace, list) else 2
            for a in spec.agents:
                where = f"agents.{a.name}.start"
                if len(a.start) != dim:
                    raise ValueError(f"{list(a.start)} has {len(a.start)} coordinates; the workspace has {dim} axes")
            where = "edges"
            system = CoupledSystem(len(names), [tuple(e) for e in spec.edges], spec.v_max, dim=dim, names=names)
            tasks = []
            for a in spec.agents:
                where = f"agents.{a.name}.formula"
                phi = parse_mitl(a.formula)
                tasks.append(AgentTask(a.name, tuple(float(v) for v in a.start), frozenset(a.services), phi))
            where = "scenario"
            return Problem(system, dec, tuple(tasks), lam=ab.lam, dt=Fraction(ab.dt), horizon=spec.horizon,
                           mode=ab.mode, R=ab.R, bound=ab.bound, transitions=ab.transitions)  # fmt: skip
        except ScenarioError as exc:
            raise ScenarioError(f"{self.source}: {exc}") from None
        except (MitlplanError, ValueError) as exc:
            message = str(exc)
            if where == "abstraction" and getattr(exc, "regions", ()):  # a region at fault: name its path
                where = f"regions.{exc.regions[-1]}"
            elif where == "abstraction" and getattr(exc, "workspace", False):  # the workspace's geometry
                where = "workspace"
                message = message.removeprefix("workspace: ").removeprefix("workspace is ").removeprefix("workspace ")
            raise ScenarioError(f"{self.source}: {where}: {message}") from None

    def synthesis_options(self) -> dict:
        """The synthesis options as keyword arguments for :func:`mitlplan.team.plan.synthesize`.

        Returns
        -------
        dict
            ``strategy``, ``max_states``, ``timeout``, ``runs_per_agent``, ``max_combinations``, ``realisation``;
            and ``transitions_fallback=False`` when the file chooses ``abstraction.transitions`` (then strategy
            ``auto`` keeps them: docs/scenarios.md).

        Examples
        --------
        >>> data = {"name": "tiny", "workspace": [[0, 4], [0, 1]],
        ...         "regions": [{"name": "g", "box": [[3, 4], [0, 1]], "services": ["goal"]}],
        ...         "agents": [{"name": "a", "start": [0.5, 0.5], "services": ["goal"], "formula": "F[0,0.3] goal"},
        ...                    {"name": "b", "start": [3.5, 0.5], "services": ["goal"], "formula": "G[0,0.3] goal"}],
        ...         "edges": [["a", "b"]], "v_max": 10, "abstraction": {"lam": 0.5, "dt": "0.1", "cell_size": 1},
        ...         "horizon": 3}
        >>> parse_scenario(data).synthesis_options()["strategy"]
        'auto'
        """
        options = self.spec.synthesis.model_dump()
        if "transitions" in self.spec.abstraction.model_fields_set:
            options["transitions_fallback"] = False
        return options


def parse_scenario(data: object, *, source: str = "<scenario>") -> Scenario:
    """Validate scenario data (a parsed YAML mapping).

    Parameters
    ----------
    data : object
        The mapping.
    source : str, optional
        Where it came from (for messages).

    Returns
    -------
    Scenario
        The validated scenario.

    Raises
    ------
    ScenarioError
        If ``data`` is not a mapping or does not follow the schema (every bad key is listed with its path).

    Examples
    --------
    >>> data = {"name": "tiny", "workspace": [[0, 4], [0, 1]],
    ...         "regions": [{"name": "g", "box": [[3, 4], [0, 1]], "services": ["goal"]}],
    ...         "agents": [{"name": "a", "start": [0.5, 0.5], "services": ["goal"], "formula": "F[0,0.3] goal"},
    ...                    {"name": "b", "start": [3.5, 0.5], "services": ["goal"], "formula": "G[0,0.3] goal"}],
    ...         "edges": [["a", "b"]], "v_max": 10, "abstraction": {"lam": 0.5, "dt": "0.1", "cell_size": 1},
    ...         "horizon": 3}
    >>> parse_scenario(data).spec.v_max
    10.0
    >>> try:
    ...     parse_scenario({**data, "colour": "red"}, source="x.yaml")
    ... except ScenarioError as exc:
    ...     print(exc)
    x.yaml: invalid scenario
      colour: unknown key (not part of the scenario format; see docs/scenarios.md)
    """
    if not isinstance(data, dict):
        raise ScenarioError(f"{source}: a scenario must be a mapping (YAML object), got {type(data).__name__}")
    try:
        spec = ScenarioSpec.model_validate(data)
    except ValidationError as exc:
        raise ScenarioError(_format_errors(exc, source, data)) from None
    return Scenario(spec, source)


def load_scenario(path: str | Path) -> Scenario:
    """Read and validate a YAML scenario file.

    Parameters
    ----------
    path : str or Path
        The file.

    Returns
    -------
    Scenario
        The validated scenario.

    Raises
    ------
    ScenarioError
        If the file does not exist, is not YAML, or is not a valid scenario.

    Examples
    --------
    >>> from importlib import resources
    >>> s = load_scenario(resources.files("mitlplan") / "examples" / "paper_acc2017.yaml")
    >>> s.name, [a.name for a in s.spec.agents]
    ('paper_acc2017', ['a1', 'a2', 'a3'])
    >>> load_scenario("/nonexistent/scenario.yaml")
    Traceback (most recent call last):
    ...
    mitlplan.errors.ScenarioError: scenario file '/nonexistent/scenario.yaml' does not exist
    """
    if not isinstance(path, str | os.PathLike):
        hint = " (parse_scenario reads a dict)" if isinstance(path, Mapping) else ""
        raise TypeError(f"load_scenario needs a file path{hint}, got {type(path).__name__}")
    file = Path(path)
    if not file.exists():
        hint = " (parse_scenario(yaml.safe_load(text)) reads a scenario's text)" if "\n" in str(path) else ""
        raise ScenarioError(f"scenario file {str(path)[:200]!r} does not exist{hint}")
    text = read_text(file, ScenarioError)
    try:
        data = load_yaml(text, name=str(path))
    except yaml.YAMLError as exc:
        raise ScenarioError(f"{path}: not valid YAML: {exc}") from None
    return parse_scenario(data, source=str(path))


def builtin_example(name: str = "paper_acc2017") -> Path:
    """The path of a scenario shipped with the package (``mitlplan demo`` uses ``paper_acc2017``).

    Parameters
    ----------
    name : str, optional
        The example's name (default ``"paper_acc2017"``).

    Returns
    -------
    Path
        The YAML file (it may not exist for an unknown name).

    Examples
    --------
    >>> path = builtin_example()
    >>> path.name, path.exists(), load_scenario(path).name
    ('paper_acc2017.yaml', True, 'paper_acc2017')
    """
    from importlib import resources

    path = resources.files("mitlplan") / "examples" / f"{name}.yaml"
    return Path(str(path))
