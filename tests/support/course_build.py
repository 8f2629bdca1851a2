"""``notebooks/build.py``, the course's own tooling, as a module the suites can call (under a name
no installed package has): the tests build, release and run the notebooks the way it does."""

import importlib.util
from pathlib import Path

_spec = importlib.util.spec_from_file_location("jointlang_course_build",
                                               Path(__file__).resolve().parents[2] / "notebooks" / "build.py")
build = importlib.util.module_from_spec(_spec)
_spec.loader.exec_module(build)
