"""The DEM worker: one LIGGGHTS instance in its own OS process behind a REP socket.

Started by :class:`~cosim.models.dem.client.DemClient` (or by hand for connect mode) as
``cosim dem-worker --bind ADDR --log FILE``. A LIGGGHTS error exits this process;
the client notices and reports the ``ERROR:`` line of the log.

With ``--ranks N`` (N > 1, under ``mpirun -np N``) LIGGGHTS decomposes the domain over N ranks. Only
rank 0 binds the socket; it broadcasts each request's raw frames, every rank handles the request
identically (same LIGGGHTS commands, same collective calls) and only rank 0 sends the reply.

Every request is authenticated (CURVE handshake on the socket, then the MAC frame, see
:mod:`cosim.models.dem.protocol`) before anything of it is decoded; a request that fails the MAC check gets the
bare reply ``unauthorised``. ``commands`` lines must pass :mod:`cosim.models.dem.allowlist`; the paths of ``save``,
``restore``, ``micro`` and ``prepare`` must be single LIGGGHTS words (:func:`~.allowlist.check_path`).
"""

from __future__ import annotations

import os
import traceback
from pathlib import Path

from . import micro
from . import protocol as proto
from .allowlist import check_lines, check_path
from .auth import curve_keys, hello_proof
from .bed import default_cache_dir, prepare_bed
from .liveness import die_with_parent
from .params import bed_from_dict
from .session import CouplingSession
from .transport import Server, check_bind, max_message_bytes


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
    secret : str
        The run's secret (``$COSIM_DEM_TOKEN`` or a token file): every bind needs one.
    parent_pid : int, optional
        The spawning master: the worker is killed when it dies (:func:`~.liveness.die_with_parent`;
        under ``mpirun`` the master is the grandparent).
    ranks : int
        MPI ranks (> 1: initialise MPI through ctypes and expect ``mpirun -np ranks``).
    """

    def __init__(self, bind: str, log_path, workdir, secret: str | None, parent_pid: int | None = None,
                 ranks: int = 1):
        from .lammps import Lammps  # only the worker loads LIGGGHTS
        from .mpi import make_comm

        if parent_pid is not None:
            die_with_parent(parent_pid, mpirun=ranks > 1)
        check_bind(bind, secret)
        self.keys = curve_keys(secret)
        self.max_bytes = max_message_bytes()
        self.comm = make_comm(ranks)  # before libliggghts: libmpi must be loaded RTLD_GLOBAL first
        self.root = self.comm.rank == 0
        self.server = Server(bind, secret, self.max_bytes) if self.root else None
        self.workdir = Path(workdir) if self.root else Path(workdir) / f"rank{self.comm.rank}"
        self.workdir.mkdir(parents=True, exist_ok=True)  # per rank: STL files are written without races
        self.log_path = Path(log_path)
        self.lmp = Lammps(log_path, self.comm)
        self.session: CouplingSession | None = None
        self.bed = None
        self.meta: dict = {}
        self.running = True
        self.parent_pid = parent_pid

    def serve(self) -> None:
        """Answer requests until ``shutdown`` (on every rank; rank 0 talks to the master)."""
        while self.running:
            frames = self.server.recv() if self.root else None
            frames = self.comm.bcast_frames(frames)
            if frames is None:
                break
            reply = self.handle(frames)
            if self.root:
                self.server.send(reply)
        if self.root:
            self.server.close()
        self.lmp.close()
        self.comm.finalize()

    def handle(self, frames: list[bytes]) -> list[bytes]:
        """One request -> one reply (Python-side errors become error replies; no MAC: ``unauthorised``)."""
        msg_id, step, key = -1, -1, self.keys.mac
        try:
            head, arrays = proto.decode(frames, key=key, kind=proto.REQUEST)
        except proto.AuthError:
            return proto.reply_error(-1, -1, "unauthorised", key=key)
        except proto.ProtocolError as exc:
            return proto.reply_error(-1, -1, f"ProtocolError: {exc}", key=key)
        try:
            msg_id, step = int(head.get("id", -1)), int(head.get("step", -1))
            fn = getattr(self, f"cmd_{head.get('cmd')}", None)
            if fn is None:
                return proto.reply_error(msg_id, step, f"unknown command {head.get('cmd')!r}", key=key)
            result, out = fn(head.get("args", {}), arrays)
            reply = proto.reply_ok(msg_id, step, result, out, key=key)
        except Exception as exc:  # noqa: BLE001 - sent back to the (authenticated) client
            tb = traceback.format_exc(limit=3)
            return proto.reply_error(msg_id, step, f"{type(exc).__name__}: {exc}\n{tb}", key=key)
        if proto.size(reply) > self.max_bytes:
            return proto.reply_error(msg_id, step, f"reply of {proto.size(reply)} bytes exceeds the bridge's "
                                     f"maximum message size {self.max_bytes} (COSIM_DEM_MAX_MESSAGE_BYTES)", key=key)
        return reply

    # ------------------------------------------------------------ commands
    def cmd_hello(self, args, arrays):
        """Handshake: protocol, LIGGGHTS version, particle count, DEM step, pid; ``proof`` of the secret."""
        natoms = self.lmp.get_natoms() if self.session or self.meta else 0
        dt = self.lmp.extract_global_float("dt") if self.session else self.meta.get("dt_s", 0.0)
        return {"protocol": proto.PROTOCOL_VERSION, "liggghts_version": self.lmp.version,
                "natoms": natoms, "dem_dt_s": dt, "pid": os.getpid(), "ranks": self.comm.size,
                "proof": hello_proof(self.keys, str(args.get("nonce", "")))}, {}

    def cmd_prepare(self, args, arrays):
        """Prepare (or load from the cache) the bed; returns its metadata."""
        self.bed = bed_from_dict(args["bed"])
        self.bed.validate()
        cache = Path(check_path(str(args.get("cache_dir") or default_cache_dir()), "cache_dir"))
        self.meta = prepare_bed(self.lmp, self.bed, cache, self.workdir)
        self.cache_dir = cache
        if not self.meta.get("cached"):
            self._fresh_instance()
        return {k: v for k, v in self.meta.items() if k != "params"}, {}

    def _fresh_instance(self) -> None:
        """Continue in a new LIGGGHTS instance after preparing a bed, as a run on a cached bed does.

        Measured: in the instance that prepared a bed (fixes made and removed, ``delete_atoms``), a later
        ``write_restart`` of the coupled session segfaulted (CI, small test bed); from the cached restart it
        never did. The preparation's log is kept beside the run's (``<log>.prepare``).
        """
        self.lmp.close()
        if self.root and self.log_path.exists():
            os.replace(self.log_path, self.log_path.with_name(self.log_path.name + ".prepare"))
        from .bed import cache_paths
        from .bedsteps import reload
        from .lammps import Lammps  # only the worker loads LIGGGHTS

        self.lmp = Lammps(self.log_path, self.comm)
        reload(self.lmp, self.bed, self.workdir, cache_paths(self.bed, self.cache_dir)[0], walls=())
        self.lmp.command("run 0 pre yes post no")  # the prepared state, as a cached bed loads it

    def cmd_setup(self, args, arrays):
        """Start the coupled session on the prepared bed."""
        self.session = CouplingSession(self.lmp, self.bed, self.meta, self.cache_dir, self.workdir,
                                       args.get("n_groups", 17), args.get("boundary_layer_m", 0.0))
        seat = {}
        if args.get("seat_force_N") is not None:
            seat = self.session.seat(float(args["seat_force_N"]), float(args.get("consolidation_N", 0.0)),
                                     int(args.get("consolidation_cycles", 0)))
        return {"natoms": self.lmp.get_natoms(), "dem_dt_s": self.lmp.extract_global_float("dt"),
                "group_edges_y_m": self.session.edges.tolist(), **seat}, self.session.group_outputs()

    def cmd_step(self, args, arrays):
        """Run ``n_steps`` with the sleeper velocity, spin and group boundary forces."""
        s = self.session
        out = s.step(int(args["n_steps"]), arrays["sleeper_velocity_m_s"], arrays["sleeper_omega_rad_s"],
                     arrays["boundary_force_N"], args.get("dt_s"),
                     float(arrays["base_velocity_m_s"][0]) if "base_velocity_m_s" in arrays else 0.0)
        return {"time_s": s.time_s, "ntimestep": self.lmp.extract_global_int("ntimestep"),
                "run_wall_s": s.run_wall_s, "natoms": self.lmp.get_natoms()}, out

    def cmd_save(self, args, arrays):
        """Write a checkpoint restart to ``path``."""
        self.session.save(Path(check_path(args["path"])))
        return {"path": args["path"], "time_s": self.session.time_s}, {}

    def cmd_restore(self, args, arrays):
        """Go back to a checkpoint written by ``save``."""
        self.session.restore(Path(check_path(args["path"])), float(args["time_s"]))
        return {"time_s": self.session.time_s}, {}

    def cmd_micro(self, args, arrays):
        """Microscopic measures; ``snapshot`` adds positions/velocities, ``vtk`` writes a dump."""
        res, out = self.session.micro(bool(args.get("snapshot", False)))
        if args.get("vtk"):
            check_path(args["vtk"], "vtk")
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
        """Execute LIGGGHTS lines that pass the allow-list (all are checked first; a LIGGGHTS error ends the worker)."""
        for line in check_lines(args.get("lines")):
            self.lmp.command(line)
        return {}, {}

    def cmd_shutdown(self, args, arrays):
        """Stop serving after this reply."""
        self.running = False
        return {}, {}


def run_worker(bind: str, log_path, workdir, secret: str | None, parent_pid: int | None = None,
               ranks: int = 1) -> None:
    """Create a :class:`DemWorker` and serve until shutdown (killed when ``parent_pid`` dies)."""
    DemWorker(bind, log_path, workdir, secret, parent_pid, ranks).serve()
