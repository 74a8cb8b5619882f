#!/usr/bin/env python3
"""Per-patch hemispherical reflectance of two Klems-full WINDOW XML files.

Compares a bsdfgen export of Radiance's sawtooth test against another Klems
file of the same surface (e.g. the genBSDF result Radiance keeps as
test/renders/sawtooth.xml). `--mirror-x` maps patch (theta, phi) of the
first file to (theta, 180 - phi) of the second: for a profile whose rise
faces the other way.

    klems_sawtooth.py ours.xml reference.xml [--mirror-x]
"""
import argparse
import math
import xml.etree.ElementTree as ET

NS = {"w": "http://windows.lbl.gov"}
EDGES = [0, 5, 15, 25, 35, 45, 55, 65, 75, 90]
NPHI = [1, 8, 16, 20, 24, 24, 24, 16, 12]


def patches():
    out = []
    for b, n in enumerate(NPHI):
        c0, c1 = math.cos(math.radians(EDGES[b])), math.cos(math.radians(EDGES[b + 1]))
        theta = 0.0 if b == 0 else 0.5 * (EDGES[b] + EDGES[b + 1])
        for k in range(n):
            out.append((theta, 360.0 * k / n, math.pi * (c0 * c0 - c1 * c1) / n))
    return out


def reflection_back(path):
    root = ET.parse(path).getroot()
    for wd in root.iter("{http://windows.lbl.gov}WavelengthData"):
        if wd.find("w:Wavelength", NS).text != "Visible":
            continue
        block = wd.find("w:WavelengthDataBlock", NS)
        if block.find("w:WavelengthDataDirection", NS).text == "Reflection Back":
            return [float(v) for v in block.find("w:ScatteringData", NS).text.replace(",", " ").split()]
    raise SystemExit(f"{path}: no Visible Reflection Back matrix")


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("ours")
    parser.add_argument("reference")
    parser.add_argument("--mirror-x", action="store_true")
    args = parser.parse_args()
    p = patches()
    n = len(p)
    a, b = reflection_back(args.ours), reflection_back(args.reference)
    if len(a) != n * n or len(b) != n * n:
        raise SystemExit("both files must hold Klems Full matrices (145 x 145)")
    hemi = lambda m, i: sum(m[o * n + i] * p[o][2] for o in range(n))

    def partner(i):
        if not args.mirror_x:
            return i
        theta, phi, _ = p[i]
        for j, (t, f, _) in enumerate(p):
            if t == theta and abs(((180.0 - phi) - f + 720.0) % 360.0) < 1e-6:
                return j
        return i

    diffs = [hemi(a, i) - hemi(b, partner(i)) for i in range(n)]
    mean_a = sum(hemi(a, i) for i in range(n)) / n
    mean_b = sum(hemi(b, i) for i in range(n)) / n
    worst = max(range(n), key=lambda i: abs(diffs[i]))
    print(f"hemispherical reflectance, mean over the 145 incident patches: ours {mean_a:.4f}, "
          f"reference {mean_b:.4f}")
    print(f"per patch |difference|: mean {sum(abs(d) for d in diffs) / n:.4f}, "
          f"max {abs(diffs[worst]):.4f} (patch {worst}: theta {p[worst][0]:g}, phi {p[worst][1]:g})")


if __name__ == "__main__":
    main()
