"""A student's first lesson (empty home, no caches) against a returning student's, side by side.

A first kernel builds what later ones read from the user's caches: lark's parser tables
(``~/.cache/jointlang``), matplotlib's font list (``~/.cache/matplotlib``) and IPython's profile.
Each lesson is a new ``jointlang`` kernel (jupyter_client, its own ``HOME``; ``XDG_CACHE_HOME``,
``MPLCONFIGDIR`` and ``IPYTHONDIR`` unset, so everything lands in that home) taking the first steps
of a lesson, each timed from request to the kernel's ``idle``:

* start: from ``start_kernel()`` to the reply of the first trivial cell;
* ``%arm two_link_planar``, ``%view`` (the kernel has no front end: the widget models are opened
  all the same), the first run (unpaced) and the first ``Plot()``.

A *first* lesson runs in a home nobody used, once without and once with the shared cache an
image build writes (``python -m jointlang_kernel.prebuild``: the parser tables and matplotlib's font
list, here into a temporary folder the kernel finds through ``JOINTLANG_SHARED_CACHE``); a
*returning* one runs in a home where one lesson ran before. The three alternate, their order turned
every round, so all see the same machine load; on a loaded machine the steps the caches do not touch
differ by up to a second from round to round, hence 7 rounds.
The table also says at which step matplotlib's modules first appear in the kernel's memory
(read from outside, in ``/proc/PID/maps``) and which caches the first lesson had to write.
Run from the repository root: ``python benchmarks/kernel/cold_start.py [--rounds 7]``.
"""

from __future__ import annotations

import argparse
import os
import shutil
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import psutil
from jupyter_client.manager import KernelManager

REPO = Path(__file__).resolve().parents[2]
RUN = ("Trace(1);\nmatrix c1 = [0; 20; -20.0/3];\nmatrix c2 = [0; -40; 40.0/3];\n"
       "PushJointPoly(1, c1, 3);\nPushJointPoly(2, c2, 3);\nStartTimer();\nWait(3);")
#: (label, cell) of a lesson's first steps after the start; the start is timed to the first reply.
STEPS = (("%arm", "%arm two_link_planar"), ("%view", "%view"), ("first run", RUN), ("first Plot()", "Plot();"))
START = "start to first reply"
KINDS = ("first", "first, image cache", "returning")
#: the user-level caches a first lesson writes, relative to its home
CACHES = {"parser tables": ".cache/jointlang", "matplotlib font list": ".cache/matplotlib",
          "IPython profile": ".ipython"}


def student_env(home: Path, shared: Path) -> dict[str, str]:
    """This checkout's kernel for a student whose every cache and setting lives in ``home``, the
    installation's shared cache in ``shared``."""
    env = dict(os.environ)
    for name in ("XDG_CACHE_HOME", "XDG_CONFIG_HOME", "XDG_DATA_HOME", "MPLCONFIGDIR", "IPYTHONDIR",
                 "JUPYTER_CONFIG_DIR", "JUPYTER_DATA_DIR"):
        env.pop(name, None)
    env["HOME"] = str(home)
    env["JOINTLANG_SHARED_CACHE"] = str(shared)
    env["JOINTLANG_SPEED"] = "max"
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(REPO), env.get("PYTHONPATH", "")) if p)
    return env


def matplotlib_loaded(pid: int) -> bool:
    """Whether a matplotlib file is mapped into process ``pid`` (its extension modules are, once imported)."""
    try:
        return any(f"{os.sep}matplotlib{os.sep}" in m.path for m in psutil.Process(pid).memory_maps())
    except psutil.Error:
        return False


def _until_idle(kc, msg_id: str, timeout: float) -> str | None:
    """Wait for the request's ``idle``; its error, if the reply says it failed."""
    error = None
    while True:
        reply = kc.get_shell_msg(timeout=timeout)
        if reply["parent_header"].get("msg_id") == msg_id:
            if reply["content"]["status"] != "ok":
                error = reply["content"].get("evalue", reply["content"]["status"])
            break
    while True:
        msg = kc.get_iopub_msg(timeout=timeout)
        if (msg["parent_header"].get("msg_id") == msg_id and msg["msg_type"] == "status"
                and msg["content"]["execution_state"] == "idle"):
            return error


def lesson(home: Path, shared: Path, timeout: float = 120.0) -> dict:
    """Seconds of each step of a lesson in ``home``; the step after which matplotlib was loaded."""
    os.environ.setdefault("JUPYTER_PATH", str(REPO / "share" / "jupyter"))
    km = KernelManager(kernel_name="jointlang")
    times: dict[str, float] = {}
    loaded_at = None
    kc = None
    log = open(home.parent / f"{home.name}-kernel.log", "ab")  # the kernel's stderr, out of the table's way
    try:
        t0 = time.perf_counter()
        km.start_kernel(env=student_env(home, shared), cwd=str(home), stderr=log)
        kc = km.client()
        kc.start_channels()
        kc.wait_for_ready(timeout=timeout)  # IOPub connected, so the first cell's idle is not missed
        error = _until_idle(kc, kc.execute("int x = 1;"), timeout)
        times[START] = time.perf_counter() - t0
        pid = km.provisioner.pid
        for label, code in ((START, None), *STEPS):
            if code is not None:
                t0 = time.perf_counter()
                error = _until_idle(kc, kc.execute(code), timeout)
                times[label] = time.perf_counter() - t0
            if error:
                raise RuntimeError(f"{label}: {error}")
            if loaded_at is None and matplotlib_loaded(pid):
                loaded_at = label
    finally:
        if kc is not None:
            kc.stop_channels()
        km.shutdown_kernel(now=True)
        log.close()
    return {"times": times, "matplotlib_at": loaded_at,
            "caches": [name for name, path in CACHES.items() if (home / path).exists()]}


def measure(rounds: int = 7) -> dict:
    """First lessons without and with the shared cache, and returning ones, in turn; the medians of
    every step and what was seen."""
    tmp = Path(tempfile.mkdtemp(prefix="jointlang-coldstart-"))
    kinds = {"first": [], "first, image cache": [], "returning": []}
    none, shared = tmp / "no-shared-cache", tmp / "shared-cache"
    try:
        subprocess.run([sys.executable, "-m", "jointlang_kernel.prebuild", str(shared)], check=True,
                       capture_output=True, env=student_env(tmp, none))
        for r in range(rounds):
            used = tmp / f"returning{r}"
            used.mkdir()
            lesson(used, none)  # this student's earlier lesson: the caches it leaves are what a return finds
            for kind in ("first", "first, image cache"):
                (tmp / f"{kind}{r}").mkdir()
            order = [("first", tmp / f"first{r}", none), ("first, image cache", tmp / f"first, image cache{r}", shared),
                     ("returning", used, none)]
            for kind, home, cache in order[r % 3:] + order[:r % 3]:
                kinds[kind].append(lesson(home, cache))
    finally:
        shutil.rmtree(tmp, ignore_errors=True)
    labels = [START, *(label for label, _ in STEPS)]

    def med(results, label):
        return statistics.median(res["times"][label] for res in results)

    return {"rounds": rounds,
            **{kind: {label: med(results, label) for label in labels} for kind, results in kinds.items()},
            "matplotlib_at": sorted({str(res["matplotlib_at"]) for results in kinds.values() for res in results}),
            "caches_written": {kind: sorted({c for res in kinds[kind] for c in res["caches"]})
                               for kind in ("first", "first, image cache")}}


def table(figures: dict) -> str:
    """The steps side by side: a first lesson without and with the image's shared cache, a return."""
    rows = [f"A first lesson (empty home) against a returning one, medians of {figures['rounds']} rounds:\n",
            "| step | first lesson (s) | first lesson, image cache (s) | returning (s) "
            "| first − returning (s) | first with image cache − returning (s) |",
            "|---|---:|---:|---:|---:|---:|"]
    totals = {kind: 0.0 for kind in KINDS}
    for label in figures["returning"]:
        cold, cached, warm = (figures[kind][label] for kind in KINDS)
        for kind in KINDS:
            totals[kind] += figures[kind][label]
        rows.append(f"| {label} | {cold:.2f} | {cached:.2f} | {warm:.2f} | {cold - warm:+.2f} | {cached - warm:+.2f} |")
    cold, cached, warm = (totals[kind] for kind in KINDS)
    rows.append(f"| **all steps** | **{cold:.2f}** | **{cached:.2f}** | **{warm:.2f}** | **{cold - warm:+.2f}** "
                f"| **{cached - warm:+.2f}** |")
    written = figures["caches_written"]
    rows.append(f"\nmatplotlib first loaded in the kernel after: {', '.join(figures['matplotlib_at'])}. "
                f"Caches a first lesson wrote in its home: {', '.join(written['first']) or 'none'}; "
                f"with the image cache: {', '.join(written['first, image cache']) or 'none'} "
                "(a font list there is the kernel's copy of the image's).")
    return "\n".join(rows)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--rounds", type=int, default=7)
    args = parser.parse_args(argv)
    print(table(measure(args.rounds)))
    return 0


if __name__ == "__main__":
    sys.exit(main())
