"""Process liveness on Linux: the worker dies with its master, the master sees a stopped or stalled worker.

Worker side, :func:`die_with_parent`: ``prctl(PR_SET_PDEATHSIG, SIGKILL)`` makes the kernel kill the worker
when its parent (the master, or ``mpirun`` for ranks > 1) exits, at any point, also in the middle of a
LIGGGHTS call; a watchdog thread (every 0.2 s) also kills it when the master pid is gone or has become a
zombie (under ``mpirun`` the master is the grandparent; rank 0's death then makes ``mpirun`` end the job).

``mpirun`` itself is started through :func:`pdeathsig_prefix` (an exec wrapper arming the same signal), so
a killed master takes ``mpirun`` down at once, and with it every rank.

Master side, :func:`sample` reads ``/proc/<pid>/stat`` of the worker processes: their state letters
(``T``/``t`` = stopped by a signal or a debugger) and their total CPU time.
"""

from __future__ import annotations

import ctypes
import os
import signal
import threading
import time
from dataclasses import dataclass
from pathlib import Path

PR_SET_PDEATHSIG = 1
WATCHDOG_POLL_S = 0.2
CLK_TCK = os.sysconf("SC_CLK_TCK") if hasattr(os, "sysconf") else 100


def stat_fields(pid: int) -> list[str] | None:
    """Fields of ``/proc/<pid>/stat`` after the command name (index 0 = state, 1 = ppid), or ``None``."""
    try:
        text = Path(f"/proc/{pid}/stat").read_text()
    except OSError:
        return None
    return text[text.rfind(")") + 2:].split()


def alive(pid: int) -> bool:
    """True if ``pid`` exists and is not a zombie (a killed master not yet reaped counts as gone)."""
    fields = stat_fields(pid)
    if fields is not None:
        return fields[0] not in ("Z", "X")
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def parent_of(pid: int) -> int | None:
    """Parent pid of ``pid`` (``None`` if unknown)."""
    fields = stat_fields(pid)
    return int(fields[1]) if fields else None


def children(pid: int) -> list[int]:
    """Direct children of ``pid`` (``/proc/<pid>/task/*/children``)."""
    out = []
    for task in Path(f"/proc/{pid}/task").glob("*"):
        try:
            out += [int(c) for c in (task / "children").read_text().split()]
        except OSError:
            pass
    return out


@dataclass(frozen=True)
class Sample:
    """States and total CPU seconds of a set of processes at one instant."""

    states: dict[int, str]
    cpu_s: float

    def stopped(self) -> list[int]:
        """Pids in state ``T`` (stopped by a signal) or ``t`` (stopped by a tracer)."""
        return [p for p, s in self.states.items() if s in ("T", "t")]


def sample(pids) -> Sample:
    """State letter and utime + stime of each existing pid."""
    states, ticks = {}, 0
    for pid in pids:
        f = stat_fields(pid)
        if f is not None:
            states[pid] = f[0]
            ticks += int(f[11]) + int(f[12])
    return Sample(states, ticks / CLK_TCK)


_ARM_AND_EXEC = ("import ctypes, os, sys; ctypes.CDLL(None).prctl(1, 9, 0, 0, 0); "
                 "os.getppid() == int(sys.argv[1]) or os._exit(1); os.execvp(sys.argv[2], sys.argv[2:])")


def pdeathsig_prefix(python: str) -> list[str]:
    """Command prefix that arms ``PR_SET_PDEATHSIG = SIGKILL`` for this process and then execs the rest.

    For programs we do not control (``mpirun``): the signal survives ``execve``. The wrapper exits 1 if the
    master is already gone when the signal is armed.
    """
    return [python, "-I", "-S", "-c", _ARM_AND_EXEC, str(os.getpid())]


def die_with_parent(master_pid: int, mpirun: bool = False) -> None:
    """Arm the parent-death signal and start the watchdog thread (Linux; a no-op elsewhere).

    Parameters
    ----------
    master_pid : int
        The spawning master. Without ``mpirun`` it must be the parent; with ``mpirun`` the grandparent.
    mpirun : bool
        The parent is ``mpirun``: the death signal then follows ``mpirun``, the watchdog the master.
    """
    ppid = os.getppid()
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0)
    except (OSError, AttributeError):
        pass
    if (not mpirun and ppid != master_pid) or not alive(master_pid):
        _die()  # the master was gone before the death signal was armed
    threading.Thread(target=_watch, args=(master_pid, ppid), daemon=True, name="cosim-dem-watchdog").start()


def _watch(master_pid: int, ppid: int) -> None:
    while True:
        time.sleep(WATCHDOG_POLL_S)
        if os.getppid() != ppid or not alive(master_pid):
            _die()


def _die() -> None:
    os.kill(os.getpid(), signal.SIGKILL)
