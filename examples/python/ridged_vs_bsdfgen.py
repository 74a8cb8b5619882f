"""bsdfgen's tabulated BSDF of a ridged surface against C3's analytic ridged BRDF.

The microgeometry is C3's sawtooth (ridge angle θr = 10°, pitch 100 µm, a
vertical back wall) in glass; the analytic model (brdf/ridged.h) is the same
surface with Beckmann-rough pitch faces and no subsurface term (ρd = 0).
Light comes across the ridges (φi = 90°); the plot compares the in-plane
cut of both BRDFs and prints their directional reflectances.

Frames: microgeom's ridged mesh tilts its pitch faces towards -y (normal
cos θr n - sin θr v, procedural.h), brdf's ridged model towards +v (normal
(0, sin θr, cos θr), ridged.h); the model is evaluated with y mirrored so
that both describe the same surface.

    python3 ridged_vs_bsdfgen.py [OUTPUT_DIR]
"""

import os
import sys

import matplotlib.pyplot as plt
import numpy as np

import microscatter as ms


def main(out_dir):
    theta_r = 10.0
    mesh = ms.microgeom.generate("ridged", ridge_angle_deg=theta_r, pitch_um=100.0,
                                 width_um=400.0, height_um=400.0)
    thetas = [10.0, 30.0, 50.0]
    table = ms.bsdf.simulate(mesh, "dielectric:1.5", mode="GM", theta_deg=thetas, phi_deg=90.0,
                             resolution=64, samples=2e5, backend="embree")
    analytic = ms.brdf.ridged(theta_r_deg=theta_r, alpha_u=0.05, alpha_v=0.05, eta=1.5,
                              rho_d=0.0)

    rng = np.random.default_rng(2)
    sin_o = np.linspace(-0.99, 0.99, 199)  # the cut x = 0 across the ridges
    wo = np.column_stack([np.zeros_like(sin_o), sin_o, np.sqrt(1 - sin_o**2)])
    fig, axes = plt.subplots(1, len(thetas), figsize=(4.2 * len(thetas), 3.8), sharey=True)
    for i, theta in enumerate(thetas):
        t = np.radians(theta)
        wi = np.array([0.0, np.sin(t), np.cos(t)])
        tabulated = table.eval(wi, wo)
        mirror = np.array([1.0, -1.0, 1.0])  # the mesh's y is the model's -v
        model = analytic.eval(wi * mirror, wo * mirror)
        # Directional reflectance: the mean sampling weight of the model, and
        # the table's reflected energy terms.
        s = analytic.sample(wi * mirror, rng.random((20000, 3)))
        albedo_model = np.where(s["valid"], s["weight"], 0.0).mean()
        e = table.energy
        albedo_table = e["reflected_direct"][i, 0] + e["reflected_indirect"][i, 0]
        print(f"theta_i {theta:4.0f}°: reflectance bsdfgen {albedo_table:.4f}, "
              f"analytic ridged {albedo_model:.4f}")
        ax = axes[i]
        ax.semilogy(np.degrees(np.arcsin(sin_o)), np.maximum(tabulated, 1e-4), label="bsdfgen GM")
        ax.semilogy(np.degrees(np.arcsin(sin_o)), np.maximum(model, 1e-4), "--",
                    label="ridged (C3), ρd = 0")
        ax.set(title=f"θi = {theta:.0f}°, across the ridges", xlabel="θo in the plane (deg)")
    axes[0].set_ylabel("f (1/sr)")
    axes[0].legend()
    fig.tight_layout()
    path = os.path.join(out_dir, "ridged_vs_bsdfgen.png")
    fig.savefig(path, dpi=100)
    print("wrote", path)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else ".")
