"""pytest set-up for the whole repository.

Every kernel, notebook and session a test starts runs the arm headless at full speed:
a live view would otherwise pace each run at real time. (A test that needs pacing sets
JOINTLANG_SPEED itself for the kernel it starts.)
"""

import os
import sys
from pathlib import Path

os.environ["JOINTLANG_SPEED"] = "max"
sys.path.insert(0, str(Path(__file__).parent / "tests" / "support"))   # helpers shared by the suites
