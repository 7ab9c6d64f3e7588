import os
import shutil
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def run_exe() -> str:
    """The rapidadapt-run executable: $RAPIDADAPT_RUN when set (to test a development build against
    an installed package), else the one installed beside this Python (pip install .), else one on
    PATH, else a development build in build/."""
    candidates = [os.environ.get("RAPIDADAPT_RUN"), Path(sys.executable).parent / "rapidadapt-run",
                  shutil.which("rapidadapt-run"), ROOT / "build" / "dev" / "rapidadapt-run"]
    for c in candidates:
        if c and Path(c).is_file() and os.access(c, os.X_OK):
            return str(c)
    pytest.fail("rapidadapt-run not found: pip install . puts it beside python; or set RAPIDADAPT_RUN")
