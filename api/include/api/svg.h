// SVG drawing of a field and its mission.
//
// Contract: RenderMissionSvg() is a pure function (no I/O) returning a standalone SVG document
// that starts with "<svg". The viewBox is in metres with the y axis pointing up (world y is drawn
// as -y), plus a margin and a band below the field for the legend and a scale bar. It draws the
// boundary, the obstacles (grey, hatched), the numbered cells (thin outlines, number at the
// centroid) and the path by segment type, one <path> element per type present, with classes
// "seg-swath" (solid green), "seg-turn" (solid orange), "seg-transit" (dashed red) and
// "seg-headland" (solid purple). Text from the input (the field name) is XML-escaped.
#pragma once

#include <string>

#include "engine/field.h"
#include "engine/mission.h"

namespace furrow::api {

struct SvgOptions {
  double width_px = 1200;  // the document's width attribute; height follows the aspect ratio
  bool draw_cells = true;
  bool draw_path = true;
};

std::string RenderMissionSvg(const Mission& mission, const Field& field,
                             const SvgOptions& options = {});

}  // namespace furrow::api
