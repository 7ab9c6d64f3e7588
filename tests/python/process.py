"""Running an executable from a test: the completed process, its exit status checked unless told
not to (the message is its stderr). Shared by test_run_executable.py and test_run_robustness.py."""
import subprocess


def run(exe, *args, check=True, timeout=300, **kw):
    proc = subprocess.run([exe, *map(str, args)], capture_output=True, text=True, timeout=timeout, **kw)
    if check:
        assert proc.returncode == 0, proc.stderr
    return proc
