"""The DEM worker: one LIGGGHTS instance in its own OS process behind a REP socket.

Started by :class:`~cosim.dem.client.DemClient` (or by hand for connect mode) as
``cosim dem-worker --bind ADDR --log FILE``. A LIGGGHTS error exits this process;
the client notices and reports the ``ERROR:`` line of the log.

With ``--ranks N`` (N > 1, under ``mpirun -np N``) LIGGGHTS decomposes the domain over N ranks. Only
rank 0 binds the socket; it broadcasts each request's raw frames, every rank handles the request
identically (same LIGGGHTS commands, same collective calls) and only rank 0 sends the reply.
"""

from __future__ import annotations

import os
import traceback
from pathlib import Path

import numpy as np

from . import micro
from . import protocol as proto
from .bed import default_cache_dir, prepare_bed
from .params import bed_from_dict
from .session import CouplingSession
from .transport import Server, token_ok


class DemWorker:
    """Dispatches bridge requests to one LIGGGHTS instance.

    Parameters
    ----------
    bind : str
        Address to bind (``ipc://...`` or ``tcp://host:port``).
    log_path : str or Path
        LIGGGHTS log file.
    workdir : str or Path
        Folder for STL files and stage restarts.
    token : str, optional
        Required on every request when set (mandatory for non-loopback binds).
    parent_pid : int, optional
        Exit when this process is no longer the parent (set by a spawning client; under ``mpirun``
        the grandparent).
    ranks : int
        MPI ranks (> 1: initialise MPI through ctypes and expect ``mpirun -np ranks``).
    """

    def __init__(self, bind: str, log_path, workdir, token: str | None = None, parent_pid: int | None = None,
                 ranks: int = 1):
        from .lammps import Lammps  # only the worker loads LIGGGHTS
        from .mpi import make_comm

        self.comm = make_comm(ranks)  # before libliggghts: libmpi must be loaded RTLD_GLOBAL first
        self.root = self.comm.rank == 0
        self.server = Server(bind, token) if self.root else None
        self.token = token
        self.workdir = Path(workdir) if self.root else Path(workdir) / f"rank{self.comm.rank}"
        self.workdir.mkdir(parents=True, exist_ok=True)  # per rank: STL files are written without races
        self.lmp = Lammps(log_path, self.comm)
        self.session: CouplingSession | None = None
        self.bed = None
        self.meta: dict = {}
        self.running = True
        self.parent_pid = parent_pid

    def serve(self) -> None:
        """Answer requests until ``shutdown`` (on every rank; rank 0 talks to the master)."""
        while self.running:
            frames = self.server.recv(self.parent_pid, mpirun=self.comm.size > 1) if self.root else None
            frames = self.comm.bcast_frames(frames)
            if frames is None:  # the spawning master is gone: do not linger as an orphan
                break
            reply = self.handle(frames)
            if self.root:
                self.server.send(reply)
        if self.root:
            self.server.close()
        self.lmp.close()
        self.comm.finalize()

    def handle(self, frames: list[bytes]) -> list[bytes]:
        """One request -> one reply (Python-side errors become error replies)."""
        msg_id, step = -1, -1
        try:
            head, arrays = proto.decode(frames)
            msg_id, step = int(head.get("id", -1)), int(head.get("step", -1))
            if not token_ok(self.token, head.get("token")):
                return proto.reply_error(msg_id, step, "bad or missing token")
            fn = getattr(self, f"cmd_{head.get('cmd')}", None)
            if fn is None:
                return proto.reply_error(msg_id, step, f"unknown command {head.get('cmd')!r}")
            result, out = fn(head.get("args", {}), arrays)
            return proto.reply_ok(msg_id, step, result, out)
        except Exception as exc:  # noqa: BLE001 - sent back to the client
            tb = traceback.format_exc(limit=3)
            return proto.reply_error(msg_id, step, f"{type(exc).__name__}: {exc}\n{tb}")

    # ------------------------------------------------------------ commands
    def cmd_hello(self, args, arrays):
        """Handshake: protocol, LIGGGHTS version, particle count, DEM step."""
        natoms = self.lmp.get_natoms() if self.session or self.meta else 0
        dt = self.lmp.extract_global_float("dt") if self.session else self.meta.get("dt_s", 0.0)
        return {"protocol": proto.PROTOCOL_VERSION, "liggghts_version": self.lmp.version,
                "natoms": natoms, "dem_dt_s": dt, "pid": os.getpid(), "ranks": self.comm.size}, {}

    def cmd_prepare(self, args, arrays):
        """Prepare (or load from the cache) the bed; returns its metadata."""
        self.bed = bed_from_dict(args["bed"])
        self.bed.validate()
        cache = Path(args.get("cache_dir") or default_cache_dir())
        self.meta = prepare_bed(self.lmp, self.bed, cache, self.workdir)
        self.cache_dir = cache
        return {k: v for k, v in self.meta.items() if k != "params"}, {}

    def cmd_setup(self, args, arrays):
        """Start the coupled session on the prepared bed."""
        self.session = CouplingSession(self.lmp, self.bed, self.meta, self.cache_dir, self.workdir,
                                       args.get("n_groups", 17), args.get("boundary_layer_m", 0.0))
        seat = {}
        if args.get("seat_force_N") is not None:
            seat = self.session.seat(float(args["seat_force_N"]))
        return {"natoms": self.lmp.get_natoms(), "dem_dt_s": self.lmp.extract_global_float("dt"),
                "group_edges_y_m": self.session.edges.tolist(), **seat}, self.session.group_outputs()

    def cmd_step(self, args, arrays):
        """Run ``n_steps`` with the sleeper velocity, spin and group boundary forces."""
        s = self.session
        base_v = arrays.get("base_velocity_m_s")
        out = s.step(int(args["n_steps"]), arrays["sleeper_velocity_m_s"], arrays["sleeper_omega_rad_s"],
                     arrays["boundary_force_N"], args.get("dt_s"),
                     0.0 if base_v is None else float(np.asarray(base_v).reshape(-1)[0]))
        return {"time_s": s.time_s, "ntimestep": self.lmp.extract_global_int("ntimestep"),
                "run_wall_s": s.run_wall_s, "natoms": self.lmp.get_natoms()}, out

    def cmd_save(self, args, arrays):
        """Write a checkpoint restart to ``path``."""
        self.session.save(Path(args["path"]))
        return {"path": args["path"], "time_s": self.session.time_s}, {}

    def cmd_restore(self, args, arrays):
        """Go back to a checkpoint written by ``save``."""
        self.session.restore(Path(args["path"]), float(args["time_s"]))
        return {"time_s": self.session.time_s}, {}

    def cmd_micro(self, args, arrays):
        """Microscopic measures; ``snapshot`` adds positions/velocities, ``vtk`` writes a dump."""
        res, out = self.session.micro(bool(args.get("snapshot", False)))
        if args.get("vtk"):
            self.lmp.command(f"write_dump all custom/vtk {args['vtk']} id type radius x y z vx vy vz")
            if self.lmp.rank == 0:  # the contact rows are complete on rank 0
                path = Path(args["vtk"])
                res["vtk_contacts"] = micro.write_contacts_vtk(path.with_name(path.name.replace("ballast", "contacts")),
                                                               *self.session.last_contacts)
        return res, out

    def cmd_atoms(self, args, arrays):
        """Per-atom arrays ordered by atom ID: x, v, omega (n, 3), radius, rmass (n,)."""
        lmp = self.lmp
        out = {k: lmp.gather_atoms(k, 3) for k in ("x", "v", "omega")}
        out.update({k: lmp.gather_atoms(k, 1)[:, 0] for k in ("radius", "rmass")})
        return {"natoms": lmp.get_natoms(), "ntimestep": lmp.extract_global_int("ntimestep")}, out

    def cmd_commands(self, args, arrays):
        """Execute raw LIGGGHTS lines (a LIGGGHTS error ends the worker)."""
        self.lmp.commands(args["lines"])
        return {}, {}

    def cmd_shutdown(self, args, arrays):
        """Stop serving after this reply."""
        self.running = False
        return {}, {}


def run_worker(bind: str, log_path, workdir, token: str | None = None, parent_pid: int | None = None,
               ranks: int = 1) -> None:
    """Create a :class:`DemWorker` and serve until shutdown (or until ``parent_pid`` exits)."""
    DemWorker(bind, log_path, workdir, token, parent_pid, ranks).serve()
