"""What a ``%view`` costs the kernel: CPU, wall time, comm models and IOPub bytes, in a real kernel.

For each arm (two_link_planar, ur5) a fresh jointlang kernel runs ``%arm NAME`` and then
``%view`` twice; per ``%view`` cell it prints

* kernel CPU: user + system seconds of the kernel process (psutil, read before the
  request and after its ``idle``), so the client's own work is not counted;
* wall: from sending the cell to the kernel's ``idle`` for it;
* models: the ``comm_open`` messages of the cell, by model name;
* IOPub bytes: the JSON content and the binary buffers of every IOPub message of the cell.

Run from the repository root: ``python benchmarks/kernel/view_cost.py [--arms two_link_planar ur5]``.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

import psutil
from jupyter_client.manager import start_new_kernel

REPO = Path(__file__).resolve().parents[2]


def kernel_env(ipython_dir: str) -> dict[str, str]:
    env = dict(os.environ)
    env["JOINTLANG_SPEED"] = "max"
    env["IPYTHONDIR"] = ipython_dir
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(REPO), env.get("PYTHONPATH", "")) if p)
    return env


def cpu(process: psutil.Process) -> float:
    times = process.cpu_times()
    return times.user + times.system


def cell(kc, process: psutil.Process, code: str, timeout: float = 120.0) -> dict:
    """Run ``code``; its kernel CPU and wall seconds, the models it opened and its IOPub bytes."""
    before = cpu(process)
    start = time.perf_counter()
    msg_id = kc.execute(code)
    models, size = Counter(), 0
    while True:
        msg = kc.get_iopub_msg(timeout=timeout)
        if msg["parent_header"].get("msg_id") != msg_id:
            continue
        if msg["msg_type"] == "status" and msg["content"]["execution_state"] == "idle":
            break
        size += len(json.dumps(msg["content"])) + sum(len(b) for b in msg.get("buffers", []))
        if msg["msg_type"] == "comm_open":
            state = msg["content"].get("data", {}).get("state", {})
            models[state.get("_model_name", "?")] += 1
    wall = time.perf_counter() - start
    reply = kc.get_shell_msg(timeout=timeout)
    while reply["parent_header"].get("msg_id") != msg_id:
        reply = kc.get_shell_msg(timeout=timeout)
    if reply["content"]["status"] != "ok":
        raise RuntimeError(f"{code!r} failed: {reply['content']}")
    return {"cpu": cpu(process) - before, "wall": wall, "models": models, "bytes": size}


def measure(arm: str) -> list[dict]:
    with tempfile.TemporaryDirectory() as home:
        km, kc = start_new_kernel(kernel_name="jointlang", env=kernel_env(home), cwd=home, startup_timeout=60)
        try:
            process = psutil.Process(km.provisioner.pid if km.provisioner else km.kernel.pid)
            cell(kc, process, f"%arm {arm}")
            return [cell(kc, process, "%view") for _ in range(2)]
        finally:
            kc.stop_channels()
            km.shutdown_kernel(now=True)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--arms", nargs="+", default=["two_link_planar", "ur5"])
    args = parser.parse_args(argv)
    print("| arm | %view | kernel CPU (s) | wall (s) | models | IOPub bytes | models by name |")
    print("|---|---|---:|---:|---:|---:|---|")
    for arm in args.arms:
        for k, row in enumerate(measure(arm)):
            names = ", ".join(f"{name} {n}" for name, n in row["models"].most_common())
            print(f"| {arm} | {('first', 'second')[k]} | {row['cpu']:.3f} | {row['wall']:.3f} | "
                  f"{sum(row['models'].values())} | {row['bytes']} | {names} |")
    return 0


if __name__ == "__main__":
    sys.exit(main())
