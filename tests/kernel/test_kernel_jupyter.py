"""The installed ``jointlang`` kernelspec over the real Jupyter protocol:
jupyter_kernel_test's suite with every sample filled, then what only a kernel
process can show -- signal interrupts, the e-stop, bad input over the wire,
throttled output, comms and widgets, and no listening port of its own."""

import atexit
import os
import random
import shutil
import tempfile
import time
from pathlib import Path
from queue import Empty

import jupyter_kernel_test
import kernels
import pytest
from kernels import messages_until_idle, result_text, run, start_running, stream, wait_idle

REPO = Path(__file__).resolve().parents[2]
MOVE = "matrix c = [10];\nPushJointPoly(1, c, 1.0);\nStopTimerAt(1.0);\nStartTimer();"
WIDGET_MIME = "application/vnd.jupyter.widget-view+json"


IPYTHON_DIR = tempfile.mkdtemp(prefix="jointlang-test-ipython-")   # a history database of our own
atexit.register(shutil.rmtree, IPYTHON_DIR, ignore_errors=True)


def start(speed="max"):
    return kernels.start("jointlang", REPO, IPYTHON_DIR, speed)


class JointLangKernelTests(jupyter_kernel_test.KernelTests):
    kernel_name = "jointlang"
    language_name = "jointlang"
    file_extension = ".jc"

    code_hello_world = 'printf("hello, world\\n");'
    code_stderr = "%speed 2"      # warns on stderr: JOINTLANG_SPEED=max keeps runs unpaced

    completion_samples = [
        {"text": "whi", "matches": ["while"]},
        {"text": "PushJ", "matches": ["PushJointPoly"]},
        {"text": "%ls", "matches": ["%lsmagic"]},
        {"text": "%arm two_", "matches": ["two_link_planar"]},
    ]
    complete_code_samples = ["int x = 1;", "x + 1", "%arm two_link_planar", "void f() { }", ""]
    incomplete_code_samples = ["void f() {", "matrix A = [1 2", "/* a note", 'printf("abc', "double y = (1 +"]
    invalid_code_samples = ["int x = 1; }", "double = ;", "x = );"]

    code_execute_result = [
        {"code": "1 + 2", "result": "3"},
        {"code": "sqrt(16.0)", "result": "4"},
        {"code": "[1 2; 3 4]", "mime": "text/html"},
    ]
    code_history_pattern = "sqrt*"
    supported_history_operations = ("tail", "range", "search")

    # widgets are tested below: this suite's message validator does not know comm messages
    code_display_data = [
        {"code": MOVE + "\nPlot();", "mime": "image/png"},
        {"code": "%plot", "mime": "text/plain"},
    ]
    code_inspect_sample = "atan2"
    code_generate_error = "undeclared_thing = 1;"

    @classmethod
    def setUpClass(cls):
        cls.km, cls.kc = start()


# ------------------------------------------------------------------ one kernel for the rest


@pytest.fixture(scope="module")
def client():
    km, kc = start()
    yield km, kc
    kc.stop_channels()
    km.shutdown_kernel(now=True)


def test_interrupt_stops_an_infinite_loop_and_keeps_its_variables(client):
    km, kc = client
    run(kc, "int spins = 0;")
    msg_id = start_running(kc, "while (1) { spins = spins + 1; }", settle=0.3)
    km.interrupt_kernel()
    reply = kc.get_shell_msg(timeout=10)
    assert reply["parent_header"]["msg_id"] == msg_id
    assert reply["content"]["status"] == "error" and reply["content"]["ename"] == "Interrupted"
    wait_idle(kc, msg_id)
    _, messages = run(kc, "spins > 0")
    assert result_text(messages) == "1"


def test_interrupt_stops_an_endless_printing_loop_with_its_output_throttled(client):
    km, kc = client
    msg_id = start_running(kc, 'while (1) { printf("spin\\n"); }', settle=0.5)
    km.interrupt_kernel()
    messages = messages_until_idle(kc, msg_id, timeout=10)
    kinds = [m["msg_type"] for m in messages]
    assert kinds[-1] == "error"                      # the throttle notice and tail come first
    assert stream(messages, "stdout").count("spin") < 5000
    assert "output throttled" in stream(messages, "stderr")


def test_bad_input_over_the_wire_is_answered_and_state_is_kept(client):
    km, kc = client
    run(kc, "int survivor = 12;")
    junk = random.Random(7).randbytes(20_000).decode("utf-8", errors="replace")
    reply, messages = run(kc, junk)
    assert reply["content"]["status"] == "error" and reply["content"]["ename"] != "InternalError"
    reply, _ = run(kc, "/*" + "m" * 1_000_000 + "*/ survivor = survivor + 1;")
    assert reply["content"]["status"] == "ok"
    for i in range(100):
        reply, _ = run(kc, f"survivor = missing_{i};")
        assert reply["content"]["status"] == "error"
    _, messages = run(kc, "survivor")
    assert result_text(messages) == "13"


@pytest.mark.slow
@pytest.mark.faults
def test_a_million_printed_lines_are_throttled(client):
    km, kc = client
    reply, messages = run(kc, 'int i;\nfor (i = 0; i < 1000000; i = i + 1) { printf("%d\\n", i); }', timeout=120)
    assert reply["content"]["status"] == "ok"
    out = stream(messages, "stdout")
    lines = out.splitlines()
    assert lines[0] == "0" and lines[-1] == "999999"
    assert len(lines) < 5000
    assert "output throttled" in stream(messages, "stderr")
    assert sum(1 for m in messages if m["msg_type"] == "stream") < 200


def test_widget_display_is_parented_to_the_request_and_its_comm_is_live(client):
    km, kc = client
    msg_id = kc.execute("%view")
    messages = messages_until_idle(kc, msg_id, timeout=30)
    shown = [m for m in messages if m["msg_type"] == "display_data" and WIDGET_MIME in m["content"]["data"]]
    assert shown, [m["msg_type"] for m in messages]
    model_id = shown[0]["content"]["data"][WIDGET_MIME]["model_id"]
    opened = {m["content"]["comm_id"] for m in messages if m["msg_type"] == "comm_open"}
    assert model_id in opened
    kc.comm_info()
    info = kc.get_shell_msg(timeout=10)
    while info["msg_type"] != "comm_info_reply":
        info = kc.get_shell_msg(timeout=10)
    assert model_id in info["content"]["comms"]


def test_comm_open_for_an_unknown_target_is_closed_by_the_comm_manager(client):
    km, kc = client
    comm_id = "test-comm-0001"
    msg = kc.session.msg("comm_open", {"comm_id": comm_id, "target_name": "no.such.target", "data": {}})
    kc.shell_channel.send(msg)
    deadline = time.time() + 10
    while time.time() < deadline:
        try:
            reply = kc.get_iopub_msg(timeout=1)
        except Empty:
            continue
        if reply["msg_type"] == "comm_close" and reply["content"]["comm_id"] == comm_id:
            return
    pytest.fail("the kernel did not answer comm_open")


def _listening(pid):
    """(address, port) of the TCP sockets the process listens on, from /proc."""
    inodes = set()
    for fd in Path(f"/proc/{pid}/fd").iterdir():
        try:
            target = os.readlink(fd)
        except OSError:
            continue
        if target.startswith("socket:["):
            inodes.add(target[8:-1])
    found = set()
    for table in ("tcp", "tcp6"):
        path = Path(f"/proc/{pid}/net/{table}")
        if not path.exists():
            continue
        for line in path.read_text().splitlines()[1:]:
            fields = line.split()
            if fields[3] == "0A" and fields[9] in inodes:
                address, port = fields[1].rsplit(":", 1)
                found.add((address, int(port, 16)))
    return found


def test_kernel_listens_only_on_the_jupyter_ports(client):
    """Besides the five connection-file ports there is only ipykernel's loopback pipe
    for subprocess output (the IPython kernel has it too); %view adds nothing."""
    km, kc = client
    run(kc, "%view")
    info = km.get_connection_info()
    jupyter_ports = {info[k] for k in ("shell_port", "iopub_port", "stdin_port", "control_port", "hb_port")}
    listening = _listening(km.provisioner.process.pid)
    extra = {(a, p) for a, p in listening if p not in jupyter_ports}
    assert jupyter_ports <= {p for _, p in listening}
    assert len(extra) <= 1 and all(address == "0100007F" for address, _ in extra)


@pytest.mark.slow
@pytest.mark.faults
def test_interrupt_during_a_paced_run_is_the_emergency_stop():
    """This one kernel paces runs (JOINTLANG_SPEED=1 with a live view): an unpaced run ends too
    fast to interrupt. Its first cell is interrupted at once, while the session is being built."""
    km, kc = start(speed="1")
    try:
        # first, an interrupt while the session may still be being built: the kernel must stay usable
        msg_id = start_running(kc, "while (1) { }", settle=0.1)
        km.interrupt_kernel()
        reply = kc.get_shell_msg(timeout=10)
        while reply["parent_header"].get("msg_id") != msg_id:  # start-up's kernel_info replies may still wait
            reply = kc.get_shell_msg(timeout=10)
        assert reply["content"]["ename"] == "Interrupted"
        wait_idle(kc, msg_id)
        assert run(kc, "int usable = 1;")[0]["content"]["status"] == "ok"
        run(kc, "%view")
        msg_id = start_running(kc, "matrix c = [10];\nPushJointPoly(1, c, 60.0);\nStopTimerAt(60.0);\nStartTimer();",
                               settle=0.8)
        km.interrupt_kernel()
        reply = kc.get_shell_msg(timeout=10)
        while reply["parent_header"].get("msg_id") != msg_id:
            reply = kc.get_shell_msg(timeout=10)
        assert reply["content"]["ename"] == "EmergencyStop"
        assert "recording up to this moment is kept" in "\n".join(reply["content"]["traceback"])
        wait_idle(kc, msg_id)
        _, messages = run(kc, "GetJointAngle(1)")
        angle = float(result_text(messages))
        assert 0 < angle < 600
    finally:
        kc.stop_channels()
        km.shutdown_kernel(now=True)
