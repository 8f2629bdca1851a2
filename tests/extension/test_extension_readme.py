"""The README's "In a Python notebook" section: its two lines are the ones the tested notebook
starts from, and every Python function it names exists."""

import re
from pathlib import Path

import jointlang_kernel

README = (Path(__file__).resolve().parents[2] / "README.md").read_text()


def _section() -> str:
    return re.search(r"## In a Python notebook \(Colab, VS Code\)\n(.*?)\n## ", README, re.S).group(1)


def test_the_two_lines_to_type():
    (block,) = re.findall(r"```\n(.*?)```", _section(), re.S)
    assert block.splitlines() == ["%pip install jointlang-*-py3-none-any.whl", "%load_ext jointlang_kernel"]


def test_the_python_api_it_names_exists():
    named = set(re.findall(r"`jl\.(\w+)\(", _section()))
    assert named == {"variables", "get_variable", "set_variable", "recording"}
    assert all(callable(getattr(jointlang_kernel, name)) for name in named)
    assert callable(jointlang_kernel.load_ipython_extension)


def test_the_python_tour_shows_the_same_two_lines():
    import json

    tour = Path(__file__).resolve().parents[2] / "notebooks" / "07_jointlang_in_python.ipynb"
    first = "".join(json.loads(tour.read_text())["cells"][0]["source"])
    (readme_block,) = re.findall(r"```\n(.*?)```", _section(), re.S)
    assert readme_block in first
