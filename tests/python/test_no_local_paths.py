"""Committed text files name no absolute path of the checkout they were written in (results,
reports and docs are read on other machines)."""
import subprocess
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
TEXT = {".md", ".py", ".json", ".csv", ".txt", ".cpp", ".hpp", ".cmake", ".toml", ".in"}


def test_no_committed_file_names_the_checkout():
    files = subprocess.run(["git", "ls-files"], cwd=ROOT, capture_output=True, text=True, check=True).stdout.split()
    needle = str(ROOT)
    offenders = [f for f in files if Path(f).suffix in TEXT and needle in (ROOT / f).read_text(errors="replace")]
    assert not offenders, f"these files name {needle}: {offenders}"
