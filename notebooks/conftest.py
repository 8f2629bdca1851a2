"""pytest set-up for `pytest --nbval notebooks/`: the kernels nbval starts run the arm
headless at full speed, as notebooks/build.py did when it stored the outputs (a live
%view would otherwise pace every run at real time)."""

import os

os.environ["JOINTLANG_SPEED"] = "max"
