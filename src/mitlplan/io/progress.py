"""Progress display for long searches, at the edge of the program: a tqdm counter on a terminal, silent otherwise."""

from __future__ import annotations

import sys
from contextlib import contextmanager


@contextmanager
def search_progress(description: str, *, quiet: bool = False, stream=None):
    """Yield a ``progress(stats)`` callback for the searches, or None when quiet or not on a terminal.

    On a terminal the callback drives a tqdm counter of product states (closed when the block ends).

    Parameters
    ----------
    description : str
        The counter's label.
    quiet : bool, optional
        Never show anything (default False).
    stream : file, optional
        Where to draw (default ``sys.stderr``).

    Yields
    ------
    callable or None
        ``progress(stats)``, reading ``stats["product_states"]`` and ``stats["seconds"]``.

    Examples
    --------
    >>> import io
    >>> with search_progress("search", stream=io.StringIO()) as progress:
    ...     print(progress)
    None
    >>> with search_progress("search", quiet=True) as progress:
    ...     print(progress)
    None
    """
    stream = stream if stream is not None else sys.stderr
    if quiet or not getattr(stream, "isatty", lambda: False)():
        yield None
        return
    from tqdm import tqdm

    # one counter whose unit follows what is being counted
    bar = tqdm(desc=description, unit="states", file=stream, leave=False, dynamic_ncols=True, mininterval=0.2,
               bar_format="{desc}: {n_fmt} {unit} [{elapsed}{postfix}]")

    def update(stats: dict) -> None:
        # searches report product states; the decomposition reports boxes cut; the simulation reports steps
        if "product_states" in stats:
            bar.set_description_str(f"{description} (search)", refresh=False)
            bar.unit = "states"
            bar.n = stats["product_states"]
            bar.set_postfix(seconds=f"{stats.get('seconds', 0):.1f}", refresh=False)
        elif "boxes_cut" in stats:
            bar.set_description_str(f"{description} (cutting cells)", refresh=False)
            bar.unit = "boxes"
            bar.n = stats["boxes_cut"]
            bar.set_postfix(of=stats.get("boxes_to_cut"), refresh=False)
        elif "step" in stats:
            bar.set_description_str(f"{description} (simulation)", refresh=False)
            bar.unit = "steps"
            bar.n = stats["step"]
            bar.set_postfix(of=stats.get("steps"), refresh=False)
        bar.refresh()

    try:
        yield update
    finally:
        bar.close()
