"""The wheel is pure Python (``py3-none-any``), so it installs wherever only wheels from PyPI
can (Pyodide/JupyterLite, Colab); and what it holds is enough for ``%load_ext jointlang_kernel``."""

import os
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

pytestmark = [pytest.mark.slow, pytest.mark.extension]

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("wheel")
    proc = subprocess.run([sys.executable, "-m", "pip", "wheel", str(REPO), "--no-deps", "--no-build-isolation",
                           "--wheel-dir", str(out)], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    (found,) = out.glob("*.whl")
    return found


def test_the_wheel_is_pure_python(wheel):
    assert wheel.name.endswith("-py3-none-any.whl")
    with zipfile.ZipFile(wheel) as archive:
        names = archive.namelist()
        (meta,) = [n for n in names if n.endswith(".dist-info/WHEEL")]
        fields = archive.read(meta).decode().splitlines()
    assert "Root-Is-Purelib: true" in fields
    assert [f for f in fields if f.startswith("Tag:")] == ["Tag: py3-none-any"]
    assert not [n for n in names if n.endswith((".so", ".pyd", ".dll", ".dylib"))]
    assert {"jointlang_kernel/__init__.py", "jointlang_kernel/ipython.py",
            "jointlang_kernel/kernel/runner.py"} <= set(names)


def test_the_installed_wheel_alone_gives_the_magics(wheel, tmp_path):
    """Installed (without its dependencies, which this interpreter has) into a folder of its own,
    first on the path, and used from outside the checkout."""
    target = tmp_path / "site"
    proc = subprocess.run([sys.executable, "-m", "pip", "install", "--no-deps", "--no-index", "--target",
                           str(target), str(wheel)], capture_output=True, text=True, timeout=300)
    assert proc.returncode == 0, proc.stderr
    script = (
        "import jointlang_kernel\n"
        "from IPython.testing.globalipapp import start_ipython\n"
        "ip = start_ipython()\n"
        "ip.run_line_magic('load_ext', 'jointlang_kernel')\n"
        "ip.run_cell_magic('jointlang', '', 'matrix A = [1 2; 3 4];\\nprintf(\"%g\\\\n\", A[2, 1]);')\n"
        "print(jointlang_kernel.get_variable('A').tolist())\n"
        f"print(jointlang_kernel.__file__.startswith({str(target)!r}))\n"
    )
    env = dict(os.environ, PYTHONPATH=str(target))
    proc = subprocess.run([sys.executable, "-c", script], cwd=tmp_path, capture_output=True, text=True,
                          timeout=120, env=env)
    assert proc.returncode == 0, proc.stderr
    assert proc.stdout.splitlines()[-3:] == ["3", "[[1.0, 2.0], [3.0, 4.0]]", "True"]
