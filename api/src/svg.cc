#include "api/svg.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <sstream>

#include "markup.h"

namespace furrow::api {

namespace {

// A number with at most 4 decimals, trailing zeros removed.
std::string Num(double value) {
  if (!std::isfinite(value)) return "0";
  char buffer[64];
  std::snprintf(buffer, sizeof(buffer), "%.4f", value);
  std::string s = buffer;
  if (s.find('.') != std::string::npos) {
    while (!s.empty() && s.back() == '0') s.pop_back();
    if (!s.empty() && s.back() == '.') s.pop_back();
  }
  if (s == "-0") s = "0";
  return s;
}

// World point to SVG user coordinates (metres, y flipped).
std::string Pt(const Vec2& p) {
  return Num(p.x()) + " " + Num(-p.y());
}

std::string RingPath(const Ring& ring) {
  if (ring.empty()) return "";
  std::string d = "M" + Pt(ring[0]);
  for (std::size_t i = 1; i < ring.size(); ++i) d += " L" + Pt(ring[i]);
  return d + " Z";
}

// Area-weighted centroid of a ring; the vertex mean when the area vanishes.
Vec2 Centroid(const Ring& ring) {
  Vec2 mean = Vec2::Zero();
  for (const Vec2& p : ring) mean += p;
  if (!ring.empty()) mean /= static_cast<double>(ring.size());
  double area2 = 0;
  Vec2 acc = Vec2::Zero();
  for (std::size_t i = 0; i < ring.size(); ++i) {
    const Vec2 a = ring[i] - mean, b = ring[(i + 1) % ring.size()] - mean;
    const double cross = a.x() * b.y() - b.x() * a.y();
    area2 += cross;
    acc += (a + b) * cross;
  }
  if (std::abs(area2) < 1e-12) return mean;
  return mean + acc / (3 * area2);
}

// The segment as path data continuing from its start (the caller emits the move-to).
std::string SegmentPath(const Segment& s) {
  if (s.kind == SegmentKind::kLine || s.radius_m <= 0) return " L" + Pt(s.end);
  // Split into pieces of at most a half turn so that no piece is degenerate (a full circle
  // has equal endpoints) and the large-arc flag is always 0.
  const int pieces = std::max(1, static_cast<int>(std::ceil(std::abs(s.sweep_rad) / M_PI - 1e-9)));
  const double step = s.sweep_rad / pieces;
  // World counter-clockwise is SVG's negative-angle direction once y is flipped.
  const char* sweep_flag = s.sweep_rad > 0 ? "0" : "1";
  std::string d;
  Vec2 r = s.start - s.center;
  for (int i = 0; i < pieces; ++i) {
    r = Rotate(r, step);
    const Vec2 p = (i + 1 == pieces) ? s.end : Vec2(s.center + r);
    d += " A" + Num(s.radius_m) + " " + Num(s.radius_m) + " 0 0 " + sweep_flag + " " + Pt(p);
  }
  return d;
}

// A round length (1, 2 or 5 x 10^k) close to `target`.
double NiceLength(double target) {
  if (!(target > 0)) return 1;
  const double base = std::pow(10.0, std::floor(std::log10(target)));
  for (double f : {5.0, 2.0, 1.0}) {
    if (f * base <= target) return f * base;
  }
  return base;
}

struct TypeStyle {
  SegmentType type;
  const char* label;
  const char* css;
};

constexpr std::array<TypeStyle, 4> kStyles = {{
    {SegmentType::kSwath, "swath", "stroke:#2e7d32"},
    {SegmentType::kTurn, "turn", "stroke:#ef6c00"},
    {SegmentType::kTransit, "transit", "stroke:#c62828;stroke-dasharray:D1,D2"},
    {SegmentType::kHeadland, "headland", "stroke:#6a1b9a"},
}};

}  // namespace

std::string RenderMissionSvg(const Mission& mission, const Field& field,
                             const SvgOptions& options) {
  // Bounds over the boundary, the obstacles and the path's segment ends.
  double min_x = std::numeric_limits<double>::infinity(), min_y = min_x;
  double max_x = -min_x, max_y = -min_x;
  auto extend = [&](const Vec2& p) {
    if (!std::isfinite(p.x()) || !std::isfinite(p.y())) return;
    min_x = std::min(min_x, p.x());
    max_x = std::max(max_x, p.x());
    min_y = std::min(min_y, p.y());
    max_y = std::max(max_y, p.y());
  };
  for (const Vec2& p : field.boundary) extend(p);
  for (const Ring& ring : field.obstacles) {
    for (const Vec2& p : ring) extend(p);
  }
  for (const Segment& s : mission.segments) {
    extend(s.start);
    extend(s.end);
    if (s.kind == SegmentKind::kArc) {
      extend(s.center - Vec2(s.radius_m, s.radius_m));
      extend(s.center + Vec2(s.radius_m, s.radius_m));
    }
  }
  if (!(min_x <= max_x)) min_x = max_x = min_y = max_y = 0;
  const double width_m = std::max(max_x - min_x, 1e-3);
  const double height_m = std::max(max_y - min_y, 1e-3);
  const double extent_m = std::max(width_m, height_m);
  const double margin_m = 0.05 * extent_m;
  const double font_m = 0.03 * extent_m;
  const double legend_m = 3.5 * font_m;  // band below the field
  const double thin_m = extent_m / 1500;
  const double line_m = extent_m / 600;

  const double vb_x = min_x - margin_m;
  const double vb_y = -max_y - margin_m;
  // Wide enough for the legend row even when the field is tall and narrow.
  const double vb_w = std::max(width_m, 1.1 * extent_m) + 2 * margin_m;
  const double vb_h = height_m + 2 * margin_m + legend_m;
  const double width_px = options.width_px > 0 ? options.width_px : 1200;
  const double height_px = width_px * vb_h / vb_w;

  std::ostringstream svg;
  svg << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << Num(width_px) << "\" height=\""
      << Num(height_px) << "\" viewBox=\"" << Num(vb_x) << " " << Num(vb_y) << " " << Num(vb_w)
      << " " << Num(vb_h) << "\">\n";
  svg << "<title>" << EscapeMarkup(mission.field_name.empty() ? field.name : mission.field_name)
      << "</title>\n";
  const std::string dash1 = Num(4 * line_m), dash2 = Num(3 * line_m);
  svg << "<defs>\n<pattern id=\"hatch\" patternUnits=\"userSpaceOnUse\" width=\""
      << Num(extent_m / 60) << "\" height=\"" << Num(extent_m / 60)
      << "\" patternTransform=\"rotate(45)\"><rect width=\"100%\" height=\"100%\" "
         "fill=\"#bdbdbd\"/><line x1=\"0\" y1=\"0\" x2=\"0\" y2=\""
      << Num(extent_m / 60) << "\" stroke=\"#616161\" stroke-width=\"" << Num(extent_m / 300)
      << "\"/></pattern>\n</defs>\n";
  svg << "<style>\n"
      << ".boundary{fill:#f1f8e9;stroke:#33691e;stroke-width:" << Num(2 * line_m) << "}\n"
      << ".obstacle{fill:url(#hatch);stroke:#424242;stroke-width:" << Num(line_m) << "}\n"
      << ".cell{fill:none;stroke:#1565c0;stroke-width:" << Num(thin_m) << "}\n"
      << ".cell-number{fill:#1565c0;font-family:sans-serif;font-size:" << Num(font_m)
      << "px;text-anchor:middle;dominant-baseline:central}\n"
      << ".label{fill:#212121;font-family:sans-serif;font-size:" << Num(0.8 * font_m)
      << "px;dominant-baseline:central}\n"
      << "path.seg,path.legend-sample{fill:none;stroke-width:" << Num(line_m)
      << ";stroke-linecap:round;stroke-linejoin:round}\n";
  for (const TypeStyle& style : kStyles) {
    std::string css = style.css;
    if (auto pos = css.find("D1,D2"); pos != std::string::npos) {
      css.replace(pos, 5, dash1 + "," + dash2);
    }
    svg << ".seg-" << style.label << "{" << css << "}\n";
  }
  svg << "</style>\n";

  // Field: the boundary with the obstacles on top.
  svg << "<path class=\"boundary\" d=\"" << RingPath(field.boundary) << "\"/>\n";
  for (const Ring& ring : field.obstacles) {
    svg << "<path class=\"obstacle\" d=\"" << RingPath(ring) << "\"/>\n";
  }

  if (options.draw_cells) {
    svg << "<g id=\"cells\">\n";
    for (const Cell& cell : mission.cells) {
      std::string d = RingPath(cell.polygon.outer);
      for (const Ring& hole : cell.polygon.holes) d += " " + RingPath(hole);
      svg << "<path class=\"cell\" d=\"" << d << "\"/>\n";
    }
    svg << "</g>\n";
  }

  std::array<bool, kStyles.size()> present{};
  if (options.draw_path) {
    svg << "<g id=\"path\">\n";
    for (std::size_t t = 0; t < kStyles.size(); ++t) {
      std::string d;
      const Segment* previous = nullptr;
      for (const Segment& s : mission.segments) {
        if (s.type != kStyles[t].type) {
          previous = nullptr;
          continue;
        }
        if (previous == nullptr || (previous->end - s.start).norm() > 1e-6) {
          d += (d.empty() ? "M" : " M") + Pt(s.start);
        }
        d += SegmentPath(s);
        previous = &s;
      }
      if (d.empty()) continue;
      present[t] = true;
      svg << "<path class=\"seg seg-" << kStyles[t].label << "\" d=\"" << d << "\"/>\n";
    }
    svg << "</g>\n";
  }

  if (options.draw_cells) {
    svg << "<g id=\"cell-numbers\">\n";
    for (const Cell& cell : mission.cells) {
      const Vec2 c = Centroid(cell.polygon.outer);
      svg << "<text class=\"cell-number\" x=\"" << Num(c.x()) << "\" y=\"" << Num(-c.y()) << "\">"
          << cell.number << "</text>\n";
    }
    svg << "</g>\n";
  }

  // Legend and scale bar in the band below the field.
  const double band_y = -min_y + margin_m + 0.5 * font_m;  // top of the band (SVG coordinates)
  const double row_y = band_y + font_m;
  svg << "<g id=\"legend\">\n";
  double x = min_x;
  const double sample_m = 0.08 * extent_m;
  for (std::size_t t = 0; t < kStyles.size(); ++t) {
    if (!present[t]) continue;
    svg << "<path class=\"legend-sample seg-" << kStyles[t].label << "\" d=\"M" << Num(x) << " "
        << Num(row_y) << " L" << Num(x + sample_m) << " " << Num(row_y) << "\"/>\n";
    svg << "<text class=\"label\" x=\"" << Num(x + sample_m + 0.3 * font_m) << "\" y=\""
        << Num(row_y) << "\">" << kStyles[t].label << "</text>\n";
    x += sample_m + 4.5 * font_m;
  }
  svg << "<rect class=\"obstacle\" x=\"" << Num(x) << "\" y=\"" << Num(row_y - 0.4 * font_m)
      << "\" width=\"" << Num(0.8 * font_m) << "\" height=\"" << Num(0.8 * font_m) << "\"/>\n";
  svg << "<text class=\"label\" x=\"" << Num(x + 1.1 * font_m) << "\" y=\"" << Num(row_y)
      << "\">obstacle</text>\n";
  svg << "</g>\n";

  const double bar_m = NiceLength(0.2 * width_m);
  const double bar_x = min_x;
  const double bar_y = row_y + 1.4 * font_m;
  svg << "<g id=\"scale\">\n";
  svg << "<path d=\"M" << Num(bar_x) << " " << Num(bar_y) << " L" << Num(bar_x + bar_m) << " "
      << Num(bar_y) << "\" stroke=\"#212121\" stroke-width=\"" << Num(2 * line_m) << "\"/>\n";
  svg << "<text class=\"label\" x=\"" << Num(bar_x) << "\" y=\"" << Num(bar_y - 0.6 * font_m)
      << "\">" << Num(bar_m) << " m</text>\n";
  svg << "</g>\n";
  svg << "</svg>\n";
  return svg.str();
}

}  // namespace furrow::api
