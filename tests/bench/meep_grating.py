#!/usr/bin/python3
"""Rigorous reference for the wave-optics first bounce: the reflected
diffraction orders of a 2D sinusoidal perfect-conductor grating by Meep's
FDTD (Debian's python3-meep), against bsdfgen's WS (the Kirchhoff integral
by the facet integral) and against Kirchhoff's closed form
J_m²(kA(cosθi + cosθm)).

  scripts/meep_benchmark.sh [--resolution 80] [--quick]    (installs Meep, builds, runs:)
  tests/bench/meep_grating.py --bsdfgen build/release/bin/bsdfgen \
      [--out docs/benchmarks/meep_grating.dat] [--resolution 80] [--quick]

The grating h(x) = A·sin(2πx/Λ), Λ = 2 µm, at λ = 0.5 µm (orders m = −3..3),
for amplitudes A = 0.05 µm (slope 0.16, kA = 0.63; normal and 20°
incidence) and 0.15 µm (slope 0.47, kA = 1.9; normal incidence), both
polarisations (Ez: E along the
grooves, the Dirichlet/s case; Hz: the Neumann/p case). bsdfgen's result is
unpolarised (the mean of s and p), so it is compared with the mean of Meep's
two. Each line of the output: A, θi, m, Meep s, Meep p, Meep mean, bsdfgen WS,
Kirchhoff's J_m². Prints the L1 differences over the orders.

Meep: the cell is one period wide (Bloch-periodic at the incident wave's
k_x), PML above and below, the metal below h(x) as a material function
(staircased: the --resolution study says by how much), a narrow-band plane
wave source above the grating; a monitor between source and grating splits
the fields into the upward diffraction orders (reflection) and the downward
incident order by mode decomposition (DiffractedPlanewave), efficiency =
|upward order|² / |incident|², divided by a flat mirror's at the same
resolution and incidence.
"""
import argparse
import math
import os
import subprocess
import sys
import tempfile

import meep as mp
import numpy as np
from scipy.special import jv

PERIOD = 2.0
LAMBDA = 0.5


def meep_orders(amplitude, theta_deg, component, resolution):
    """Efficiencies of the reflected orders m = -3..3 (a dict)."""
    fcen = 1.0 / LAMBDA
    kx = fcen * math.sin(math.radians(theta_deg))
    dpml, gap = 1.0, 1.0
    sy = 2 * dpml + 2 * gap + 2 * amplitude + 0.5
    y_surface = -0.5 * sy + dpml + gap  # mean surface; metal below h
    y_monitor = y_surface + amplitude + 0.5 * gap
    y_source = y_surface + amplitude + gap

    def material(p):
        h = y_surface + amplitude * math.sin(2 * math.pi * p.x / PERIOD)
        return mp.metal if p.y < h else mp.air

    def amp(p):
        return np.exp(2j * math.pi * kx * p.x)

    sources = [
        mp.Source(
            mp.GaussianSource(fcen, fwidth=0.05 * fcen),
            component=component,
            center=mp.Vector3(0, y_source),
            size=mp.Vector3(PERIOD, 0),
            amp_func=amp,
        )
    ]
    sim = mp.Simulation(
        cell_size=mp.Vector3(PERIOD, sy),
        boundary_layers=[mp.PML(dpml, direction=mp.Y)],
        k_point=mp.Vector3(kx, 0, 0),
        sources=sources,
        material_function=material,
        resolution=resolution,
    )
    monitor = sim.add_mode_monitor(
        fcen, 0, 1, mp.ModeRegion(center=mp.Vector3(0, y_monitor), size=mp.Vector3(PERIOD, 0))
    )
    sim.run(until_after_sources=mp.stop_when_fields_decayed(25, component,
                                                            mp.Vector3(0, y_monitor), 1e-7))

    def power(m, direction):
        # Both polarisation labels: in 2D one of them holds the order.
        total = 0.0
        for s, p in ((1, 0), (0, 1)):
            res = sim.get_eigenmode_coefficients(
                monitor, mp.DiffractedPlanewave((m, 0, 0), mp.Vector3(0, 0, 1), s, p))
            total += abs(res.alpha[0, 0, direction]) ** 2
        return total

    incident = power(0, 1)  # downward (−y): the incident wave
    out = {}
    for m in range(-3, 4):
        sin_m = math.sin(math.radians(theta_deg)) + m * LAMBDA / PERIOD
        out[m] = power(m, 0) / incident if abs(sin_m) < 1 else 0.0
    sim.reset_meep()
    return out


def kirchhoff(amplitude, theta_deg, m):
    si = math.sin(math.radians(theta_deg))
    sin_m = si + m * LAMBDA / PERIOD
    if abs(sin_m) >= 1:
        return 0.0
    ci, cm = math.cos(math.radians(theta_deg)), math.sqrt(1 - sin_m * sin_m)
    k = 2 * math.pi / LAMBDA
    # The small-slope Kirchhoff efficiency of order m of a sinusoidal mirror
    # (Beckmann & Spizzichino), without an obliquity factor.
    return jv(m, k * amplitude * (ci + cm)) ** 2


def write_grating_obj(path, amplitude, chords=96, width=0.25):
    with open(path, "w") as f:
        f.write(f"# microscatter tiling 0 0 {PERIOD} {width} periodic\n")
        for j in range(2):
            for i in range(chords + 1):
                x = PERIOD * i / chords
                f.write(f"v {x:.9g} {width * j:.9g} "
                        f"{amplitude * math.sin(2 * math.pi * x / PERIOD):.9g}\n")
        n = chords + 1
        for i in range(chords):
            a, b, c, d = i + 1, i + 2, n + i + 2, n + i + 1
            f.write(f"f {a} {b} {c}\nf {a} {c} {d}\n")


def bsdfgen_orders(tool, amplitude, theta_deg, work):
    mesh = os.path.join(work, f"grating_{amplitude}.obj")
    write_grating_obj(mesh, amplitude)
    out = os.path.join(work, f"ws_{amplitude}_{theta_deg}.bsdf")
    csv = out + ".csv"
    subprocess.run([tool, "run", "--geometry", mesh, "--boundary", "periodic", "--mode", "WS",
                    "--integrator", "facet", "--material", "mirror:1", "--wavelengths", "500",
                    "--theta-i", str(theta_deg), "--coherence-sigma-um", "4", "--res", "65",
                    "--quiet", "-o", out], check=True, stdout=subprocess.DEVNULL,
                   stderr=subprocess.DEVNULL)
    subprocess.run([tool, "slice", out, "--theta-i", str(theta_deg), "--raw", "-o", csv],
                   check=True, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    rows = np.genfromtxt(csv, delimiter=",", skip_header=2, dtype=None, encoding=None)
    omega = 4.0 / (65 * 65)
    si = math.sin(math.radians(theta_deg))
    out_orders = {}
    for m in range(-3, 4):
        # Orders at direction cosine x = −sinθi + mλ/Λ (the light comes from
        # +x here: bsdfgen's φi = 0 puts ωi toward +x, so the specular lobe is at −x).
        x0 = -si + m * LAMBDA / PERIOD
        e = 0.0
        for r in rows:
            if r[0] != "upper":
                continue
            if abs(r[3] - x0) < 0.1 and abs(r[4]) < 0.1:
                e += r[9] * omega
        out_orders[-m] = e  # sign: bsdfgen's x axis against Meep's k_x
    return out_orders


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--bsdfgen", required=True, help="path of the bsdfgen tool")
    ap.add_argument("--out", default="docs/benchmarks/meep_grating.dat")
    ap.add_argument("--resolution", type=int, default=80, help="Meep pixels per µm")
    ap.add_argument("--quick", action="store_true", help="one case, low resolution")
    ap.add_argument("--convergence", default="",
                    help="comma-separated resolutions: Meep's orders for A = 0.05 um at "
                         "normal incidence at each, to see how far Meep is from converged")
    args = ap.parse_args()
    if not os.access(args.bsdfgen, os.X_OK):
        sys.exit(f"meep_grating: --bsdfgen {args.bsdfgen} is not an executable")
    mp.verbosity(0)
    if args.convergence:
        for res in [int(r) for r in args.convergence.split(",")]:
            rs = meep_orders(0.0, 0.0, mp.Ez, res)[0]
            rp = meep_orders(0.0, 0.0, mp.Hz, res)[0]
            s = meep_orders(0.05, 0.0, mp.Ez, res)
            p = meep_orders(0.05, 0.0, mp.Hz, res)
            mean = {m: 0.5 * (s[m] / rs + p[m] / rp) for m in range(4)}
            print(f"resolution {res}: flat {rs:.4f} {rp:.4f}; orders 0..3 (mean of s, p) "
                  + " ".join(f"{mean[m]:.5f}" for m in range(4)), flush=True)
        return
    cases = [(0.05, 0.0)] if args.quick else [(0.05, 0.0), (0.05, 20.0), (0.15, 0.0)]
    resolution = 40 if args.quick else args.resolution
    # A flat mirror at the same resolution and incidence: Meep's mode
    # decomposition over-reads its specular order by a discretisation factor
    # (1.105 at 40 pixels per µm, 1.025 at 80); the efficiencies are divided by it.
    flat = {}

    def reference(theta, component):
        if (theta, component) not in flat:
            flat[(theta, component)] = meep_orders(0.0, theta, component, resolution)[0]
        return flat[(theta, component)]

    lines = ["# A_um theta_deg m meep_s meep_p meep_mean bsdfgen_ws kirchhoff_jm2"]
    with tempfile.TemporaryDirectory() as work:
        for amplitude, theta in cases:
            s = meep_orders(amplitude, theta, mp.Ez, resolution)
            p = meep_orders(amplitude, theta, mp.Hz, resolution)
            rs, rp = reference(theta, mp.Ez), reference(theta, mp.Hz)
            s = {m: v / rs for m, v in s.items()}
            p = {m: v / rp for m, v in p.items()}
            ws = bsdfgen_orders(args.bsdfgen, amplitude, theta, work)
            l1_ws = l1_k = 0.0
            for m in range(-3, 4):
                mean = 0.5 * (s[m] + p[m])
                k = kirchhoff(amplitude, theta, m)
                lines.append(f"{amplitude} {theta} {m} {s[m]:.6f} {p[m]:.6f} {mean:.6f} "
                             f"{ws[m]:.6f} {k:.6f}")
                l1_ws += abs(ws[m] - mean)
                l1_k += abs(k - mean)
            print(f"A = {amplitude} um, theta_i = {theta} deg: L1 over the orders, "
                  f"bsdfgen WS vs Meep {l1_ws:.4f}, Kirchhoff J_m^2 vs Meep {l1_k:.4f}; "
                  f"Meep s+p energy {sum(s.values()):.4f} / {sum(p.values()):.4f}", flush=True)
    os.makedirs(os.path.dirname(args.out) or ".", exist_ok=True)
    with open(args.out + ".tmp", "w") as f:
        f.write("\n".join(lines) + "\n")
    os.replace(args.out + ".tmp", args.out)
    print(f"wrote {args.out}")


if __name__ == "__main__":
    main()
