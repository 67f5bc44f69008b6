"""Output files appear whole or not at all: written under a temporary name, then renamed.

An export, a report table or a comparison CSV that fails half-way (a damaged store, a full disk,
Ctrl-C) leaves the previous file, or none, never a truncated one. And no output replaces the store
it was read from (`not_the_store`): `antbench export results.db -o results.db` is refused.
"""

from __future__ import annotations

import contextlib
import os
from collections.abc import Iterator
from pathlib import Path
from typing import IO, Any

from antbench.results.errors import ExportError

# the files of one SQLite store: the database and its journals
_STORE_SUFFIXES = ("", "-wal", "-shm", "-journal")


def not_the_store(out: str | os.PathLike[str], store: str | os.PathLike[str]) -> Path:
    """`out`, unless it is the results store `store` or one of its journal files under any name
    (the same device and inode: a symlink or a hard link too): writing it would replace the
    results it was read from."""
    out, store = Path(out), Path(store)
    for suffix in _STORE_SUFFIXES:
        own = store.with_name(store.name + suffix)
        try:
            same = os.path.samefile(out, own)
        except OSError:  # either does not exist
            continue
        if same:
            what = "the results store" if not suffix else f"the {suffix[1:]} file of the store"
            raise ExportError(
                f"{out} is {what} {store} itself: writing it would destroy the results; "
                "give another output file with -o"
            )
    return out


@contextlib.contextmanager
def replacing(path: str | os.PathLike[str], mode: str = "w", **options: Any) -> Iterator[IO[Any]]:
    """Open a temporary file beside `path`; it replaces `path` when the block ends without error
    and is removed when it raises."""
    path = Path(path)
    temporary = path.with_name(f".{path.name}.{os.getpid()}.partial")
    try:
        handle = open(temporary, mode, **options)  # noqa: SIM115 - closed below
    except OSError as error:  # name the file asked for, not the temporary one
        raise type(error)(error.errno, error.strerror, str(path)) from None
    try:
        with handle:
            yield handle
        os.replace(temporary, path)
    except BaseException:
        with contextlib.suppress(OSError):
            os.unlink(temporary)
        raise


def write_text(path: str | os.PathLike[str], text: str, encoding: str = "utf-8") -> Path:
    """`Path.write_text`, whole or not at all."""
    with replacing(path, "w", encoding=encoding) as handle:
        handle.write(text)
    return Path(path)
