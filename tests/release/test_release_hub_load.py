"""A hub under a small class's load: benchmarks/hub/run.py with three students at once. The
benchmark's figures are its own business; this pins what must hold under load whatever the
machine's speed: every student's server and kernel start and stay alive, every cell answers
without an error, every %view opens its widget models, and every frame the kernel sends (counted
on a reference kernel over ZMQ) reaches every student through the proxy, on servers with the image's
kernel websocket connection class."""

import importlib.util
import os
import shutil
import sys

import pytest

from release_support import REPO

pytestmark = [pytest.mark.slow, pytest.mark.release, pytest.mark.timeout(900)]


def _benchmark():
    spec = importlib.util.spec_from_file_location("jointlang_hub_benchmark", REPO / "benchmarks" / "hub" / "run.py")
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # its dataclasses look their module up there
    spec.loader.exec_module(module)
    return module


def test_three_students_at_once_get_every_answer_and_every_frame():
    if not shutil.which("configurable-http-proxy"):
        if os.environ.get("CI", "").strip().lower() == "true":
            pytest.fail("configurable-http-proxy is missing: .ci/run installs it")
        pytest.skip("configurable-http-proxy is missing (npm install -g configurable-http-proxy)")
    bench = _benchmark()
    sent, _direct = bench.reference_frames()
    result = bench.measure(3, timeout=600)
    assert result["servers_failed_to_start"] == [] and result["dead_servers"] == [] and result["dead_kernels"] == []
    assert result["errors"] == {}
    assert sent > 25  # a 3 s run at %speed 1: a frame per 0.1 s tick
    assert result["frames_received"] == [sent]
    (models,) = result["view_models"]
    assert models == 4  # the panel's Box, its one Layout, the 3D view and the controls, over the websocket
    assert result["rss_mb_per_student"][0] > 100  # a server and a kernel were measured
    assert result["kernel_processes_found"] == 3 and result["view_cpu_s"][0] > 0  # %view's kernel CPU was read
    assert result["student_cpu_s"][0] > result["view_cpu_s"][0]  # the lesson's CPU holds its %view's
