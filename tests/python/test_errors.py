"""The libraries' error kinds as Python exceptions, with the CLIs' messages."""

import pytest

import microscatter as ms


def _cli_error(run_cli, *args):
    proc = run_cli(*args, check=False)
    assert proc.returncode != 0
    prefix = f"{args[0]}: error: "
    message = proc.stderr[proc.stderr.index(prefix) + len(prefix):]
    return proc.returncode, message.rstrip("\n")


def test_invalid_argument_is_value_error_with_the_same_message(run_cli):
    code, message = _cli_error(run_cli, "mie-fit", "sphere", "--m", "1.5", "--x", "-1")
    assert code == 1
    with pytest.raises(ValueError) as e:
        ms.mie.efficiencies(1.5, -1.0)
    assert str(e.value) == message
    assert type(e.value) is ValueError


def test_io_error_is_os_error_with_the_same_message(run_cli, tmp_path):
    missing = tmp_path / "missing.csv"
    code, message = _cli_error(run_cli, "mie-fit", "fit", missing, "--preset", "milk")
    assert code == 3
    with pytest.raises(OSError) as e:
        ms.mie.fit(str(missing), preset="milk")
    assert str(e.value) == message


def test_data_error_is_a_value_error_subclass(run_cli, tmp_path):
    bad = tmp_path / "bad.csv"
    bad.write_text("wavelength_nm,mus_prime_per_cm\n500,10\n490,11\n")
    code, message = _cli_error(run_cli, "mie-fit", "fit", bad, "--preset", "milk")
    assert code == 1
    with pytest.raises(ms.DataError) as e:
        ms.mie.fit(str(bad), preset="milk")
    assert str(e.value) == message
    assert isinstance(e.value, ValueError)
    with pytest.raises(ms.DataError, match="not a readable OpenEXR"):
        ms.bsdf.open(str(bad))


def test_backend_failure_is_backend_error(run_cli, tmp_path):
    code, message = _cli_error(run_cli, "bsdfgen", "run", "--generate", "flat",
                               "--backend", "opencl", "--device", "no-such-device",
                               "--res", 8, "--samples", 100, "--quiet",
                               "-o", tmp_path / "never.bsdf")
    assert code == 4
    with pytest.raises(ms.BackendError) as e:
        ms.bsdf.simulate("flat", backend="opencl", device="no-such-device", resolution=8,
                         samples=100)
    assert str(e.value) == message
    assert isinstance(e.value, RuntimeError) and not isinstance(e.value, ValueError)
    assert ms.BackendError.__module__ == "microscatter"


def test_array_arguments_are_named():
    import numpy as np

    with pytest.raises(ValueError, match="^x: element 1 is nan"):
        ms.mie.efficiencies(1.5, [1.0, np.nan])
    with pytest.raises(ValueError, match="^x: expected real numbers, got complex"):
        ms.mie.efficiencies(1.5, 1 + 1j)
    with pytest.raises(ValueError, match="^m: expected a number"):
        ms.mie.efficiencies("glass", 1.0)
    with pytest.raises(ValueError, match="^m, x: shapes cannot be broadcast"):
        ms.mie.efficiencies([1.5, 1.6], [1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match=r"^mu: element 0 is 2 \(cos θ must lie in \[-1, 1\]\)"):
        ms.mie.amplitudes(1.5, 1.0, [2.0])
    with pytest.raises(ValueError, match="^mus_prime_per_cm: 1 values for 2 wavelengths"):
        ms.mie.Spectrum([500.0, 600.0], [1.0])
    with pytest.raises(ValueError, match="array:2"):  # unsorted, named as row 2
        ms.mie.Spectrum([600.0, 500.0], [1.0, 2.0])
    with pytest.raises(ValueError, match="^method: 'lbfgs'"):
        ms.mie.fit(ms.mie.Spectrum([500.0, 600.0], [1.0, 2.0]), preset="milk", method="lbfgs")
    with pytest.raises(ValueError, match="^modes: give at least one"):
        ms.mie.bulk([], [500.0])
    with pytest.raises(ValueError, match="^host: expected a spectral.Ior, a number"):
        ms.mie.bulk([ms.mie.Mode("casein", 0.04, 0.1, 0.03)], [500.0], host={})
    with pytest.raises(ValueError, match="^index: expected one refractive index"):
        ms.mie.Mode("x", 0.01, 0.1, 0.03, index=[1.4, 1.5])
    # numpy scalars are numbers too
    assert ms.mie.Mode("x", 0.01, 0.1, 0.03, index=np.float32(1.5)).index(500.0) == 1.5 + 0j
    assert ms.mie.Mode("x", 0.01, 0.1, 0.03, index=np.int64(2)).index(500.0) == 2
