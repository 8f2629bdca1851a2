"""A session that always recovers: an internal error leaves no run in progress, a failed cell
keeps nothing alive, the limits are read from the environment, and the long numeric built-ins
give the numbers of independent references (GNU Octave's conv2, LAPACK's full SVD)."""

from __future__ import annotations

import gc
import shutil
import subprocess
import weakref

import numpy as np
import pytest

from jointlang_kernel.errors import JointLangRuntimeError, release
from jointlang_kernel.kernel.output import ThrottledWriter
from jointlang_kernel.kernel.runner import CellRunner
from jointlang_kernel.lang.builtins import STANDARD_BUILTINS
from jointlang_kernel.robot import vision
from jointlang_kernel.robot.events import RobotObserver
from jointlang_kernel.session import limits_from_env

norm = STANDARD_BUILTINS["norm"].func


class _Breaks(RobotObserver):
    """A robot observer with a bug: it fails on the block that holds the fifth tick of a run."""

    def __init__(self) -> None:
        self.seen = 0

    def ticks(self, robot, start, stop) -> None:
        before, self.seen = self.seen, self.seen + stop - start
        if before < 5 <= self.seen:
            raise ValueError("an observer's own bug")


def test_an_internal_error_during_a_run_leaves_no_run_in_progress(capsys):
    runner = CellRunner()
    session = runner.jl_session
    broken = _Breaks()
    session.robot.observers.append(broken)
    failed = runner.run_cell("PushJointPoly(1, [10], 2); StartTimer();", "c1")
    assert failed is not None and failed.ename == "InternalError"
    assert not session.robot.running
    assert session.robot.recording.end_reason == "error"
    session.robot.observers.remove(broken)
    assert runner.run_cell('printf("alive\\n");', "c2") is None
    assert runner.run_cell("PushJointPoly(1, [10], 1); StartTimer();", "c3") is None
    assert session.robot.recording.end_reason == "done"
    assert "alive" in capsys.readouterr().out


def test_a_failed_cell_keeps_nothing_its_frames_held_without_waiting_for_the_collector():
    class Big:
        pass

    def deep(n, keep):
        held = Big()
        keep.append(weakref.ref(held))
        if n == 0:
            raise JointLangRuntimeError("the bottom")
        return deep(n - 1, keep)

    refs: list = []
    collecting = gc.isenabled()
    gc.disable()
    try:
        try:
            deep(20, refs)
        except JointLangRuntimeError as exc:
            release(exc)
            assert exc.message == "the bottom" and exc.__traceback__ is None
        assert all(r() is None for r in refs)
    finally:
        if collecting:
            gc.enable()


def test_the_memory_budget_is_read_from_the_environment(monkeypatch):
    monkeypatch.setenv("JOINTLANG_MEMORY_MB", "1234")
    assert limits_from_env().memory_mb == 1234
    notes: list[str] = []
    monkeypatch.setenv("JOINTLANG_MEMORY_MB", "lots")
    limits = limits_from_env(notes.append)
    assert limits.memory_mb >= 256 and notes and notes[0].startswith("warning: JOINTLANG_MEMORY_MB='lots'")


def test_a_matrix_past_the_memory_budget_names_the_size_and_the_budget(monkeypatch):
    from jointlang_kernel.lang.limits import resident_bytes
    from jointlang_kernel.session import Session

    budget = resident_bytes() // 2**20 + 150
    monkeypatch.setenv("JOINTLANG_MEMORY_MB", str(budget))
    session = Session()
    with pytest.raises(JointLangRuntimeError) as failed:    # 8 x 31 MB held: past 150 MB more than now
        session.execute("matrix a = ones(2000, 2000); matrix b = ones(2000, 2000); matrix c = ones(2000, 2000); "
                        "matrix d = ones(2000, 2000); matrix e = ones(2000, 2000); matrix f = ones(2000, 2000); "
                        "matrix g = ones(2000, 2000); matrix h = ones(2000, 2000);")
    assert "a 2000x2000 matrix needs 31 MB" in failed.value.message
    assert f"of its memory budget of {budget:,} MB" in failed.value.message


@pytest.mark.parametrize("ishape, kshape, top", [((60, 70), (25, 25), 255), ((9, 200), (7, 150), 9),
                                                  ((120, 40), (3, 3), 3)])
@pytest.mark.skipif(shutil.which("octave-cli") is None, reason="GNU Octave is not installed")
def test_conv2_gives_octaves_exact_integers_with_either_method(ishape, kshape, top):
    rng = np.random.default_rng(11)
    img = rng.integers(0, 256, ishape).astype(float)
    ker = rng.integers(-top, top + 1, kshape).astype(float)
    literal = lambda a: "[" + ";".join(" ".join(f"{x:.0f}" for x in row) for row in a) + "]"  # noqa: E731
    script = f"A = {literal(img)}; K = {literal(ker)}; printf('%.17g\\n', conv2(A, K, 'same'));"
    out = subprocess.run(["octave-cli", "--no-gui", "--norc", "--eval", script], capture_output=True, text=True,
                         timeout=120, check=True).stdout.split()
    expected = np.array([float(x) for x in out]).reshape(ishape[::-1]).T   # Octave prints column by column
    assert np.array_equal(vision.conv2(img, ker), expected)


def test_conv2_refuses_a_direct_sum_past_its_work_estimate():
    huge = np.full((1500, 1500), 2.0**45)
    with pytest.raises(JointLangRuntimeError, match="multiply-adds, more than the limit"):
        vision.conv2(huge, huge[:1000, :1000])


@pytest.mark.parametrize("shape, scale", [((400, 300), 1.0), ((250, 600), 1e200), ((500, 500), 1e-200)])
def test_norm_of_a_large_matrix_is_lapacks_largest_singular_value(shape, scale):
    a = np.random.default_rng(5).standard_normal(shape) * scale
    reference = np.linalg.svd(a, compute_uv=False)[0]
    assert norm(a) == pytest.approx(reference, rel=1e-13)


def test_the_throttle_notice_is_a_warning_that_names_the_limit_that_fired():
    shown, notices = [], []
    out = ThrottledWriter(shown.append, notice_sink=notices.append, max_lines=10, max_chars=1000, tail_lines=2)
    for i in range(30):
        out(f"{i}\n")
    out.finish()
    assert notices == ["warning: output throttled: the cell printed more than 10 lines, the most a cell shows; "
                       "18 lines not shown, the last 2 follow\n"]
    for i in range(30):
        out("x" * 399 + "\n")
    out.finish()
    assert notices[-1].startswith("warning: output throttled: the cell printed more than 1,000 characters")
