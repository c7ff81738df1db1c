"""Building compliant cell decompositions (paper Def. cell_decomposition, eq. final_decomposition): the inputs
(workspace, labelled regions) and :func:`decompose`; the result and its queries are in
:mod:`mitlplan.abstraction.decomposition` (see its docstring for the layout and the boundary rule).
"""

from __future__ import annotations

import math
import numbers
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import Polygon, box
from shapely.validation import explain_validity

from ..frozen import FrozenDict
from ..logic.ast import is_atom_name
from .decomposition import Decomposition, GeometryError, _diameter, _polygons, _reference_point


# --------------------------------------------------------------------------- inputs
@dataclass(frozen=True, init=False)
class Box:
    """An axis-aligned box ``[lo_1, hi_1] x ... x [lo_n, hi_n]`` in any dimension: ``Box((0, 1), (0, 2), (0, 3))``.

    Parameters
    ----------
    *intervals : pair of float
        One ``(lo, hi)`` per axis (or a single list of them).

    Raises
    ------
    GeometryError
        If the intervals are not ``(lo, hi)`` pairs.

    Examples
    --------
    >>> Box((0, 1), (0, 2), (0, 3))
    Box(intervals=((0.0, 1.0), (0.0, 2.0), (0.0, 3.0)))
    >>> Box([(0, 1), (0, 2)]).intervals
    ((0.0, 1.0), (0.0, 2.0))
    """

    intervals: tuple[tuple[float, float], ...]

    def __init__(self, *intervals: Sequence[float]) -> None:
        intervals = tuple(_plain(x) for x in intervals)
        one = intervals[0] if len(intervals) == 1 else None
        if isinstance(one, Sequence) and not isinstance(one, str | bytes) and one and isinstance(one[0], Sequence):
            intervals = tuple(one)  # Box([(0, 1), (0, 2)])
        iv = _as_intervals(intervals, allow_many=True)
        if iv is None:
            raise GeometryError(f"a Box needs one (lo, hi) pair per axis, got {intervals!r}")
        object.__setattr__(self, "intervals", iv)


def _plain(value: object) -> object:
    """A numpy array as nested lists (read like the lists it holds); anything else as it is."""
    return value.tolist() if isinstance(value, np.ndarray) else value


def _as_intervals(shape: object, *, allow_many: bool = False) -> tuple[tuple[float, float], ...] | None:
    """``[(lo, hi), ...]`` (one pair per axis) or None when ``shape`` is not of that form.

    A plain sequence of pairs is a box only when it has exactly two pairs (``[(xmin, xmax), (ymin, ymax)]``); three or
    more pairs are polygon vertices. Boxes in other dimensions are written with :class:`Box`.
    """
    if isinstance(shape, Box):
        return shape.intervals
    shape = _plain(shape)
    if isinstance(shape, str | bytes) or not isinstance(shape, Sequence) or not shape:
        return None
    if not allow_many and len(shape) != 2:
        return None
    out = []
    for item in shape:
        if isinstance(item, str | bytes) or not isinstance(item, Sequence) or len(item) != 2:
            return None
        try:
            lo, hi = float(item[0]), float(item[1])
        except (TypeError, ValueError):
            return None
        out.append((lo, hi))
    return tuple(out)


def _as_geometry(shape: object, what: str) -> tuple[Polygon | None, tuple[tuple[float, float], ...] | None]:
    """``(polygon, None)`` for a 2-D shape, ``(None, intervals)`` for an n-D box (also returns the box in 2-D)."""
    if isinstance(shape, shapely.geometry.base.BaseGeometry):
        if not isinstance(shape, Polygon):
            raise GeometryError(f"{what} must be a Polygon, got a {shape.geom_type}")
        poly = shape
    else:
        shape = _plain(shape)
        iv = _as_intervals(shape)
        if iv is not None:
            for k, (lo, hi) in enumerate(iv):
                if not (math.isfinite(lo) and math.isfinite(hi) and lo < hi):
                    raise GeometryError(f"{what}: axis {k} interval ({lo}, {hi}) must be finite with lo < hi")
            if len(iv) != 2:
                return None, iv
            (x0, x1), (y0, y1) = iv
            return box(x0, y0, x1, y1), iv
        try:
            pts = [tuple(float(c) for c in p) for p in shape]  # type: ignore[union-attr]
        except (TypeError, ValueError):
            raise GeometryError(
                f"{what} must be a shapely Polygon, a list of >= 3 vertices (x, y), a box [(xmin, xmax), "
                f"(ymin, ymax)] or a Box(...), got {shape!r}"
            ) from None
        if len(pts) < 3 or any(len(p) != 2 for p in pts):
            raise GeometryError(f"{what}: a polygon needs >= 3 vertices (x, y), got {shape!r}")
        poly = Polygon(pts)
        if not poly.is_valid or poly.area <= 0:  # perhaps a box of another dimension written as pairs
            hint = (f" (three or more pairs are read as a polygon's vertices; a box in {len(pts)}-D is written "
                    f"Box({', '.join(str(tuple(p)) for p in shape)}))" if all(lo < hi for lo, hi in pts)
                    else "")  # fmt: skip
            why = explain_validity(poly) if not poly.is_valid else "zero area"
            raise GeometryError(f"{what} is not a valid polygon: {why}{hint}")
    if not poly.is_valid:
        raise GeometryError(f"{what} is not a valid polygon: {explain_validity(poly)}")
    if poly.area <= 0:
        raise GeometryError(f"{what} has zero area")
    b = poly.bounds
    is_box = abs(poly.area - (b[2] - b[0]) * (b[3] - b[1])) <= 1e-12 * poly.area
    return poly, (((b[0], b[2]), (b[1], b[3])) if is_box else None)


@dataclass(frozen=True, init=False)
class Region:
    """A labelled region ``S_ell``: a polygon (or box) and the services (atomic propositions) offered in it.

    Parameters
    ----------
    shape : object
        A shapely polygon, a list of 2-D vertices, ``[(xmin, xmax), (ymin, ymax)]``, or a :class:`Box`.
    services : iterable of str or str, optional
        The services offered (a single string is one service).
    name : str, optional
        A name for messages and figures.

    Raises
    ------
    GeometryError
        For an invalid shape or an empty service name.

    Examples
    --------
    >>> r = Region([(0, 1), (0, 1)], "green", name="g")
    >>> str(r), r.dim, sorted(r.services)
    ('g {green}', 2, ['green'])
    >>> str(Region([(0, 0), (2, 0), (0, 2)], {"a", "b"}))
    'region {a, b}'
    """

    geometry: Polygon | None
    intervals: tuple[tuple[float, float], ...] | None
    services: frozenset[str]
    name: str | None

    def __init__(self, shape: object, services: Iterable[str] | str = (), name: str | None = None) -> None:
        label = name or "region"
        poly, iv = _as_geometry(shape, f"region {label!r}")
        if isinstance(services, str):
            services = (services,)
        try:
            svc = frozenset(services)
        except TypeError:
            raise GeometryError(f"region {label!r}: services must be a set of names, got {services!r}") from None
        for s in svc:
            if not is_atom_name(s):
                raise GeometryError(f"region {label!r}: services must be non-empty strings that formulas can name "
                                    f"(atoms: [a-z_][A-Za-z0-9_]*, not a keyword), got {s!r}")  # fmt: skip
        object.__setattr__(self, "geometry", poly)
        object.__setattr__(self, "intervals", iv)
        object.__setattr__(self, "services", svc)
        object.__setattr__(self, "name", name)

    @property
    def dim(self) -> int:
        """The dimension of the region (2 for polygons).

        Returns
        -------
        int
            The number of coordinates.

        Examples
        --------
        >>> Region([(0, 1), (0, 1)]).dim, Region(Box((0, 1), (0, 1), (0, 1)), "x").dim
        (2, 3)
        """
        return 2 if self.geometry is not None else len(self.intervals or ())

    def __str__(self) -> str:
        return f"{self.name or 'region'} {{{', '.join(sorted(self.services))}}}"



# --------------------------------------------------------------------------- the builder
def _grid(lo: np.ndarray, hi: np.ndarray, dmax: float | None, cell_size: object) -> tuple[np.ndarray, np.ndarray]:
    dim = lo.shape[0]
    span = hi - lo
    if cell_size is not None:
        try:
            sizes = np.asarray(cell_size, dtype=float)
        except (TypeError, ValueError):
            raise GeometryError(f"cell_size must be a number or one number per axis, got {cell_size!r}") from None
        if sizes.ndim > 1 or sizes.size not in (1, dim):
            raise GeometryError(f"cell_size must be one number or one per axis ({dim}), got {cell_size!r}")
        cs = np.broadcast_to(sizes.reshape(-1) if sizes.ndim else sizes, (dim,)).copy()
        if np.any(~np.isfinite(cs)) or np.any(cs <= 0):
            raise GeometryError(f"cell_size must be > 0, got {cell_size!r}")
        counts = np.maximum(np.ceil(span / cs - 1e-9), 1)
        if np.any(counts > 2**53):
            raise GeometryError(f"cell_size {cell_size!r} is too small for the workspace: it would need "
                                f"{counts.tolist()} boxes per axis")  # fmt: skip
        n = counts.astype(np.int64)
    else:
        side = dmax / math.sqrt(dim)
        n = np.maximum(np.ceil(span / side - 1e-9), 1).astype(np.int64)
        while math.sqrt(float(((span / n) ** 2).sum())) > dmax:  # rounding
            n = n + 1
    return n, span / n


def decompose(workspace: object, regions: Iterable[Region] = (), *, dmax: object = None,
              cell_size: object = None, max_cells: int = 20_000_000, progress=None) -> Decomposition:
    """Build the compliant decomposition of ``workspace`` by a grid (``dmax`` or ``cell_size``) and ``regions``.

    ``dmax``: the largest admissible cell diameter (the grid is the coarsest with square-ish boxes of diameter
    ``<= dmax``); ``cell_size``: the largest grid box side (a number or one per axis). With both, the grid comes from
    ``cell_size`` and its diameter is checked against ``dmax``.

    Parameters
    ----------
    workspace : object
        A box (``[(xmin, xmax), (ymin, ymax)]`` in 2-D, :class:`Box` in any dimension) or a 2-D polygon (a list of
        three or more vertices ``(x, y)``).
    regions : iterable of Region, optional
        The labelled regions, of the workspace's dimension.
    dmax : float, optional
        The largest cell diameter.
    cell_size : float or sequence of float, optional
        The largest grid box side.
    max_cells : int, optional
        Refuse grids with more boxes (default 20,000,000).
    progress : callable, optional
        Called as ``progress({"boxes_cut": k, "boxes_to_cut": n})`` while region boundaries cut grid boxes (the
        slow part of a build); for progress bars at the edge of a program.

    Returns
    -------
    Decomposition
        The decomposition.

    Raises
    ------
    GeometryError
        If neither ``dmax`` nor ``cell_size`` is given, a value is invalid, a region does not fit, or the grid is
        too large.

    Examples
    --------
    >>> dec = decompose([(0, 4), (0, 2)], [Region([(0, 1), (0, 1)], {"green"})], cell_size=1)
    >>> len(dec), dec.labels(dec.cell_at((0.5, 0.5))), dec.cell_at((1.0, 1.0)) == dec.cell_at((1.5, 1.5))
    (8, frozenset({'green'}), True)
    >>> decompose(Box((0, 1), (0, 1), (0, 1)), [Region(Box((0, 0.5), (0, 1), (0, 1)), "x")], dmax=1)
    Decomposition(8 cells on a 2 x 2 x 2 grid, max diameter 0.866, 1 regions)
    """
    if dmax is None and cell_size is None:
        raise GeometryError("give dmax (the largest cell diameter) or cell_size (the grid box side)")
    d = None
    if dmax is not None:
        if isinstance(dmax, bool):
            raise GeometryError(f"dmax must be a number > 0, got {dmax!r}")
        try:
            d = float(dmax)  # type: ignore[arg-type]
        except (TypeError, ValueError):
            raise GeometryError(f"dmax must be a finite number > 0, got {dmax!r}") from None
        if not math.isfinite(d) or d <= 0:
            raise GeometryError(f"dmax must be a finite number > 0, got {dmax!r}")
    try:
        ws_poly, ws_iv = _as_geometry(workspace, "workspace")
    except GeometryError as exc:
        raise GeometryError(str(exc), workspace=True) from None
    dim = 2 if ws_poly is not None else len(ws_iv)  # type: ignore[arg-type]
    if ws_poly is not None:
        b = ws_poly.bounds
        lo, hi = np.array([b[0], b[1]]), np.array([b[2], b[3]])
    else:
        lo = np.array([iv[0] for iv in ws_iv])  # type: ignore[union-attr]
        hi = np.array([iv[1] for iv in ws_iv])  # type: ignore[union-attr]
    if isinstance(regions, str | bytes) or not isinstance(regions, Iterable):
        raise GeometryError(f"regions must be a list of Region, got {regions!r}")
    regions = tuple(regions)
    for k, r in enumerate(regions):
        if not isinstance(r, Region):
            raise GeometryError(f"regions[{k}] must be a Region, got {type(r).__name__}", regions=(k,))
        if r.dim != dim:
            raise GeometryError(f"region {r.name or k!r} is {r.dim}-dimensional, the workspace {dim}-dimensional",
                                regions=(k,))  # fmt: skip
    if isinstance(max_cells, bool) or not isinstance(max_cells, numbers.Real) or not max_cells >= 1:
        raise GeometryError(f"max_cells must be a number >= 1 (inf: no limit), got {max_cells!r}")
    n, h = _grid(lo, hi, d, cell_size)
    total = math.prod(int(k) for k in n)  # exact: a tiny cell size must not overflow into a small count
    if total > max_cells:
        raise GeometryError(f"the grid would have {total} boxes (> max_cells = {max_cells}); use a larger cell size")
    box_diam = float(math.sqrt(float((h * h).sum())))
    if d is not None and box_diam > d * (1 + 1e-12):
        raise GeometryError(f"cell_size gives grid boxes of diameter {box_diam:.6g} > dmax = {d:.6g}")
    if dim == 2:
        parts = _build_2d(ws_poly, regions, lo, n, h, progress)  # type: ignore[arg-type]
    else:
        parts = _build_boxes(regions, lo, hi, n, h)
    label_sets, box_count, cell_label, pieces, piece_centres, piece_diams = parts
    box_start = np.zeros(total, dtype=np.int64)
    np.cumsum(box_count[:-1], out=box_start[1:])
    n_cells = int(box_count.sum())
    cell_box = np.repeat(np.arange(total, dtype=np.int64), box_count)
    gidx = np.stack(np.unravel_index(cell_box, tuple(int(v) for v in n)), -1)
    centres = lo + (gidx + 0.5) * h
    diameters = np.full(n_cells, box_diam)
    for cid, c in piece_centres.items():
        centres[cid] = c
        diameters[cid] = piece_diams[cid]
    if d is not None and n_cells and float(diameters.max()) > d * (1 + 1e-12):  # pragma: no cover - by construction
        raise GeometryError(f"a cell has diameter {float(diameters.max()):.6g} > dmax = {d:.6g}")
    for arr in (box_count, box_start, cell_box, cell_label, centres, diameters):
        arr.setflags(write=False)
    return Decomposition(
        dim=dim, lo=tuple(map(float, lo)), hi=tuple(map(float, hi)), shape=tuple(int(v) for v in n),
        h=tuple(map(float, h)), dmax=d, workspace=ws_poly, regions=regions, label_sets=label_sets,
        box_start=box_start, box_count=box_count, cell_box=cell_box, cell_label=cell_label, centres=centres,
        diameters=diameters, pieces=FrozenDict(pieces), workspace_is_box=ws_iv is not None,
    )


def _label_groups(regions: tuple[Region, ...]) -> tuple[tuple[frozenset[str], ...], list[list[int]]]:
    """Label sets (index 0: no service) and, per label set, the regions carrying it, in first-seen order."""
    sets: list[frozenset[str]] = [frozenset()]
    members: list[list[int]] = [[]]
    for k, r in enumerate(regions):
        if r.services not in sets:
            sets.append(r.services)
            members.append([])
        members[sets.index(r.services)].append(k)
    return tuple(sets), members


def _region_name(regions: tuple[Region, ...], k: int) -> str:
    return repr(regions[k].name) if regions[k].name else f"regions[{k}]"


def _connected_pieces(geom) -> list[Polygon]:
    """The connected polygons of one label set's part of a box, each a cell: ordered by their lowest point, then
    their leftmost (then their top, right side and area), whatever order the geometry engine returns them in."""
    return sorted(_polygons(geom), key=lambda p: (p.bounds[1], p.bounds[0], p.bounds[3], p.bounds[2], p.area))


def _build_2d(ws: Polygon, regions: tuple[Region, ...], lo: np.ndarray, n: np.ndarray, h: np.ndarray,
              progress=None):
    label_sets, members = _label_groups(regions)
    area_tol = 1e-9 * float(h[0] * h[1])
    for k, r in enumerate(regions):
        outside = r.geometry.difference(ws).area
        if outside > 1e-9 * r.geometry.area:
            raise GeometryError(
                f"region {_region_name(regions, k)} extends outside the workspace (area {outside:.6g} of "
                f"{r.geometry.area:.6g} outside)", regions=(k,)
            )
    for a in range(len(regions)):
        for b in range(a + 1, len(regions)):
            ra, rb = regions[a], regions[b]
            if ra.services != rb.services and ra.geometry.intersects(rb.geometry):
                overlap = ra.geometry.intersection(rb.geometry).area
                if overlap > 1e-9 * min(ra.geometry.area, rb.geometry.area):
                    raise GeometryError(
                        f"regions {_region_name(regions, a)} {{{', '.join(sorted(ra.services))}}} and "
                        f"{_region_name(regions, b)} {{{', '.join(sorted(rb.services))}}} overlap (area {overlap:.6g})"
                        " with different services; every cell must have one label set", regions=(a, b)
                    )
    groups = [shapely.union_all([regions[k].geometry for k in mem]) if mem else None for mem in members]
    nx_, ny_ = int(n[0]), int(n[1])
    total = nx_ * ny_
    box_label = np.zeros(total, dtype=np.int32)
    box_count = np.ones(total, dtype=np.int64)
    dirty: dict[int, list[int]] = {}

    def candidates(geom) -> tuple[np.ndarray, np.ndarray]:
        b = geom.bounds
        i0 = max(int(math.floor((b[0] - lo[0]) / h[0])), 0)
        i1 = min(int(math.floor((b[2] - lo[0]) / h[0])), nx_ - 1)
        j0 = max(int(math.floor((b[1] - lo[1]) / h[1])), 0)
        j1 = min(int(math.floor((b[3] - lo[1]) / h[1])), ny_ - 1)
        ii, jj = np.meshgrid(np.arange(i0, i1 + 1), np.arange(j0, j1 + 1), indexing="ij")
        ii, jj = ii.ravel(), jj.ravel()
        x0, y0 = lo[0] + ii * h[0], lo[1] + jj * h[1]
        boxes = shapely.box(x0, y0, x0 + h[0], y0 + h[1])
        return ii * ny_ + jj, boxes

    ws_is_box = abs(ws.area - float(np.prod(n * h))) <= 1e-12 * ws.area
    if not ws_is_box:
        flat, boxes = candidates(ws)
        shapely.prepare(ws)
        cov = shapely.covers(ws, boxes)
        hit = shapely.intersects(ws, boxes)
        box_count[flat[~hit]] = 0
        for f in flat[hit & ~cov]:
            dirty.setdefault(int(f), [])
    for g, geom in enumerate(groups):
        if geom is None:
            continue
        flat, boxes = candidates(geom)
        shapely.prepare(geom)
        cov = shapely.covers(geom, boxes)
        hit = shapely.intersects(geom, boxes)
        box_label[flat[cov]] = g
        for f in flat[hit & ~cov]:
            dirty.setdefault(int(f), []).append(g)
    # cut the dirty boxes into pieces
    box_pieces: dict[int, list[tuple[int, Polygon]]] = {}
    for done, f in enumerate(sorted(dirty)):
        if progress is not None and done % 512 == 0:
            progress({"boxes_cut": done, "boxes_to_cut": len(dirty)})
        if box_count[f] == 0:
            continue
        i, j = divmod(f, ny_)
        x0, y0 = lo[0] + i * h[0], lo[1] + j * h[1]
        cell_box_geom = box(x0, y0, x0 + h[0], y0 + h[1])
        base = cell_box_geom if ws_is_box else cell_box_geom.intersection(ws)
        found: list[tuple[int, Polygon]] = []
        rest = base
        gs = sorted(set(dirty[f]) | ({int(box_label[f])} - {0}))
        for g in gs:
            part = base.intersection(groups[g])
            rest = rest.difference(groups[g])
            found.extend((g, p) for p in _connected_pieces(part) if p.area > area_tol)
        found.extend((0, p) for p in _connected_pieces(rest) if p.area > area_tol)
        if not found:
            box_count[f] = 0
            continue
        if len(found) == 1 and abs(found[0][1].area - h[0] * h[1]) <= 1e-9 * h[0] * h[1]:
            box_label[f] = found[0][0]  # the whole box after all (a region touching it only on its boundary)
            continue
        box_pieces[f] = found
        box_count[f] = len(found)
    cell_label = np.repeat(box_label, box_count)
    starts = np.zeros(total, dtype=np.int64)
    np.cumsum(box_count[:-1], out=starts[1:])
    pieces: dict[int, object] = {}
    centres: dict[int, tuple[float, float]] = {}
    diams: dict[int, float] = {}
    for f, found in box_pieces.items():
        s = int(starts[f])
        for k, (g, poly) in enumerate(found):
            poly = shapely.normalize(poly)
            pieces[s + k] = poly
            cell_label[s + k] = g
            centres[s + k] = _reference_point(poly)
            diams[s + k] = _diameter(poly)
    return label_sets, box_count, cell_label, pieces, centres, diams


def _build_boxes(regions: tuple[Region, ...], lo: np.ndarray, hi: np.ndarray, n: np.ndarray, h: np.ndarray):
    """n-D: box regions; a grid box met by region faces is cut along them into sub-boxes."""
    dim = lo.shape[0]
    label_sets, _ = _label_groups(regions)
    for k, r in enumerate(regions):
        if r.intervals is None:
            raise GeometryError(f"region {_region_name(regions, k)}: in {dim} dimensions regions must be boxes",
                                regions=(k,))  # fmt: skip
        for a, (rl, rh) in enumerate(r.intervals):
            if rl < lo[a] - 1e-12 or rh > hi[a] + 1e-12:
                raise GeometryError(f"region {_region_name(regions, k)} extends outside the workspace on axis {a}",
                                    regions=(k,))  # fmt: skip
    for a_ in range(len(regions)):
        for b_ in range(a_ + 1, len(regions)):
            ra, rb = regions[a_], regions[b_]
            if ra.services != rb.services and all(
                min(x1, y1) - max(x0, y0) > 1e-12 for (x0, x1), (y0, y1) in zip(ra.intervals, rb.intervals, strict=True)
            ):
                raise GeometryError(
                    f"regions {_region_name(regions, a_)} and {_region_name(regions, b_)} overlap with different "
                    "services; every cell must have one label set", regions=(a_, b_)
                )
    total = int(np.prod(n))
    box_label = np.zeros(total, dtype=np.int32)
    box_count = np.ones(total, dtype=np.int64)
    box_pieces: dict[int, list[tuple[int, tuple]]] = {}
    shape = tuple(int(v) for v in n)
    for r in regions:
        g = label_sets.index(r.services)
        rng = [range(max(int(math.floor((rl - lo[a]) / h[a])), 0),
                     min(int(math.floor((rh - lo[a]) / h[a])), shape[a] - 1) + 1)
               for a, (rl, rh) in enumerate(r.intervals)]
        grids = np.stack(np.meshgrid(*rng, indexing="ij"), -1).reshape(-1, dim)
        blo = lo + grids * h
        bhi = blo + h
        rl = np.array([iv[0] for iv in r.intervals])
        rh = np.array([iv[1] for iv in r.intervals])
        covered = np.all((blo >= rl - 1e-12 * h) & (bhi <= rh + 1e-12 * h), axis=1)
        overlap = np.all(np.minimum(bhi, rh) - np.maximum(blo, rl) > 1e-12 * h, axis=1)
        flat = np.ravel_multi_index(tuple(grids.T), shape)
        box_label[flat[covered]] = g
        for f in flat[overlap & ~covered]:
            box_pieces[int(f)] = []
    for f in box_pieces:
        gi = np.unravel_index(f, shape)
        blo = lo + np.array(gi) * h
        bhi = blo + h
        cuts = []
        for a in range(dim):
            pts = {float(blo[a]), float(bhi[a])}
            for r in regions:
                for v in r.intervals[a]:
                    if blo[a] + 1e-12 * h[a] < v < bhi[a] - 1e-12 * h[a]:
                        pts.add(float(v))
            s = sorted(pts)
            cuts.append(list(zip(s[:-1], s[1:], strict=True)))
        subs = []
        for combo in np.ndindex(*[len(c) for c in cuts]):
            iv = tuple(cuts[a][k] for a, k in enumerate(combo))
            mid = [(x0 + x1) / 2 for x0, x1 in iv]
            g = 0
            for r in regions:
                if all(rl <= m <= rh for m, (rl, rh) in zip(mid, r.intervals, strict=True)):
                    g = label_sets.index(r.services)
                    break
            subs.append((g, iv))
        box_pieces[f] = subs
        box_count[f] = len(subs)
    cell_label = np.repeat(box_label, box_count)
    starts = np.zeros(total, dtype=np.int64)
    np.cumsum(box_count[:-1], out=starts[1:])
    pieces: dict[int, object] = {}
    centres: dict[int, tuple[float, ...]] = {}
    diams: dict[int, float] = {}
    for f, subs in box_pieces.items():
        s = int(starts[f])
        for k, (g, iv) in enumerate(subs):
            pieces[s + k] = iv
            cell_label[s + k] = g
            centres[s + k] = tuple((x0 + x1) / 2 for x0, x1 in iv)
            diams[s + k] = math.sqrt(sum((x1 - x0) ** 2 for x0, x1 in iv))
    return label_sets, box_count, cell_label, pieces, centres, diams
