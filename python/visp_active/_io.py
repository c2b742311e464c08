"""Atomic file output: a reader never sees a half-written file, and a failure leaves the old one."""
from __future__ import annotations

import math
import numbers
import os
import tempfile
from contextlib import contextmanager
from pathlib import Path


@contextmanager
def atomic_path(path: str | Path):
    """Yields a temporary path beside ``path``; renames it onto ``path`` if the block succeeds."""
    path = Path(path)
    try:
        fd, tmp = tempfile.mkstemp(dir=path.parent, prefix=f".{path.name}.", suffix=path.suffix)
    except OSError as err:  # named by the file it was for, not by mkstemp's temporary name
        raise OSError(err.errno, err.strerror, str(path)) from err
    os.fchmod(fd, 0o666 & ~_umask())  # mkstemp makes 0600; a written file gets what the umask allows
    os.close(fd)
    try:
        yield Path(tmp)
        os.replace(tmp, path)
    except OSError as err:
        Path(tmp).unlink(missing_ok=True)
        if err.filename in (tmp, None) and err.errno is not None:  # the temporary's error is the file's
            raise OSError(err.errno, err.strerror or os.strerror(err.errno), str(path)) from err
        raise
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


def write_csv(path: str | Path, columns: dict) -> None:
    """A CSV file of one row per index of ``columns`` (name -> float64 or int8 numpy array, all of
    one length), its header the names; every value the shortest text that reads back as the same
    double (pyarrow's CSV writer)."""
    import numpy as np
    import pyarrow as pa
    import pyarrow.csv as pacsv

    names = list(columns)
    table = pa.Table.from_arrays([_arrow_array(np.asarray(columns[name])) for name in names], names=names)
    with atomic_path(path) as tmp, pa.OSFile(str(tmp), "wb") as f:
        f.write((",".join(names) + "\n").encode())  # unquoted, as pyarrow's own header is not
        pacsv.write_csv(table, f, pacsv.WriteOptions(include_header=False))


def _arrow_array(values):
    """A pyarrow array over a numpy array's memory: pa.array(ndarray) would import pandas (0.25 s)."""
    import numpy as np
    import pyarrow as pa

    values = np.ascontiguousarray(values)
    kind = {np.dtype(np.float64): pa.float64(), np.dtype(np.int8): pa.int8()}[values.dtype]
    return pa.Array.from_buffers(kind, len(values), [None, pa.py_buffer(values)])


MARKER = ".visp-active"  # in every folder visp-active owns: {"kind": "paper" | "study" | ..., "files": [...]}
# the kinds of output published whole (OutputSet): a new set replaces the folder, so a user's file there is refused
WHOLE_SETS = ("paper", "compare", "recording", "replay")
TMP_MARKER = ".visp-active-tmp"  # inside a temporary folder visp-active made: only those are stale temporaries
PATH_MAX, NAME_MAX = 4096, 255
NAME_ROOM = len(".tmp-") + 8 + 2  # what a temporary or lock name adds to --out's last component
# a study folder's own files: what batch writes (series/ holds scenario_NNNNNN.npz)
STUDY_FILES = ("study.json", "runs.jsonl", "runs.parquet", "summary.json", "summary.png", "summary.pdf", "summary.svg",
               "report.html")


class BadPath(ValueError):
    """A path given for output cannot be used as given: exit status 2, the message names it."""


def open_nofollow(path: str | Path, flags: int, mode: int = 0o666) -> int:
    """os.open without following a symlink at ``path`` itself (O_NOFOLLOW): a link planted where
    visp-active writes a lock or a journal is refused instead of having its target truncated or
    appended to. Raises ValueError naming the path for a symlink, OSError otherwise."""
    try:
        return os.open(path, flags | os.O_NOFOLLOW | os.O_CLOEXEC, mode)
    except OSError as err:
        if err.errno == 40:  # ELOOP: the last component is a symlink
            raise BadPath(f"{path}: is a symbolic link; visp-active writes only files it creates there") from None
        raise


def open_regular(path: str | Path, flags: int, mode: int = 0o666) -> int:
    """The one way visp-active opens a file it reads or appends to in an output folder (a lock,
    runs.jsonl, study.json): never through a symlink (open_nofollow), never blocking on a pipe
    (O_NONBLOCK), and only a regular file: BadPath naming the path for a folder, a pipe, a device
    or a socket; FileNotFoundError when it is missing and not created."""
    import stat

    try:
        fd = open_nofollow(path, flags | os.O_NONBLOCK, mode)
    except IsADirectoryError:
        raise BadPath(f"{path}: is a folder, not a file visp-active wrote") from None
    except OSError as err:
        if err.errno == 6:  # ENXIO: a pipe opened for writing with no reader
            raise BadPath(f"{path}: not a regular file (a pipe); not one visp-active wrote") from None
        raise
    if not stat.S_ISREG(os.fstat(fd).st_mode):
        os.close(fd)
        raise BadPath(f"{path}: not a regular file (a folder, a pipe, a device or a socket); not one visp-active "
                      f"wrote")
    os.set_blocking(fd, True)
    return fd


def lock(path: str | Path, what: str):
    """An exclusive lock file at ``path`` (created if missing, never through a symlink), held while
    the returned file object is open; ValueError when another process holds it."""
    import fcntl

    try:
        fd = open_regular(path, os.O_RDWR | os.O_CREAT)
    except BadPath as err:
        raise BadPath(f"{what}: {err}") from None
    handle = os.fdopen(fd, "r+")
    try:
        fcntl.flock(handle, fcntl.LOCK_EX | fcntl.LOCK_NB)
    except BlockingIOError:
        handle.close()
        raise BadPath(f"{what}: another run is writing there") from None
    return handle


def output_lock(out: Path, what: str):
    """The one lock of an output path, whatever writes there (paper, batch, a Python caller):
    ``.NAME.lock`` beside it, so that two kinds of run on one path refuse each other."""
    return lock(out.parent / f".{out.name}.lock", f"{what} {out}")


def environment_failure(err: OSError, what: str, path: Path) -> Exception:
    """The exception for an OSError met while preparing ``path``: the environment's (a permission,
    a read-only or full disk: exit 3) or the path's (it cannot be made: exit 2), naming the
    user's path, not a temporary file."""
    from ._errors import ENVIRONMENT_ERRNOS, EnvironmentFailure

    reason = err.strerror or os.strerror(err.errno or 0)
    if err.errno in ENVIRONMENT_ERRNOS:
        return EnvironmentFailure(f"{what} {path}: cannot write there: {reason}")
    return BadPath(f"{what} {path}: cannot write there: {reason}")


def check_path_text(text: str, what: str) -> Path:
    """The checks of a path's text that every output path goes through (--out, --json, a folder
    given to save()), before anything runs: not empty, no NUL, UTF-8 (a name the messages, the
    journal and the marker can hold), not ending with '..' (a folder named as the one above it), within PATH_MAX and NAME_MAX with room
    for the temporary names visp-active makes beside it. BadPath naming it otherwise."""
    if not isinstance(text, str):
        raise BadPath(f"{what}: expected a path, got {type(text).__name__}")
    if not text.strip():
        raise BadPath(f"{what}: an empty path")
    problem = text_problem(text)
    if problem:
        raise BadPath(f"{what} {text!r}: {problem}" + ("; give a name in UTF-8" if "UTF-8" in problem else ""))
    parts = Path(text).parts
    if parts and parts[-1] == "..":  # "new/..": the folder above, named as if it were a new one beside it
        raise BadPath(f"{what} {text}: ends with '..'; give the folder by its own name")
    path = Path(text).absolute()
    if len(os.fsencode(str(path))) + NAME_ROOM >= PATH_MAX:
        raise BadPath(f"{what}: a path of {len(os.fsencode(str(path)))} bytes, beyond what the system takes "
                      f"({PATH_MAX - NAME_ROOM - 1} with visp-active's temporary names)")
    for part in path.parts:
        if len(os.fsencode(part)) > NAME_MAX:
            raise BadPath(f"{what} {path}: a name of {len(os.fsencode(part))} bytes, beyond {NAME_MAX}")
    if len(os.fsencode(path.name)) > NAME_MAX - NAME_ROOM:
        raise BadPath(f"{what} {path}: its last name has {len(os.fsencode(path.name))} bytes; at most "
                      f"{NAME_MAX - NAME_ROOM} (visp-active makes temporary names beside it)")
    return path


def text_problem(text: str) -> str | None:
    """What keeps a string from a file name, a TOML file or a message, None when nothing does: a
    NUL character, or a lone surrogate (a name in another encoding than UTF-8)."""
    if "\x00" in text:
        return "a NUL character cannot be in it"
    try:
        text.encode("utf-8")
    except UnicodeEncodeError:
        return "not UTF-8 text"
    return None


def check_output_path(out, kind: str, what: str = "--out") -> Path:
    """The one check of an output folder, before anything runs, for every kind of output (paper,
    study): its text (check_path_text); not a symbolic link (it would be renamed or written
    through); not inside another visp-active output (a paper set inside a study folder, a study
    inside a paper set); and what check_output_folder asks. Returns it absolute."""
    out = check_path_text(os.fspath(out), what)
    if out.is_symlink():
        raise BadPath(f"{what} {out}: is a symbolic link; give the folder it points to, or another")
    for parent in out.parents:  # by the marker only: a user's own study.json higher up is not an output
        doc = _marker(parent)
        if doc is not None:
            found = doc.get("kind") if isinstance(doc.get("kind"), str) else "unknown"
            raise BadPath(f"{what} {out}: inside {parent}, which holds visp-active's {found} output; give a folder "
                          f"outside it")
    check_output_folder(out, kind, what)
    return out


def check_file_target(path, what: str) -> Path:
    """A file visp-active will write (bench --json), checked before anything runs: its text
    (check_path_text), not a folder, in a folder that exists and can be written (exit 3 if not)."""
    target = check_path_text(os.fspath(path), what)
    if target.is_dir():
        raise BadPath(f"{what} {target}: is a folder; give a file name")
    if not target.parent.is_dir():
        raise BadPath(f"{what} {target}: {target.parent} is not a folder")
    if not os.access(target.parent, os.W_OK | os.X_OK):
        from ._errors import EnvironmentFailure

        raise EnvironmentFailure(f"{what} {target}: cannot write there: {os.strerror(13)}")
    return target


@contextmanager
def naming(path: Path):
    """An OSError raised in the block without a file name (a full disk during savefig, for
    instance) gets ``path``: the one line of exit status 3 names where it happened."""
    try:
        yield
    except OSError as err:
        if err.filename or err.errno is None:
            raise
        raise OSError(err.errno, err.strerror or os.strerror(err.errno), str(path)) from err


def _regular(fd: int) -> bool:
    import stat

    return stat.S_ISREG(os.fstat(fd).st_mode)


def _marker(folder: Path) -> dict | None:
    import json

    marker = folder / MARKER
    try:
        if not marker.is_file() or marker.is_symlink():
            return None
    except OSError:  # a folder we may not search holds no marker we can read
        return None
    try:
        doc = json.loads(marker.read_text())
        return doc if isinstance(doc, dict) else {"kind": "unknown"}
    except (ValueError, OSError):
        return {"kind": "unknown"}


def folder_kind(folder: Path) -> str | None:
    """The kind of output a folder holds ("paper", "study", "compare"), None when it has no marker; a study
    folder written before markers is known by its study.json."""
    doc = _marker(folder)
    if doc is not None:
        kind = doc.get("kind")
        return kind if isinstance(kind, str) else "unknown"
    try:
        if (folder / "study.json").is_file():
            return "study"
    except OSError:
        pass
    return None


def foreign_files(out: Path) -> list[str]:
    """The files of a paper or compare set's folder that its marker does not list: a user's, which a new set
    would replace; [] when every file is visp-active's."""
    doc = _marker(out) or {}
    listed = doc.get("files") if isinstance(doc.get("files"), list) else []
    known = set(map(str, listed)) | {MARKER, TMP_MARKER}  # TMP_MARKER: a publish killed before removing it
    found = []
    for root, dirs, files in os.walk(out):
        for name in files + [d for d in dirs if os.path.islink(os.path.join(root, d))]:
            rel = os.path.relpath(os.path.join(root, name), out)
            if rel not in known:
                found.append(rel)
    return sorted(found)


def check_output_folder(out: Path, kind: str, what: str) -> None:
    """A folder may receive output of ``kind`` when it is new, empty, or holds that kind already:
    ValueError naming it otherwise (a folder of a user's files, or another kind of output); a
    set published whole (WHOLE_SETS: paper, compare, recording, replay) whose folder holds files it
    did not write is refused, naming the first (a new set replaces the folder whole)."""
    if out.is_symlink() and not out.exists():
        raise BadPath(f"{what} {out}: a dangling symbolic link")
    if out.exists() and not out.is_dir():
        raise BadPath(f"{what} {out}: exists and is not a folder")
    try:
        if not out.is_dir() or not any(out.iterdir()):
            return
    except OSError as err:
        raise environment_failure(err, what, out) from None
    found = folder_kind(out)
    if found is None:
        raise BadPath(f"{what} {out}: a folder with other files in it (no {MARKER}); give a new or empty folder, "
                      f"or one visp-active wrote")
    if found != kind:
        raise BadPath(f"{what} {out}: holds visp-active's {found} output, not a {kind} set; give another folder")
    if kind in WHOLE_SETS:
        foreign = foreign_files(out)
        if foreign:
            raise BadPath(f"{what} {out}: holds {out / foreign[0]}, which visp-active did not write"
                          f"{f' (and {len(foreign) - 1} more)' if len(foreign) > 1 else ''}; a new set replaces "
                          f"the folder whole: move them away or give another folder")


def check_apart(outputs, inputs=()) -> None:
    """The one check that a command's folders do not overlap, before it locks or computes anything:
    ``outputs`` and ``inputs`` are (path, what) pairs (None paths skipped). An output inside an
    input, or an input inside an output (a set replaced whole deletes what it read; a study appends
    into it), or one output inside another, is refused (BadPath, both named). Paths compared as
    they resolve, links and '..' followed."""
    def real(path):
        return Path(os.path.realpath(os.fspath(path)))

    def within(a: Path, b: Path) -> bool:
        return a == b or b in a.parents

    outs = [(real(p), what, p) for p, what in outputs if p is not None]
    ins = [(real(p), what, p) for p, what in inputs if p is not None]
    for i, (out, what, given) in enumerate(outs):
        for other, other_what, other_given in ins + [(o, w, g) for o, w, g in outs[i + 1:]]:
            role = "it reads" if any(other is x[0] for x in ins) else "another output of the command"
            if out == other:
                raise BadPath(f"{what} {given}: is {other_what} {other_given}, {role}; give another folder")
            if within(out, other):
                raise BadPath(f"{what} {given}: inside {other_what} {other_given}, {role}; give a folder outside it")
            if within(other, out):
                raise BadPath(f"{what} {given}: holds {other_what} {other_given}, {role} (an output is replaced "
                              f"whole); give a folder apart from it")


def stale_temporaries(parent: Path, prefix: str) -> list[Path]:
    """The temporary folders ``tempfile.mkdtemp(prefix=prefix)`` made in ``parent`` (and the
    "old" one of a publish without an atomic swap): the names compared as text, the prefix then
    exactly 8 of mkdtemp's characters, never a glob pattern built from a user's path (another
    output named "x.tmp-1" has temporaries ".x.tmp-1.tmp-…", which this never matches for "x");
    and only folders visp-active made: a real folder (not a link) holding its TMP_MARKER (the
    "old" one: the marker of a published set), or an empty one (a run killed between mkdtemp and
    its marker: removing it loses nothing). A user's folder of the same name is left alone."""
    import re

    pattern = re.compile(re.escape(prefix) + r"([a-z0-9_]{8}|old)")
    try:
        entries = [Path(e.path) for e in os.scandir(parent) if pattern.fullmatch(e.name)]
    except OSError:
        return []
    owned = []
    for entry in entries:
        if not entry.is_dir() or entry.is_symlink():
            continue
        markers = [entry / TMP_MARKER] + ([entry / MARKER] if entry.name.endswith("old") else [])
        if any(m.is_file() and not m.is_symlink() for m in markers) or not any(entry.iterdir()):
            owned.append(entry)
    return owned


def _remove_marked(folder: Path) -> None:
    """Removes a temporary folder of visp-active's, its TMP_MARKER last: killed on the way, it is
    left marked or empty, and the next run removes it."""
    import shutil

    if not folder.is_dir() or folder.is_symlink():
        return
    try:
        (folder / TMP_MARKER).touch()  # marked first (a previous set or a stale "old" one is not yet)
    except OSError:
        pass
    for entry in list(os.scandir(folder)):
        if entry.name == TMP_MARKER:
            continue
        if entry.is_dir(follow_symlinks=False):
            shutil.rmtree(entry.path, ignore_errors=True)
        else:
            Path(entry.path).unlink(missing_ok=True)
    (folder / TMP_MARKER).unlink(missing_ok=True)
    try:
        folder.rmdir()
    except OSError:
        pass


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

    Opening checks the folder before anything runs (check_output_path; a refusal raises
    BadPath, a ValueError, naming it; a permission or a read-only disk EnvironmentFailure): it
    must be new, empty, or hold an earlier set whose every file it wrote; the one lock of the
    path (output_lock) refuses a second writer of any kind; temporary folders a killed run left
    (holding TMP_MARKER) are removed.
    """

    def __init__(self, out: str | Path, what: str = "--out", kind: str = "paper"):
        self.out = out = check_output_path(out, kind, what)
        self.what, self.kind = what, kind
        try:
            out.parent.mkdir(parents=True, exist_ok=True)
            self._lock = output_lock(out, what)
        except OSError as err:
            raise environment_failure(err, what, out) from None
        try:
            check_output_path(out, kind, what)  # again, now that we hold the lock
            for stale in stale_temporaries(out.parent, f".{out.name}.tmp-"):  # a killed run's: we hold the lock
                _remove_marked(stale)
            try:
                self.tmp = Path(tempfile.mkdtemp(dir=out.parent, prefix=f".{out.name}.tmp-"))
                os.chmod(self.tmp, 0o777 & ~_umask())
                (self.tmp / TMP_MARKER).write_text(f"{os.getpid()}\n")
            except OSError as err:
                raise environment_failure(err, what, out) from None
        except BaseException:
            self._lock.close()
            raise

    def publish(self, kind: str | None = None) -> Path:
        """Moves the written set into place and releases the folder; returns it."""
        kind = kind or self.kind
        import json

        # A kill at any instant leaves every temporary folder holding TMP_MARKER, or empty: both
        # are removed by the next run (stale_temporaries); the marker goes last.
        with naming(self.out):
            (self.tmp / MARKER).write_text(json.dumps({"kind": kind, "files": sorted(
                str(p.relative_to(self.tmp)) for p in self.tmp.rglob("*") if p.is_file() and p.name != TMP_MARKER)},
                indent=1) + "\n")
            if self.out.exists():
                check_output_folder(self.out, kind, self.what)  # a file a user added while it ran stays
                if not _exchange(self.tmp, self.out):
                    old = self.out.parent / f".{self.out.name}.tmp-old"
                    os.replace(self.out, old)  # without an atomic swap: a kill here leaves no folder, not a mix
                    os.replace(self.tmp, self.out)
                    self.tmp = old
                (self.tmp / TMP_MARKER).write_text(f"{os.getpid()}\n")  # now the previous set, every file ours
                (self.out / TMP_MARKER).unlink(missing_ok=True)
                _remove_marked(self.tmp)
            else:
                os.replace(self.tmp, self.out)
                (self.out / TMP_MARKER).unlink(missing_ok=True)
        self.close()
        return self.out

    def discard(self) -> None:
        _remove_marked(self.tmp)
        self.close()

    def close(self) -> None:
        if not self._lock.closed:
            self._lock.close()

    def __enter__(self) -> "OutputSet":
        return self

    def __exit__(self, kind, value, tb) -> None:
        if value is not None:
            self.discard()
            if isinstance(value, OSError) and value.errno is not None:
                # named by the user's path: the output folder, or the file's place in it, never the temporary set
                where = str(value.filename) if value.filename else ""
                tmp = str(self.tmp)
                if not where or where == tmp or where.startswith(tmp + os.sep):
                    named = self.out / where[len(tmp) + 1:] if where.startswith(tmp + os.sep) else self.out
                    raise OSError(value.errno, value.strerror or os.strerror(value.errno), str(named)) from value
        self.close()


def json_safe(obj):
    """``obj`` as JSON can hold it, for every file visp-active writes: NaN and infinities as null
    (JSON has no such numbers), numpy's numbers and arrays as Python's."""
    if isinstance(obj, dict):
        return {k: json_safe(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [json_safe(v) for v in obj]
    if obj is None or isinstance(obj, (bool, str)):
        return obj
    if isinstance(obj, numbers.Integral):
        return int(obj)
    if isinstance(obj, numbers.Real):
        return float(obj) if math.isfinite(obj) else None
    if hasattr(obj, "tolist"):  # a numpy array or scalar (numpy's bool among them)
        return json_safe(obj.tolist())
    return obj
