"""The examples in examples/python run without a display and write their plots."""

import os
import subprocess
import sys

import pytest

EXAMPLES = {
    "milk_fit.py": ("milk_fit.png", "fat: v = 0.0350"),
    "sinusoid_bsdf.py": ("sinusoid_bsdf.png", "theta_i   60°: reflected"),
    "ridged_vs_bsdfgen.py": ("ridged_vs_bsdfgen.png", "analytic ridged"),
}


@pytest.mark.parametrize("script", sorted(EXAMPLES))
def test_example_runs(script, source_dir, tmp_path):
    picture, expected = EXAMPLES[script]
    env = dict(os.environ, MPLBACKEND="Agg", MPLCONFIGDIR=str(tmp_path / "mpl"))
    proc = subprocess.run([sys.executable, os.path.join(source_dir, "examples", "python", script),
                           str(tmp_path)], capture_output=True, text=True, env=env, cwd=tmp_path,
                          timeout=120)
    assert proc.returncode == 0, proc.stderr
    assert expected in proc.stdout
    path = tmp_path / picture
    assert path.stat().st_size > 10_000
    with open(path, "rb") as f:
        assert f.read(8) == b"\x89PNG\r\n\x1a\n"
