"""pytest set-up for `pytest --nbval notebooks/`: the kernels nbval starts run the arm
headless at full speed, as notebooks/build.py did when it stored the outputs (a live
%view would otherwise pace every run at real time).

nbval checks the tours and the solutions against their stored outputs, and the student
versions (stored without outputs, every cell tagged nbval-ignore-output) for their structure.
The nbgrader sources under source/ carry no outputs: the solutions are their executed copies,
so nbval does not run them twice.
"""

import os

os.environ["JOINTLANG_SPEED"] = "max"

collect_ignore = ["source", "release", "submitted", "autograded", "feedback"]
