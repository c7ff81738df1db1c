"""Ball, disk and segment queries of a cell decomposition: the geometry of ``Post_i`` and of the closed loop's path.

``Post_i`` (Def. indiv_WTS, with the transition law of ``docs/paper-notes.md``, Sec. 6) is the set of cells meeting
an open ball of radius ``lam v_max dt`` around ``x_{l_i,G} + dt f_i(x_G)``; the verification crosses straight segments.
These queries use the grid arithmetic of :class:`~mitlplan.abstraction.decomposition.Decomposition` (a mix-in of it):
candidate boxes from index ranges, exact box distances in numpy, shapely only for the cut pieces.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import shapely
from shapely.geometry import Point, Polygon


def _geometry_error(message: str) -> Exception:
    from .decomposition import GeometryError  # the decomposition module imports this one

    return GeometryError(message)


class BallQueries:
    """The queries, mixed into :class:`~mitlplan.abstraction.decomposition.Decomposition` (which holds the data)."""

    def _piece_distance(self, c: int, p: np.ndarray) -> float:
        piece = self.pieces[c]
        if isinstance(piece, Polygon):
            return float(piece.distance(Point(float(p[0]), float(p[1]))))
        d = [max(lo - float(p[a]), 0.0, float(p[a]) - hi) for a, (lo, hi) in enumerate(piece)]
        return math.sqrt(sum(v * v for v in d))

    def cells_in_ball(self, centre: Sequence[float], radius: float) -> frozenset[int]:
        """Cells meeting the *open* ball ``{y : |y - centre| < radius}`` (so each has interior points in the ball).

        For robustness a cell counts only when it comes closer than ``radius - ball_margin`` to ``centre``
        (``ball_margin = 1e-9`` grid box sides), so a cell barely grazed by the ball is left out.
        With ``radius == 0`` this is the cell containing ``centre`` (boundary rule), or nothing outside.

        Parameters
        ----------
        centre : sequence of float
            The ball's centre.
        radius : float
            Its radius.

        Returns
        -------
        frozenset of int
            The cells.

        Examples
        --------
        >>> from mitlplan.abstraction import decompose
        >>> dec = decompose([(0, 4), (0, 2)], cell_size=1)
        >>> sorted(dec.cells_in_ball((0.5, 0.5), 1.0)), sorted(dec.cells_in_ball((0.5, 0.5), 0.5))
        ([0, 1, 2, 3], [0])
        """
        try:
            r = float(radius)
            c = np.asarray(centre, dtype=float)
        except (TypeError, ValueError):
            raise _geometry_error(f"cells_in_ball needs a point and a radius, got centre {centre!r}, radius "
                                  f"{radius!r}") from None  # fmt: skip
        _check_radius(r, radius, "cells_in_ball")
        if c.shape != (self.dim,) or not np.isfinite(c).all():
            raise _geometry_error(f"cells_in_ball: centre must be a finite point with {self.dim} coordinates, got "
                                  f"{centre!r}")  # fmt: skip
        return self._cells_in_ball(c, r)

    def _cells_in_ball(self, centre: Sequence[float], r: float) -> frozenset[int]:
        """:meth:`cells_in_ball` without the argument checks (the library's own queries: finite points)."""
        c = np.asarray(centre, dtype=float)
        if self.dim == 2 and r > 0:
            return self._cells_in_disk(float(c[0]), float(c[1]), r)
        if r <= 0:
            found = self.find_cell(c)
            return frozenset() if found is None else frozenset((found,))
        r = r - self.ball_margin
        if r <= 0:
            return frozenset()
        ranges = self._box_range(c - r, c + r)
        if any(len(rg) == 0 for rg in ranges):
            return frozenset()
        lo, h = np.array(self.lo), np.array(self.h)
        grids = np.stack(np.meshgrid(*ranges, indexing="ij"), -1).reshape(-1, self.dim)
        blo = lo + grids * h
        gap = np.maximum(np.maximum(blo - c, 0.0), c - (blo + h))
        near = grids[(gap * gap).sum(1) < r * r]
        if near.shape[0] == 0:
            return frozenset()
        boxes = np.ravel_multi_index(tuple(near.T), self.shape)
        out = []
        for cid in self._cells_of_boxes(boxes):
            if cid not in self.pieces or self._piece_distance(cid, c) < r:
                out.append(cid)
        return frozenset(out)

    def _cells_in_disk(self, cx: float, cy: float, r: float) -> frozenset[int]:
        """2-D fast path of :meth:`cells_in_ball` (plain float arithmetic, no temporary arrays)."""
        (x0, y0), (hx, hy), (nx_, ny_) = self.lo, self.h, self.shape
        i0 = max(math.floor((cx - r - x0) / hx), 0)
        i1 = min(math.floor((cx + r - x0) / hx), nx_ - 1)
        j0 = max(math.floor((cy - r - y0) / hy), 0)
        j1 = min(math.floor((cy + r - y0) / hy), ny_ - 1)
        r = r - self.ball_margin
        if r <= 0:
            return frozenset()
        r2 = r * r
        if i0 == 0 and j0 == 0 and i1 == nx_ - 1 and j1 == ny_ - 1 and math.hypot(
            max(abs(cx - x0), abs(x0 + nx_ * hx - cx)), max(abs(cy - y0), abs(y0 + ny_ * hy - cy))
        ) < r:  # the disk holds the whole grid: every cell (hypot: no overflow for a huge radius)
            everything = self.__dict__.get("_all_cells")
            if everything is None:
                everything = frozenset(range(self.n_cells))
                object.__setattr__(self, "_all_cells", everything)
            return everything
        if (i1 - i0 + 1) * (j1 - j0 + 1) > 256:  # a large disk (over-approximations): numpy over its boxes
            return self._cells_in_large_disk(cx, cy, r, i0, i1, j0, j1)
        lists = self.__dict__.get("_box_lists")
        if lists is None:  # plain Python lists: indexing a numpy array per box costs more than the arithmetic
            lists = (self.box_start.tolist(), self.box_count.tolist())
            object.__setattr__(self, "_box_lists", lists)
        starts, counts = lists
        pieces = self.pieces
        out = []
        pt = None
        for i in range(i0, i1 + 1):
            bx = x0 + i * hx
            dx = bx - cx if bx > cx else (cx - bx - hx if cx > bx + hx else 0.0)
            rest = r2 - dx * dx
            if rest <= 0:
                continue
            base = i * ny_
            for j in range(j0, j1 + 1):
                by = y0 + j * hy
                dy = by - cy if by > cy else (cy - by - hy if cy > by + hy else 0.0)
                if dy * dy >= rest:
                    continue
                b = base + j
                n = counts[b]
                if n == 0:
                    continue
                s = starts[b]
                if n == 1 and s not in pieces:
                    out.append(s)
                    continue
                # a box whose farthest corner is inside the disk: every piece of it meets the disk
                fx = max(cx - bx, bx + hx - cx)
                fy = max(cy - by, by + hy - cy)
                if fx * fx + fy * fy < r2:
                    out.extend(range(s, s + n))
                    continue
                if pt is None:
                    pt = Point(cx, cy)
                for cid in range(s, s + n):
                    if cid not in pieces or pieces[cid].distance(pt) < r:
                        out.append(cid)
        return frozenset(out)

    def _read_disks(self, centres: object, radius: object, name: str) -> tuple[np.ndarray, float]:
        """``(centres as an (m, dim) float array, radius as a float)``, or a GeometryError naming the bad one (one
        point of ``dim`` coordinates counts as ``m = 1``)."""
        try:
            pts = np.asarray(centres, dtype=float)
            r = float(radius)
        except (TypeError, ValueError):
            raise _geometry_error(f"{name} needs centres and a radius, got centres {centres!r}, radius "
                                  f"{radius!r}"[:300]) from None  # fmt: skip
        if pts.ndim <= 1 and pts.size % self.dim == 0:  # one point, or the centres' coordinates in a row
            pts = pts.reshape(-1, self.dim)
        if pts.ndim != 2 or pts.shape[1] != self.dim:
            plural = "s" * (self.dim != 1)
            raise _geometry_error(f"{name}: centres must be points of {self.dim} coordinate{plural}, an array of shape "
                                  f"(m, {self.dim}), got shape {pts.shape}")  # fmt: skip
        if not math.isfinite(pts.sum()):  # one sum: cheap for the library's own many small queries
            finite = np.isfinite(pts).all(axis=1)
            if not finite.all():
                raise _geometry_error(f"{name}: centres must be finite, got {pts[~finite][0].tolist()}")
        _check_radius(r, radius, name)
        return pts, r

    def cells_in_disks(self, centres: np.ndarray, radius: float) -> frozenset[int]:
        """The union of :meth:`cells_in_ball` over many centres with one radius (2-D), computed at once.

        Parameters
        ----------
        centres : array of shape (m, 2)
            The disks' centres.
        radius : float
            Their common radius (> 0).

        Returns
        -------
        frozenset of int
            Every cell meeting some disk, by the rule of :meth:`cells_in_ball`.

        Examples
        --------
        >>> from mitlplan.abstraction import decompose
        >>> dec = decompose([(0, 4), (0, 2)], cell_size=1)
        >>> sorted(dec.cells_in_disks(np.array([[0.5, 0.5], [3.5, 1.5]]), 0.5))
        [0, 7]
        """
        pts, radius = self._read_disks(centres, radius, "cells_in_disks")
        if self.dim != 2 or float(radius) <= 0 or len(pts) <= 1:
            return frozenset().union(*(self._cells_in_ball(p, radius) for p in pts))
        (x0, y0), (hx, hy), (nx_, ny_) = self.lo, self.h, self.shape
        full = float(radius)  # the window from the radius before the margin, as in _cells_in_disk
        i0 = max(math.floor((pts[:, 0].min() - full - x0) / hx), 0)
        i1 = min(math.floor((pts[:, 0].max() + full - x0) / hx), nx_ - 1)
        j0 = max(math.floor((pts[:, 1].min() - full - y0) / hy), 0)
        j1 = min(math.floor((pts[:, 1].max() + full - y0) / hy), ny_ - 1)
        r = full - self.ball_margin
        if r <= 0:
            return frozenset()
        return self._disks_union(pts, r, i0, i1, j0, j1)

    def cells_in_disks_each(self, centres: np.ndarray, radius: float) -> list[frozenset[int]]:
        """:meth:`cells_in_ball` for each of many centres with one radius (2-D), computed together.

        Each centre takes the path :meth:`cells_in_ball` takes for it, with the same arithmetic per box and centre,
        so every set equals the single query's (:meth:`cells_in_disks_pairs`).

        Parameters
        ----------
        centres : array of shape (m, 2)
            The disks' centres.
        radius : float
            Their common radius.

        Returns
        -------
        list of frozenset of int
            One set per centre, in order.

        Examples
        --------
        >>> from mitlplan.abstraction import decompose
        >>> dec = decompose([(0, 4), (0, 2)], cell_size=1)
        >>> [sorted(c) for c in dec.cells_in_disks_each(np.array([[0.5, 0.5], [3.5, 1.5]]), 0.5)]
        [[0], [7]]
        """
        pts, radius = self._read_disks(centres, radius, "cells_in_disks_each")
        if self.dim != 2:
            return [self._cells_in_ball(p, radius) for p in pts]
        owner, cells = self.cells_in_disks_pairs(pts, radius)
        bounds = np.searchsorted(owner, np.arange(len(pts) + 1)).tolist()
        cells = cells.tolist()
        return [frozenset(cells[bounds[m] : bounds[m + 1]]) for m in range(len(pts))]

    def cells_in_disks_pairs(self, centres: np.ndarray, radius: float) -> tuple[np.ndarray, np.ndarray]:
        """:meth:`cells_in_ball` of many centres with one radius, as ``(centre index, cell)`` pairs (2-D).

        The disks whose window has at most 256 grid boxes take the box test of the single query's loop, the
        larger ones its vectorised test, each over its own window of boxes and in one array computation for all
        centres; the whole-grid test runs per centre, and a radius of at most ``ball_margin`` (0: the cell
        holding the centre) goes one centre at a time. The cells of a centre are those of its single query.

        Parameters
        ----------
        centres : array of shape (m, 2)
            The disks' centres.
        radius : float
            Their common radius.

        Returns
        -------
        (ndarray, ndarray)
            The centre index and the cell of every pair, sorted by centre, then cell.

        Examples
        --------
        >>> from mitlplan.abstraction import decompose
        >>> dec = decompose([(0, 4), (0, 2)], cell_size=1)
        >>> [a.tolist() for a in dec.cells_in_disks_pairs(np.array([[1.0, 0.5], [3.5, 1.5]]), 0.4)]
        [[0, 0, 1], [0, 2, 7]]
        """
        pts, full = self._read_disks(centres, radius, "cells_in_disks_pairs")
        if self.dim != 2:
            raise _geometry_error(f"cells_in_disks_pairs is for 2-D decompositions, this one has dimension {self.dim}")
        (x0, y0), (hx, hy), (nx_, ny_) = self.lo, self.h, self.shape
        r = full - self.ball_margin
        if full <= 0 or r <= 0:  # a radius of 0 (the cell holding the centre), or no disk left by the margin
            return set_pairs(self._cells_in_ball(p, full) for p in pts)
        if len(pts) * (_SINGLE_COST + (2 * full / hx + 2) * (2 * full / hy + 2)) <= _BATCH_COST:
            # few centres or small windows: the single queries themselves are faster than the array set-up
            return set_pairs(self._cells_in_disk(x, y, full) for x, y in pts.tolist())
        cx, cy = pts[:, 0], pts[:, 1]  # the window of _cells_in_disk per centre, with its arithmetic (clipped
        # to one box past the grid before the cast to integers, which changes no window: it still misses the grid)
        i0 = np.clip(np.floor((cx - full - x0) / hx), 0, nx_).astype(np.int64)
        i1 = np.clip(np.floor((cx + full - x0) / hx), -1, nx_ - 1).astype(np.int64)
        j0 = np.clip(np.floor((cy - full - y0) / hy), 0, ny_).astype(np.int64)
        j1 = np.clip(np.floor((cy + full - y0) / hy), -1, ny_ - 1).astype(np.int64)
        owners, cells = [], []
        single = (i1 < i0) | (j1 < j0)  # the window misses the grid: no cell
        whole = np.flatnonzero(~single & (i0 == 0) & (j0 == 0) & (i1 == nx_ - 1) & (j1 == ny_ - 1))
        if len(whole):  # the whole-grid test of _cells_in_disk, with its arithmetic: every cell, or as any other
            r2, right, top = r * r, x0 + nx_ * hx, y0 + ny_ * hy
            everything = np.arange(self.n_cells, dtype=np.int64)
            for m, x, y in zip(whole.tolist(), cx[whole].tolist(), cy[whole].tolist(), strict=True):
                if max(abs(x - x0), abs(right - x)) ** 2 + max(abs(y - y0), abs(top - y)) ** 2 < r2:
                    single[m] = True
                    owners.append(np.full(self.n_cells, m, dtype=np.int64))
                    cells.append(everything)
        small = (i1 - i0 + 1) * (j1 - j0 + 1) <= 256  # the box loop of _cells_in_disk, else its numpy path
        windows = np.stack([i0, i1, j0, j1], axis=1)
        for corner in (True, False):
            members = np.flatnonzero(~single & (small == corner))
            if len(members):
                owner, found = self._disks_pairs(pts[members], r, windows[members], corner=corner)
                owners.append(members[owner])
                cells.append(found)
        owner = np.concatenate(owners) if owners else np.zeros(0, dtype=np.int64)
        cells = np.concatenate(cells) if cells else np.zeros(0, dtype=np.int64)
        order = np.argsort(owner * max(1, self.n_cells) + cells, kind="stable")  # by centre, then cell
        return owner[order], cells[order]

    def _disks_pairs(self, pts: np.ndarray, r: float, windows: np.ndarray, *, corner: bool):
        """``(centre, cell)`` pairs: per centre the cells of its window ``(i0, i1, j0, j1)`` meeting its disk of
        radius ``r`` (margin taken), with the box test and the piece test of :meth:`_disks_union` for a single
        centre, or (``corner``) of the box loop of :meth:`_cells_in_disk`, which takes every piece of a box whose
        farthest corner is in the disk. Each centre's boxes are its own window's (offsets from its corner)."""
        (x0, y0), (hx, hy), (_nx, ny_) = self.lo, self.h, self.shape
        width = int((windows[:, 1] - windows[:, 0]).max()) + 1
        height = int((windows[:, 3] - windows[:, 2]).max()) + 1
        found: list[tuple[int, int]] = []  # cells of cut boxes, checked one by one
        pair_centres: list[np.ndarray] = []  # (centre, cell) pairs found in bulk
        pair_cells: list[np.ndarray] = []
        piece_mask = self._piece_mask()
        chunk = max(1, (1 << 22) // (width * height))
        for k in range(0, len(pts), chunk):
            cx, cy = pts[k : k + chunk, 0], pts[k : k + chunk, 1]
            w = windows[k : k + chunk]
            ii = w[:, :1] + np.arange(width)[None, :]  # (centre, column of its window)
            jj = w[:, 2:3] + np.arange(height)[None, :]
            bx, by = x0 + ii * hx, y0 + jj * hy
            dx = _gap(bx, cx[:, None], hx)
            dy = _gap(by, cy[:, None], hy)
            near = dy[:, None, :] * dy[:, None, :] < (r * r - dx * dx)[:, :, None]  # (centre, box i, box j)
            near &= (ii <= w[:, 1:2])[:, :, None]
            near &= (jj <= w[:, 3:4])[:, None, :]
            c, a, b = np.nonzero(near)
            bxs, bys = bx[c, a], by[c, b]
            boxes = ii[c, a] * ny_ + jj[c, b]
            counts, starts = self.box_count[boxes], self.box_start[boxes]
            plain = (counts == 1) & ~piece_mask[np.minimum(starts, self.n_cells - 1)]
            pair_centres.append(c[plain] + k)
            pair_cells.append(starts[plain])
            cut = ~plain & (counts > 0)
            if corner:  # the farthest corner of the box inside the disk: every piece meets it
                fx = np.maximum(cx[c] - bxs, bxs + hx - cx[c])
                fy = np.maximum(cy[c] - bys, bys + hy - cy[c])
                inside = cut & (fx * fx + fy * fy < r * r)
                n = counts[inside]
                pair_centres.append(np.repeat(c[inside] + k, n))
                offsets = np.arange(int(n.sum())) - np.repeat(np.cumsum(n) - n, n)  # 0 .. n-1 within each box
                pair_cells.append(np.repeat(starts[inside], n) + offsets)
                cut &= ~inside
            for centre, st, n in zip((c[cut] + k).tolist(), starts[cut].tolist(), counts[cut].tolist(), strict=True):
                point = shapely.points(pts[centre])
                for cid in range(st, st + n):
                    if cid not in self.pieces or bool(shapely.distance(self.pieces[cid], point) < r):
                        found.append((centre, cid))
        if found:
            pair_centres.append(np.array([c for c, _ in found], dtype=np.int64))
            pair_cells.append(np.array([cid for _, cid in found], dtype=np.int64))
        centres = np.concatenate(pair_centres) if pair_centres else np.zeros(0, dtype=np.int64)
        cells = np.concatenate(pair_cells) if pair_cells else np.zeros(0, dtype=np.int64)
        return centres, cells.astype(np.int64)

    def _disks_union(self, pts: np.ndarray, r: float, i0: int, i1: int, j0: int, j1: int) -> frozenset[int]:
        """Cells of the box window ``[i0, i1] x [j0, j1]`` meeting a disk of radius ``r`` (margin already taken)
        around some point of ``pts``, vectorised over boxes and points; cut boxes check each piece exactly."""
        if i1 < i0 or j1 < j0:  # the window misses the grid
            return frozenset()
        (x0, y0), (hx, hy), (_nx, ny_) = self.lo, self.h, self.shape
        ii, jj = np.arange(i0, i1 + 1), np.arange(j0, j1 + 1)
        bx, by = x0 + ii * hx, y0 + jj * hy
        near = np.zeros((len(ii), len(jj)), dtype=bool)
        chunk = max(1, (1 << 22) // (len(ii) * len(jj)))
        for k in range(0, len(pts), chunk):  # box-to-centre distances, a block of centres at a time
            cx, cy = pts[k : k + chunk, 0], pts[k : k + chunk, 1]
            dx = _gap(bx[:, None], cx[None, :], hx)
            dy = _gap(by[:, None], cy[None, :], hy)
            # dy^2 < r^2 - dx^2, rounded exactly as the box loop of _cells_in_disk compares
            near |= (dy[None, :, :] * dy[None, :, :] < (r * r - dx * dx)[:, None, :]).any(axis=2)
        boxes = (ii[:, None] * ny_ + jj[None, :])[near]
        counts, starts = self.box_count[boxes], self.box_start[boxes]
        plain = (counts == 1) & ~self._piece_mask()[np.minimum(starts, self.n_cells - 1)]
        out = starts[plain].tolist()
        for b, st, n in zip(boxes[~plain & (counts > 0)].tolist(), starts[~plain & (counts > 0)].tolist(),
                            counts[~plain & (counts > 0)].tolist(), strict=True):  # fmt: skip
            i, j = divmod(b, ny_)
            gx = _gap(x0 + i * hx, pts[:, 0], hx)
            gy = _gap(y0 + j * hy, pts[:, 1], hy)
            close = pts[gy * gy < r * r - gx * gx]  # the centres whose disk meets this (cut) box
            points = shapely.points(close)
            for cid in range(st, st + n):
                if cid not in self.pieces or bool((shapely.distance(self.pieces[cid], points) < r).any()):
                    out.append(cid)
        return frozenset(out)

    def _piece_mask(self) -> np.ndarray:
        found = self.__dict__.get("_is_piece")
        if found is None:
            found = np.zeros(self.n_cells, dtype=bool)
            found[list(self.pieces)] = True
            object.__setattr__(self, "_is_piece", found)
        return found

    def _cells_in_large_disk(self, cx: float, cy: float, r: float, i0: int, i1: int, j0: int, j1: int):
        """:meth:`_cells_in_disk` over a window of many boxes, vectorised (``r`` already reduced by the margin)."""
        return self._disks_union(np.array([[cx, cy]]), r, i0, i1, j0, j1)

    def _inside_one_box(self, a: list, b: list) -> int | None:
        """The cell of the grid box whose interior holds the segment ``[a, b]`` a millionth of a side away from its
        boundary, when that box is one uncut cell; else None (then no other box's closure meets the segment)."""
        index = 0
        for axis, (x, y) in enumerate(zip(a, b, strict=True)):
            low, side, count = self.lo[axis], self.h[axis], self.shape[axis]
            k = math.floor((min(x, y) - low) / side)
            if not 0 <= k < count:
                return None
            margin = 1e-6 * side
            if not (min(x, y) > low + k * side + margin and max(x, y) < low + (k + 1) * side - margin):
                return None
            index = index * count + k  # row-major, as np.ravel_multi_index
        if int(self.box_count[index]) != 1:
            return None
        cell = int(self.box_start[index])
        return None if cell in self.pieces else cell

    def cells_on_segment(self, p: Sequence[float], q: Sequence[float]) -> tuple[int, ...]:
        """The cells whose closure meets the segment ``[p, q]``, in the order the segment reaches them.

        Parameters
        ----------
        p, q : sequence of float
            The end points.

        Returns
        -------
        tuple of int
            Cell ids.

        Examples
        --------
        >>> from mitlplan.abstraction import decompose
        >>> decompose([(0, 4), (0, 2)], cell_size=1).cells_on_segment((0.5, 0.5), (3.5, 0.5))
        (0, 2, 4, 6)
        """
        a = self.read_point(p, what="p")
        b = self.read_point(q, what="q")
        inside = self._inside_one_box(a.tolist(), b.tolist())
        if inside is not None:  # a short segment well inside one whole box (most steps of a simulated path)
            return (inside,)
        d = b - a
        lo, h = np.array(self.lo), np.array(self.h)
        # boxes whose closure touches the segment from below count too: widen the floor's range by a hair
        ranges = self._box_range(np.minimum(a, b) - 1e-9 * h, np.maximum(a, b))
        if any(len(rg) == 0 for rg in ranges):
            return ()
        grids = np.stack(np.meshgrid(*ranges, indexing="ij"), -1).reshape(-1, self.dim)
        entries: list[tuple[float, int]] = []
        eps = 1e-12 * max(self.h)
        line = None
        for g in grids:
            blo = lo + g * h
            hit = _slab(a, d, blo, blo + h, eps)
            if hit is None:
                continue
            bidx = int(np.ravel_multi_index(tuple(int(v) for v in g), self.shape))
            s, n = int(self.box_start[bidx]), int(self.box_count[bidx])
            for cid in range(s, s + n):
                piece = self.pieces.get(cid)
                if piece is None:
                    entries.append((hit, cid))
                elif isinstance(piece, Polygon):
                    if line is None:
                        line = shapely.LineString([a, b]) if np.any(d != 0) else Point(a)
                    inter = line.intersection(piece)
                    if not inter.is_empty:
                        coords = shapely.get_coordinates(inter)
                        ts = (coords - a) @ d / float(d @ d) if np.any(d != 0) else np.zeros(1)
                        entries.append((float(ts.min()), cid))
                else:
                    t = _slab(a, d, np.array([iv[0] for iv in piece]), np.array([iv[1] for iv in piece]), eps)
                    if t is not None:
                        entries.append((t, cid))
        entries.sort()
        seen: dict[int, None] = {}
        for _, cid in entries:
            seen.setdefault(cid, None)
        return tuple(seen)


# the cost model of cells_in_disks_pairs, in units of one box test of the single query's loop (about 0.45 us):
# a single query costs _SINGLE_COST plus one unit per box of its window, the batched one _BATCH_COST to set up
_SINGLE_COST = 13
_BATCH_COST = 800


def set_pairs(sets) -> tuple[np.ndarray, np.ndarray]:
    """``(index, element)`` arrays listing the integer sets ``sets``, each in ascending order: the form of
    :meth:`BallQueries.cells_in_disks_pairs` for answers computed one set at a time.

    Examples
    --------
    >>> [a.tolist() for a in set_pairs([{3, 1}, set(), {2}])]
    [[0, 0, 2], [1, 3, 2]]
    """
    ordered = [sorted(s) for s in sets]
    owner = np.repeat(np.arange(len(ordered), dtype=np.int64), [len(s) for s in ordered])
    return owner, np.fromiter((c for s in ordered for c in s), dtype=np.int64, count=len(owner))


def _check_radius(r: float, given: object, name: str) -> None:
    """A GeometryError unless the radius ``r`` (read from ``given``) of query ``name`` is finite and >= 0."""
    if not 0 <= r < math.inf:
        raise _geometry_error(f"{name}: radius must be a finite number >= 0, got {given!r}")


def _gap(lo, c, h):
    """Distance along one axis from ``c`` to the box side ``[lo, lo + h]``, rounded exactly as
    ``Decomposition._cells_in_disk`` computes it (so batched and single disk queries decide ties alike)."""
    return np.where(lo > c, lo - c, np.where(c > lo + h, c - lo - h, 0.0))


def _slab(a: np.ndarray, d: np.ndarray, lo: np.ndarray, hi: np.ndarray, eps: float) -> float | None:
    """Entry parameter ``t`` of the segment ``a + t d, t in [0, 1]`` into the closed box ``[lo, hi]`` (or None)."""
    t0, t1 = 0.0, 1.0
    for ax in range(a.shape[0]):
        if abs(d[ax]) < 1e-300:
            if not lo[ax] - eps <= a[ax] <= hi[ax] + eps:
                return None
            continue
        u0, u1 = sorted(((lo[ax] - a[ax]) / d[ax], (hi[ax] - a[ax]) / d[ax]))
        t0, t1 = max(t0, u0), min(t1, u1)
    return t0 if t0 <= t1 + 1e-12 else None
