import re
from pathlib import Path

import rapidadapt


def test_version_matches_cmake_project():
    text = (Path(__file__).parents[2] / "CMakeLists.txt").read_text()
    declared = re.search(r"project\(rapidadapt VERSION ([0-9.]+)", text).group(1)
    assert rapidadapt.__version__ == declared
