"""The installed package stands alone (issue 16): the built-in arenas are compiled into the library,
so the modules and rapidadapt-run carry no path of the checkout or build folder they were built in,
and they run from any folder with no arena files around."""
import shutil
import subprocess
import sys
from pathlib import Path

import rapidadapt

CHECKOUT = Path(__file__).resolve().parents[2]


def installed_binaries():
    package = Path(rapidadapt.__file__).parent
    yield from package.glob("_core*.so")
    yield from package.glob("_bench*.so")
    exe = shutil.which("rapidadapt-run", path=str(Path(sys.executable).parent))
    if exe:
        yield Path(exe)


def test_no_build_machine_path_in_the_installed_binaries():
    found = list(installed_binaries())
    assert found, "no installed module found"
    for binary in found:
        data = binary.read_bytes()
        for folder in {CHECKOUT, CHECKOUT / "build", CHECKOUT / "arenas"}:
            assert str(folder).encode() not in data, f"{binary.name} names {folder}"


def test_the_executable_runs_a_built_in_scenario_from_an_empty_folder(tmp_path):
    exe = shutil.which("rapidadapt-run", path=str(Path(sys.executable).parent))
    assert exe, "rapidadapt-run is not installed beside this Python"
    proc = subprocess.run([exe, "--duration=2", "policy_dynamic"], cwd=tmp_path, capture_output=True, text=True,
                          env={"PATH": "/usr/bin:/bin"}, timeout=60)
    assert proc.returncode == 0, proc.stderr
    assert "policy_dynamic: 40 ticks" in proc.stdout
