"""Run by the Python of an installed environment (not this checkout's): find the ``jointlang``
kernelspec there, start that kernel, run the cells given as JSON on stdin, and print as JSON what
the kernel said: its kernelspec folder, its ``kernel_info`` version, and each cell's stdout and
errors."""

import json
import sys

from jupyter_client.kernelspec import KernelSpecManager
from jupyter_client.manager import start_new_kernel


def run(kc, code):
    msg_id = kc.execute(code)
    out, errors, shown = [], [], []
    while True:
        msg = kc.get_iopub_msg(timeout=120)
        if msg["parent_header"].get("msg_id") != msg_id:
            continue
        kind, content = msg["msg_type"], msg["content"]
        if kind == "stream" and content["name"] == "stdout":
            out.append(content["text"])
        elif kind == "error":
            errors.append("\n".join(content["traceback"]))
        elif kind == "display_data":
            shown.extend(content["data"])
        elif kind == "status" and content["execution_state"] == "idle":
            return {"stdout": "".join(out), "errors": errors, "shown": shown}


def main():
    cells = json.load(sys.stdin)
    spec = KernelSpecManager().get_kernel_spec("jointlang")
    km, kc = start_new_kernel(kernel_name="jointlang", startup_timeout=120)
    try:
        kc.kernel_info()
        info = kc.get_shell_msg(timeout=60)["content"]
        results = [run(kc, cell) for cell in cells]
    finally:
        kc.stop_channels()
        km.shutdown_kernel(now=True)
    print(json.dumps({"spec_dir": spec.resource_dir, "version": info["implementation_version"],
                      "results": results}))


if __name__ == "__main__":
    main()
