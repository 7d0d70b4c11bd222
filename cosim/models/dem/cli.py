"""``dem-worker`` click command (attached by the lead as ``cosim dem-worker``).

The per-run secret comes from ``$COSIM_DEM_TOKEN`` or a mode-0600 ``--token-file``, never from the command
line (``/proc/<pid>/cmdline`` is world-readable): ``--token`` is refused.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path

import click


@click.command("dem-worker")
@click.option("--bind", "bind", required=True, help="ipc://PATH or tcp://HOST:PORT to bind.")
@click.option("--log", "log", type=click.Path(dir_okay=False), required=True, help="LIGGGHTS log file.")
@click.option("--workdir", type=click.Path(file_okay=False), default=None,
              help="Folder for STL and stage files (default: the log's folder).")
@click.option("--token-file", type=click.Path(dir_okay=False), default=None,
              help="File (mode 0600, yours) holding the per-run secret; else $COSIM_DEM_TOKEN. Every bind needs one.")
@click.option("--token", default=None, hidden=True, help="Refused: a secret on the command line shows in ps.")
@click.option("--parent-pid", type=int, default=None,
              help="The spawning master: the worker is killed when it dies (parent-death signal + watchdog).")
@click.option("--ranks", type=click.IntRange(1), default=1, show_default=True,
              help="MPI ranks; > 1 needs mpirun -np RANKS (LIGGGHTS' own domain decomposition).")
def dem_worker(bind: str, log: str, workdir: str | None, token_file: str | None, token: str | None,
               parent_pid: int | None, ranks: int) -> None:
    """Run one LIGGGHTS instance behind the DEM bridge socket."""
    import zmq

    from ...errors import CosimError
    from .auth import ENV_VAR, find_secret
    from .worker import run_worker

    try:
        if token is not None:
            raise click.UsageError(f"--token is refused (a secret on the command line shows in ps): put it in "
                                   f"${ENV_VAR} or in a mode-0600 file given with --token-file")
        secret = find_secret(token_file)
        run_worker(bind, log, workdir or Path(log).resolve().parent, secret, parent_pid, ranks)
    except (CosimError, click.UsageError) as exc:
        click.echo(f"dem-worker: {exc.format_message() if isinstance(exc, click.UsageError) else exc}", err=True)
        sys.stderr.flush()
        os._exit(2)
    except zmq.ZMQError as exc:
        click.echo(f"dem-worker: cannot bind {bind}: {exc}", err=True)
        sys.stderr.flush()
        os._exit(1)


if __name__ == "__main__":
    dem_worker()
