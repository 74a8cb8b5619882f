// Reading a single-azimuth (isotropic) table between its incident slices by
// displacement, for exporters that resample it at arbitrary incidence
// (merl.cpp, ttree.cpp). Each bracketing slice θk is read at wo shifted by
// the change of the mirror direction from wi to that slice's wi, so a sharp
// specular peak moves with wi instead of fading out at one slice's position
// and in at the next: TabulatedBsdf's linear blend leaves two ghost peaks up
// to half a slice step apart, which fine output bins then read as energy
// where there is none (docs/formats/merl.md gives the measurements).
// Transmitted directions (wo on the other side) are read by the blend.
#pragma once

#include <vector>

#include "microscatter/bsdf/tabulated.h"

namespace microscatter::bsdf {

class DisplacedEval {
  public:
    DisplacedEval(const TabulatedBsdf& bsdf, bool from_below);
    double operator()(const Direction& wi, const Direction& wo, double wavelength_nm) const;

  private:
    const TabulatedBsdf& bsdf_;
    bool from_below_;
    std::vector<double> thetas_;  // the side's distinct θ, increasing
};

}  // namespace microscatter::bsdf
