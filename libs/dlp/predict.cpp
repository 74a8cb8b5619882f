// Printed-surface prediction (predict.h).
#include "microscatter/dlp/predict.h"

#include <fmt/format.h>

#include <algorithm>
#include <cmath>

#include "microscatter/core/error.h"
#include "microscatter/microgeom/noise.h"

namespace microscatter::dlp {

std::vector<std::uint8_t> PatternLayer(const Pattern& pattern, int width, int height,
                                       double pitch_um, double layer_um, const GrayOptions& gray) {
    CheckPattern(pattern, layer_um);
    if (width < 1 || height < 1 || !(pitch_um > 0)) {
        throw InvalidArgument(fmt::format("pattern layer {}×{} pixels of {} µm: all must be > 0",
                                          width, height, pitch_um));
    }
    std::vector<float> coverage(static_cast<std::size_t>(width) * height);
    for (int j = 0; j < height; ++j) {
        for (int i = 0; i < width; ++i) {
            // Image row 0 at the top, y up (slice.h).
            const double x = (i + 0.5) * pitch_um, y = (height - 1 - j + 0.5) * pitch_um;
            const double p = PatternValue(pattern, x, y, 0.5 * layer_um, layer_um);
            coverage[static_cast<std::size_t>(j) * width + i] =
                static_cast<float>(1.0 - pattern.depth * (1.0 - p));
        }
    }
    return QuantizeLayer(coverage, width, height, gray, layer_um);
}

microgeom::Heightmap PredictSurface(const std::vector<std::uint8_t>& image, int width, int height,
                                    double pitch_um, double layer_um,
                                    const PredictOptions& options) {
    CheckGrayOptions(options.gray);
    if (width < 1 || height < 1 || image.size() != static_cast<std::size_t>(width) * height) {
        throw InvalidArgument(fmt::format("predict: an image of {}×{} needs {} values, got {}",
                                          width, height, static_cast<std::size_t>(width) * height,
                                          image.size()));
    }
    if (!(pitch_um > 0 && layer_um > 0 && std::isfinite(pitch_um) && std::isfinite(layer_um))) {
        throw InvalidArgument(
            fmt::format("predict: pitch {} µm and layer {} µm must be > 0", pitch_um, layer_um));
    }
    if (!(options.ground_scale >= 0 && std::isfinite(options.ground_scale))) {
        throw InvalidArgument(
            fmt::format("predict: ground noise scale {} must be >= 0", options.ground_scale));
    }
    microgeom::Heightmap map = microgeom::MakeHeightmap(width, height, pitch_um, pitch_um);
    map.source = "predicted surface";
    std::vector<float> ground;
    if (options.ground_scale > 0) {
        std::vector<microgeom::Vec3f> points;
        points.reserve(image.size());
        for (int j = 0; j < height; ++j) {
            for (int i = 0; i < width; ++i) {
                points.push_back(
                    {static_cast<float>(map.X_um(i)), static_cast<float>(map.Y_um(j)), 0.0f});
            }
        }
        ground =
            microgeom::EvaluateNoiseField(microgeom::PrinterGroundNoise(), options.seed, points);
    }
    for (std::size_t p = 0; p < image.size(); ++p) {
        double f = PrintedFraction(options.gray, image[p], layer_um);
        if (!ground.empty()) f += options.ground_scale * ground[p];
        // The membrane: nothing cures past the layer, and no height is negative.
        map.heights_um[p] = static_cast<float>(layer_um * std::clamp(f, 0.0, 1.0));
    }
    return map;
}

double RmsSlope(const microgeom::Heightmap& m) {
    double sum = 0;
    std::size_t count = 0;
    for (int j = 1; j + 1 < m.height; ++j) {
        for (int i = 1; i + 1 < m.width; ++i) {
            const double dx = (m.at(i + 1, j) - m.at(i - 1, j)) / (2 * m.pitch_x_um);
            const double dy = (m.at(i, j - 1) - m.at(i, j + 1)) / (2 * m.pitch_y_um);
            sum += dx * dx + dy * dy;
            ++count;
        }
    }
    return count > 0 ? std::sqrt(sum / static_cast<double>(count)) : 0.0;
}

}  // namespace microscatter::dlp
