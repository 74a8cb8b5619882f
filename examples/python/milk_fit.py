"""Fit the size distributions of milk to its reduced-scattering spectrum (C2).

A measured spectrum is simulated here (the forward model of whole milk with
1 % noise, seeded) and fitted from the preset's initial guesses with the
volume fractions held at the composition's (as C2 §4 does: with them free
the fat mode runs off along a flat valley). The fit, the fitted size
distributions and the true ones are plotted; the standard errors and the
warnings say how well the spectrum constrains each parameter.

    python3 milk_fit.py [OUTPUT_DIR]
"""

import os
import sys
import warnings

import matplotlib.pyplot as plt
import numpy as np

import microscatter as ms


def main(out_dir):
    truth = [ms.mie.Mode("casein", 0.04, 0.1, 0.03), ms.mie.Mode("fat", 0.035, 0.7, 0.35)]
    wavelengths_nm = np.arange(465.0, 946.0, 10.0)
    clean = ms.mie.bulk(truth, wavelengths_nm).mus_prime_per_cm
    noisy = clean * (1 + 0.01 * np.random.default_rng(1).standard_normal(clean.size))
    spectrum = ms.mie.Spectrum(wavelengths_nm, noisy, sigma_per_cm=0.01 * clean)

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ms.FitWarning)  # printed below, from the result
        result = ms.mie.fit(spectrum, preset="whole-milk", starts=8, fix_v=True)
    print(f"{len(result.minima)} distinct minima; reduced chi2 {result.reduced_chi2:.3g}")
    for mode, true in zip(result.modes, truth):
        print(f"{mode.name:>7}: v = {mode.v:.4f} ± {mode.v_se:.1g} (true {true.v}), "
              f"mean = {mode.mean_um:.3f} ± {mode.mean_se_um:.1g} µm (true {true.mean_um}), "
              f"std = {mode.std_um:.3f} ± {mode.std_se_um:.1g} µm (true {true.std_um})")
    for warning in result.warnings:
        print("warning:", warning)

    fig, (ax_fit, ax_size) = plt.subplots(1, 2, figsize=(11, 4.2))
    ax_fit.plot(wavelengths_nm, noisy, "o", ms=3, label="measured (simulated)")
    ax_fit.plot(wavelengths_nm, result.fitted_per_cm, label="fit")
    for mode, part in zip(result.modes, result.mode_fitted_per_cm):
        ax_fit.plot(wavelengths_nm, part, "--", label=mode.name)
    ax_fit.set(xlabel="wavelength λ (nm)", ylabel="µ′s (cm⁻¹)", title="µ′s fit (C2 Eq 1)")
    ax_fit.legend()

    radii_um = np.geomspace(0.01, 5.0, 400)
    for fitted, true in zip(result.fitted_modes, truth):
        line, = ax_size.semilogx(radii_um, fitted.volume_frequency(radii_um) * radii_um,
                                 label=f"{fitted.name} (fit)")
        ax_size.semilogx(radii_um, true.volume_frequency(radii_um) * radii_um, ":",
                         color=line.get_color(), label=f"{true.name} (true)")
    ax_size.set(xlabel="radius r (µm)", ylabel="dv / d ln r", title="size distribution by volume")
    ax_size.legend()
    fig.tight_layout()
    path = os.path.join(out_dir, "milk_fit.png")
    fig.savefig(path, dpi=100)
    print("wrote", path)


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else ".")
