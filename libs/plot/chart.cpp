#include "microscatter/plot/chart.h"

#include <fmt/format.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <filesystem>
#include <limits>

#include "chart_internal.h"
#include "microscatter/core/error.h"
#include "microscatter/core/files.h"
#include "microscatter/core/strings.h"
#include "text.h"

namespace microscatter::plot {

namespace {

constexpr int kMaxPictureSize = 16384;
constexpr int kMaxFontScale = 16;

void CheckRange(const char* axis, double lo, double hi, AxisScale scale) {
    if (!std::isfinite(lo) || !std::isfinite(hi) || !(lo < hi)) {
        throw InvalidArgument(
            fmt::format("chart {} range [{}, {}] must be finite with lo < hi", axis, lo, hi));
    }
    if (scale == AxisScale::kLog10 && !(lo > 0.0)) {
        throw InvalidArgument(fmt::format(
            "chart {} range [{}, {}] conflicts with its log10 scale: a log10 axis needs lo > 0",
            axis, lo, hi));
    }
}

bool Drawable(double v, AxisScale scale) {
    return std::isfinite(v) && (scale == AxisScale::kLinear || v > 0.0);
}

double ToAxis(double v, AxisScale scale) {
    if (scale == AxisScale::kLinear) return v;
    return v > 0.0 ? std::log10(v) : std::numeric_limits<double>::quiet_NaN();
}

double Map(double v, const AxisLayout& axis, double pixel_lo, double pixel_hi) {
    const double a = ToAxis(axis.ticks.lo, axis.scale);
    const double b = ToAxis(axis.ticks.hi, axis.scale);
    const double t = (ToAxis(v, axis.scale) - a) / (b - a);
    return pixel_lo + t * (pixel_hi - pixel_lo);
}

// The range the data of one axis covers, optionally only over points whose
// other coordinate lies in a fixed range; falls back to a unit range.
std::pair<double, double> DataRange(const std::vector<Series>& series, bool want_x, AxisScale scale,
                                    AxisScale other_scale,
                                    const std::optional<std::pair<double, double>>& other_range) {
    double lo = std::numeric_limits<double>::infinity();
    double hi = -lo;
    for (const Series& s : series) {
        const std::vector<double>& values = want_x ? s.x : s.y;
        const std::vector<double>& others = want_x ? s.y : s.x;
        for (std::size_t i = 0; i < values.size(); ++i) {
            if (!Drawable(values[i], scale) || !Drawable(others[i], other_scale)) continue;
            if (other_range &&
                (others[i] < other_range->first || others[i] > other_range->second)) {
                continue;
            }
            lo = std::min(lo, values[i]);
            hi = std::max(hi, values[i]);
        }
    }
    if (lo > hi) return scale == AxisScale::kLog10 ? std::pair{1.0, 10.0} : std::pair{0.0, 1.0};
    if (lo == hi) {
        if (scale == AxisScale::kLog10) return {lo / std::sqrt(10.0), lo * std::sqrt(10.0)};
        const double pad = lo == 0.0 ? 1.0 : 0.1 * std::fabs(lo);
        return {lo - pad, hi + pad};
    }
    return {lo, hi};
}

// An automatic range: linear axes get a margin of 4% of the data's span on
// each side (so that no line runs along the frame) and keep ticks inside it;
// log10 axes widen to whole decades instead.
constexpr double kAutoMargin = 0.04;

std::pair<double, double> WithMargin(std::pair<double, double> range, AxisScale scale) {
    if (scale == AxisScale::kLog10) return range;
    const double margin = kAutoMargin * (range.second - range.first);
    return {range.first - margin, range.second + margin};
}

int WidestLabel(const AxisTicks& ticks, int scale) {
    int widest = 0;
    for (const Tick& tick : ticks.major) widest = std::max(widest, text::Width(tick.label, scale));
    return widest;
}

}  // namespace

Color PaletteColor(std::size_t index) {
    // Okabe & Ito, "Color Universal Design" (2008).
    static constexpr Color kPalette[kPaletteSize] = {
        {0, 114, 178},   {213, 94, 0},   {0, 158, 115}, {230, 159, 0},
        {204, 121, 167}, {86, 180, 233}, {0, 0, 0},     {240, 228, 66},
    };
    return kPalette[index % kPaletteSize];
}

double ChartLayout::XToPixel(double x_value) const {
    return Map(x_value, x, plot_left + 0.5, plot_right + 0.5);
}

double ChartLayout::YToPixel(double y_value) const {
    return Map(y_value, y, plot_bottom + 0.5, plot_top + 0.5);
}

Chart& Chart::SetTitle(std::string title) {
    title_ = std::move(title);
    return *this;
}
Chart& Chart::SetXLabel(std::string label) {
    x_label_ = std::move(label);
    return *this;
}
Chart& Chart::SetYLabel(std::string label) {
    y_label_ = std::move(label);
    return *this;
}

Chart& Chart::SetXScale(AxisScale scale) {
    if (x_range_) CheckRange("x", x_range_->first, x_range_->second, scale);
    x_scale_ = scale;
    return *this;
}
Chart& Chart::SetYScale(AxisScale scale) {
    if (y_range_) CheckRange("y", y_range_->first, y_range_->second, scale);
    y_scale_ = scale;
    return *this;
}
Chart& Chart::SetXRange(double lo, double hi) {
    CheckRange("x", lo, hi, x_scale_);
    x_range_ = {lo, hi};
    return *this;
}
Chart& Chart::SetYRange(double lo, double hi) {
    CheckRange("y", lo, hi, y_scale_);
    y_range_ = {lo, hi};
    return *this;
}
Chart& Chart::ClearXRange() {
    x_range_.reset();
    return *this;
}
Chart& Chart::ClearYRange() {
    y_range_.reset();
    return *this;
}
Chart& Chart::SetLegend(LegendPosition position) {
    legend_ = position;
    return *this;
}
Chart& Chart::SetFontScale(int scale) {
    if (scale < 0 || scale > kMaxFontScale) {
        throw InvalidArgument(fmt::format("chart font scale {} is outside [0, {}] (0: automatic)",
                                          scale, kMaxFontScale));
    }
    font_scale_ = scale;
    return *this;
}

Chart& Chart::AddSeries(std::string name, std::vector<double> x, std::vector<double> y,
                        SeriesStyle style) {
    const std::string label = name.empty() ? fmt::format("#{}", series_.size()) : name;
    if (x.size() != y.size()) {
        throw InvalidArgument(fmt::format("chart series '{}': {} x values but {} y values", label,
                                          x.size(), y.size()));
    }
    if (!style.line && style.marker == Marker::kNone) {
        throw InvalidArgument(
            fmt::format("chart series '{}' draws nothing: set line or a marker", label));
    }
    for (const auto& [field, value] : {std::pair{"line_width_px", style.line_width_px},
                                       std::pair{"marker_size_px", style.marker_size_px}}) {
        if (!std::isfinite(value) || value < 0.0) {
            throw InvalidArgument(
                fmt::format("chart series '{}': {} {} must be finite and >= 0 (0: automatic)",
                            label, field, value));
        }
    }
    Series series;
    series.name = std::move(name);
    series.x = std::move(x);
    series.y = std::move(y);
    series.color = style.color.value_or(PaletteColor(series_.size()));
    series.style = std::move(style);
    series_.push_back(std::move(series));
    return *this;
}

ChartLayout Chart::Layout(int width, int height) const {
    if (width < 1 || height < 1 || width > kMaxPictureSize || height > kMaxPictureSize) {
        throw InvalidArgument(fmt::format("chart size {}×{} is outside [1, {}] in each direction",
                                          width, height, kMaxPictureSize));
    }
    ChartLayout layout;
    layout.width = width;
    layout.height = height;
    const int s =
        font_scale_ > 0
            ? font_scale_
            : std::clamp(static_cast<int>(std::lround(std::min(width / 400.0, height / 250.0))), 1,
                         kMaxFontScale);
    layout.font_scale = s;
    const detail::Metrics m(s);
    const int line = text::LineHeight(s);
    layout.x.scale = x_scale_;
    layout.y.scale = y_scale_;

    const int top = m.pad + (title_.empty() ? line / 2 : line + 2 * s);
    const int below = m.tick_length + m.tick_gap + line + (x_label_.empty() ? 0 : line + s) + m.pad;
    const int left_fixed =
        m.pad + (y_label_.empty() ? 0 : line + 2 * s) + m.tick_gap + m.tick_length;
    constexpr int kMinPlot = 24;
    const auto too_small = [&](int need_w, int need_h) {
        return InvalidArgument(fmt::format(
            "chart size {}×{} is too small for its text at font scale {}: need at least {}×{}",
            width, height, s, need_w, need_h));
    };
    layout.plot_top = top;
    layout.plot_bottom = height - 1 - below;
    const int plot_h = layout.plot_bottom - layout.plot_top;
    if (plot_h < kMinPlot)
        throw too_small(std::max(width, left_fixed + 2 * kMinPlot), top + below + kMinPlot + 1);

    // y first: its labels' width sets the left margin.
    const auto y_data =
        y_range_ ? *y_range_
                 : WithMargin(DataRange(series_, false, y_scale_, x_scale_, x_range_), y_scale_);
    const bool y_expand = !y_range_ && y_scale_ == AxisScale::kLog10;
    const int max_y_ticks = std::clamp(plot_h / (2 * line), 2, 10);
    layout.y.ticks = ComputeTicks(y_data.first, y_data.second, y_scale_, max_y_ticks, y_expand);
    layout.plot_left = left_fixed + WidestLabel(layout.y.ticks, s);

    const auto x_data =
        x_range_ ? *x_range_
                 : WithMargin(DataRange(series_, true, x_scale_, y_scale_, y_range_), x_scale_);
    const bool x_expand = !x_range_ && x_scale_ == AxisScale::kLog10;
    int right_margin = m.pad + 2 * s;
    for (int pass = 0; pass < 2; ++pass) {
        layout.plot_right = width - 1 - right_margin;
        const int plot_w = layout.plot_right - layout.plot_left;
        if (plot_w < kMinPlot) {
            throw too_small(layout.plot_left + right_margin + kMinPlot + 1,
                            std::max(height, top + below + kMinPlot + 1));
        }
        // The most ticks whose labels keep two character widths apart.
        const int most = std::clamp(plot_w / (40 * s), 2, 12);
        for (int max_ticks = most; max_ticks >= 2; --max_ticks) {
            layout.x.ticks =
                ComputeTicks(x_data.first, x_data.second, x_scale_, max_ticks, x_expand);
            const auto& major = layout.x.ticks.major;
            double spacing = plot_w;
            for (std::size_t i = 0; i + 1 < major.size(); ++i) {
                spacing = std::min(
                    spacing, layout.XToPixel(major[i + 1].value) - layout.XToPixel(major[i].value));
            }
            if (spacing >= WidestLabel(layout.x.ticks, s) + 12 * s) break;
        }
        // The last label is centred on its tick and may reach past the frame.
        int needed = m.pad;
        if (!layout.x.ticks.major.empty()) {
            const Tick& last = layout.x.ticks.major.back();
            const double overhang = layout.XToPixel(last.value) + text::Width(last.label, s) / 2.0 -
                                    (layout.plot_right + 0.5);
            needed = std::max(needed, static_cast<int>(std::ceil(overhang)) + m.pad);
        }
        if (needed <= right_margin) break;
        right_margin = needed;
    }
    return layout;
}

void Chart::WritePng(const std::string& path, int width, int height) const {
    const std::string ext = LowerExtension(path);
    if (ext != ".png") {
        throw InvalidArgument(
            fmt::format("{}: WritePng writes .png files, not '{}' (use image::WriteImage on "
                        "Render() for other formats)",
                        path, ext));
    }
    image::WriteImage(path, Render(width, height));
}

void Chart::WriteSvg(const std::string& path, int width, int height) const {
    WriteFileAtomically(path, ToSvg(width, height));
}

namespace detail {

int PixelIndex(double coordinate) { return static_cast<int>(std::floor(coordinate)); }

std::vector<std::vector<raster::Point>> SeriesPolylines(const Series& series,
                                                        const ChartLayout& layout) {
    std::vector<std::vector<raster::Point>> lines(1);
    for (std::size_t i = 0; i < series.x.size(); ++i) {
        const double px = layout.XToPixel(series.x[i]);
        const double py = layout.YToPixel(series.y[i]);
        if (!std::isfinite(px) || !std::isfinite(py)) {
            if (!lines.back().empty()) lines.emplace_back();
            continue;
        }
        lines.back().push_back({px, py});
    }
    if (lines.back().empty()) lines.pop_back();
    return lines;
}

double LineWidth(const Series& series, const Metrics& metrics) {
    return series.style.line_width_px > 0.0 ? series.style.line_width_px : metrics.line_width;
}

double MarkerSize(const Series& series, const Metrics& metrics) {
    return series.style.marker_size_px > 0.0 ? series.style.marker_size_px : metrics.marker_size;
}

int LegendLayout::Baseline(std::size_t k) const {
    return top + pad + static_cast<int>(k) * row_height + text::CapHeight(scale);
}

double LegendLayout::SampleY(std::size_t k) const {
    return Baseline(k) - text::CapHeight(scale) / 2.0;
}

LegendLayout PlaceLegend(const Chart& chart, const ChartLayout& layout) {
    LegendLayout legend;
    const std::vector<Series>& series = chart.series();
    for (std::size_t i = 0; i < series.size(); ++i) {
        if (!series[i].name.empty()) legend.entries.push_back(i);
    }
    if (legend.entries.empty() || chart.legend() == LegendPosition::kHidden) return legend;
    const int s = layout.font_scale;
    legend.visible = true;
    legend.scale = s;
    legend.row_height = text::LineHeight(s);
    legend.pad = 4 * s;
    legend.sample_width = 20 * s;
    legend.text_gap = 4 * s;
    int text_width = 0;
    for (std::size_t i : legend.entries) {
        text_width = std::max(text_width, text::Width(series[i].name, s));
    }
    const int w = 2 * legend.pad + legend.sample_width + legend.text_gap + text_width;
    const int n = static_cast<int>(legend.entries.size());
    const int h = 2 * legend.pad + (n - 1) * legend.row_height + 9 * s;
    const int inset = 6 * s;

    struct Corner {
        LegendPosition position;
        int left;
        int top;
    };
    const Corner corners[] = {
        {LegendPosition::kTopRight, layout.plot_right - inset - w, layout.plot_top + inset},
        {LegendPosition::kTopLeft, layout.plot_left + inset, layout.plot_top + inset},
        {LegendPosition::kBottomRight, layout.plot_right - inset - w,
         layout.plot_bottom - inset - h},
        {LegendPosition::kBottomLeft, layout.plot_left + inset, layout.plot_bottom - inset - h},
    };
    const Corner* chosen = &corners[0];
    if (chart.legend() == LegendPosition::kAuto) {
        // Points sampled every two pixels along each line (and every marker)
        // that the box would hide.
        long best = std::numeric_limits<long>::max();
        for (const Corner& corner : corners) {
            const double x0 = corner.left - 2 * s;
            const double x1 = corner.left + w + 2 * s;
            const double y0 = corner.top - 2 * s;
            const double y1 = corner.top + h + 2 * s;
            const auto inside = [&](double x, double y) {
                return x >= x0 && x <= x1 && y >= y0 && y <= y1;
            };
            long hidden = 0;
            for (const Series& one : series) {
                for (const auto& points : SeriesPolylines(one, layout)) {
                    for (std::size_t i = 0; i < points.size(); ++i) {
                        hidden += inside(points[i].x, points[i].y) ? 4 : 0;
                        if (i + 1 == points.size() || !one.style.line) continue;
                        const raster::Point a = points[i];
                        const raster::Point b = points[i + 1];
                        const double length = std::hypot(b.x - a.x, b.y - a.y);
                        const int steps = static_cast<int>(std::min(length / 2.0, 1e5));
                        for (int k = 1; k < steps; ++k) {
                            const double t = static_cast<double>(k) / steps;
                            hidden += inside(a.x + t * (b.x - a.x), a.y + t * (b.y - a.y)) ? 1 : 0;
                        }
                    }
                }
            }
            if (hidden < best) {
                best = hidden;
                chosen = &corner;
            }
        }
    } else {
        for (const Corner& corner : corners) {
            if (corner.position == chart.legend()) chosen = &corner;
        }
    }
    legend.left = chosen->left;
    legend.top = chosen->top;
    legend.right = chosen->left + w;
    legend.bottom = chosen->top + h;
    return legend;
}

}  // namespace detail

}  // namespace microscatter::plot
