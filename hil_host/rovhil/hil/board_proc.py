"""Spawns ``rov_board --slcan pty`` (the board app as a Linux process) and stops it.

The board opens a pty pair itself and prints ``rov_board: slcan pty /dev/pts/N`` on stderr;
:meth:`BoardProcess.start` waits for that line and returns the path. The process runs in its
own session, so a Ctrl-C on the terminal reaches only rov-hil, which then disarms the board over
CAN before stopping it (SIGTERM, then SIGKILL after a timeout). Its stderr is copied to
``DIR/board.log``.
"""

from __future__ import annotations

import atexit
import os
import re
import signal
import subprocess
import threading
import time
from pathlib import Path
from typing import IO, Sequence

REPO_ROOT = Path(__file__).resolve().parents[3]
DEFAULT_BOARD = REPO_ROOT / "build" / "native" / "bin" / "rov_board"
_PTY_LINE = re.compile(r"rov_board: slcan pty (\S+)")


class BoardProcessError(RuntimeError):
    pass


class BoardProcess:
    def __init__(self, exe: Path = DEFAULT_BOARD, args: Sequence[str] = (),
                 log_path: Path | None = None) -> None:
        self.exe = Path(exe)
        self.args = list(args)
        self.log_path = log_path
        self.proc: subprocess.Popen[bytes] | None = None
        self.pty: str | None = None
        self.returncode: int | None = None
        self._log: IO[str] | None = None
        self._lines: list[str] = []
        self._pty_seen = threading.Event()
        self._reader: threading.Thread | None = None

    @property
    def cmdline(self) -> list[str]:
        return [str(self.exe), "--slcan", "pty", *self.args]

    def start(self, timeout_s: float = 10.0) -> str:
        if not self.exe.is_file():
            raise BoardProcessError(f"{self.exe} not found (build it with `make native`)")
        if self.log_path is not None:
            self._log = self.log_path.open("w")
        self.proc = subprocess.Popen(
            self.cmdline, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
            stderr=subprocess.PIPE, start_new_session=True, preexec_fn=_die_with_parent,
        )
        atexit.register(self.stop)
        self._reader = threading.Thread(target=self._read_stderr, daemon=True)
        self._reader.start()
        if not self._pty_seen.wait(timeout_s) or self.pty is None:
            tail = "".join(self._lines[-10:])
            self.stop()
            raise BoardProcessError(
                f"{' '.join(self.cmdline)} did not print 'rov_board: slcan pty ...' within "
                f"{timeout_s:g} s (exit code {self.returncode}); stderr:\n{tail}"
            )
        return self.pty

    def _read_stderr(self) -> None:
        assert self.proc is not None and self.proc.stderr is not None
        for raw in iter(self.proc.stderr.readline, b""):
            line = raw.decode(errors="replace")
            self._lines.append(line)
            del self._lines[:-200]
            if self._log is not None:
                self._log.write(line)
                self._log.flush()
            m = _PTY_LINE.search(line)
            if m and self.pty is None:
                self.pty = m.group(1)
                self._pty_seen.set()
        self._pty_seen.set()

    def alive(self) -> bool:
        return self.proc is not None and self.proc.poll() is None

    def stop(self, timeout_s: float = 3.0) -> int | None:
        """SIGTERM (the board then sends a zero ThrusterCmd and exits), SIGKILL if it hangs."""
        p = self.proc
        if p is None:
            return self.returncode
        if p.poll() is None:
            try:
                p.send_signal(signal.SIGTERM)
                p.wait(timeout_s)
            except subprocess.TimeoutExpired:
                os.killpg(p.pid, signal.SIGKILL)
                p.wait(timeout_s)
            except ProcessLookupError:
                pass
        self.returncode = p.returncode
        if self._reader is not None:
            self._reader.join(1.0)
        if self._log is not None:
            self._log.close()
            self._log = None
        self.proc = None
        try:
            atexit.unregister(self.stop)
        except Exception:  # noqa: BLE001 - interpreter shutting down
            pass
        return self.returncode

    def __enter__(self) -> "BoardProcess":
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()


def _die_with_parent() -> None:
    """In the child before exec: SIGTERM when rov-hil dies, even by SIGKILL (Linux
    PR_SET_PDEATHSIG), so a killed host leaves no board running in its own session."""
    try:
        import ctypes

        ctypes.CDLL(None, use_errno=True).prctl(1, signal.SIGTERM)  # 1 = PR_SET_PDEATHSIG
    except (OSError, AttributeError):
        pass


def wait_for_path(path: str, timeout_s: float = 2.0) -> None:
    """A pty slave appears at once, but be tolerant of a slow start."""
    end = time.monotonic() + timeout_s
    while not os.path.exists(path) and time.monotonic() < end:
        time.sleep(0.01)
