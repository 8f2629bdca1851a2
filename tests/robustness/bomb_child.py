"""Runs resource-bomb programs one after another in one process and reports each as a JSON line.

Started by test_robust_resource_limits.py in a child process with an address-space limit, so a
bomb that gets past the language's limits fails here instead of taking memory from the machine.
Input (stdin): a JSON list of {"name", "source", "cpu_seconds"}.  Output (stdout): one JSON line
per bomb with the outcome, the error text, the printed size, the wall time and the resident memory
before and after (after = once the interpreter forgot the program's variables), then {"alive": true}.
"""

from __future__ import annotations

import gc
import json
import sys
import time
from pathlib import Path

import psutil

sys.path.insert(0, str(Path(__file__).resolve().parent))
sys.path.insert(0, str(Path(__file__).resolve().parents[2]))

from robust_support import CaseTimeout, cpu_time_limit  # noqa: E402

from jointlang_kernel.errors import JointLangError  # noqa: E402
from jointlang_kernel.lang.interpreter import Interpreter  # noqa: E402


def rss_mb() -> float:
    return psutil.Process().memory_info().rss / 1e6


def main() -> None:
    bombs = json.load(sys.stdin)
    printed = [0, ""]

    def write(text: str) -> None:
        printed[0] += len(text)
        printed[1] = (printed[1] + text)[-200:]

    it = Interpreter(write=write)
    it.execute("matrix warm = ones(50, 50) * ones(50, 50); warm = [1]; printf(\"%d\", 1);")
    it.reset()
    gc.collect()
    for bomb in bombs:
        printed[0], printed[1] = 0, ""
        gc.collect()
        before = rss_mb()
        started = time.perf_counter()
        outcome, text, value = "completed", "", None
        try:
            with cpu_time_limit(bomb["cpu_seconds"]):
                result = it.execute(bomb["source"], "bomb.jc", cell=True)
            if isinstance(result.value, (int, float)) and abs(result.value) < 1e300:
                value = result.value
        except CaseTimeout:
            outcome = "timeout"
        except JointLangError as err:
            outcome, text = type(err).__name__, err.render()
        except BaseException as exc:  # noqa: BLE001 - the report must say what escaped
            outcome, text = "python:" + type(exc).__name__, repr(exc)[:500]
        seconds = time.perf_counter() - started
        held = rss_mb()
        it.reset()
        gc.collect()
        print(json.dumps({"name": bomb["name"], "outcome": outcome, "error": text, "value": value,
                          "printed": printed[0], "tail": printed[1], "seconds": seconds,
                          "rss_before": before, "rss_held": held, "rss_after": rss_mb()}), flush=True)
    print(json.dumps({"alive": True}), flush=True)


if __name__ == "__main__":
    main()
