// The sweep's plot as hand-written SVG: two log-log panels of RMSE against
// time, bake phase and whole process.
#include <fmt/core.h>

#include <algorithm>
#include <cmath>
#include <map>

#include "core/path.h"
#include "sweep/sweep_report.h"

namespace aobox {

namespace {

// Layout in SVG user units (pixels at 100%): two panels side by side, a
// title above and the legend below.
constexpr double kPanelWidth = 460, kPanelHeight = 380;
constexpr double kMarginLeft = 72, kMarginRight = 16, kMarginTop = 56, kMarginBottom = 52;
constexpr double kLegendRowHeight = 18;

// Okabe-Ito colours: distinguishable with every common colour-vision deficiency.
struct Style {
  const char* colour;
  const char* marker;  // circle, square, triangle, diamond
};
Style family_style(size_t index) {
  static const Style styles[] = {{"#0072B2", "circle"},  {"#D55E00", "square"}, {"#009E73", "triangle"},
                                 {"#CC79A7", "diamond"}, {"#E69F00", "circle"}, {"#56B4E9", "square"}};
  return styles[index % (sizeof styles / sizeof styles[0])];
}

std::string family_title(const std::string& family) {
  if (family == "mc") return "Monte Carlo, K rays per point";
  if (family == "presets") return "cache presets (fast, default, accurate)";
  if (family == "box_size") return "cache, box size k (default preset otherwise)";
  if (family == "buffer_resolution") return "cache, buffer resolution R (default preset otherwise)";
  if (family == "buffer_cell_rays") return "cache, rays per buffer cell (default preset otherwise)";
  return "cache, " + family;
}

std::string esc(const std::string& s) {
  std::string o;
  for (char c : s) {
    if (c == '&')
      o += "&amp;";
    else if (c == '<')
      o += "&lt;";
    else if (c == '>')
      o += "&gt;";
    else if (c == '"')
      o += "&quot;";
    else
      o += c;
  }
  return o;
}

std::string num(double v) { return fmt::format("{}", v); }

// A log10 axis over whole decades covering [lo, hi].
struct LogAxis {
  double lo_exp = 0, hi_exp = 1;
  static LogAxis covering(double lo, double hi) {
    LogAxis a;
    if (!(lo > 0) || !(hi > 0)) return a;
    a.lo_exp = std::floor(std::log10(lo) + 1e-9);
    a.hi_exp = std::ceil(std::log10(hi) - 1e-9);
    if (a.hi_exp <= a.lo_exp) a.hi_exp = a.lo_exp + 1;
    return a;
  }
  double fraction(double v) const { return (std::log10(v) - lo_exp) / (hi_exp - lo_exp); }
  double decades() const { return hi_exp - lo_exp; }
};

std::string tick_label(double v) { return fmt::format("{:g}", v); }

std::string marker(const Style& style, double x, double y, const std::string& attributes) {
  const double r = 4.5;  // marker radius: visible, and smaller than the label font
  std::string common = fmt::format("fill=\"{}\" stroke=\"#ffffff\" stroke-width=\"0.8\" {}", style.colour, attributes);
  std::string m = style.marker;
  if (m == "square")
    return fmt::format("<rect x=\"{:.2f}\" y=\"{:.2f}\" width=\"{:.2f}\" height=\"{:.2f}\" {}/>", x - r, y - r, 2 * r,
                       2 * r, common);
  if (m == "triangle")
    return fmt::format("<polygon points=\"{:.2f},{:.2f} {:.2f},{:.2f} {:.2f},{:.2f}\" {}/>", x, y - 1.2 * r,
                       x - 1.1 * r, y + 0.8 * r, x + 1.1 * r, y + 0.8 * r, common);
  if (m == "diamond")
    return fmt::format("<polygon points=\"{:.2f},{:.2f} {:.2f},{:.2f} {:.2f},{:.2f} {:.2f},{:.2f}\" {}/>", x,
                       y - 1.3 * r, x + 1.1 * r, y, x, y + 1.3 * r, x - 1.1 * r, y, common);
  return fmt::format("<circle cx=\"{:.2f}\" cy=\"{:.2f}\" r=\"{:.2f}\" {}/>", x, y, r, common);
}

struct Series {
  std::string family;
  std::vector<size_t> runs;  // in drawing order
};

}  // namespace

std::string sweep_svg(const SweepResult& r) {
  // Families in order of first appearance; runs within a family in parameter order.
  std::vector<Series> series;
  for (size_t i = 0; i < r.runs.size(); ++i) {
    const SweepRun& run = r.runs[i];
    auto it = std::find_if(series.begin(), series.end(), [&](const Series& s) { return s.family == run.family; });
    if (it == series.end()) {
      series.push_back({run.family, {}});
      it = series.end() - 1;
    }
    it->runs.push_back(i);
  }
  for (Series& s : series) {
    auto key = [&](size_t i) -> double {
      const SweepRun& run = r.runs[i];
      if (s.family == "mc") return run.rays_per_point;
      if (s.family == "box_size") return run.cache.box_size;
      if (s.family == "buffer_resolution") return run.cache.buffer_resolution;
      if (s.family == "buffer_cell_rays") return run.cache.buffer_cell_rays;
      return double(i);
    };
    std::stable_sort(s.runs.begin(), s.runs.end(), [&](size_t a, size_t b) { return key(a) < key(b); });
  }

  auto plottable = [](double seconds, double rmse) {
    return seconds > 0 && rmse > 0 && std::isfinite(seconds) && std::isfinite(rmse);
  };
  double y_lo = INFINITY, y_hi = 0;
  double x_lo[2] = {INFINITY, INFINITY}, x_hi[2] = {0, 0};
  size_t skipped = 0;
  for (const SweepRun& run : r.runs) {
    double xs[2] = {run.bake_seconds, r.whole_seconds(run)};
    if (!plottable(xs[0], run.metrics.rmse)) {
      ++skipped;
      continue;
    }
    y_lo = std::min(y_lo, run.metrics.rmse);
    y_hi = std::max(y_hi, run.metrics.rmse);
    for (int p = 0; p < 2; ++p) {
      x_lo[p] = std::min(x_lo[p], xs[p]);
      x_hi[p] = std::max(x_hi[p], xs[p]);
    }
  }
  LogAxis y_axis = LogAxis::covering(y_lo, y_hi);

  const double width = 2 * (kMarginLeft + kPanelWidth + kMarginRight);
  const double legend_top = kMarginTop + kPanelHeight + kMarginBottom;
  const double height = legend_top + kLegendRowHeight * double(series.size()) + 24;
  std::string svg;
  svg += "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  svg += fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"{0:.0f}\" height=\"{1:.0f}\" viewBox=\"0 0 {0:.0f} {1:.0f}\" "
      "font-family=\"DejaVu Sans, Helvetica, Arial, sans-serif\" font-size=\"12\">\n",
      width, height);
  svg += fmt::format("<rect x=\"0\" y=\"0\" width=\"{:.0f}\" height=\"{:.0f}\" fill=\"#ffffff\"/>\n", width, height);
  std::string name = split_path(r.mesh_path).name();
  svg += fmt::format(
      "<text x=\"{:.0f}\" y=\"22\" text-anchor=\"middle\" font-size=\"15\" font-weight=\"bold\">{}: error against "
      "time</text>\n",
      width / 2, esc(name + (r.subdivide_levels > 0 ? fmt::format(" subdivided {}x", r.subdivide_levels) : "")));
  svg += fmt::format(
      "<text x=\"{:.0f}\" y=\"40\" text-anchor=\"middle\" fill=\"#444444\">{}, {} threads, reference {} rays "
      "per point on {} {}; aobox {}</text>\n",
      width / 2,
      esc(r.texels() ? fmt::format("{} covered texels ({} x {} lightmap)", r.units, r.options.lightmap.texels,
                                   r.options.lightmap.texels)
                     : fmt::format("{} points", r.points)),
      r.threads, r.options.reference_rays, r.subset.size(), r.texels() ? "texels" : "points", AOBOX_VERSION);

  const char* panel_names[2] = {"bake", "whole"};
  const char* x_titles[2] = {"bake phase, seconds (wall)", "whole process (load + build + bake), seconds (wall)"};
  for (int p = 0; p < 2; ++p) {
    LogAxis x_axis = LogAxis::covering(x_lo[p], x_hi[p]);
    double left = p * (kMarginLeft + kPanelWidth + kMarginRight) + kMarginLeft, top = kMarginTop;
    auto px = [&](double v) { return left + x_axis.fraction(v) * kPanelWidth; };
    auto py = [&](double v) { return top + (1 - y_axis.fraction(v)) * kPanelHeight; };
    svg += fmt::format("<g class=\"panel\" data-panel=\"{}\">\n", panel_names[p]);
    svg += fmt::format(
        "<rect x=\"{:.2f}\" y=\"{:.2f}\" width=\"{:.2f}\" height=\"{:.2f}\" fill=\"#fbfbfb\" stroke=\"#333333\"/>\n",
        left, top, kPanelWidth, kPanelHeight);
    // Grid and ticks: decades labelled; 2 and 5 labelled too when the axis
    // spans at most two decades, so a short axis still reads.
    auto ticks = [&](const LogAxis& axis, bool is_x) {
      for (double e = axis.lo_exp; e <= axis.hi_exp + 1e-9; e += 1) {
        for (int m = 1; m <= 9; ++m) {
          double v = double(m) * std::pow(10.0, e);
          double f = axis.fraction(v);
          if (f > 1 + 1e-9) break;
          bool major = m == 1, labelled = major || (axis.decades() <= 2 && (m == 2 || m == 5));
          double pos = is_x ? left + f * kPanelWidth : top + (1 - f) * kPanelHeight;
          const char* grid = major ? "#d0d0d0" : "#ececec";
          if (is_x) {
            svg += fmt::format("<line x1=\"{0:.2f}\" y1=\"{1:.2f}\" x2=\"{0:.2f}\" y2=\"{2:.2f}\" stroke=\"{3}\"/>\n",
                               pos, top, top + kPanelHeight, grid);
            svg +=
                fmt::format("<line x1=\"{0:.2f}\" y1=\"{1:.2f}\" x2=\"{0:.2f}\" y2=\"{2:.2f}\" stroke=\"#333333\"/>\n",
                            pos, top + kPanelHeight, top + kPanelHeight + (major ? 6 : 3));
            if (labelled)
              svg += fmt::format("<text x=\"{:.2f}\" y=\"{:.2f}\" text-anchor=\"middle\">{}</text>\n", pos,
                                 top + kPanelHeight + 19, tick_label(v));
          } else {
            svg += fmt::format("<line x1=\"{0:.2f}\" y1=\"{1:.2f}\" x2=\"{2:.2f}\" y2=\"{1:.2f}\" stroke=\"{3}\"/>\n",
                               left, pos, left + kPanelWidth, grid);
            svg +=
                fmt::format("<line x1=\"{0:.2f}\" y1=\"{1:.2f}\" x2=\"{2:.2f}\" y2=\"{1:.2f}\" stroke=\"#333333\"/>\n",
                            left - (major ? 6 : 3), pos, left);
            if (labelled)
              svg += fmt::format("<text x=\"{:.2f}\" y=\"{:.2f}\" text-anchor=\"end\">{}</text>\n", left - 9, pos + 4,
                                 tick_label(v));
          }
          if (m == 1 && e >= axis.hi_exp - 1e-9) break;
        }
      }
    };
    ticks(x_axis, true);
    ticks(y_axis, false);
    svg += fmt::format("<text x=\"{:.2f}\" y=\"{:.2f}\" text-anchor=\"middle\">{}</text>\n", left + kPanelWidth / 2,
                       top + kPanelHeight + 40, x_titles[p]);
    svg += fmt::format(
        "<text x=\"{0:.2f}\" y=\"{1:.2f}\" text-anchor=\"middle\" transform=\"rotate(-90 {0:.2f} {1:.2f})\">RMSE "
        "against the reference (accessibility)</text>\n",
        left - 54, top + kPanelHeight / 2);

    for (size_t s = 0; s < series.size(); ++s) {
      Style style = family_style(s);
      std::string points_attr;
      for (size_t i : series[s].runs) {
        const SweepRun& run = r.runs[i];
        double x = p == 0 ? run.bake_seconds : r.whole_seconds(run);
        if (!plottable(x, run.metrics.rmse)) continue;
        points_attr += fmt::format("{:.2f},{:.2f} ", px(x), py(run.metrics.rmse));
      }
      if (series[s].runs.size() > 1)
        svg += fmt::format(
            "<polyline points=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"1.6\" stroke-linejoin=\"round\"/>\n",
            points_attr, style.colour);
      for (size_t i : series[s].runs) {
        const SweepRun& run = r.runs[i];
        double x = p == 0 ? run.bake_seconds : r.whole_seconds(run);
        if (!plottable(x, run.metrics.rmse)) continue;
        svg += marker(style, px(x), py(run.metrics.rmse),
                      fmt::format("data-panel=\"{}\" data-label=\"{}\" data-seconds=\"{}\" data-rmse=\"{}\"",
                                  panel_names[p], esc(run.method + " " + run.label), num(x), num(run.metrics.rmse)));
        svg += "\n";
        // Labels of the first and third family above their marker, of the
        // second and fourth below, so that clustered curves overlap less;
        // right of it, or left of it for the third and fourth family and near
        // the panel's right edge.
        bool left_side = (s % 4) >= 2 ? px(x) > left + 0.15 * kPanelWidth : px(x) > left + 0.85 * kPanelWidth;
        double dy = s % 2 == 0 ? -6 : 15;
        svg += fmt::format("<text x=\"{:.2f}\" y=\"{:.2f}\" font-size=\"10\" fill=\"{}\"{}>{}</text>\n",
                           left_side ? px(x) - 7 : px(x) + 7, py(run.metrics.rmse) + dy, style.colour,
                           left_side ? " text-anchor=\"end\"" : "", esc(run.label));
      }
    }
    svg += "</g>\n";
  }

  // Legend.
  for (size_t s = 0; s < series.size(); ++s) {
    Style style = family_style(s);
    double y = legend_top + kLegendRowHeight * double(s) + 8;
    double x = kMarginLeft;
    svg += fmt::format(
        "<line x1=\"{:.2f}\" y1=\"{:.2f}\" x2=\"{:.2f}\" y2=\"{:.2f}\" stroke=\"{}\" stroke-width=\"1.6\"/>\n", x, y,
        x + 28, y, style.colour);
    svg += marker(style, x + 14, y, "class=\"legend\"") + "\n";
    svg +=
        fmt::format("<text x=\"{:.2f}\" y=\"{:.2f}\">{}</text>\n", x + 36, y + 4, esc(family_title(series[s].family)));
  }
  if (skipped)
    svg += fmt::format(
        "<text x=\"{:.2f}\" y=\"{:.2f}\" fill=\"#a50026\">{} run(s) with zero time or zero RMSE not "
        "drawn on log axes</text>\n",
        width / 2, legend_top + 8, skipped);
  svg += "</svg>\n";
  return svg;
}

}  // namespace aobox
