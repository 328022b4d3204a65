"""The type stubs (tlo2m/_native.pyi) say what the native module has: mypy's stubtest compares
them with the module at run time (names, signatures, defaults)."""

import subprocess
import sys

from conftest import skip_or_fail


def test_stubs_match_the_native_module():
    try:
        import mypy  # noqa: F401
    except ImportError:
        skip_or_fail("mypy is not installed (its stubtest checks the stubs)")
    run = subprocess.run([sys.executable, "-m", "mypy.stubtest", "tlo2m._native"], capture_output=True, text=True)
    assert run.returncode == 0, run.stdout + run.stderr
