"""What one ``%view`` costs on the wire: the IOPub bytes a real jointlang kernel sends for it.

Runs ``%arm two_link_planar`` then ``%view`` twice in a jupyter_client kernel and
sums, per ``%view`` cell, the JSON content and the binary buffers of every IOPub
message (comm_open of each widget with its state, the scene, display_data), and
prints the share of meshcat's compressed bundle.  Usage: ``python benchmarks/view_wire_bytes.py``.
"""

from __future__ import annotations

import json
import os
import sys
from collections import Counter
from pathlib import Path

from jupyter_client.manager import start_new_kernel

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from jointlang_kernel.viewer.widget import meshcat_bundle, meshcat_bundle_gzip  # noqa: E402


def cell_bytes(client, code: str) -> tuple[int, Counter]:
    msg_id = client.execute(code)
    total, kinds = 0, Counter()
    while True:
        msg = client.get_iopub_msg(timeout=60)
        if msg["parent_header"].get("msg_id") != msg_id:
            continue
        if msg["msg_type"] == "status" and msg["content"]["execution_state"] == "idle":
            break
        size = len(json.dumps(msg["content"])) + sum(len(b) for b in msg.get("buffers", []))
        total += size
        kinds[msg["msg_type"]] += size
    client.get_shell_msg(timeout=60)
    return total, kinds


def main() -> None:
    os.environ["JOINTLANG_SPEED"] = "max"
    manager, client = start_new_kernel(kernel_name="jointlang")
    try:
        cell_bytes(client, "%arm two_link_planar")
        for n in (1, 2):
            total, kinds = cell_bytes(client, "%view")
            parts = ", ".join(f"{k} {v / 1000:.1f} kB" for k, v in kinds.most_common())
            print(f"%view #{n}: {total / 1000:.1f} kB on IOPub ({parts})")
        gz, raw = len(meshcat_bundle_gzip()), len(meshcat_bundle())
        print(f"meshcat bundle: {raw / 1000:.1f} kB, gzip {gz / 1000:.1f} kB (ratio {raw / gz:.2f})")
    finally:
        client.stop_channels()
        manager.shutdown_kernel(now=True)


if __name__ == "__main__":
    main()
