// Internal entry points of sphere.cpp shared with the size-distribution code:
// the coefficient recurrences without input checks or allocation per call.
#pragma once

#include <complex>
#include <vector>

namespace microscatter::mie::internal {

// Reused buffers (one per thread of work).
template <typename X>
struct MieScratch {
    std::vector<std::complex<double>> d;
    std::vector<double> d_real;  // D_n for a real index and size parameter
    std::vector<X> psi;
    std::vector<std::complex<double>> a, b;
};

// a_n, b_n, n = 1..terms, for a relative index m (Im m >= 0) and a real or
// complex size parameter; no small-particle series, no checks.
template <typename X>
void ComputeCoefficientsGeneral(std::complex<double> m, X x, int terms, MieScratch<X>& scratch,
                                std::complex<double>* a, std::complex<double>* b);

// The same for a real index and size parameter in real arithmetic (D_n, ψ,
// χ real; a_n = P/(P − iQ) with one real division).
void ComputeCoefficientsReal(double m, double x, int terms, MieScratch<double>& scratch,
                             std::complex<double>* a, std::complex<double>* b);

struct QscaG {
    double qext = 0.0;
    double qsca = 0.0;
    double g = 0.0;
};

// Qext, Qsca and g of a sphere in a non-absorbing host (small-particle series
// below |m|x = 0.1); inputs already validated.
QscaG FastQscaG(std::complex<double> m, double x, MieScratch<double>& scratch);

}  // namespace microscatter::mie::internal
