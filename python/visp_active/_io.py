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


MARKER = ".visp-active"  # in every folder visp-active owns: {"kind": "paper" | "study", ...}


def open_nofollow(path: str | Path, flags: int, mode: int = 0o666) -> int:
    """os.open without following a symlink at ``path`` itself (O_NOFOLLOW): a link planted where
    visp-active writes a lock or a journal is refused instead of having its target truncated or
    appended to. Raises ValueError naming the path for a symlink, OSError otherwise."""
    try:
        return os.open(path, flags | os.O_NOFOLLOW | os.O_CLOEXEC, mode)
    except OSError as err:
        if err.errno == 40:  # ELOOP: the last component is a symlink
            raise ValueError(f"{path}: is a symbolic link; visp-active writes only files it creates there") from None
        raise


def lock(path: str | Path, what: str):
    """An exclusive lock file at ``path`` (created if missing, never through a symlink), held while
    the returned file object is open; ValueError when another process holds it."""
    import fcntl

    fd = open_nofollow(path, os.O_RDWR | os.O_CREAT)
    if not _regular(fd):
        os.close(fd)
        raise ValueError(f"{what}: {path} is not a regular file; visp-active keeps its lock there")
    handle = os.fdopen(fd, "r+")
    try:
        fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        handle.close()
        raise ValueError(f"{what}: another run is writing there") from None
    return handle


def _regular(fd: int) -> bool:
    import stat

    return stat.S_ISREG(os.fstat(fd).st_mode)


def folder_kind(folder: Path) -> str | None:
    """The kind of output a folder holds ("paper", "study"), None when it has no marker; a study
    folder written before markers is known by its study.json."""
    import json

    marker = folder / MARKER
    if marker.is_file() and not marker.is_symlink():
        try:
            kind = json.loads(marker.read_text()).get("kind")
            return kind if isinstance(kind, str) else "unknown"
        except (ValueError, OSError, AttributeError):
            return "unknown"
    if (folder / "study.json").is_file():
        return "study"
    return None


def check_output_folder(out: Path, kind: str, what: str) -> None:
    """A folder may receive output of ``kind`` when it is new, empty, or holds that kind already:
    ValueError naming it otherwise (a folder of a user's files, or another kind of output)."""
    if out.is_symlink() and not out.exists():
        raise ValueError(f"{what} {out}: a dangling symbolic link")
    if out.exists() and not out.is_dir():
        raise ValueError(f"{what} {out}: exists and is not a folder")
    if not out.is_dir() or not any(out.iterdir()):
        return
    found = folder_kind(out)
    if found is None:
        raise ValueError(f"{what} {out}: a folder with other files in it (no {MARKER}); give a new or empty folder, "
                         f"or one visp-active wrote")
    if found != kind:
        raise ValueError(f"{what} {out}: holds visp-active's {found} output, not a {kind} set; give another folder")


def stale_temporaries(parent: Path, prefix: str) -> list[Path]:
    """The temporary folders ``tempfile.mkdtemp(prefix=prefix)`` made in ``parent`` (and the
    "old" one of a publish without an atomic swap): the names compared as text, the prefix then
    exactly 8 of mkdtemp's characters, never a glob pattern built from a user's path (another
    output named "x.tmp-1" has temporaries ".x.tmp-1.tmp-…", which this never matches for "x")."""
    import re

    pattern = re.compile(re.escape(prefix) + r"([a-z0-9_]{8}|old)")
    try:
        return [Path(e.path) for e in os.scandir(parent) if pattern.fullmatch(e.name)]
    except OSError:
        return []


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

    def __init__(self, out: str | Path, what: str = "--out", kind: str = "paper"):
        text = os.fspath(out)
        if not text.strip():
            raise ValueError(f"{what}: an empty path; give a folder")
        self.out, self.what, self.kind = Path(text).absolute(), what, kind
        out = self.out
        check_output_folder(out, kind, what)
        try:
            out.parent.mkdir(parents=True, exist_ok=True)
            self._lock = lock(out.parent / f".{out.name}.lock", f"{what} {out}")
        except OSError as err:
            raise ValueError(f"{what} {out}: cannot write there: {err.strerror}") from None
        import shutil

        for stale in stale_temporaries(out.parent, f".{out.name}.tmp-"):  # left by a killed run: we hold the lock
            if stale.is_dir() and not stale.is_symlink():
                shutil.rmtree(stale, ignore_errors=True)
        try:
            self.tmp = Path(tempfile.mkdtemp(dir=out.parent, prefix=f".{out.name}.tmp-"))
            os.chmod(self.tmp, 0o777 & ~_umask())
        except OSError as err:
            self._lock.close()
            raise ValueError(f"{what} {out}: cannot write there: {err.strerror}") from None

    def publish(self, kind: str | None = None) -> Path:
        """Moves the written set into place and releases the folder; returns it."""
        kind = kind or self.kind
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
