"""Atomic writes: a file is written to a temporary sibling and renamed, so readers never see half a file."""

from __future__ import annotations

import errno
import json
import os
import stat
import tempfile
from functools import lru_cache
from pathlib import Path


def read_text(path: str | os.PathLike, error: type[Exception]) -> str:
    """The UTF-8 text of ``path``; an unreadable or non-UTF-8 file raises ``error`` naming the file.

    Examples
    --------
    >>> read_text("/nonexistent/file.yaml", ValueError)
    Traceback (most recent call last):
    ...
    ValueError: /nonexistent/file.yaml: cannot be read (No such file or directory)
    """
    try:
        return Path(path).read_text(encoding="utf-8")
    except UnicodeDecodeError as exc:
        raise error(f"{path}: not UTF-8 text ({exc.reason} at byte {exc.start})") from None
    except OSError as exc:
        raise error(f"{path}: cannot be read ({exc.strerror or exc})") from None


def check_output_path(path: str | os.PathLike, *, folder: bool) -> None:
    """A MitlplanError unless ``path`` can be written: a folder (``folder``) or a file, existing or not, whose missing
    folders can be created (no file where one of them would go).

    Examples
    --------
    >>> check_output_path("/", folder=False)
    Traceback (most recent call last):
    ...
    mitlplan.errors.MitlplanError: /: is a folder; give a file name
    """
    from ..errors import MitlplanError

    if not str(path).strip():
        raise MitlplanError(f"an empty path; give a {'folder' if folder else 'file name'}")
    given = Path(path)
    try:
        mode = os.stat(given).st_mode  # through symbolic links
    except OSError:
        mode = None  # missing (or unreadable: the write will say so)
    if folder and mode is not None and not stat.S_ISDIR(mode):
        raise MitlplanError(f"{path}: is a file; give a folder (it is created if missing)")
    if not folder and mode is not None and stat.S_ISDIR(mode):
        raise MitlplanError(f"{path}: is a folder; give a file name")
    if not folder and mode is not None and not stat.S_ISREG(mode):
        return  # /dev/stdout, a named pipe: written in place (an open descriptor's rights are not access()'s)
    # the files go into the folder itself, or into the nearest existing folder above the path (atomically, by rename)
    home = given if mode is not None and folder else next((p for p in given.absolute().parents if p.exists()), None)
    if mode is None and home is not None and not home.is_dir():
        raise MitlplanError(f"{path}: {home} is a file, so the folder cannot be created")
    if home is not None and not os.access(home, os.W_OK | os.X_OK):
        raise MitlplanError(f"{path}: cannot write into {home} (permission denied)")


def _umask_mode() -> int:
    """The mode a plain ``open()`` would create files with (0666 minus the umask); mkstemp would give 0600."""
    mask = os.umask(0)
    os.umask(mask)
    return 0o666 & ~mask


def write_text_atomic(path: str | os.PathLike, text: str) -> Path:
    r"""Write ``text`` to ``path`` atomically (temporary sibling, then rename); parent folders are created.

    The file gets the mode a plain ``open()`` would give it (0666 minus the umask).

    Parameters
    ----------
    path : str or PathLike
        The target file.
    text : str
        The content (UTF-8, newlines written as given).

    Returns
    -------
    Path
        The target path.

    Raises
    ------
    OSError
        If the folder cannot be created or the file written.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     out = write_text_atomic(Path(tmp) / "sub" / "a.txt", "hello\n")
    ...     print(out.name, repr(out.read_text()), sorted(p.name for p in out.parent.iterdir()))
    a.txt 'hello\n' ['a.txt']
    """
    return write_bytes_atomic(path, text.encode("utf-8"))


def write_bytes_atomic(path: str | os.PathLike, data: bytes) -> Path:
    r"""Write ``data`` to ``path`` atomically (temporary sibling, then rename); parent folders are created.

    A symbolic link is followed (the file it points to is replaced, the link stays); a path that is not a regular
    file (``/dev/stdout``, ``/dev/null``, a named pipe) is written in place, as a stream, and never replaced.

    Parameters
    ----------
    path : str or PathLike
        The target file.
    data : bytes
        The content.

    Returns
    -------
    Path
        The target path.

    Raises
    ------
    OSError
        If the folder cannot be created or the file written.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     out = write_bytes_atomic(Path(tmp) / "a.bin", b"\x00\x01")
    ...     print(out.read_bytes())
    b'\x00\x01'
    """
    target = Path(path)
    if target.is_dir():  # say so here: os.replace would name the temporary file
        raise IsADirectoryError(errno.EISDIR, "is a directory, expected a file path", str(target))
    try:
        kind = os.stat(target).st_mode  # through symbolic links
    except OSError:
        kind = None
    if kind is not None and not stat.S_ISREG(kind):
        # a stream or device (/dev/stdout, a named pipe, /dev/null): written in place, never replaced by a file
        with open(target, "wb") as handle:
            handle.write(data)
        return Path(path)
    if target.is_symlink():  # the file the link points to is written (atomically); the link stays
        target = Path(os.path.realpath(target))
    target.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{target.name}.", dir=target.parent)
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
        os.chmod(tmp, _umask_mode())
        os.replace(tmp, target)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return Path(path)


def write_json_atomic(path: str | os.PathLike, data: object) -> Path:
    """Write ``data`` as indented JSON (with a final newline) to ``path`` atomically.

    Parameters
    ----------
    path : str or PathLike
        The target file.
    data : object
        Anything ``json.dumps`` accepts.

    Returns
    -------
    Path
        The target path.

    Raises
    ------
    TypeError
        If ``data`` is not JSON-serialisable.
    OSError
        If the file cannot be written.

    Examples
    --------
    >>> import tempfile
    >>> from pathlib import Path
    >>> with tempfile.TemporaryDirectory() as tmp:
    ...     out = write_json_atomic(Path(tmp) / "a.json", {"b": [1, 2]})
    ...     print(out.read_text(), end="")
    {
      "b": [
        1,
        2
      ]
    }
    """
    return write_text_atomic(path, json.dumps(data, indent=2, sort_keys=False) + "\n")


def load_yaml(text: str, *, name: str | None = None) -> object:
    """``yaml.safe_load`` that refuses a mapping with the same key twice (YAML says keys are unique; PyYAML would
    keep the last silently): a ``yaml.YAMLError`` naming the key and both lines. ``name`` (the file) is what the
    errors' positions name.

    Examples
    --------
    >>> load_yaml("dt: 0.1\\nlam: 0.5")
    {'dt': 0.1, 'lam': 0.5}
    >>> try:
    ...     load_yaml("dt: 0.1\\nlam: 0.5\\ndt: 0.2")
    ... except Exception as exc:
    ...     print(type(exc).__name__, "|", exc.problem)
    ConstructorError | found the key 'dt' twice (first on line 1)
    """
    loader = _unique_key_loader()(text)
    if name is not None:
        loader.name = name
    try:
        data = loader.get_single_data()
    finally:
        loader.dispose()
    _check_aliases(data)
    return data


_EXPANDED_VALUES = 1_000_000  # aliases may repeat values, but not expand a file beyond this many (and 10x its own)


def _check_aliases(data: object) -> None:
    """Refuse a document whose aliases (``&anchor`` ... ``*anchor``) expand it to more than ``_EXPANDED_VALUES``
    values and ten times the values it stores ("billion laughs": 300 bytes that expand to 10^8 strings, which any
    later walk over them, or a message showing one, would take minutes and gigabytes to go through), or make it
    contain itself. A ``yaml.YAMLError``."""
    import yaml

    sizes: dict[int, int] = {}  # id -> expanded size of a container (aliases are shared objects)
    open_: set[int] = set()

    def size(value: object) -> int:
        if not isinstance(value, dict | list):
            return 1
        key = id(value)
        found = sizes.get(key)
        if found is not None:
            return found
        if key in open_:
            raise yaml.YAMLError("the document contains itself through an alias (&anchor ... *anchor inside it)")
        open_.add(key)
        children = [*value.keys(), *value.values()] if isinstance(value, dict) else value
        total = 1 + sum(size(v) for v in children)
        open_.discard(key)
        sizes[key] = total
        return total

    try:
        expanded = size(data)
    except RecursionError:
        raise yaml.YAMLError("the document is nested too deeply to read") from None
    stored = max(1, len(sizes))
    if expanded > _EXPANDED_VALUES and expanded > 10 * stored:
        raise yaml.YAMLError(f"the document's aliases (*anchor) expand it to {expanded:,} values from "
                             f"{stored:,} containers; mitlplan reads at most {_EXPANDED_VALUES:,} values expanded "
                             "this way")  # fmt: skip


@lru_cache(maxsize=1)
def _unique_key_loader():
    """PyYAML's safe loader with mappings that refuse a key given twice (the class made once, on first use)."""
    import yaml

    class UniqueKeyLoader(yaml.SafeLoader):
        pass

    def mapping(loader: yaml.SafeLoader, node: yaml.MappingNode, deep: bool = False) -> dict:
        first: dict = {}
        for key_node, _value in node.value:
            if key_node.tag == "tag:yaml.org,2002:merge":  # `<<: *base` may be overridden by the keys after it
                continue
            key = loader.construct_object(key_node, deep=True)
            try:
                line = first.get(key)
            except TypeError:  # an unhashable key: the constructor below says so
                continue
            if line is not None:
                raise yaml.constructor.ConstructorError(
                    "while reading a mapping", node.start_mark, f"found the key {key!r} twice (first on line {line})",
                    key_node.start_mark,
                )
            first[key] = key_node.start_mark.line + 1
        return loader.construct_mapping(node, deep=deep)

    UniqueKeyLoader.add_constructor(yaml.resolver.BaseResolver.DEFAULT_MAPPING_TAG, mapping)
    return UniqueKeyLoader


def load_json(text: str) -> object:
    """``json.loads`` that refuses an object with the same key twice (a ``ValueError`` naming the key).

    Examples
    --------
    >>> load_json('{"a": 1, "a": 2}')
    Traceback (most recent call last):
    ...
    ValueError: found the key 'a' twice in one object
    """

    def unique(pairs: list) -> dict:
        out: dict = {}
        for key, value in pairs:
            if key in out:
                raise ValueError(f"found the key {key!r} twice in one object")
            out[key] = value
        return out

    return json.loads(text, object_pairs_hook=unique)
