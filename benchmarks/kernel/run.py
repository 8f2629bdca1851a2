"""Kernel speed, JointLang vs the IPython kernel, side by side in one run.

Measures with jupyter_client; the two kernels alternate (start-ups one after the
other, cells interleaved one by one, the order swapped every round) so both see
the same machine load:

* start-up: from ``start_kernel()`` to the first ``kernel_info_reply``;
* first cell: the round trip of the first trivial cell right after start-up
  (JointLang builds its session -- interpreter, arm, robot -- on a background
  thread from process start; a cell sent at once waits for the rest of that);
* trivial cell: the median round trip (request to ``idle``) of a trivial cell
  after warm-up.

Prints a markdown table with the ratio JointLang / IPython (targets: <= 1.3x on
start-up and trivial cell, <= 2x on the first cell). Run from the repository root:
``python benchmarks/kernel/run.py [--startups N] [--cells N]``.
"""

from __future__ import annotations

import argparse
import os
import statistics
import sys
import time
from pathlib import Path

from jupyter_client.manager import KernelManager

REPO = Path(__file__).resolve().parents[2]
KERNELS = {
    "IPython": ("python3", "x = 1"),
    "JointLang": ("jointlang", "int x = 1;"),
}


def kernel_env() -> dict[str, str]:
    env = dict(os.environ)
    env["JOINTLANG_SPEED"] = "max"
    env["PYTHONPATH"] = os.pathsep.join(p for p in (str(REPO), env.get("PYTHONPATH", "")) if p)
    return env


def round_trip(kc, code: str, timeout: float = 60.0) -> float:
    """Seconds from sending the execute request to the kernel's ``idle`` for it."""
    t0 = time.perf_counter()
    msg_id = kc.execute(code)
    reply = kc.get_shell_msg(timeout=timeout)
    while reply["parent_header"].get("msg_id") != msg_id:
        reply = kc.get_shell_msg(timeout=timeout)
    if reply["content"]["status"] != "ok":
        raise RuntimeError(f"trivial cell failed: {reply['content']}")
    while True:
        msg = kc.get_iopub_msg(timeout=timeout)
        if (msg["parent_header"].get("msg_id") == msg_id and msg["msg_type"] == "status"
                and msg["content"]["execution_state"] == "idle"):
            return time.perf_counter() - t0


def start(kernel_name: str):
    """(manager, client, seconds from start_kernel() to the first kernel_info_reply)."""
    km = KernelManager(kernel_name=kernel_name)
    t0 = time.perf_counter()
    km.start_kernel(env=kernel_env(), cwd=str(REPO))
    kc = km.client()
    kc.start_channels()
    msg_id = kc.kernel_info()       # queued by zmq until the kernel's shell socket is up
    while True:
        reply = kc.get_shell_msg(timeout=60)
        if reply["parent_header"].get("msg_id") == msg_id:
            break
    startup = time.perf_counter() - t0
    kc.wait_for_ready(timeout=60)   # and IOPub connected, before any cell is timed
    return km, kc, startup


def one_round(cells: int, order: list[str], results: dict) -> None:
    """Start both kernels (one after the other), then alternate their trivial cells."""
    running = {}
    try:
        for label in order:     # its first cell done before the next kernel starts: no overlap
            km, kc, startup = start(KERNELS[label][0])
            running[label] = (km, kc)
            results[label]["startup"].append(startup)
            results[label]["first"].append(round_trip(kc, KERNELS[label][1]))
        for _ in range(5):
            for label in order:
                round_trip(running[label][1], KERNELS[label][1])
        for _ in range(cells):
            for label in order:
                results[label]["cell"].append(round_trip(running[label][1], KERNELS[label][1]))
    finally:
        for km, kc in running.values():
            kc.stop_channels()
            km.shutdown_kernel(now=True)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--startups", type=int, default=5, help="kernel starts per kernel")
    parser.add_argument("--cells", type=int, default=40, help="timed trivial cells per start")
    args = parser.parse_args(argv)

    results: dict[str, dict[str, list[float]]] = {k: {"startup": [], "first": [], "cell": []} for k in KERNELS}
    labels = list(KERNELS)
    for i in range(args.startups):
        one_round(args.cells, labels if i % 2 == 0 else labels[::-1], results)

    rows = [     # (title, key, target ratio)
        ("kernel start-up to first reply", "startup", 1.3),
        ("first trivial cell right after start-up", "first", 2.0),
        ("trivial cell round trip", "cell", 1.3),
    ]
    print(f"Kernel speed ({args.startups} starts per kernel, {args.cells} timed cells per start, medians)\n")
    print("| measure | IPython kernel | JointLang kernel | ratio | target |")
    print("| --- | ---: | ---: | ---: | --- |")
    missed = []
    for title, key, target in rows:
        ipy = statistics.median(results["IPython"][key])
        jl = statistics.median(results["JointLang"][key])
        ratio = jl / ipy
        if ratio > target:
            missed.append(title)
        print(f"| {title} | {ipy * 1000:.1f} ms | {jl * 1000:.1f} ms | {ratio:.2f}x | <= {target}x |")
    print("\nevery target met" if not missed else f"\ntargets missed: {', '.join(missed)}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
