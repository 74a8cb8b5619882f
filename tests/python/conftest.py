"""Shared fixtures of the Python tests: the CLIs and python_reference of the
build tree (their paths come from CTest's environment), run as subprocesses."""

import json
import os
import subprocess

import numpy as np
import pytest


def _env_path(name):
    value = os.environ.get(name)
    if not value:
        pytest.skip(f"{name} is not set (run the tests through ctest)")
    return value


@pytest.fixture(scope="session")
def bin_dir():
    return _env_path("MICROSCATTER_BIN")


@pytest.fixture(scope="session")
def source_dir():
    return _env_path("MICROSCATTER_SOURCE")


@pytest.fixture(scope="session")
def run_cli(bin_dir):
    """run_cli("mie-fit", "sphere", ...) -> stdout; check=False returns the process."""

    def run(tool, *args, check=True):
        proc = subprocess.run([os.path.join(bin_dir, tool), *map(str, args)],
                              capture_output=True, text=True)
        if check:
            assert proc.returncode == 0, f"{tool} {args}: {proc.stderr}"
            return proc.stdout
        return proc

    return run


@pytest.fixture(scope="session")
def cli_json(run_cli):
    return lambda tool, *args: json.loads(run_cli(tool, *args, "--json"))


@pytest.fixture(scope="session")
def reference():
    """reference(args, rows) -> float64 array of python_reference's hex floats."""
    exe = _env_path("MICROSCATTER_REFERENCE")

    def run(args, rows=None):
        text = "" if rows is None else "\n".join(
            " ".join(float(v).hex() for v in row) for row in np.atleast_2d(rows)) + "\n"
        proc = subprocess.run([exe, *map(str, args)], input=text, capture_output=True, text=True)
        assert proc.returncode == 0, proc.stderr
        return np.array([[float.fromhex(v) if "0x" in v or "p" in v else float(v)
                          for v in line.split()] for line in proc.stdout.splitlines()])

    return run


def bits_equal(a, b):
    """Same float64 values to the last bit (NaN equal to NaN)."""
    a = np.asarray(a, dtype=np.float64)
    b = np.asarray(b, dtype=np.float64)
    return a.shape == b.shape and np.array_equal(a.view(np.int64), b.view(np.int64))
