"""The BSDF of a sinusoidal glass surface (C4 Eq 3), its slices plotted.

Simulates z = A sin(2πx/λu) sin(2πy/λv) in glass with geometric optics
(all bounces) at three incident angles and shows each slice's two
hemispheres (reflection, transmission) in the orthographic projection of
C5 Eq 11.

    python3 sinusoid_bsdf.py [OUTPUT_DIR]
"""

import os
import sys

import matplotlib.pyplot as plt
import numpy as np

import microscatter as ms


def main(out_dir):
    mesh = ms.microgeom.generate("sinusoid", amplitude_um=1.0, wavelength_u_um=10.0,
                                 wavelength_v_um=10.0, width_um=20.0, height_um=20.0)
    print(mesh)
    thetas = [0.0, 30.0, 60.0]
    table = ms.bsdf.simulate(mesh, "dielectric:1.5", mode="GM", theta_deg=thetas,
                             resolution=64, samples=4e5, backend="embree")
    energy = table.energy
    reflected = energy["reflected_direct"] + energy["reflected_indirect"]
    for i, theta in enumerate(thetas):
        print(f"theta_i {theta:4.0f}°: reflected {reflected[i, 0]:.4f}")

    fig, axes = plt.subplots(2, len(thetas), figsize=(3.6 * len(thetas), 7))
    for i, theta in enumerate(thetas):
        values = table.slice(i, term="value")[..., 0]  # (hemisphere, H, W)
        for h, name in enumerate(["reflection (BRDF)", "transmission (BTDF)"]):
            image = np.log10(np.maximum(values[h], 1e-4))
            ax = axes[h, i]
            shown = ax.imshow(image, extent=(-1, 1, -1, 1), cmap="magma", vmin=-4)
            ax.set_title(f"θi = {theta:.0f}°, {name}", fontsize=9)
            ax.set_xlabel("x = sin θo cos φo")
            if i == 0:
                ax.set_ylabel("y = sin θo sin φo")
    fig.colorbar(shown, ax=axes, shrink=0.6, label="log₁₀ f (1/sr)")
    path = os.path.join(out_dir, "sinusoid_bsdf.png")
    fig.savefig(path, dpi=90)
    print("wrote", path)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else ".")
