"""The kernel killed with SIGKILL: mid-run, and mid-export of a MATLAB file.

After a restart the notebook continues once it has run ``%arm`` again (the session is new: old
variables are gone, new cells work).  ExportM writes an unnamed file and links it into place when it
is complete, so a kill while the file is being written leaves either no target file or the complete
one -- never a part, and no temporary file.
"""

from __future__ import annotations

import os
import signal
import time
from pathlib import Path

import pytest
from kernel_client import SOAK_ARM, kernel_process, run, start
from reliability import record

pytestmark = [pytest.mark.slow, pytest.mark.faults]

LONG_RUN = "SetJointAngle(1, 0); SetJointAngle(2, 180); StartTimer(); while (1) { Wait(0.01); }"
EXPORT = 'SetJointAngle(1, 0); SetJointAngle(2, 180); PushJointPoly(1, [0.01], 1500); ExportM("{name}"); StartTimer();'


@pytest.fixture
def kernel(tmp_path):
    (tmp_path / "soak_arm.toml").write_text(SOAK_ARM)
    km, kc = start(tmp_path)
    yield km, kc, tmp_path
    kc.stop_channels()
    km.shutdown_kernel(now=True)


def kill_and_restart(km, kc) -> float:
    """SIGKILL the kernel process, restart it; seconds until the new kernel answers."""
    pid = km.provisioner.process.pid
    os.kill(pid, signal.SIGKILL)
    deadline = time.monotonic() + 10
    while km.is_alive() and time.monotonic() < deadline:
        time.sleep(0.02)
    assert not km.is_alive()
    started = time.perf_counter()
    km.restart_kernel(now=True)
    kc.wait_for_ready(timeout=60)
    # the restarted kernel's first 'starting'/'idle' messages are not for our requests
    while True:
        try:
            kc.get_iopub_msg(timeout=0.2)
        except Exception:
            break
    return time.perf_counter() - started


def test_a_kernel_killed_mid_run_continues_after_arm(kernel):
    km, kc, workdir = kernel
    assert run(kc, "%arm soak_arm.toml").status == "ok"
    assert run(kc, "int before_kill = 5;").status == "ok"
    kc.execute(LONG_RUN)
    time.sleep(0.4)
    assert kernel_process(km).status() != "zombie"      # the run is in progress
    restart = kill_and_restart(km, kc)

    reply = run(kc, "%arm soak_arm.toml")
    assert reply.status == "ok" and "soak_arm" in reply.stdout
    reply = run(kc, "before_kill")                      # a new session: the old variables are gone
    assert reply.status == "error" and reply.ename == "JointLangCompileError"
    reply = run(kc, 'PushJointPoly(1, [10], 1.0); StartTimer(); Wait(1.0); printf("%.3f\\n", GetTime());')
    assert (reply.status, reply.stdout) == ("ok", "1.000\n"), reply
    reply = run(kc, "NumJoints() + 40")
    assert reply.result == "42"
    record("kernel faults", "SIGKILL mid-run, restart until answering", restart, "s")


def _writing_in(pid: int, folder: Path) -> bool:
    """Whether process ``pid`` holds a file directly in ``folder`` open for writing (the export's
    unnamed file shows in /proc as 'FOLDER/#INODE (deleted)'; the history database is in a subfolder)."""
    fds = Path(f"/proc/{pid}/fd")
    for fd in fds.iterdir() if fds.is_dir() else ():
        try:
            target = os.readlink(fd)
            flags = int((Path(f"/proc/{pid}/fdinfo") / fd.name).read_text().split("flags:")[1].split()[0], 8)
        except (OSError, IndexError, ValueError):
            continue
        if os.path.dirname(target) == str(folder) and flags & os.O_ACCMODE != os.O_RDONLY:
            return True
    return False


def test_a_kill_while_exportm_writes_leaves_no_partial_file_and_no_temp_file(kernel):
    km, kc, workdir = kernel
    folder = workdir.resolve()
    assert run(kc, "%arm soak_arm.toml").status == "ok"
    reply = run(kc, EXPORT.format(name="reference.m"), timeout=120)
    assert reply.status == "ok", reply
    reference = (workdir / "reference.m").read_bytes()
    assert len(reference) > 1_000_000

    attempts, caught_writing, leftovers, partial = 4, 0, [], []
    for attempt in range(attempts):
        name = f"killed_{attempt}.m"
        before = set(os.listdir(workdir))
        pid = km.provisioner.process.pid
        kc.execute(EXPORT.format(name=name))
        deadline = time.monotonic() + 60
        writing = fresh = False
        while time.monotonic() < deadline:       # kill the moment the export writes, or its file appears
            writing = _writing_in(pid, folder)
            fresh = bool(set(os.listdir(workdir)) - before)
            if writing or fresh:
                break
            time.sleep(0.0005)
        assert writing or fresh, "the export never started writing"
        kill_and_restart(km, kc)
        caught_writing += writing
        target = workdir / name
        if target.exists() and target.read_bytes() != reference:
            partial.append(f"{name}: {target.stat().st_size} of {len(reference)} bytes")
        leftovers += sorted(set(os.listdir(workdir)) - before - {name})
        assert run(kc, "%arm soak_arm.toml").status == "ok"
    record("kernel faults", "kills while ExportM was writing", attempts)
    record("kernel faults", "partial target files left", len(partial))
    record("kernel faults", "kills that caught the file being written", caught_writing)
    record("kernel faults", "temp files left by SIGKILL (not the target)", len(leftovers))
    assert not partial, partial
    assert caught_writing >= 1, "no kill came while the file was being written"
    assert leftovers == [], leftovers
    # the kernel still exports after the kills
    reply = run(kc, EXPORT.format(name="after.m"), timeout=120)
    assert reply.status == "ok" and (workdir / "after.m").read_bytes() == reference
