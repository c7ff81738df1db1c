"""Atomic writes: a file is written to a temporary sibling and renamed, so readers never see half a file."""

from __future__ import annotations

import errno
import json
import os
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

    given = Path(path)
    if folder and given.exists() and not given.is_dir():
        raise MitlplanError(f"{path}: is a file; give a folder (it is created if missing)")
    if not folder and given.is_dir():
        raise MitlplanError(f"{path}: is a folder; give a file name")
    parent = next((p for p in given.absolute().parents if p.exists()), None)
    if not given.exists() and parent is not None and not parent.is_dir():
        raise MitlplanError(f"{path}: {parent} is a file, so the folder cannot be created")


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
    return target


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
        return loader.get_single_data()
    finally:
        loader.dispose()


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
