"""The run directory of ``revolt-eval``: where it is, its fingerprint, resume, and its lock.

``run.json`` / ``episodes.jsonl`` / ``results.json`` (see :mod:`revolt.eval.runner`).
"""
from __future__ import annotations

import errno
import fcntl
import hashlib
import json
import logging
import os
import socket
from pathlib import Path
from typing import Any

from omegaconf import DictConfig, OmegaConf

from revolt.eval.common import _get, _write_json
from revolt.eval.report import EPISODES_FILE, RUN_FILE, read_episodes
from revolt.eval.selection import Selection
from revolt.errors import EnvironmentFault, InputError

log = logging.getLogger("revolt.eval")
#: Config keys that do not change an episode's result: left out of the run fingerprint, so a
#: run can be resumed with other workers, another shard layout or more episodes.
MACHINERY_KEYS = (
    "paths", "hydra", "name", "task_name", "episodes",
    "eval.workers", "eval.progress", "eval.shard", "eval.save_topdown", "eval.save_video",
    "eval.start_method", "eval.video_format", "eval.topdown_resolution_m", "eval.retry_errors",
    "eval.save_trajectories", "eval.save_detections", "eval.validate_houses", "eval.rerun_changed",
)


def _drop(d: dict[str, Any], dotted: str) -> None:
    keys = dotted.split(".")
    for k in keys[:-1]:
        d = d.get(k) if isinstance(d.get(k), dict) else None  # type: ignore[assignment]
        if d is None:
            return
    d.pop(keys[-1], None)


def config_fingerprint(cfg_dict: dict[str, Any]) -> tuple[str, dict[str, Any]]:
    """``(sha256 hex, the dict hashed)``: the config minus :data:`MACHINERY_KEYS`."""
    d = json.loads(json.dumps(cfg_dict, default=str))
    for k in MACHINERY_KEYS:
        _drop(d, k)
    text = json.dumps(d, sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()[:16], d


def _diff(a: Any, b: Any, prefix: str = "") -> list[str]:
    if isinstance(a, dict) and isinstance(b, dict):
        out = []
        for k in sorted(set(a) | set(b)):
            out += _diff(a.get(k), b.get(k), f"{prefix}{k}.")
        return out
    return [] if a == b else [f"{prefix[:-1]}: {a!r} -> {b!r}"]


def run_name(cfg: Any) -> str:
    """The label of a run in reports: ``name`` if set, else the agent's type plus the
    command-line overrides that change results (Hydra's, where Hydra runs the job)."""
    if cfg.get("name"):
        return str(cfg.get("name"))
    base = str(_get(cfg, "agent.type", "agent"))
    try:
        from hydra.core.hydra_config import HydraConfig

        overrides = list(HydraConfig.get().overrides.task) if HydraConfig.initialized() else []
    except Exception:  # noqa: BLE001 - no Hydra context (API use, compose)
        overrides = []
    skip = ("agent=", "agent.type=", "paths.", "hydra.", "name=", "eval.workers=", "eval.progress=",
            "eval.shard=", "eval.save_", "eval.start_method=", "eval.video_format=", "eval.retry_errors=",
            "eval.topdown_resolution_m=", "eval.validate_houses=", "eval.rerun_changed=")
    keep = [o for o in overrides if not o.lstrip("+~").startswith(skip)]
    return f"{base} ({', '.join(keep)})" if keep else base


def _resolve_cfg(cfg: DictConfig | dict[str, Any], run_dir: Path) -> dict[str, Any]:
    if isinstance(cfg, DictConfig):
        c = cfg.copy()
        OmegaConf.set_struct(c, False)
        if "paths" in c:
            c.paths.output_dir = str(run_dir)
        d = OmegaConf.to_container(c, resolve=True)
    else:
        d = json.loads(json.dumps(cfg, default=str))
        d.setdefault("paths", {})["output_dir"] = str(run_dir)
    d.pop("hydra", None)
    return d  # type: ignore[return-value]


def _run_dir(cfg: Any, run_dir: str | Path | None) -> Path:
    if run_dir is not None:
        return Path(run_dir)
    try:
        out = _get(cfg, "paths.output_dir")
    except Exception as e:  # noqa: BLE001 - ${hydra:...} outside a Hydra run
        raise InputError("cannot be resolved outside a Hydra run; pass run_dir= or set "
                         f"paths.output_dir=DIR ({type(e).__name__}: {e})", field="paths.output_dir") from None
    if not out:
        raise InputError("is not set; set paths.output_dir=DIR (or hydra.run.dir=DIR)", field="paths.output_dir")
    return Path(str(out))


class ProvenanceChanged(InputError):
    """A resumed run's inputs (episodes, houses, checkpoints, grammar) differ from its records'."""


def _prepare_run_dir(run_dir: Path, meta: dict[str, Any], fp_cfg: dict[str, Any], sel: Selection,
                     retry_errors: bool, rerun_changed: bool = False,
                     inputs: dict[str, dict[str, Any]] | None = None) -> dict[str, dict[str, Any]]:
    """Check a resumed run is the same run; return the finished records to keep (rewritten clean).

    Same configuration (fingerprint), same shard, and the same inputs: a kept record whose
    episode or house digest differs from this run's, or any changed checkpoint or grammar
    (:func:`revolt.eval.provenance.compare`), is refused with :class:`ProvenanceChanged`; with
    ``rerun_changed`` those records are dropped and run again instead. Records made by another
    code version are kept, with a warning.
    """
    from revolt.eval import provenance

    run_dir.mkdir(parents=True, exist_ok=True)
    run_file, ep_file = run_dir / RUN_FILE, run_dir / EPISODES_FILE
    old: dict[str, Any] = {}
    if run_file.exists():
        try:
            old = json.loads(run_file.read_text())
        except ValueError as e:
            raise InputError(f"not valid JSON ({e}); give a new hydra.run.dir, or delete it to resume the records "
                             "of episodes.jsonl", file=str(run_file)) from None
        if old.get("fingerprint") != meta["fingerprint"]:
            diff = _diff(old.get("fingerprint_config", {}), fp_cfg)
            raise InputError(
                f"holds a run of another configuration ({'; '.join(diff[:8]) or 'fingerprint differs'}); "
                "resume with the same config, or give a new hydra.run.dir", file=str(run_file), field="fingerprint",
                value=old.get("fingerprint"))
        old_shard = old.get("shard")
        if (old_shard or None) != (meta["shard"] or None):
            raise InputError(f"holds shard {old_shard} of a sharded run; this run is shard {meta['shard']}: "
                             "give each shard its own run dir", file=str(run_file), field="shard", value=old_shard)
    ids = {e.episode_id for e in sel.episodes}
    kept: dict[str, dict[str, Any]] = {}
    skipped: list[str] = []
    for r in read_episodes(ep_file, skipped=skipped):
        if r["id"] in ids and not (retry_errors and r.get("error")):
            kept[r["id"]] = r
    for line in skipped:
        log.warning("%s; its episode is run again", line)
    prov = meta.get("provenance")
    if prov is not None and kept:
        changes, per = provenance.compare(old.get("provenance") if old else None, prov, kept, inputs or {})
        drop = set(kept) if changes else set(per)
        if drop:
            what = provenance.describe(changes, per)
            if not rerun_changed:
                raise ProvenanceChanged(
                    f"the inputs of {len(drop)} of its {len(kept)} record(s) changed since they were made: {what}. "
                    "Never mixed: start afresh with a new hydra.run.dir, or re-run only the changed episodes with "
                    "eval.rerun_changed=true", file=str(run_file), field="provenance")
            log.warning("%s: re-running %d record(s) whose inputs changed (eval.rerun_changed=true): %s",
                        run_dir, len(drop), what)
            for rid in drop:
                kept.pop(rid, None)
        label = (prov.get("code") or {}).get("label")
        others: dict[str, int] = {}
        for r in kept.values():
            if r.get("code") != label:
                others[str(r.get("code") or "unknown")] = others.get(str(r.get("code") or "unknown"), 0) + 1
        if others:
            log.warning("%s: %d kept record(s) were made by another code version (%s); this run is %s. Kept: a "
                        "changed code version is recorded per record, not refused", run_dir, sum(others.values()),
                        ", ".join(f"{k}: {v}" for k, v in sorted(others.items())), label)
    if ep_file.exists():
        tmp = ep_file.with_suffix(".jsonl.tmp")
        tmp.write_text("".join(json.dumps(r) + "\n" for r in kept.values()))
        tmp.replace(ep_file)
    traj_file = run_dir / "trajectories.jsonl"  # revolt.eval.trajectories.TRAJECTORIES_FILE
    if traj_file.exists():  # keep the trajectories of the kept records only (one per episode)
        lines = {}
        for line in traj_file.read_text().splitlines():
            try:
                t = json.loads(line)
            except ValueError:
                continue
            if str(t.get("id")) in kept:
                lines[str(t["id"])] = line
        tmp = traj_file.with_suffix(".jsonl.tmp")
        tmp.write_text("".join(v + "\n" for v in lines.values()))
        tmp.replace(traj_file)
    _write_json(run_file, meta)
    return kept



# -- environment faults -----------------------------------------------------------------------------
#: errno -> (what happened, what to do before resuming)
FAULTS: dict[int, tuple[str, str]] = {
    errno.ENOSPC: ("no space left on device", "free space"),
    errno.EDQUOT: ("disk quota exceeded", "free space or raise the quota"),
    errno.EFBIG: ("file too large (a file-size limit: ulimit -f, the scheduler's, or the file system's)",
                  "raise the limit"),
    errno.EROFS: ("read-only file system", "make it writable (or give another hydra.run.dir to start afresh)"),
    errno.EACCES: ("permission denied", "make it writable (or give another hydra.run.dir to start afresh)"),
    errno.EPERM: ("operation not permitted", "make it writable (or give another hydra.run.dir to start afresh)"),
    errno.ENOENT: ("no such file or directory (removed while the run used it?)", "create it again"),
    errno.ENOTDIR: ("not a directory (a part of the path is a file)", "give a directory there"),
}


def resume_command(run_dir: Path) -> str:
    """The command that resumes this run: the Hydra job's own overrides with
    ``hydra.run.dir=<run dir>`` (one job of a multirun resumes on its own), or, outside a
    Hydra job, the same call with ``run_dir=``."""
    import shlex
    import sys

    try:
        from hydra.core.hydra_config import HydraConfig

        if HydraConfig.initialized():
            prog = Path(sys.argv[0]).name if Path(sys.argv[0]).name.startswith("revolt-") else "revolt-eval"
            over = [o for o in HydraConfig.get().overrides.task if not o.startswith("hydra.run.dir=")]
            return " ".join([prog, *(shlex.quote(o) for o in over), shlex.quote(f"hydra.run.dir={run_dir}")])
    except Exception:  # noqa: BLE001 - no Hydra context
        pass
    return f"run_from_config(cfg, run_dir={str(run_dir)!r}) again"


def _under(path: Path, root: Any) -> bool:
    if root is None:
        return False
    try:
        r = Path(str(root)).expanduser().resolve()
        p = path.expanduser().resolve()
    except (OSError, RuntimeError):
        return False
    return p == r or r in p.parents


def environment_fault(e: OSError, run_dir: Path, resume: str, data_dir: Any = None) -> EnvironmentFault | None:
    """The one-line :class:`~revolt.errors.EnvironmentFault` of an ``OSError`` the machine raised
    writing the run dir or the split cache, or ``None`` when ``e`` is not such a fault (a missing
    *input* file keeps its own message)."""
    if e.errno not in FAULTS:
        return None
    named = e
    while named.filename is None and isinstance(named.__context__, OSError):
        named = named.__context__  # closing a file whose write failed raises again, without the name
    path = Path(os.fsdecode(named.filename)) if named.filename is not None else Path(run_dir)
    in_run, in_cache = _under(path, run_dir), _under(path, data_dir)
    if e.errno == errno.ENOENT and not (in_run or in_cache):
        return None
    what, fix = FAULTS[e.errno]
    ep_file = Path(run_dir) / EPISODES_FILE
    try:
        safe = len(read_episodes(ep_file))
    except OSError:
        safe = 0
    where = "the run dir" if in_run else ("the split cache (paths.data_dir)" if in_cache else "a file the run needs")
    name = errno.errorcode.get(e.errno, str(e.errno))
    return EnvironmentFault(
        f"{what} [{name}] writing {where}; {safe} finished record(s) are safe in {ep_file}; {fix}, then resume "
        f"with: {resume}", file=str(path))


def check_writable(run_dir: Path, resume: str) -> None:
    """Create the run dir and write, sync and remove a probe file in it, so that a run dir the
    run cannot write fails at once (before any split is generated or any episode runs).

    Raises:
        EnvironmentFault: naming the run dir, the errno and the command that resumes.
    """
    probe = Path(run_dir) / f".write-test.{os.getpid()}"
    try:
        Path(run_dir).mkdir(parents=True, exist_ok=True)
        fd = os.open(probe, os.O_WRONLY | os.O_CREAT | os.O_TRUNC, 0o644)
        try:
            os.write(fd, b"revolt\n")
            os.fsync(fd)
        finally:
            os.close(fd)
        probe.unlink()
    except OSError as e:
        if e.filename is None:
            e.filename = str(probe)
        fault = environment_fault(e, Path(run_dir), resume)
        if fault is None:
            raise
        raise fault from e


#: The lock file of a run dir (holds the pid and host of the run using it).
LOCK_FILE = ".lock"


class RunDirBusy(InputError):
    """Another live process holds the run dir's lock."""


class RunLock:
    """An exclusive lock on a run dir for the lifetime of a run (``fcntl.flock`` on ``<run dir>/.lock``).

    The lock file records ``pid`` and ``host`` of its holder. The kernel releases a ``flock``
    when its process dies (even by SIGKILL), so a killed run never leaves a stale lock: the next
    run on the dir takes it and resumes. A second run while the first is alive is refused with
    :class:`RunDirBusy` naming the holder. (``flock`` on NFS is per host on old kernels: give
    concurrent jobs on a shared file system their own run dirs, as shards do.)
    """

    def __init__(self, run_dir: Path) -> None:
        self.path = Path(run_dir) / LOCK_FILE
        self._fd: int | None = None

    def acquire(self) -> "RunLock":
        self.path.parent.mkdir(parents=True, exist_ok=True)
        fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as e:
            holder = ""
            try:
                holder = os.pread(fd, 4096, 0).decode(errors="replace").strip()
            except OSError:
                pass
            os.close(fd)
            if e.errno in (errno.EAGAIN, errno.EACCES, errno.EWOULDBLOCK):
                info = {}
                try:
                    info = json.loads(holder) if holder else {}
                except ValueError:
                    pass
                raise RunDirBusy(
                    f"is in use by another run (pid {info.get('pid', '?')} on host {info.get('host', '?')}); "
                    "wait for it to finish, or give this run another hydra.run.dir",
                    file=str(self.path.parent), field="run dir") from None
            raise
        os.ftruncate(fd, 0)
        os.pwrite(fd, json.dumps({"pid": os.getpid(), "host": socket.gethostname()}).encode(), 0)
        self._fd = fd
        return self

    def release(self) -> None:
        if self._fd is not None:
            try:
                os.ftruncate(self._fd, 0)
                fcntl.flock(self._fd, fcntl.LOCK_UN)
            finally:
                os.close(self._fd)
                self._fd = None

    def __enter__(self) -> "RunLock":
        return self.acquire()

    def __exit__(self, *exc: Any) -> None:
        self.release()
