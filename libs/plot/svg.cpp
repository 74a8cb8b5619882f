// Chart::ToSvg: the same chart as an SVG document, with text as SVG text.
#include <fmt/format.h>

#include <cmath>
#include <string>

#include "chart_internal.h"
#include "microscatter/core/xml.h"
#include "microscatter/plot/chart.h"
#include "text.h"

namespace microscatter::plot {

namespace {

std::string Hex(Color c) { return fmt::format("#{:02x}{:02x}{:02x}", c.r, c.g, c.b); }

using microscatter::XmlEscape;

// Coordinates with two decimals, without trailing zeros.
std::string Num(double v) {
    std::string s = fmt::format("{:.2f}", v);
    while (!s.empty() && s.back() == '0') s.pop_back();
    if (!s.empty() && s.back() == '.') s.pop_back();
    if (s == "-0") s = "0";
    return s;
}

// The bitmap font's capitals are 7 units high; a sans-serif face's capitals
// are about 0.72 em, so 10 units per em match it.
double FontSize(int scale) { return 10.0 * scale; }

// Text content with the markup as shifted, smaller tspans.
std::string TextContent(std::string_view text, int scale) {
    std::string out;
    const double size = FontSize(scale);
    const double script_size = FontSize(text::ScriptScale(scale));
    double shift = 0.0;  // current baseline offset (SVG y down)
    for (const text::Run& run : text::ParseMarkup(text)) {
        double target = 0.0;
        if (run.level == text::Level::kSuper) target = -text::SuperscriptRaise(scale);
        if (run.level == text::Level::kSub) target = text::SubscriptDrop(scale);
        const double dy = target - shift;
        shift = target;
        const bool script = run.level != text::Level::kNormal;
        if (dy == 0.0 && !script) {
            out += XmlEscape(run.utf8);
            continue;
        }
        out += "<tspan";
        if (dy != 0.0) out += fmt::format(" dy=\"{}\"", Num(dy));
        if (script && script_size != size)
            out += fmt::format(" font-size=\"{}\"", Num(script_size));
        out += ">" + XmlEscape(run.utf8) + "</tspan>";
    }
    if (shift != 0.0) out += fmt::format("<tspan dy=\"{}\"></tspan>", Num(-shift));
    return out;
}

const char* Anchor(raster::Align align) {
    switch (align) {
        case raster::Align::kStart:
            return "start";
        case raster::Align::kCentre:
            return "middle";
        case raster::Align::kEnd:
            return "end";
    }
    return "start";
}

void Text(std::string& svg, double x, double y, std::string_view content, int scale,
          raster::Align align, const char* extra = "") {
    svg += fmt::format("<text x=\"{}\" y=\"{}\" font-size=\"{}\" text-anchor=\"{}\"{}>{}</text>\n",
                       Num(x), Num(y), Num(FontSize(scale)), Anchor(align), extra,
                       TextContent(content, scale));
}

std::string DashArray(const Series& series, double width) {
    if (!series.style.dashed) return "";
    // As the raster's dashes, less the round caps SVG adds to each dash.
    const double on = 3.5 * width + 2.0;
    const double off = 2.5 * width + 1.0;
    return fmt::format(" stroke-dasharray=\"{} {}\"", Num(std::max(0.1, on - width)),
                       Num(off + width));
}

void MarkerShape(std::string& svg, raster::Point p, plot::Marker marker, double size, Color color) {
    const double r = size / 2.0;
    const std::string fill = Hex(color);
    switch (marker) {
        case Marker::kNone:
            return;
        case Marker::kCircle:
            svg += fmt::format("<circle cx=\"{}\" cy=\"{}\" r=\"{}\" fill=\"{}\"/>\n", Num(p.x),
                               Num(p.y), Num(r), fill);
            return;
        case Marker::kSquare: {
            const double a = 0.85 * r;
            svg += fmt::format("<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"{}\"/>\n",
                               Num(p.x - a), Num(p.y - a), Num(2 * a), Num(2 * a), fill);
            return;
        }
        case Marker::kDiamond: {
            const double a = 1.2 * r;
            svg += fmt::format("<path d=\"M{} {}L{} {}L{} {}L{} {}Z\" fill=\"{}\"/>\n", Num(p.x),
                               Num(p.y - a), Num(p.x + a), Num(p.y), Num(p.x), Num(p.y + a),
                               Num(p.x - a), Num(p.y), fill);
            return;
        }
        case Marker::kTriangle: {
            const double circum = 1.25 * r;
            const double half_side = circum * 0.8660254;
            svg += fmt::format("<path d=\"M{} {}L{} {}L{} {}Z\" fill=\"{}\"/>\n", Num(p.x),
                               Num(p.y - circum), Num(p.x + half_side), Num(p.y + circum / 2),
                               Num(p.x - half_side), Num(p.y + circum / 2), fill);
            return;
        }
        case Marker::kCross: {
            const double a = 0.85 * r;
            const double w = 2.0 * std::max(0.75, 0.2 * r);
            svg += fmt::format(
                "<path d=\"M{} {}L{} {}M{} {}L{} {}\" stroke=\"{}\" stroke-width=\"{}\" "
                "stroke-linecap=\"round\" fill=\"none\"/>\n",
                Num(p.x - a), Num(p.y - a), Num(p.x + a), Num(p.y + a), Num(p.x - a), Num(p.y + a),
                Num(p.x + a), Num(p.y - a), fill, Num(w));
            return;
        }
    }
}

std::string Points(const std::vector<raster::Point>& points) {
    std::string out;
    for (const raster::Point& p : points) {
        if (!out.empty()) out.push_back(' ');
        out += Num(p.x) + "," + Num(p.y);
    }
    return out;
}

}  // namespace

std::string Chart::ToSvg(int width, int height) const {
    const ChartLayout layout = Layout(width, height);
    const detail::Metrics m(layout.font_scale);
    const int s = layout.font_scale;
    // Pixel (i, j) of the raster is the unit square at (i, j); 1-px lines are
    // drawn through pixel centres so that they stay crisp.
    const double l = layout.plot_left + 0.5;
    const double r = layout.plot_right + 0.5;
    const double t = layout.plot_top + 0.5;
    const double b = layout.plot_bottom + 0.5;

    std::string svg;
    svg += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
    svg += fmt::format(
        "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0}\" height=\"{1}\" "
        "viewBox=\"0 0 {0} {1}\" font-family=\"DejaVu Sans, Helvetica, Arial, sans-serif\" "
        "fill=\"{2}\">\n",
        width, height, Hex(detail::kText));
    svg += fmt::format("<rect width=\"{}\" height=\"{}\" fill=\"{}\"/>\n", width, height,
                       Hex(detail::kBackground));
    svg += fmt::format(
        "<defs><clipPath id=\"plot-area\"><rect x=\"{}\" y=\"{}\" width=\"{}\" "
        "height=\"{}\"/></clipPath></defs>\n",
        layout.plot_left, layout.plot_top, layout.plot_right - layout.plot_left + 1,
        layout.plot_bottom - layout.plot_top + 1);

    // Grid.
    const auto grid = [&](Color color, const std::vector<double>& xs,
                          const std::vector<double>& ys) {
        std::string d;
        for (double v : xs) {
            const int x = detail::PixelIndex(layout.XToPixel(v));
            if (x > layout.plot_left && x < layout.plot_right) {
                d += fmt::format("M{} {}V{}", Num(x + 0.5), Num(t), Num(b));
            }
        }
        for (double v : ys) {
            const int y = detail::PixelIndex(layout.YToPixel(v));
            if (y > layout.plot_top && y < layout.plot_bottom) {
                d += fmt::format("M{} {}H{}", Num(l), Num(y + 0.5), Num(r));
            }
        }
        if (!d.empty()) {
            svg += fmt::format("<path d=\"{}\" stroke=\"{}\" stroke-width=\"1\" fill=\"none\"/>\n",
                               d, Hex(color));
        }
    };
    grid(detail::kGridMinor, layout.x.ticks.minor, layout.y.ticks.minor);
    std::vector<double> major_x;
    std::vector<double> major_y;
    for (const Tick& tick : layout.x.ticks.major) major_x.push_back(tick.value);
    for (const Tick& tick : layout.y.ticks.major) major_y.push_back(tick.value);
    grid(detail::kGridMajor, major_x, major_y);

    // Series.
    svg += "<g clip-path=\"url(#plot-area)\">\n";
    for (std::size_t i = 0; i < series_.size(); ++i) {
        const Series& series = series_[i];
        svg += fmt::format("<g class=\"series\" id=\"series-{}\" data-name=\"{}\">\n", i,
                           XmlEscape(series.name));
        if (!series.name.empty()) svg += "<title>" + XmlEscape(series.name) + "</title>\n";
        const auto polylines = detail::SeriesPolylines(series, layout);
        const double width_px = detail::LineWidth(series, m);
        if (series.style.line) {
            for (const auto& points : polylines) {
                svg += fmt::format(
                    "<polyline points=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"{}\" "
                    "stroke-linejoin=\"round\" stroke-linecap=\"round\"{}/>\n",
                    Points(points), Hex(series.color), Num(width_px), DashArray(series, width_px));
            }
        }
        for (const auto& points : polylines) {
            for (const raster::Point& p : points) {
                MarkerShape(svg, p, series.style.marker, detail::MarkerSize(series, m),
                            series.color);
            }
        }
        svg += "</g>\n";
    }
    svg += "</g>\n";

    // Frame and ticks.
    const double fw = m.frame_width;
    const double inset = (fw - 1.0) / 2.0;  // the raster's frame grows outwards
    svg += fmt::format(
        "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"none\" stroke=\"{}\" "
        "stroke-width=\"{}\"/>\n",
        Num(l - inset), Num(t - inset), Num(r - l + 2 * inset), Num(b - t + 2 * inset),
        Hex(detail::kFrame), Num(fw));
    std::string ticks;
    const double minor_length = std::max(1, m.tick_length / 2);
    for (double v : layout.x.ticks.minor) {
        const double x = detail::PixelIndex(layout.XToPixel(v)) + 0.5;
        if (x >= l && x <= r)
            ticks += fmt::format("M{} {}v{}", Num(x), Num(b + fw / 2), Num(minor_length));
    }
    for (double v : layout.y.ticks.minor) {
        const double y = detail::PixelIndex(layout.YToPixel(v)) + 0.5;
        if (y >= t && y <= b)
            ticks += fmt::format("M{} {}h{}", Num(l - fw / 2), Num(y), Num(-minor_length));
    }
    for (double v : major_x) {
        const double x = detail::PixelIndex(layout.XToPixel(v)) + 0.5;
        ticks += fmt::format("M{} {}v{}", Num(x), Num(b + fw / 2), Num(m.tick_length));
    }
    for (double v : major_y) {
        const double y = detail::PixelIndex(layout.YToPixel(v)) + 0.5;
        ticks += fmt::format("M{} {}h{}", Num(l - fw / 2), Num(y), Num(-m.tick_length));
    }
    if (!ticks.empty()) {
        svg += fmt::format("<path d=\"{}\" stroke=\"{}\" stroke-width=\"{}\" fill=\"none\"/>\n",
                           ticks, Hex(detail::kFrame), Num(fw));
    }

    // Tick labels, axis labels, title (baselines as in the raster).
    const int x_label_baseline =
        layout.plot_bottom + m.frame_width + m.tick_length + m.tick_gap + text::Ascent(s);
    for (const Tick& tick : layout.x.ticks.major) {
        Text(svg, detail::PixelIndex(layout.XToPixel(tick.value)) + 0.5, x_label_baseline,
             tick.label, s, raster::Align::kCentre);
    }
    for (const Tick& tick : layout.y.ticks.major) {
        const double py = layout.YToPixel(tick.value);
        Text(svg, layout.plot_left - m.frame_width + 1 - m.tick_length - m.tick_gap,
             std::round(py + text::CapHeight(s) / 2.0), tick.label, s, raster::Align::kEnd);
    }
    const double centre_x = (layout.plot_left + layout.plot_right + 1) / 2.0;
    if (!title_.empty()) {
        Text(svg, centre_x, m.pad + text::Ascent(s), title_, s, raster::Align::kCentre,
             " font-weight=\"bold\"");
    }
    if (!x_label_.empty()) {
        Text(svg, centre_x, x_label_baseline + text::LineHeight(s) + s, x_label_, s,
             raster::Align::kCentre);
    }
    if (!y_label_.empty()) {
        const double x = m.pad + text::Ascent(s);
        const double y = (layout.plot_top + layout.plot_bottom + 1) / 2.0;
        Text(svg, x, y, y_label_, s, raster::Align::kCentre,
             fmt::format(" transform=\"rotate(-90 {} {})\"", Num(x), Num(y)).c_str());
    }

    // Legend.
    const detail::LegendLayout legend = detail::PlaceLegend(*this, layout);
    if (legend.visible) {
        svg += "<g class=\"legend\">\n";
        svg += fmt::format(
            "<rect x=\"{}\" y=\"{}\" width=\"{}\" height=\"{}\" fill=\"{}\" fill-opacity=\"{}\" "
            "stroke=\"{}\" stroke-width=\"1\"/>\n",
            Num(legend.left + 0.5), Num(legend.top + 0.5), legend.right - legend.left,
            legend.bottom - legend.top, Hex(detail::kBackground), Num(detail::kLegendOpacity),
            Hex(detail::kLegendBorder));
        for (std::size_t k = 0; k < legend.entries.size(); ++k) {
            const Series& series = series_[legend.entries[k]];
            const double y = legend.SampleY(k);
            const double x0 = legend.left + legend.pad;
            const double x1 = x0 + legend.sample_width;
            const double width_px = detail::LineWidth(series, m);
            if (series.style.line) {
                svg += fmt::format(
                    "<path d=\"M{} {}H{}\" stroke=\"{}\" stroke-width=\"{}\" "
                    "stroke-linecap=\"round\"{}/>\n",
                    Num(x0), Num(y), Num(x1), Hex(series.color), Num(width_px),
                    DashArray(series, width_px));
            }
            MarkerShape(svg, {(x0 + x1) / 2.0, y}, series.style.marker,
                        detail::MarkerSize(series, m), series.color);
            Text(svg, static_cast<int>(x1) + legend.text_gap, legend.Baseline(k), series.name, s,
                 raster::Align::kStart);
        }
        svg += "</g>\n";
    }
    svg += "</svg>\n";
    return svg;
}

}  // namespace microscatter::plot
