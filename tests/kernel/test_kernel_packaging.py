"""The kernelspec ships the right launch command, logos and language."""

import json
import struct
from pathlib import Path

from jupyter_client.kernelspec import KernelSpecManager

REPO = Path(__file__).resolve().parents[2]
SPEC_DIR = REPO / "share" / "jupyter" / "kernels" / "jointlang"


def png_size(path: Path) -> tuple[int, int]:
    data = path.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n"
    return struct.unpack(">II", data[16:24])


def test_kernel_json_launches_this_package_with_signal_interrupts():
    spec = json.loads((SPEC_DIR / "kernel.json").read_text())
    assert spec["argv"][1:] == ["-m", "jointlang_kernel", "-f", "{connection_file}"]
    assert spec["language"] == "jointlang"
    assert spec["interrupt_mode"] == "signal"


def test_logos_are_pngs_of_the_named_sizes():
    assert png_size(SPEC_DIR / "logo-32x32.png") == (32, 32)
    assert png_size(SPEC_DIR / "logo-64x64.png") == (64, 64)


def test_logo_script_redraws_the_logos(tmp_path):
    import runpy

    draw = runpy.run_path(str(REPO / "scripts" / "logo.py"))["draw"]
    draw(tmp_path / "logo.png", 64)
    assert png_size(tmp_path / "logo.png") == (64, 64)


def test_installed_kernelspec_is_found_by_name():
    spec = KernelSpecManager().get_kernel_spec("jointlang")
    assert spec.language == "jointlang"
    assert spec.interrupt_mode == "signal"
    assert "logo-64x64.png" in {p.name for p in Path(spec.resource_dir).iterdir()}


def test_language_info_matches_the_issue():
    from jointlang_kernel.kernel.kernel import LANGUAGE_INFO

    assert LANGUAGE_INFO["name"] == "jointlang"
    assert LANGUAGE_INFO["file_extension"] == ".jc"
    assert LANGUAGE_INFO["mimetype"] == "text/x-jointlang"
    assert LANGUAGE_INFO["pygments_lexer"] == "jointlang"
    assert LANGUAGE_INFO["codemirror_mode"] == "text/x-csrc"
