"""The README's Python blocks, in order as one file (as test_readme_python.py runs them),
type-check under `mypy --strict` and pyright: what a user's editor and CI will say about code
copied from the README (the package ships `_core.pyi` and `py.typed`)."""
import re
import subprocess
import sys
from pathlib import Path

README = Path(__file__).resolve().parents[2] / "README.md"


def _blocks_file(tmp_path: Path) -> Path:
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), re.S)
    assert len(blocks) >= 5
    path = tmp_path / "readme_blocks.py"
    path.write_text("\n".join(blocks))
    return path


def test_readme_blocks_pass_mypy_strict(tmp_path):
    path = _blocks_file(tmp_path)
    done = subprocess.run([sys.executable, "-m", "mypy", "--strict", "--no-incremental", "--cache-dir", str(tmp_path / "cache"),
                           str(path)], capture_output=True, text=True, timeout=600, cwd=tmp_path)
    assert done.returncode == 0, done.stdout + done.stderr


def test_readme_blocks_pass_pyright(tmp_path):
    path = _blocks_file(tmp_path)
    done = subprocess.run([sys.executable, "-m", "pyright", "--pythonpath", sys.executable, str(path)],
                          capture_output=True, text=True, timeout=600, cwd=tmp_path)
    assert done.returncode == 0 and "\n0 errors" in done.stdout, done.stdout + done.stderr
