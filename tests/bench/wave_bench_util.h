// Shared by the wave-optics benchmarks: the demo's HEMISPHERES tile, its
// options, and the errors of one table against another.
#pragma once

#include <algorithm>
#include <cmath>
#include <utility>
#include <vector>

#include "microscatter/bsdf/simulate.h"
#include "microscatter/microgeom/procedural.h"

namespace microscatter::bench {

namespace bs = microscatter::bsdf;
namespace mg = microscatter::microgeom;

// Relative L2 error over every bin and wavelength of `a` against `reference`,
// and the worst relative error in the reference's brightest bins holding
// 90 % of its energy.
struct SliceErrors {
    double relative_l2 = 0.0, worst_bright = 0.0;
};
inline SliceErrors Errors(const bs::BsdfTable& a, const bs::BsdfTable& reference) {
    double num = 0.0, den = 0.0, total = 0.0;
    std::vector<std::pair<double, double>> values;
    for (std::size_t k = 0; k < reference.slices.size(); ++k) {
        const bs::Slice& s = a.slices.at(k);
        const bs::Slice& r = reference.slices.at(k);
        for (std::size_t b = 0; b < r.direct.size(); ++b) {
            num += (s.Value(b) - r.Value(b)) * (s.Value(b) - r.Value(b));
            den += r.Value(b) * r.Value(b);
            values.emplace_back(r.Value(b), s.Value(b));
            total += r.Value(b);
        }
    }
    SliceErrors e;
    e.relative_l2 = std::sqrt(num / den);
    std::sort(values.rbegin(), values.rend());
    double acc = 0.0;
    for (const auto& [ref, got] : values) {
        if (acc > 0.9 * total) break;
        acc += ref;
        e.worst_bright = std::max(e.worst_bright, std::abs(got - ref) / ref);
    }
    return e;
}

inline const mg::Mesh& Hemispheres() {
    static const mg::Mesh mesh =
        mg::Generate(mg::DefaultProceduralParams(mg::ProceduralKind::kHemispheres));
    return mesh;
}

inline bs::SimulationOptions HemispheresOptions(int res, std::vector<double> wavelengths) {
    bs::SimulationOptions o;
    o.mode = bs::Mode::kWS;
    o.incident = {bs::IncidentDirection{30.0, 0.0}};
    o.grid = bs::OutgoingGrid{res, res};
    o.wavelengths_nm = std::move(wavelengths);
    o.boundary = bs::Boundary::kPeriodic;
    o.threads = 2;
    return o;
}

}  // namespace microscatter::bench
