"""One writer per results file: an exclusive lock held for the whole run.

Two locks, both `flock`, both taken for as long as the store is open:

- on the database file itself, so that every name of the file (a symlink, a hard link, a path
  through another folder) is one lock: two runs writing one file through two names would each get
  a SQLite journal of their own and one would lose its rows;
- on `RESULTS.lock` beside the name the run was given, which also says who holds it (process id,
  host, start time, command), so a second `antbench run -o same.db` can name the other run (through
  another name of the file, the other run is found by its lock in `/proc/locks`).

The kernel drops a lock when its holder dies however it dies (even `kill -9`), so a lock file left
behind by a killed run never blocks the next one. Readers (`report`, `export`, `compare`) take no
lock: SQLite's WAL lets them read while the writer writes. The lock on the database file is
released only after the store's SQLite connection is closed (closing any descriptor of a file
drops the process's POSIX locks on it, SQLite's own among them).
"""

from __future__ import annotations

import contextlib
import fcntl
import os
import shlex
import socket
import sys
from pathlib import Path

from antbench.results.errors import StoreError


def lock_path(db_path: str | Path) -> Path:
    """`RESULTS.db.lock` beside the file itself (symlinks resolved: two names, one lock)."""
    path = Path(db_path).resolve()
    return path.with_name(path.name + ".lock")


class StoreLock:
    """Held from `acquire()` to `release()`; a second holder gets a StoreError naming the first."""

    def __init__(self, db_path: str | Path) -> None:
        self.db_path = Path(db_path)
        self.path = lock_path(db_path)
        self._fd: int | None = None
        self._db_fd: int | None = None

    def acquire(self) -> StoreLock:
        self._db_fd = self._lock_database()
        try:
            self._fd = self._lock_named()
        except BaseException:
            os.close(self._db_fd)
            self._db_fd = None
            raise
        return self

    def _busy(self, holder: str) -> StoreError:
        return StoreError(
            f"{self.db_path} is being written by another antbench run"
            + (f" ({holder})" if holder else "")
            + "; wait for it to finish, or write to another file with -o"
        )

    def _lock_database(self) -> int:
        """The lock on the file's identity (device and inode), whatever name it was reached by."""
        try:
            fd = os.open(self.db_path, os.O_RDONLY | os.O_CREAT | os.O_CLOEXEC, 0o644)
        except OSError as error:
            reason = error.strerror or error
            raise StoreError(f"{self.db_path}: cannot open it ({reason})") from None
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            holder = ""
            with contextlib.suppress(OSError):
                holder = _read(os.open(self.path, os.O_RDONLY | os.O_CLOEXEC), close=True)
            if not holder:  # the other run reached the file through another name
                holder = _flock_holder(os.fstat(fd))
            os.close(fd)
            raise self._busy(holder) from None
        return fd

    def _lock_named(self) -> int:
        while True:
            try:
                fd = os.open(self.path, os.O_RDWR | os.O_CREAT | os.O_CLOEXEC, 0o644)
            except OSError as error:
                raise StoreError(
                    f"{self.db_path}: cannot create its lock file {self.path} "
                    f"({error.strerror or error})"
                ) from None
            try:
                fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
            except BlockingIOError:
                holder = _read(fd)
                os.close(fd)
                raise self._busy(holder) from None
            # The previous holder removes the file when it is done: if that happened between our
            # open and our lock, we hold a lock on a file nobody else will open. Start again.
            try:
                current = os.stat(self.path).st_ino
            except FileNotFoundError:
                current = None
            if current == os.fstat(fd).st_ino:
                break
            os.close(fd)
        os.ftruncate(fd, 0)
        os.write(fd, _holder_text().encode())
        return fd

    def replaced(self) -> str | None:
        """None while the results file is still at its path; else what happened to it (removed,
        or another file now has its name): the rows written since went into no file."""
        if self._db_fd is None:
            return None
        own = os.fstat(self._db_fd)
        try:
            now = os.stat(self.db_path)
        except FileNotFoundError:
            return "was removed"
        except OSError as error:
            return f"cannot be read any more ({error.strerror or error})"
        if (now.st_dev, now.st_ino) != (own.st_dev, own.st_ino):
            return "was replaced by another file"
        if own.st_nlink == 0:
            return "was removed"
        return None

    def release(self) -> None:
        if self._fd is not None:
            with contextlib.suppress(OSError):
                os.unlink(self.path)  # before closing: nobody can lock this file after us
            os.close(self._fd)
            self._fd = None
        if self._db_fd is not None:
            os.close(self._db_fd)
            self._db_fd = None


def _holder_text() -> str:
    from antbench.results.values import now_iso

    command = shlex.join(["antbench", *sys.argv[1:]]) if sys.argv else "antbench"
    return f"pid {os.getpid()} on {socket.gethostname()} since {now_iso()}: {command}"


def _flock_holder(stat: os.stat_result) -> str:
    """'pid N (through another name of the file): COMMAND' from the kernel's lock table (Linux),
    or a plainer text elsewhere."""
    wanted = f"{os.major(stat.st_dev):02x}:{os.minor(stat.st_dev):02x}:{stat.st_ino}"
    pid = None
    with contextlib.suppress(OSError), open("/proc/locks") as table:
        for line in table:
            fields = line.split()
            if len(fields) > 5 and fields[1] == "FLOCK" and fields[5] == wanted:
                pid = fields[4]
                break
    if pid is None:
        return "through another name of the same file"
    command = ""
    with contextlib.suppress(OSError), open(f"/proc/{pid}/cmdline", "rb") as handle:
        command = shlex.join(handle.read().decode(errors="replace").rstrip("\0").split("\0"))
    return f"pid {pid}, through another name of the same file" + (f": {command}" if command else "")


def _read(fd: int, close: bool = False) -> str:
    try:
        with contextlib.suppress(OSError):
            return os.pread(fd, 1000, 0).decode(errors="replace").strip()
        return ""
    finally:
        if close:
            os.close(fd)
