"""``dem-worker`` click command (attached by the lead as ``cosim dem-worker``)."""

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
@click.option("--token", default=None, envvar="COSIM_DEM_TOKEN",
              help="Per-run secret required on every request; mandatory for non-loopback binds.")
@click.option("--parent-pid", type=int, default=None,
              help="Exit when this process (the spawning master) is gone.")
@click.option("--ranks", type=click.IntRange(1), default=1, show_default=True,
              help="MPI ranks; > 1 needs mpirun -np RANKS (LIGGGHTS' own domain decomposition).")
def dem_worker(bind: str, log: str, workdir: str | None, token: str | None, parent_pid: int | None,
               ranks: int) -> None:
    """Run one LIGGGHTS instance behind the DEM bridge socket."""
    from ..errors import CosimError
    from .worker import run_worker

    try:
        run_worker(bind, log, workdir or Path(log).resolve().parent, token, parent_pid, ranks)
    except CosimError as exc:
        click.echo(f"dem-worker: {exc}", err=True)
        sys.stderr.flush()
        os._exit(2)


if __name__ == "__main__":
    dem_worker()
