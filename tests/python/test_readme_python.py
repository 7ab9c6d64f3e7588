"""The README's Python blocks run as written, in order, in one namespace (later blocks use the
names earlier ones define), from an empty working folder."""
import re
from pathlib import Path

README = Path(__file__).resolve().parents[2] / "README.md"


def test_readme_python_blocks_run(tmp_path, monkeypatch):
    blocks = re.findall(r"```python\n(.*?)```", README.read_text(), re.S)
    assert len(blocks) >= 5
    monkeypatch.chdir(tmp_path)
    namespace: dict = {}
    for k, block in enumerate(blocks):
        exec(compile(block, f"README.md python block {k}", "exec"), namespace)
    log = namespace["log"]  # the user-written learner's run (Layout section)
    assert log["time"].size == 200 and (log["belief"].sum(axis=1) > 0.999).all()
