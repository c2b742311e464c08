"""The command line's exit statuses, one meaning each, and the one way its messages are printed.

==========  =====================================================================================
status      meaning
==========  =====================================================================================
0           done: for ``paper`` every case completed and converged; for ``batch`` and
            ``summarize`` every scenario is recorded and summarised; for ``replay`` the
            sequence is replayed
1           a named outcome: a case ended early or did not converge (its files are written)
2           bad input: a file, a key, a value or an argument is wrong (nothing is written)
3           the environment failed: a disk full or read-only, a permission refused, a scheduler
            that cannot be reached (one line names the path or the address)
4           an internal error: a bug of visp-active (one line says so and where the log is; the
            traceback only with ``--debug``)
130, 143    interrupted by SIGINT (Ctrl-C) or SIGTERM
==========  =====================================================================================

Every line goes through :func:`say`, which escapes control characters: a path with a newline or
an escape sequence in it cannot forge a line of output.
"""
from __future__ import annotations

import errno
import os
import signal
import sys
import tempfile
import traceback
import unicodedata

OK, OUTCOME, BAD_INPUT, ENVIRONMENT, INTERNAL, SIGINT, SIGTERM = 0, 1, 2, 3, 4, 130, 143

# errno values that say the machine, not the input or visp-active, failed
ENVIRONMENT_ERRNOS = {errno.ENOSPC, errno.EDQUOT, errno.EFBIG, errno.EROFS, errno.EACCES, errno.EPERM, errno.EIO, errno.EMFILE,
                       errno.ENFILE, errno.ENOMEM, errno.ETXTBSY, errno.EBUSY, errno.ECONNREFUSED, errno.EHOSTUNREACH,
                       errno.ENETUNREACH, errno.ETIMEDOUT, errno.ECONNRESET}


class EnvironmentFailure(Exception):
    """The machine failed (a disk, a permission, the network): exit status 3; the message names the
    path or the address."""


class Interrupted(BaseException):
    """SIGINT or SIGTERM arrived; ``status`` is 130 or 143. A BaseException, like KeyboardInterrupt,
    so that no ``except Exception`` swallows it."""

    def __init__(self, status: int, message: str = "interrupted"):
        super().__init__(message)
        self.status = status


def escape(text: str) -> str:
    """``text`` with every control character (C0, C1, DEL, and the other Unicode controls, format
    and separator characters) written as a Python escape: one printed line stays one line."""
    out = []
    for ch in text:
        if ch == " " or unicodedata.category(ch)[0] not in "CZ":
            out.append(ch)
        else:
            out.append(ch.encode("unicode_escape").decode("ascii") if ord(ch) < 0x10000 else f"\\U{ord(ch):08x}")
    return "".join(out)


def say(message: str, stream=None) -> None:
    """Prints one line of the command line's output, control characters escaped (stderr by default)."""
    print(escape(str(message)), file=sys.stderr if stream is None else stream)


def show(message: str) -> None:
    """Prints one line of a command's results on stdout, through say() (the one printer)."""
    say(message, sys.stdout)


class _ReaderMayLeave:
    """stdout or stderr of the program: once its reader has gone (``visp-active summarize D | head``)
    the rest of what it prints is dropped instead of raising BrokenPipeError, so the command still
    completes, writes its files and exits with its own status. The stream's descriptor is pointed
    at /dev/null, so the interpreter's last flush cannot fail either."""

    def __init__(self, stream):
        self._stream = stream

    def write(self, text):
        try:
            return self._stream.write(text)
        except BrokenPipeError:
            self._drop()
            return len(text)

    def flush(self):
        try:
            self._stream.flush()
        except BrokenPipeError:
            self._drop()

    def _drop(self):
        null = os.open(os.devnull, os.O_WRONLY)
        try:
            os.dup2(null, self._stream.fileno())
        finally:
            os.close(null)
        try:
            self._stream.flush()  # what was buffered goes to /dev/null now
        except (BrokenPipeError, ValueError):
            pass

    def __getattr__(self, name):
        return getattr(self._stream, name)


def tolerate_leaving_readers():
    """Wraps sys.stdout and sys.stderr in _ReaderMayLeave for the program's run; returns the
    function that flushes them and puts the originals back."""
    saved = sys.stdout, sys.stderr
    sys.stdout, sys.stderr = (_ReaderMayLeave(s) if s is not None else s for s in saved)

    def restore():
        for stream in (sys.stdout, sys.stderr):
            if stream is not None:
                stream.flush()
        sys.stdout, sys.stderr = saved

    return restore


def environment_message(err: OSError) -> str | None:
    """The one line for an OSError the machine caused, naming the path; None for another OSError."""
    if err.errno not in ENVIRONMENT_ERRNOS:
        return None
    where = f" {err.filename}" if err.filename else ""
    return f"cannot use{where}: {err.strerror or os.strerror(err.errno)}"


def internal_error(err: BaseException, program: str, debug: bool) -> int:
    """Writes the traceback to a log file, prints one line saying where (and the traceback with
    --debug); returns the internal-error status."""
    text = "".join(traceback.format_exception(type(err), err, err.__traceback__))
    try:
        fd, log = tempfile.mkstemp(prefix=f"{program}-", suffix=".log")
        with os.fdopen(fd, "w") as f:
            f.write(text)
        where = f"the traceback is in {log}"
    except OSError:
        where = "the traceback could not be written to a log file"
    if debug:
        print(text, file=sys.stderr, end="")
    say(f"{program}: internal error ({type(err).__name__}: {err}); {where}; please report it "
        f"(rerun with --debug to print it)")
    return INTERNAL


def install_signal_handlers():
    """The command line's handling of SIGINT and SIGTERM, in the main thread: the first raises
    KeyboardInterrupt (SIGINT) or Interrupted(143) (SIGTERM) where the program is; every later one,
    of either kind, is ignored, so that the shutdown the first started (workers stopped, cases
    stopped at their next chunk, the journal closed) finishes and the status is the first
    signal's, never a second exception in the middle of the cleanup or a kill by the default
    action. Returns a function that restores the previous handlers."""
    previous = {s: signal.getsignal(s) for s in (signal.SIGINT, signal.SIGTERM)}
    received = []

    def handler(signum, frame):
        received.append(signum)
        for s in previous:
            signal.signal(s, signal.SIG_IGN)  # the first signal only: the shutdown is under way
        if signum == signal.SIGINT:
            raise KeyboardInterrupt
        raise Interrupted(SIGTERM, "terminated")

    for s in previous:
        signal.signal(s, handler)

    def restore(exiting: bool = False) -> None:
        """``exiting``: the process ends now; after a signal, later ones stay ignored until it has."""
        if exiting and received:
            return
        for s, h in previous.items():
            signal.signal(s, h if h is not None else signal.SIG_DFL)

    return restore


def install_termination_handler() -> None:
    """SIGTERM raises Interrupted(143) in the main thread, as SIGINT raises KeyboardInterrupt."""
    def handler(signum, frame):
        raise Interrupted(SIGTERM, "terminated")

    signal.signal(signal.SIGTERM, handler)
