"""Atomic file output: a reader never sees a half-written file, and a failure leaves the old one."""
from __future__ import annotations

import os
import tempfile
from contextlib import contextmanager
from pathlib import Path


@contextmanager
def atomic_path(path: str | Path):
    """Yields a temporary path beside ``path``; renames it onto ``path`` if the block succeeds."""
    path = Path(path)
    fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=path.suffix)
    os.fchmod(fd, 0o666 & ~_umask())  # mkstemp makes 0600; a written file gets what the umask allows
    os.close(fd)
    try:
        yield Path(tmp)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise


def _umask() -> int:
    mask = os.umask(0)
    os.umask(mask)
    return mask


def write_text(path: str | Path, text: str) -> None:
    with atomic_path(path) as tmp:
        tmp.write_text(text)


MARKER = ".visp-active"  # in every folder an output set was published to: it may be replaced whole
_RENAME_EXCHANGE = 2
_AT_FDCWD = -100


def _exchange(a: Path, b: Path) -> bool:
    """Swaps two paths in one step (Linux renameat2 RENAME_EXCHANGE); False where unavailable."""
    import ctypes

    try:
        renameat2 = ctypes.CDLL(None, use_errno=True).renameat2
    except AttributeError:
        return False
    if renameat2(_AT_FDCWD, os.fsencode(a), _AT_FDCWD, os.fsencode(b), _RENAME_EXCHANGE) == 0:
        return True
    err = ctypes.get_errno()
    if err in (22, 38, 95):  # EINVAL, ENOSYS, EOPNOTSUPP: the file system cannot swap
        return False
    raise OSError(err, os.strerror(err), str(b))


class OutputSet:
    """A set of files published whole into a folder: written in a temporary folder beside it, then
    swapped in at once, so the folder holds the previous set or the new one, never a mix.

    Opening checks the folder before anything runs (a refusal raises ValueError naming it): it
    must be new, empty, or hold an earlier set (its marker file .visp-active); a lock beside it
    refuses a second writer; temporary folders a killed run left are removed.
    """

    def __init__(self, out: str | Path, what: str = "--out"):
        text = os.fspath(out)
        if not text.strip():
            raise ValueError(f"{what}: an empty path; give a folder")
        self.out, self.what = Path(text).absolute(), what
        out = self.out
        if out.exists() and not out.is_dir():
            raise ValueError(f"{what} {out}: exists and is not a folder")
        if out.is_dir() and any(out.iterdir()) and not (out / MARKER).exists():
            raise ValueError(f"{what} {out}: a folder with other files in it (no {MARKER}); give a new or empty "
                             f"folder, or one visp-active wrote")
        try:
            out.parent.mkdir(parents=True, exist_ok=True)
            self._lock = open(out.parent / f".{out.name}.lock", "w")
        except OSError as err:
            raise ValueError(f"{what} {out}: cannot write there: {err.strerror}") from None
        import fcntl

        try:
            fcntl.flock(self._lock, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            self._lock.close()
            raise ValueError(f"{what} {out}: another run is writing there") from None
        import shutil

        for stale in out.parent.glob(f".{out.name}.tmp-*"):  # left by a killed run: we hold the lock
            shutil.rmtree(stale, ignore_errors=True)
        try:
            self.tmp = Path(tempfile.mkdtemp(dir=out.parent, prefix=f".{out.name}.tmp-"))
            os.chmod(self.tmp, 0o777 & ~_umask())
        except OSError as err:
            self._lock.close()
            raise ValueError(f"{what} {out}: cannot write there: {err.strerror}") from None

    def publish(self, kind: str) -> Path:
        """Moves the written set into place and releases the folder; returns it."""
        import json
        import shutil

        (self.tmp / MARKER).write_text(json.dumps({"kind": kind, "files": sorted(
            str(p.relative_to(self.tmp)) for p in self.tmp.rglob("*") if p.is_file())}, indent=1) + "\n")
        if self.out.exists():
            if not _exchange(self.tmp, self.out):
                old = self.out.parent / f".{self.out.name}.tmp-old"
                os.replace(self.out, old)  # without an atomic swap: a kill here leaves no folder, not a mix
                os.replace(self.tmp, self.out)
                self.tmp = old
            shutil.rmtree(self.tmp, ignore_errors=True)  # now the previous set
        else:
            os.replace(self.tmp, self.out)
        self.close()
        return self.out

    def discard(self) -> None:
        import shutil

        shutil.rmtree(self.tmp, ignore_errors=True)
        self.close()

    def close(self) -> None:
        if not self._lock.closed:
            self._lock.close()

    def __enter__(self) -> "OutputSet":
        return self

    def __exit__(self, kind, value, tb) -> None:
        if value is not None:
            self.discard()
        self.close()
