"""The C++ components as the installed package ships them (shared, beside the extension modules):
the method's library holds no file I/O of recordings, which is the recording component's."""
import shutil
import subprocess
from pathlib import Path

import pytest

import visp_active

PACKAGE = Path(visp_active.__file__).parent


def _defined(library: str) -> list[str]:
    nm = shutil.which("nm")
    if nm is None:
        pytest.fail("nm (binutils, which the C++ build needs) is not on the PATH")
    out = subprocess.run([nm, "-DC", "--defined-only", str(PACKAGE / f"lib{library}.so")], capture_output=True,
                         text=True, check=True).stdout
    return [line.split(" ", 2)[-1] for line in out.splitlines()]


def test_the_core_library_defines_no_recording_symbol():
    core, recording = _defined("visp_active_core"), _defined("visp_active_recording")
    assert any("visp_active::ActiveServo::" in s for s in core), "nm reads the method's symbols"
    assert any("visp_active::SequenceRecorder::" in s for s in recording)
    assert not [s for s in core if "visp_active::Sequence" in s], "recordings are the recording component's"
