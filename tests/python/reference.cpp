// The C++ side of the Python tests: calls the libraries directly on inputs
// read from stdin and prints the results as hexadecimal floats (%a), so the
// tests can require the binding's numbers to be the same to the last bit.
// It also times the C++ loop the binding's vectorised eval is compared with.
//
//   python_reference bsdf FILE.bsdf       lines: wi(3) wo(3) λ u(3)
//                                         -> eval pdf ok wo(3) pdf weight
//   python_reference brdf MODEL           the same for brdf::MakeModel(MODEL)
//   python_reference fresnel              lines: cos_i n1(re im) n2(re im)
//                                         -> Rs Rp Ts Tp r_s(re im) r_p(re im)
//   python_reference xyz FILE.csv         -> X Y Z r g b (D65, CIE 1931)
//   python_reference bsdf-bench FILE N    seconds of N Eval calls (median of 3)
//   python_reference mie-kernel P W       seconds (median of 3) of the casein and
//                                         fat kernels, P radii in [0.005, 5] µm x W
//                                         wavelengths in [465, 945] nm, in water
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <string>
#include <vector>

#include "microscatter/brdf/model.h"
#include "microscatter/bsdf/file.h"
#include "microscatter/bsdf/tabulated.h"
#include "microscatter/core/error.h"
#include "microscatter/mie/distribution.h"
#include "microscatter/mie/presets.h"
#include "microscatter/spectral/colour.h"
#include "microscatter/spectral/fresnel.h"
#include "microscatter/spectral/spectrum.h"

namespace bs = microscatter::bsdf;
namespace mb = microscatter::brdf;
namespace sp = microscatter::spectral;

namespace {

std::vector<double> ReadRow(const std::string& line) {
    std::vector<double> v;
    std::istringstream ss(line);
    std::string field;
    while (ss >> field) v.push_back(std::strtod(field.c_str(), nullptr));
    return v;
}

template <typename F>
void ForEachRow(std::size_t fields, F f) {
    std::string line;
    while (std::getline(std::cin, line)) {
        const std::vector<double> v = ReadRow(line);
        if (v.size() != fields) {
            std::fprintf(stderr, "python_reference: expected %zu fields, got %zu\n", fields,
                         v.size());
            std::exit(2);
        }
        f(v);
    }
}

void Bsdf(const std::string& path) {
    const bs::TabulatedBsdf bsdf(bs::ReadBsdfFile(path));
    ForEachRow(10, [&](const std::vector<double>& v) {
        const bs::Direction wi{v[0], v[1], v[2]}, wo{v[3], v[4], v[5]};
        const auto s = bsdf.Sample(wi, v[6], {v[7], v[8], v[9]});
        std::printf("%a %a %d %a %a %a %a %a\n", bsdf.Eval(wi, wo, v[6]), bsdf.Pdf(wi, wo, v[6]),
                    s ? 1 : 0, s ? s->wo.x : 0.0, s ? s->wo.y : 0.0, s ? s->wo.z : 0.0,
                    s ? s->pdf : 0.0, s ? s->weight : 0.0);
    });
}

void Brdf(const std::string& model) {
    mb::ModelOptions options;
    options.model = model;
    const auto brdf = mb::MakeModel(options);
    ForEachRow(10, [&](const std::vector<double>& v) {
        const mb::Vec3 wi{v[0], v[1], v[2]}, wo{v[3], v[4], v[5]};
        const auto s = brdf->Sample(wi, {v[7], v[8], v[9]}, v[6]);
        std::printf("%a %a %d %a %a %a %a %a\n", brdf->Eval(wi, wo, v[6]), brdf->Pdf(wi, wo, v[6]),
                    s ? 1 : 0, s ? s->wo.x : 0.0, s ? s->wo.y : 0.0, s ? s->wo.z : 0.0,
                    s ? s->pdf : 0.0, s ? s->weight : 0.0);
    });
}

void Fresnel() {
    ForEachRow(5, [](const std::vector<double>& v) {
        const std::complex<double> n1{v[1], v[2]}, n2{v[3], v[4]};
        const sp::FresnelPower p = sp::FresnelReflectanceTransmittance(v[0], n1, n2);
        const sp::FresnelAmplitudes a = sp::FresnelAmplitude(v[0], n1, n2);
        std::printf("%a %a %a %a %a %a %a %a\n", p.reflectance_s, p.reflectance_p,
                    p.transmittance_s, p.transmittance_p, a.r_s.real(), a.r_s.imag(), a.r_p.real(),
                    a.r_p.imag());
    });
}

void Xyz(const std::string& path) {
    const sp::SampledSpectrum s = sp::SampledSpectrum::ReadCsv(path);
    const sp::Xyz xyz = sp::SpectrumToXyz(s);
    const sp::Rgb rgb = sp::SpectrumToLinearSrgb(s);
    std::printf("%a %a %a %a %a %a\n", xyz.x, xyz.y, xyz.z, rgb.r, rgb.g, rgb.b);
}

// The loop the binding's Table.eval runs, over the same directions as the
// benchmark script: wi fixed at 30°, wo on a golden-angle spiral.
void BsdfBench(const std::string& path, long n) {
    const bs::TabulatedBsdf bsdf(bs::ReadBsdfFile(path));
    std::vector<bs::Direction> wo(static_cast<std::size_t>(n));
    for (long i = 0; i < n; ++i) {
        const double z = 1.0 - (double(i) + 0.5) / double(n);
        const double r = std::sqrt(std::max(0.0, 1.0 - z * z));
        const double phi = 2.399963229728653 * double(i);
        wo[std::size_t(i)] = {r * std::cos(phi), r * std::sin(phi), z};
    }
    const bs::Direction wi{0.5, 0.0, std::sqrt(0.75)};
    std::vector<double> times;
    double sum = 0.0;
    for (int rep = 0; rep < 3; ++rep) {
        const auto start = std::chrono::steady_clock::now();
        for (const auto& d : wo) sum += bsdf.Eval(wi, d, 550.0);
        times.push_back(
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    }
    std::sort(times.begin(), times.end());
    std::printf("%.6f %a\n", times[1], sum / 3.0);
}

// The µ′s spectrum of two modes on fixed kernels, as the benchmark computes
// it through the binding (mie.Kernel, then mus_prime per mode).
void MieKernel(int points, int wavelengths) {
    std::vector<double> wl(static_cast<std::size_t>(wavelengths));
    for (int i = 0; i < wavelengths; ++i) {
        wl[std::size_t(i)] = 465.0 + 480.0 * double(i) / double(std::max(1, wavelengths - 1));
    }
    auto water = sp::ParseIorSpec("water", {true});
    const auto casein = microscatter::mie::DefaultIndexForMode("casein");
    const auto fat = microscatter::mie::DefaultIndexForMode("fat");
    std::vector<double> times, total(wl.size());
    for (int rep = 0; rep < 3; ++rep) {
        const auto start = std::chrono::steady_clock::now();
        const microscatter::mie::ReducedScatteringKernel kc(*casein, *water, wl, 0.005, 5.0,
                                                            points);
        const microscatter::mie::ReducedScatteringKernel kf(*fat, *water, wl, 0.005, 5.0, points);
        std::vector<double> a(wl.size()), b(wl.size());
        kc.MusPrime(0.04, 0.1, 0.03, a.data());
        kf.MusPrime(0.015, 0.5, 0.4, b.data());
        for (std::size_t i = 0; i < wl.size(); ++i) total[i] = a[i] + b[i];
        times.push_back(
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
    }
    std::sort(times.begin(), times.end());
    std::printf("%.6f %a\n", times[1], total[0]);
}

}  // namespace

int main(int argc, char** argv) {
    try {
        const std::string command = argc > 1 ? argv[1] : "";
        if (command == "bsdf" && argc == 3) {
            Bsdf(argv[2]);
        } else if (command == "brdf" && argc == 3) {
            Brdf(argv[2]);
        } else if (command == "fresnel" && argc == 2) {
            Fresnel();
        } else if (command == "xyz" && argc == 3) {
            Xyz(argv[2]);
        } else if (command == "mie-kernel" && argc == 4) {
            MieKernel(std::atoi(argv[2]), std::atoi(argv[3]));
        } else if (command == "bsdf-bench" && argc == 4) {
            BsdfBench(argv[2], std::atol(argv[3]));
        } else {
            std::fprintf(stderr, "usage: see the comment at the top of reference.cpp\n");
            return 2;
        }
    } catch (const microscatter::Error& e) {
        std::fprintf(stderr, "python_reference: error: %s\n", e.what());
        return 1;
    }
    return 0;
}
