// Radiance / WINDOW XML tensor trees (docs/formats/radiance-ttree.md): the
// variable-resolution BSDF Radiance's genBSDF writes with -t3, on the
// Shirley–Chiu concentric map, reduced to a target error. Isotropic
// (TensorTree3) only; the writer resamples a TabulatedBsdf, the reader and
// lookup repeat Radiance's loader (src/common/bsdf_t.c) so that tests and
// `bsdfgen info` see what Radiance sees.
#pragma once

#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "microscatter/bsdf/klems.h"
#include "microscatter/bsdf/tabulated.h"

namespace microscatter::bsdf {

// A node of a tree over [0, 1)³: a branch of 8 children (child index bit i
// set for the upper half along dimension i), or a leaf grid of 2^(3·log2)
// values, dimension 0 the slowest (bsdf_t.c SDlookupTre).
struct TensorTreeNode {
    int log2 = 0;  // leaf: grid resolution 2^log2 per dimension; branch: -1
    std::vector<float> values;
    std::vector<TensorTreeNode> children;

    bool branch() const { return log2 < 0; }
    // The value at a position in [0, 1)³ (no interpolation).
    double Lookup(const std::array<double, 3>& pos) const;
    std::size_t LeafCount() const;
};

struct TensorTreeBlock {
    std::string direction;  // "Reflection Back", ... as in KlemsMatrix
    std::string component;  // "Visible" (CIE Y), "CIE-u", "CIE-v" (u', v')
    TensorTreeNode root;
};

struct TensorTreeDocument {
    std::string material_name;
    double thickness_mm = 0.0;
    std::string comment;
    std::vector<TensorTreeBlock> blocks;
    const TensorTreeBlock* Find(std::string_view direction, std::string_view component) const;
};

struct TensorTreeOptions {
    // Leaf grid before reduction: 2^log2 per dimension (genBSDF -t3 N).
    int log2_resolution = 6;
    // Reduction: 8 sibling leaves merge into their mean where each lies
    // within this relative error of it (of at least 1e-3 of the block's
    // largest value); a merge keeps the sum over its leaves, and moves any
    // one incident row's hemispherical sum by at most this relative error.
    double tree_error = 0.01;
    spectral::Illuminant illuminant = spectral::Illuminant::kE;
    KlemsExportOptions::Sides sides = KlemsExportOptions::Sides::kBoth;
    // The export is refused (nothing written) when, at any of the table's
    // incident directions up to 80°, the tree's hemispherical sum (Y)
    // differs from the slice's energy by more than this.
    double tolerance = 0.02;
    void Validate() const;
};

// InvalidArgument before work: no side asked for, or a side whose incident
// directions lie at more than one azimuth (an anisotropic table needs
// TensorTree4, which is not written).
void CheckTensorTreeExportable(const BsdfTable& table, const TensorTreeOptions& options);

// The trees of the table (Visible, CIE-u, CIE-v per side and hemisphere).
TensorTreeDocument MakeTensorTreeDocument(const TabulatedBsdf& bsdf,
                                          const TensorTreeOptions& options);

// Radiance's query for a TensorTree3 block (bsdf_t.c SDqueryTre): in_vec
// toward the source, out_vec away from the surface, both unit.
double TensorTreeEval(const TensorTreeBlock& block, const Direction& in_vec,
                      const Direction& out_vec);
// Σ over the outgoing cells of value × π/4^log2 for light at θ (deg) from
// the block's side: the hemispherical reflectance or transmittance.
double TensorTreeHemispherical(const TensorTreeBlock& block, double theta_deg, int resolution);

std::string TensorTreeXml(const TensorTreeDocument& document);
void WriteTensorTreeFile(const std::string& path, const TensorTreeDocument& document);
// DataError naming the file and what is wrong (as bsdf_t.c refuses it).
TensorTreeDocument ParseTensorTreeXml(std::string_view text, const std::string& origin);
TensorTreeDocument ReadTensorTreeFile(const std::string& path);
std::string DescribeTensorTree(const TensorTreeDocument& document);

// The Shirley–Chiu concentric map (JGT 1997) as Radiance's disk2square.c
// defines it: the unit square to the unit disk, area-preserving.
std::array<double, 2> SquareToDisk(double u, double v);
std::array<double, 2> DiskToSquare(double x, double y);

}  // namespace microscatter::bsdf
