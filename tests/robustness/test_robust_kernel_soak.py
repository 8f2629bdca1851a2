"""A 1,000-cell soak of one kernel: good code, errors, interrupts, %reset, runs and e-stops.

The cells go to the installed ``jointlang`` kernelspec over jupyter_client (JOINTLANG_SPEED=max).
Every cell that is not interrupted is also run by an in-process Session (the model), and the
kernel's answer must be the model's: the same status and error class, the same printed output,
the same cell result, the same number of figures, the same exported file.  Interrupted cells must
answer "Interrupted" (or "EmergencyStop" during a run) quickly; afterwards the state is what the
cells say.  At the end every variable the model has is read back from the kernel, and the growth
of the kernel's resident memory is measured and bounded.
"""

from __future__ import annotations

import random
import statistics

import pytest
from kernel_client import SOAK_ARM, kernel_process, run, run_interrupted, start
from reliability import record

from jointlang_kernel.errors import JointLangError
from jointlang_kernel.lang.display import format_value
from jointlang_kernel.session import Session

pytestmark = [pytest.mark.slow, pytest.mark.soak]

CELLS = 1000
RSS_GROWTH_LIMIT_MB = 40.0
INTERRUPT_LATENCY_LIMIT_S = 1.0
REDECLARE = "int total = 0; double acc = 0.5; matrix M = eye(2); int bump(int x) { return x + 1; }"
RESYNC = "SetJointAngle(1, 0); SetJointAngle(2, 180); StopTimerAt(0.05); StartTimer();"
# before the memory baseline: every kind of cell once, so that lazy imports (matplotlib for Plot())
# and first-use caches are not counted as growth
WARM_UP = [("magic", "%arm soak_arm.toml"), ("code", REDECLARE),
           ("run", 'PushJointPoly(1, [5], 1.0); Plot(); ExportM("warm.m"); StartTimer(); Wait(0.5);'),
           ("code", "total = undefined_name;"), ("code", "M[9, 9]"), ("code", 'printf("%d\\n", total);')]


def soak_cells(rng: random.Random, n: int) -> list[tuple[str, str]]:
    """(kind, code) of n cells; the first declares what the others use."""
    cells = [("magic", "%arm soak_arm.toml"), ("code", REDECLARE)]
    plots = exports = 0
    while len(cells) < n:
        k = rng.randint(-9, 9)
        roll = rng.random()
        if roll < 0.14:
            cells.append(("code", f"total = total + {k}; acc = acc * 1.5 - {k};"))
        elif roll < 0.22:
            cells.append(("code", f"total * 2 + {k}"))
        elif roll < 0.30:
            cells.append(("code", 'printf("%d %.9g %.6g\\n", total, acc, M[1,2]);'))
        elif roll < 0.34:
            cells.append(("code", f"int bump(int x) {{ return x * 2 + ({k}); }}"))
        elif roll < 0.38:
            cells.append(("code", "total = bump(total) % 100000;"))
        elif roll < 0.42:
            cells.append(("code", f"M = M * [1 {k}; 0 1]; M[1,2]"))
        elif roll < 0.46:
            cells.append(("code", rng.choice([f"total = undefined_{k + 9};", "int = ;", 'total = "text";',
                                               "matrix Q = [1 2; 3];", "while (total) {", "acc = acc +* 2;"])))
        elif roll < 0.51:
            cells.append(("code", rng.choice(["total = total + 1; int z = total / 0;", "M[5, 5]",
                                               "acc = acc + 1; inv(zeros(2, 2))", "sqrt(-1.0 - acc * acc)",
                                               "Wait(1.0);", "PushJointPoly(9, [1], 1);"])))
        elif roll < 0.66:
            a, b = rng.uniform(-90, 90), rng.uniform(-90, 180)
            c0, c1, c2 = (round(rng.uniform(-30, 30), 3) for _ in range(3))
            d = round(rng.uniform(0.05, 2.0), 2)
            extra = ""
            if plots < 4 and rng.random() < 0.06:
                extra, plots = " Plot();", plots + 1
            elif exports < 6 and rng.random() < 0.08:
                extra, exports = f' ExportM("soak_{len(cells)}.m");', exports + 1
            cells.append(("run", f"SetJointAngle(1, {a:.3f}); SetJointAngle(2, {b:.3f}); "
                                 f"PushJointPoly(1, [{c0}; {c1}], {d}); PushJointPoly(2, [{c2}], {d});{extra} "
                                 f"StartTimer(); Wait({d / 2:.2f}); "
                                 'printf("%.9f %.9f %.3f\\n", GetJointAngle(1), GetJointAngle(2), GetTime());'))
        elif roll < 0.70:
            cells.append(("run", "SetJointAngle(1, 170); PushJointPoly(1, [60], 2.0); StartTimer();"))
        elif roll < 0.76:
            cells.append(("code", 'printf("%.9f %.9f %.3f\\n", GetJointAngle(1), GetJointAngle(2), GetTime());'))
        elif roll < 0.81:
            cells.append(("interrupt", "int spins = 0; while (1) { spins++; }"))
        elif roll < 0.85:
            cells.append(("estop", "SetJointAngle(1, 10); StartTimer(); while (1) { Wait(0.01); }"))
            cells.append(("run", RESYNC))
        elif roll < 0.86:
            cells.append(("badmagic", rng.choice(["%speed fast", "%pose 1 2 3 4 5", "%arm no_such_arm", "%trace maybe",
                                                  "%export ../outside.m", "%reset now", "%nosuchmagic", "%plot 3",
                                                  "%help PushJointPoly extra words", "%pose nan inf"])))
        elif roll < 0.89:
            cells.append(("magic", "%reset"))
            cells.append(("code", REDECLARE))
        else:
            cells.append(("code", f"acc = acc / 3 + {k}; total = total - {k}; total"))
    return cells[:n]


class Model:
    """The in-process Session the kernel's answers are compared with."""

    def __init__(self, workdir) -> None:
        self.out: list[str] = []
        self.figures = 0
        self.session = Session(write=self.out.append, display=self._display, workdir=workdir, warn=lambda s: None)

    def _display(self, fig) -> None:
        self.figures += 1

    def run(self, kind: str, code: str, number: int) -> tuple[str, str, str, str | None, int]:
        """(status, ename, stdout, result text, figures) of one cell."""
        self.out.clear()
        self.figures = 0
        if kind == "magic":
            if code == "%reset":
                self.session.reset()
            else:
                self.session.load_arm(str(self.session.workdir / code.split()[1]))
            return "ok", "", "", None, 0
        try:
            result = self.session.execute(code, f"In[{number}]", cell=True)
        except JointLangError as err:
            return "error", type(err).__name__, "".join(self.out), None, self.figures
        text = None if result.type is None else format_value(result.value, result.type)
        return "ok", "", "".join(self.out), text, self.figures


@pytest.fixture
def soak_dirs(tmp_path):
    kernel_dir, model_dir = tmp_path / "kernel", tmp_path / "model"
    for d in (kernel_dir, model_dir):
        d.mkdir()
        (d / "soak_arm.toml").write_text(SOAK_ARM)
    return kernel_dir, model_dir


def test_a_thousand_mixed_cells_against_one_kernel(soak_dirs):
    kernel_dir, model_dir = soak_dirs
    cells = WARM_UP + soak_cells(random.Random(2026), CELLS)
    model = Model(model_dir)
    km, kc = start(kernel_dir)
    proc = kernel_process(km)
    latencies: dict[str, list[float]] = {"Interrupted": [], "EmergencyStop": []}
    counts: dict[str, int] = {}
    rss_start = None
    try:
        for number, (kind, code) in enumerate(cells, start=1):
            counts[kind] = counts.get(kind, 0) + 1
            where = f"cell {number} ({kind}): {code}"
            if kind in ("interrupt", "estop"):
                after = 0.05 + 0.1 * (number % 3) + (0.25 if kind == "estop" else 0.0)
                reply, latency = run_interrupted(km, kc, code, after=after)
                want = "Interrupted" if kind == "interrupt" else "EmergencyStop"
                # on a loaded machine the interrupt can reach an e-stop cell before its StartTimer()
                accepted = {want} if kind == "interrupt" else {want, "Interrupted"}
                assert reply.status == "error" and reply.ename in accepted, (where, reply)
                want = reply.ename
                assert reply.traceback.strip() and "Traceback (most recent call last)" not in reply.traceback
                latencies[want].append(latency)
                continue
            reply = run(kc, code)
            if kind == "badmagic":       # a misused magic: a clear error, and nothing changes
                assert reply.status == "error" and reply.ename not in ("InternalError", ""), (where, reply)
                assert "Traceback (most recent call last)" not in reply.traceback, where
                continue
            status, ename, stdout, result, figures = model.run(kind, code, number)
            assert reply.status == status and reply.ename == ename, (where, reply, ename)
            if reply.status == "error":
                assert reply.traceback.strip() and "Traceback (most recent call last)" not in reply.traceback, where
                assert reply.ename != "InternalError", (where, reply.traceback)
            if kind != "magic":
                assert reply.stdout == stdout, (where, reply.stdout, stdout)
                assert reply.result == result, (where, reply.result, result)
                assert sum("image/png" in d for d in reply.displays) == figures, where
            if 'ExportM("' in code and reply.status == "ok":
                name = code.split('ExportM("')[1].split('"')[0]
                assert (kernel_dir / name).read_bytes() == (model_dir / name).read_bytes(), name
            if number == len(WARM_UP):
                rss_start = proc.memory_info().rss
        # the state is what the cells say: every variable of the model, read back from the kernel
        checked = 0
        for var in model.session.interpreter.variables():
            reply = run(kc, var.name)
            assert reply.status == "ok" and reply.result == format_value(var.value, var.type), (var, reply)
            checked += 1
        assert checked >= 3
        rss_end = proc.memory_info().rss
    finally:
        kc.stop_channels()
        km.shutdown_kernel(now=True)
    growth = (rss_end - rss_start) / 1e6
    all_latencies = latencies["Interrupted"] + latencies["EmergencyStop"]
    record("kernel soak", "cells run against one kernel", len(cells) - len(WARM_UP))
    record("kernel soak", "interrupts and e-stops", len(all_latencies))
    record("kernel soak", "kernel RSS after the warm-up cells", rss_start / 1e6, "MB")
    record("kernel soak", "RSS growth over the 1,000 cells", growth, "MB")
    record("kernel soak", "interrupt latency (median)", statistics.median(all_latencies) * 1000, "ms")
    record("kernel soak", "interrupt latency (max)", max(all_latencies) * 1000, "ms")
    record("kernel soak", "e-stops during a run", len(latencies["EmergencyStop"]))
    record("kernel soak", "e-stop latency (max)", max(latencies["EmergencyStop"]) * 1000, "ms")
    assert counts.get("interrupt", 0) >= 30 and len(latencies["EmergencyStop"]) >= 15, (counts, latencies)
    assert growth < RSS_GROWTH_LIMIT_MB
    assert max(all_latencies) < INTERRUPT_LATENCY_LIMIT_S
