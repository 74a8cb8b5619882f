"""Benchmarks of the Python module (docs/benchmarks.md, "Python bindings").

1. A Mie µ′s spectrum, 2 modes (casein, milk fat) x 201 radii x 100
   wavelengths: through microscatter.mie (Kernel + mus_prime), the same in
   C++ (python_reference mie-kernel), and a vectorised numpy Lorenz-Mie
   written here (the algorithm miepython uses: Bohren & Huffman's BHMIE with
   a downward recurrence for the logarithmic derivative), on the same grid.
2. Table.eval of 10^6 directions against the C++ loop over TabulatedBsdf::Eval
   (python_reference bsdf-bench) on the same table and directions.

Medians of 3 in one run.

    PYTHONPATH=build/release/python /usr/bin/python3 tests/python/bench_python.py \
        build/release/tests/python/python_reference
"""

import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

import microscatter as ms

POINTS, WAVELENGTHS = 201, 100
R_MIN_UM, R_MAX_UM = 0.005, 5.0
MODES = [("casein", 0.04, 0.1, 0.03), ("fat", 0.015, 0.5, 0.4)]


def median_time(f, repeats=3):
    times, result = [], None
    for _ in range(repeats):
        start = time.perf_counter()
        result = f()
        times.append(time.perf_counter() - start)
    return statistics.median(times), result


def wavelengths_nm():
    return 465.0 + 480.0 * np.arange(WAVELENGTHS) / (WAVELENGTHS - 1)


def binding_spectrum(host):
    wl = wavelengths_nm()
    total = np.zeros(WAVELENGTHS)
    for name, v, mean, std in MODES:
        kernel = ms.mie.Kernel(ms.mie.default_index(name), host, wl, R_MIN_UM, R_MAX_UM,
                               POINTS)
        total += kernel.mus_prime(v, mean, std)
    return total


def numpy_qsca_g(m, x):
    """Qsca and g for arrays of relative index m and size parameter x (same
    shape), vectorised over the elements and over the series' terms."""
    m = np.asarray(m, dtype=np.complex128).ravel()
    x = np.asarray(x, dtype=np.float64).ravel()
    nstop = np.floor(x + 4.05 * np.cbrt(x) + 2).astype(int)  # Wiscombe's term count
    n_max = int(nstop.max())
    mx = m * x
    # D_n(mx) by the downward recurrence D_{n-1} = n/mx - 1/(D_n + n/mx),
    # started well above the last term.
    n_start = int(max(n_max, np.abs(mx).max())) + 16
    d = np.zeros((n_start + 1, x.size), dtype=np.complex128)
    for n in range(n_start, 0, -1):
        d[n - 1] = n / mx - 1.0 / (d[n] + n / mx)
    # ψ_n and ξ_n upward from n = 0, 1 (BHMIE).
    psi_prev, psi = np.sin(x), np.sin(x) / x - np.cos(x)
    xi_prev = psi_prev - 1j * np.cos(x)
    xi = psi - 1j * (np.cos(x) / x + np.sin(x))
    a = np.zeros((n_max + 1, x.size), dtype=np.complex128)
    b = np.zeros_like(a)
    # Past an element's own term count its recurrences overflow; those terms
    # are masked out below.
    overflow = np.errstate(over="ignore", invalid="ignore", divide="ignore")
    overflow.__enter__()
    for n in range(1, n_max + 1):
        t = d[n] / m + n / x
        a[n] = (t * psi - psi_prev) / (t * xi - xi_prev)
        t = d[n] * m + n / x
        b[n] = (t * psi - psi_prev) / (t * xi - xi_prev)
        xi_next = (2 * n + 1) / x * xi - xi_prev
        xi_prev, xi = xi, xi_next
        psi_prev, psi = psi, xi.real
    overflow.__exit__(None, None, None)
    n = np.arange(n_max + 1)[:, None]
    live = (n >= 1) & (n <= nstop[None, :])
    a = np.where(live, a, 0)
    b = np.where(live, b, 0)
    with np.errstate(divide="ignore", invalid="ignore"):
        qsca = 2 / x**2 * np.sum((2 * n + 1) * (np.abs(a)**2 + np.abs(b)**2), axis=0)
        nn = n[1:-1]
        cross = (nn * (nn + 2) / (nn + 1) * (a[1:-1] * np.conj(a[2:])
                                             + b[1:-1] * np.conj(b[2:])).real).sum(axis=0)
        own = ((2 * n[1:] + 1) / (n[1:] * (n[1:] + 1)) * (a[1:] * np.conj(b[1:])).real).sum(axis=0)
        g = 4 / (x**2 * qsca) * (cross + own)
    return qsca, g


def numpy_spectrum(host):
    wl = wavelengths_nm()
    n_host = host(wl).real
    r = np.exp(np.linspace(np.log(R_MIN_UM), np.log(R_MAX_UM), POINTS))
    step = np.log(R_MAX_UM / R_MIN_UM) / (POINTS - 1)
    weights = np.full(POINTS, step)
    weights[[0, -1]] /= 2  # trapezoid in ln r
    total = np.zeros(WAVELENGTHS)
    for name, v, mean, std in MODES:
        m = ms.mie.default_index(name)(550.0) / n_host  # constant particle index
        x = 2 * np.pi * r[None, :] * n_host[:, None] / wl[:, None] * 1e3
        qsca, g = numpy_qsca_g(np.broadcast_to(m[:, None], x.shape), x)
        k_um2 = ((1 - g) * qsca).reshape(x.shape) * np.pi * r[None, :]**2
        # Number density N(r) of the volume lognormal (C2 Eqs 3-4), by formula.
        beta2 = np.log(1 + (std / mean)**2)
        alpha = np.log(mean) - beta2 / 2
        volume = v / (r * np.sqrt(2 * np.pi * beta2)) * np.exp(
            -0.5 * (np.log(r) - alpha)**2 / beta2)
        number = volume / (4 / 3 * np.pi * r**3)
        total += 1e4 * k_um2 @ (number * r * weights)
    return total


def bench_mie(reference):
    host = ms.spectral.ior("water", extrapolate=True)
    t_binding, binding = median_time(lambda: binding_spectrum(host))
    t_numpy, peer = median_time(lambda: numpy_spectrum(host))
    out = subprocess.run([reference, "mie-kernel", str(POINTS), str(WAVELENGTHS)],
                         capture_output=True, text=True, check=True).stdout.split()
    t_cpp, cpp_first = float(out[0]), float.fromhex(out[1])
    assert binding[0] == cpp_first, "the binding must give the C++ numbers"
    diff = np.max(np.abs(peer / binding - 1))
    return t_binding, t_cpp, t_numpy, diff


def bench_eval(reference, n=1_000_000):
    table = ms.bsdf.simulate("sinusoid:amplitude_um=1,width_um=20,height_um=20",
                             "dielectric:1.5", mode="GM", theta_deg=[0, 20, 40, 60],
                             resolution=64, samples=2e5, backend="embree")
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "bench.bsdf")
        table.save(path)
        table = ms.bsdf.open(path)
        i = np.arange(n)
        z = 1 - (i + 0.5) / n
        rr = np.sqrt(np.maximum(0, 1 - z * z))
        phi = 2.399963229728653 * i
        wo = np.column_stack([rr * np.cos(phi), rr * np.sin(phi), z])
        wi = np.array([0.5, 0.0, np.sqrt(0.75)])
        table.eval(wi, wo[:10])  # sampling tables built before timing
        t_binding, values = median_time(lambda: table.eval(wi, wo))
        out = subprocess.run([reference, "bsdf-bench", path, str(n)], capture_output=True,
                             text=True, check=True).stdout.split()
        t_cpp, cpp_sum = float(out[0]), float.fromhex(out[1])
        assert np.isclose(values.sum(), cpp_sum, rtol=1e-12)
    return t_binding, t_cpp


def main():
    reference = sys.argv[1]
    print(f"machine: {platform.processor() or platform.machine()}, {os.cpu_count()} cores, "
          f"Python {platform.python_version()}, numpy {np.__version__}")
    t_binding, t_cpp, t_numpy, diff = bench_mie(reference)
    print(f"mie µ′s spectrum 2 modes x {POINTS} radii x {WAVELENGTHS} wavelengths:")
    print(f"  microscatter.mie {t_binding * 1e3:.1f} ms, C++ {t_cpp * 1e3:.1f} ms "
          f"(binding overhead {100 * (t_binding / t_cpp - 1):+.1f} %), "
          f"numpy Lorenz-Mie {t_numpy * 1e3:.0f} ms ({t_numpy / t_binding:.0f}x slower); "
          f"largest relative difference {diff:.1e}")
    t_binding, t_cpp = bench_eval(reference)
    print(f"bsdf eval of 10^6 directions: Table.eval {t_binding * 1e3:.0f} ms, "
          f"C++ loop {t_cpp * 1e3:.0f} ms ({100 * (t_binding / t_cpp - 1):+.1f} %)")


if __name__ == "__main__":
    main()
