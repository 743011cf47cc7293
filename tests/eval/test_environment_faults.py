"""Environment faults are one-line errors with real faults (no mocks): a file-size limit (EFBIG),
a full file system (ENOSPC, a small tmpfs), a read-only run dir (EROFS, a read-only bind mount),
a permission-denied run dir (EACCES, non-root), a cache dir that cannot be created; and
SIGTERM (a scheduler's pre-emption) exits at once with the records kept and the resume identical."""
from __future__ import annotations

import json
import os
import re
import resource
import shlex
import shutil
import signal
import subprocess
import sys
import textwrap
import time
from pathlib import Path

import pytest

from revolt.eval.episode import without_timing
from revolt.errors import EnvironmentFault
from revolt.eval.report import read_episodes
from revolt.eval.rundir import RunLock
from revolt.eval.runner import run_from_config
from revolt.scenes.dataset import ensure_split

ARGS = ["agent=random", "eval.progress=false", "eval.max_steps=3", "simulator.width=64", "simulator.height=48"]


@pytest.fixture(scope="module")
def ep_file(tmp_path_factory) -> Path:
    d = tmp_path_factory.mktemp("fault_data")
    ensure_split(d, "val", 2, 12)
    return d / "val" / "episodes.json.gz"




def _eval(args, env, cwd, **kw) -> subprocess.CompletedProcess:
    return subprocess.run(["revolt-eval", *args], env=env, cwd=cwd, capture_output=True, text=True, timeout=600, **kw)


def _error_line(out: subprocess.CompletedProcess) -> str:
    lines = [ln for ln in out.stderr.splitlines() if ln.strip()]
    assert out.returncode == 2, (out.returncode, out.stderr[-3000:])
    assert "Traceback" not in out.stderr, out.stderr[-3000:]
    errors = [ln for ln in lines if ln.startswith("error: ")]
    assert len(errors) == 1 and len(lines) == 1, out.stderr[-3000:]
    return errors[0]


def _can_mount() -> bool:
    if os.geteuid() != 0 or shutil.which("unshare") is None:
        return False
    return subprocess.run(["unshare", "-m", "sh", "-c", "mount -t tmpfs -o size=64k tmpfs /mnt"],
                          capture_output=True).returncode == 0


needs_mount = pytest.mark.skipif(not _can_mount(), reason="needs root and a private mount namespace (unshare -m) for "
                                 "a real full or read-only file system")


def test_a_file_size_limit_is_one_line_with_the_safe_records_and_the_resume_identical(ep_file, cli_env, tmp_path):
    ref, lim = tmp_path / "ref", tmp_path / "lim"
    args = [f"episodes_path={ep_file}", *ARGS]
    assert _eval([*args, f"hydra.run.dir={ref}"], cli_env, tmp_path).returncode == 0
    limit = (ref / "run.json").stat().st_size + 1500  # run.json fits; episodes.jsonl outgrows it

    def limited() -> None:  # a real RLIMIT_FSIZE: writes past it fail with EFBIG (SIGXFSZ ignored)
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)
        resource.setrlimit(resource.RLIMIT_FSIZE, (limit, limit))

    out = _eval([*args, f"hydra.run.dir={lim}"], cli_env, tmp_path, preexec_fn=limited)
    line = _error_line(out)
    safe = len(read_episodes(lim / "episodes.jsonl"))
    assert 0 < safe < 24
    assert line.startswith(f"error: {lim / 'episodes.jsonl'}: file too large"), line
    assert "[EFBIG] writing the run dir" in line
    assert f"{safe} finished record(s) are safe in {lim / 'episodes.jsonl'}" in line
    resume = line.split("then resume with: ", 1)[1]
    assert f"hydra.run.dir={lim}" in resume
    again = subprocess.run(shlex.split(resume), env=cli_env, cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert again.returncode == 0, again.stderr[-2000:]
    assert without_timing(read_episodes(lim / "episodes.jsonl")) == without_timing(read_episodes(ref / "episodes.jsonl"))


@needs_mount
def test_a_full_disk_is_one_line_naming_the_safe_records(ep_file, cli_env, tmp_path):
    ref, run, saved = tmp_path / "ref", tmp_path / "full", tmp_path / "saved"
    args = [f"episodes_path={ep_file}", *ARGS]
    assert _eval([*args, f"hydra.run.dir={ref}"], cli_env, tmp_path).returncode == 0
    pages = sum(-(-p.stat().st_size // 4096) for p in ref.rglob("*") if p.is_file() and p.name not in
                ("episodes.jsonl", "results.json"))
    run.mkdir()
    saved.mkdir()
    cmd = " ".join(shlex.quote(a) for a in ["revolt-eval", *args, f"hydra.run.dir={run}"])
    script = (f"mount -t tmpfs -o size={(pages + 2) * 4096} tmpfs {run} && {cmd}; rc=$?; "
              f"cp -a {run}/. {saved}/; exit $rc")
    out = subprocess.run(["unshare", "-m", "sh", "-c", script], env=cli_env, cwd=tmp_path, capture_output=True,
                         text=True, timeout=600)
    line = _error_line(out)
    assert "no space left on device [ENOSPC] writing the run dir" in line, line
    safe = len(read_episodes(saved / "episodes.jsonl"))
    assert f"{safe} finished record(s) are safe in {run / 'episodes.jsonl'}" in line
    assert f"then resume with: revolt-eval episodes_path={ep_file}" in line and f"hydra.run.dir={run}" in line


@needs_mount
def test_a_read_only_run_dir_and_cache_dir_are_one_line_and_checked_before_the_split(ep_file, cli_env, tmp_path):
    run = tmp_path / "ro"
    args = [f"episodes_path={ep_file}", *ARGS, "episodes=3"]
    assert _eval([*args, f"hydra.run.dir={run}"], cli_env, tmp_path).returncode == 0
    cmd = " ".join(shlex.quote(a) for a in ["revolt-eval", *args, f"hydra.run.dir={run}"])
    ro = f"mount --bind {run} {run} && mount -o remount,bind,ro {run}"
    out = subprocess.run(["unshare", "-m", "sh", "-c", f"{ro} && {cmd}"], env=cli_env, cwd=tmp_path,
                         capture_output=True, text=True, timeout=600)
    line = _error_line(out)
    assert line.startswith(f"error: {run}") and "read-only file system [EROFS] writing the run dir" in line, line
    assert f"3 finished record(s) are safe in {run / 'episodes.jsonl'}" in line and "then resume with: " in line

    # the API: the run dir is checked before any split is generated; a cache dir that cannot be created
    ro_dir, data = tmp_path / "rodir", tmp_path / "rodir" / "cache"
    ro_dir.mkdir()
    code = textwrap.dedent(f"""
        from pathlib import Path
        from revolt.errors import EnvironmentFault
        from revolt.eval.runner import run_from_config
        cfg = {{"split": "val", "episodes": 2, "paths": {{"data_dir": {str(tmp_path / 'fresh_data')!r}}},
               "dataset": {{"houses": 1, "episodes_per_house": 2}}, "eval": {{"progress": False, "max_steps": 3}},
               "simulator": {{"type": "prochouse", "grammar": "default", "width": 64, "height": 48}},
               "agent": {{"type": "random"}}}}
        try:
            run_from_config(cfg, run_dir={str(ro_dir / 'run')!r})
        except EnvironmentFault as e:
            print("RUN", e)
        cfg["paths"]["data_dir"] = {str(data)!r}
        try:
            run_from_config(cfg, run_dir={str(tmp_path / 'writable')!r})
        except EnvironmentFault as e:
            print("CACHE", e)
    """)
    script = tmp_path / "api.py"
    script.write_text(code)
    ro = f"mount --bind {ro_dir} {ro_dir} && mount -o remount,bind,ro {ro_dir}"
    out = subprocess.run(["unshare", "-m", "sh", "-c", f"{ro} && {shlex.quote(sys.executable)} {script}"],
                         env=cli_env, cwd=tmp_path, capture_output=True, text=True, timeout=600)
    assert out.returncode == 0, out.stderr[-3000:]
    got = dict(ln.split(" ", 1) for ln in out.stdout.splitlines() if ln.startswith(("RUN ", "CACHE ")))
    assert got["RUN"].startswith(f"{ro_dir / 'run'}: read-only file system [EROFS] writing the run dir; 0 finished")
    assert not (tmp_path / "fresh_data").exists()  # checked before the split was generated
    assert got["CACHE"].startswith(f"{data}: read-only file system [EROFS] writing the split cache (paths.data_dir)")
    assert "then resume with: run_from_config(cfg, run_dir=" in got["CACHE"]


@pytest.mark.skipif(os.geteuid() == 0, reason="root ignores directory permissions (the read-only bind test covers "
                    "an unwritable run dir as root)")
def test_a_permission_denied_run_dir_is_one_line(ep_file, tmp_path):
    parent = tmp_path / "locked"
    parent.mkdir()
    parent.chmod(0o555)
    cfg = {"episodes_path": str(ep_file), "eval": {"progress": False, "max_steps": 3}, "agent": {"type": "random"},
           "simulator": {"type": "prochouse", "grammar": "default", "width": 64, "height": 48}}
    try:
        with pytest.raises(EnvironmentFault, match=r"permission denied \[EACCES\] writing the run dir; 0 finished"):
            run_from_config(cfg, run_dir=parent / "run")
    finally:
        parent.chmod(0o755)


def _alive(pid: int) -> bool:
    try:
        return Path(f"/proc/{pid}/stat").read_text().split()[2] != "Z"
    except OSError:
        return False


def _children(pid: int) -> list[int]:
    out = []
    for p in Path("/proc").iterdir():
        if p.name.isdigit():
            try:
                if int((p / "stat").read_text().rsplit(")", 1)[1].split()[1]) == pid:
                    out.append(int(p.name))
            except (OSError, IndexError, ValueError):
                pass
    return out


def test_sigterm_exits_at_once_keeps_the_records_and_the_resume_is_identical(tmp_path):
    """A scheduler's pre-emption (SLURM sends SIGTERM): the default action ends the process at
    once (a shell reports 143 = 128 + 15); every record written is whole, no worker is left, the
    lock goes with the process, and rerunning the same command finishes the run identically."""
    ensure_split(tmp_path / "data", "val", 2, 4)
    code = f"""
        from revolt.eval.runner import run_from_config
        import sys
        cfg = {{"split": "val", "episodes": 8, "seed": 0, "paths": {{"data_dir": {str(tmp_path / "data")!r}}},
               "dataset": {{"houses": 2, "episodes_per_house": 4}},
               "eval": {{"progress": False, "max_steps": 300, "workers": 2}},
               "simulator": {{"type": "prochouse", "grammar": "default", "width": 96, "height": 72}},
               "agent": {{"type": "random", "actions": ["move_forward", "turn_left", "turn_right"]}}}}
        if __name__ == "__main__":
            run_from_config(cfg, run_dir=sys.argv[1])
    """
    script = tmp_path / "job.py"
    script.write_text(textwrap.dedent(code))
    run_dir = tmp_path / "term"
    p = subprocess.Popen([sys.executable, str(script), str(run_dir)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True)
    ep_file = run_dir / "episodes.jsonl"
    deadline = time.time() + 300
    while time.time() < deadline and not (ep_file.exists() and ep_file.read_text().count("\n") >= 1):
        time.sleep(0.05)
    workers = _children(p.pid)
    t0 = time.time()
    p.send_signal(signal.SIGTERM)
    p.communicate(timeout=60)
    assert p.returncode == -signal.SIGTERM  # the shell's 143
    assert time.time() - t0 < 10  # at once, not after the running episodes
    lines = ep_file.read_text().splitlines()
    assert 1 <= len(lines) < 8 and all(json.loads(x)["id"] for x in lines)
    deadline = time.time() + 15
    while any(_alive(w) for w in workers) and time.time() < deadline:
        time.sleep(0.1)
    assert workers and not any(_alive(w) for w in workers)  # no worker left behind
    with RunLock(run_dir):
        pass
    subprocess.run([sys.executable, str(script), str(run_dir)], check=True, capture_output=True, timeout=600)
    subprocess.run([sys.executable, str(script), str(tmp_path / "whole")], check=True, capture_output=True, timeout=600)
    recs = read_episodes(ep_file)
    assert len(recs) == 8 and without_timing(recs) == without_timing(read_episodes(tmp_path / "whole" / "episodes.jsonl"))


def test_a_path_through_a_file_is_a_one_line_fault(tmp_path):
    """A cache or run dir under a regular file (ENOTDIR: e.g. ``rl.bc.cache_dir`` set to a file's path)."""
    import errno

    from revolt.eval.rundir import environment_fault

    f = tmp_path / "a_file"
    f.write_text("x")
    try:
        (f / "demos").mkdir(parents=True)
    except OSError as e:
        assert e.errno == errno.ENOTDIR
        fault = environment_fault(e, f / "demos", "revolt-train task=ppo", data_dir=tmp_path)
    else:  # pragma: no cover - every POSIX file system refuses it
        pytest.fail("mkdir under a file succeeded")
    assert fault is not None
    line = str(fault)
    assert "\n" not in line and "not a directory" in line and str(f / "demos") in line
