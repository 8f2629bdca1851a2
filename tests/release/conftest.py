"""The release suite's helpers (release_support, kernel_probe) sit beside its tests."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))
