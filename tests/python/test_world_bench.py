"""The world benchmark runs (quick mode); its figures are for bench/, not a pass/fail here."""
import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).parents[2]


def test_bench_world_quick_runs(tmp_path):
    import os

    import rapidadapt

    # The bench imports the same rapidadapt this test sees (installed, or python/ in a checkout).
    env = dict(os.environ)
    env["PYTHONPATH"] = str(Path(rapidadapt.__file__).parents[1]) + os.pathsep + env.get("PYTHONPATH", "")
    out = subprocess.run([sys.executable, str(ROOT / "bench" / "bench_world.py"), "--quick", "--json", tmp_path / "w.json"],
                         capture_output=True, text=True, env=env, timeout=120)
    assert out.returncode == 0, out.stderr
    rows = {r["implementation"]: r for r in json.loads((tmp_path / "w.json").read_text())}
    assert rows["rapidadapt (C++ loop)"]["median"] > 0
    assert rows["rapidadapt (Python calls)"]["median"] > 0
    assert rows["largest range difference"]["median"] < 1e-3  # the same run on both engines
