// ISO 11783-10 TASKDATA partfields (field_import.h), read with GDAL's XML parser (cpl_minixml.h:
// no DTDs, no external entities).
#include <cpl_minixml.h>
#include <cpl_string.h>

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <memory>
#include <set>

#include "api/field_import.h"
#include "field_file_support.h"

namespace furrow::api {
namespace {

using nlohmann::json;

struct XmlDeleter {
  void operator()(CPLXMLNode* node) const { CPLDestroyXMLNode(node); }
};
using XmlTree = std::unique_ptr<CPLXMLNode, XmlDeleter>;

// ISO 11783-10 codes this reader uses.
constexpr int kPolygonBoundary = 1;  // PLN A: partfield boundary
// PLN A values whose area the robot must not enter: water surface, building, obstacle.
const std::set<int> kObstaclePolygonTypes = {3, 4, 6};
constexpr char kLineExterior[] = "1";  // LSG A: polygon exterior
constexpr char kLineInterior[] = "2";  // LSG A: polygon interior

// The TASKDATA.XML tree and the external files (XFR) it includes; every element list here runs
// over the root and the external files' XFC roots.
struct TaskData {
  std::vector<XmlTree> trees;
  std::vector<const CPLXMLNode*> roots;
};

std::vector<const CPLXMLNode*> Children(const CPLXMLNode* parent, const char* tag) {
  std::vector<const CPLXMLNode*> children;
  for (const CPLXMLNode* child = parent->psChild; child != nullptr; child = child->psNext) {
    if (child->eType == CXT_Element && EQUAL(child->pszValue, tag)) children.push_back(child);
  }
  return children;
}

std::vector<const CPLXMLNode*> Elements(const TaskData& data, const char* tag) {
  std::vector<const CPLXMLNode*> all;
  for (const CPLXMLNode* root : data.roots) {
    for (const CPLXMLNode* element : Children(root, tag)) all.push_back(element);
  }
  return all;
}

std::string Attribute(const CPLXMLNode* element, const char* name) {
  const char* value = CPLGetXMLValue(element, name, nullptr);
  return value == nullptr ? "" : value;
}

std::optional<double> Number(const std::string& text) {
  if (text.empty()) return std::nullopt;
  char* end = nullptr;
  errno = 0;
  const double value = std::strtod(text.c_str(), &end);
  if (errno != 0 || *end != '\0' || !std::isfinite(value)) return std::nullopt;
  return value;
}

ApiResult<XmlTree> ParseXml(const std::string& text, const std::string& file_name,
                            const char* root_tag) {
  QuietGdalErrors errors;
  XmlTree tree(CPLParseXMLString(text.c_str()));
  if (!tree) {
    return FileError(file_name + " is not well-formed XML: " + errors.Last("no element found"));
  }
  if (CPLGetXMLNode(tree.get(), (std::string("=") + root_tag).c_str()) == nullptr) {
    return FileError(file_name + " is not ISO 11783-10 task data: its root element is not " +
                     root_tag);
  }
  return tree;
}

const CPLXMLNode* Root(const XmlTree& tree, const char* root_tag) {
  return CPLGetXMLNode(tree.get(), (std::string("=") + root_tag).c_str());
}

// Reads an external file an XFR element names (A, without ".XML"); empty for a lone TASKDATA.XML.
using ExternalFileReader = std::function<ApiResult<std::string>(const std::string& name)>;

ApiResult<TaskData> ReadTaskData(const std::string& xml, const ExternalFileReader& read_external) {
  TaskData data;
  ApiResult<XmlTree> main = ParseXml(xml, "TASKDATA.XML", "ISO11783_TaskData");
  if (!main.ok()) return main.error();
  data.roots.push_back(Root(*main, "ISO11783_TaskData"));
  data.trees.push_back(std::move(main).value());
  for (const CPLXMLNode* reference : Children(data.roots.front(), "XFR")) {
    const std::string name = Attribute(reference, "A") + ".XML";
    if (!read_external) {
      return FileError("TASKDATA.XML keeps part of its data in the external file " + name +
                       " (XFR): send the zipped TASKDATA directory as application/zip");
    }
    ApiResult<std::string> text = read_external(name);
    if (!text.ok()) return text.error();
    ApiResult<XmlTree> external = ParseXml(*text, name, "XFC");
    if (!external.ok()) return external.error();
    data.roots.push_back(Root(*external, "XFC"));
    data.trees.push_back(std::move(external).value());
  }
  return data;
}

// Every reference this reader relies on must name an element of the file.
std::optional<ApiError> CheckReferences(const TaskData& data) {
  std::set<std::string> ids;
  for (const char* tag : {"PFD", "CTR", "FRM"}) {
    for (const CPLXMLNode* element : Elements(data, tag)) ids.insert(Attribute(element, "A"));
  }
  struct Reference {
    const char* tag;
    const char* attribute;
    const char* target;
  };
  const Reference references[] = {{"TSK", "C", "customer CTR"},  {"TSK", "D", "farm FRM"},
                                  {"TSK", "E", "partfield PFD"}, {"PFD", "E", "customer CTR"},
                                  {"PFD", "F", "farm FRM"},      {"PFD", "I", "field PFD"}};
  for (const Reference& reference : references) {
    for (const CPLXMLNode* element : Elements(data, reference.tag)) {
      const std::string target = Attribute(element, reference.attribute);
      if (!target.empty() && ids.count(target) == 0) {
        return FileError(std::string(reference.tag) + " " + Attribute(element, "A") +
                         " refers to the " + reference.target + " \"" + target + "\" (attribute " +
                         reference.attribute + "), which the task data does not define");
      }
    }
  }
  return std::nullopt;
}

ApiResult<LonLatRing> ReadLineString(const CPLXMLNode* line, const std::string& where) {
  const std::vector<const CPLXMLNode*> points = Children(line, "PNT");
  if (points.empty()) return FileError(where + " has no points (PNT)");
  LonLatRing ring;
  for (std::size_t i = 0; i < points.size(); ++i) {
    const std::optional<double> north = Number(Attribute(points[i], "C"));
    const std::optional<double> east = Number(Attribute(points[i], "D"));
    if (!north || !east) {
      return FileError(where + ", PNT " + std::to_string(i) +
                       ": needs numbers C (north, latitude) and D (east, longitude), not C=\"" +
                       Attribute(points[i], "C") + "\" D=\"" + Attribute(points[i], "D") + "\"");
    }
    ring.push_back({*east, *north});
  }
  return ring;
}

// A polygon's rings: the exterior first, then the interiors.
ApiResult<std::vector<LonLatRing>> ReadPolygon(const CPLXMLNode* polygon,
                                               const std::string& where) {
  std::vector<LonLatRing> exterior, interiors;
  const std::vector<const CPLXMLNode*> lines = Children(polygon, "LSG");
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const std::string type = Attribute(lines[i], "A");
    if (type != kLineExterior && type != kLineInterior) continue;
    ApiResult<LonLatRing> ring = ReadLineString(lines[i], where + ", LSG " + std::to_string(i));
    if (!ring.ok()) return ring.error();
    (type == kLineExterior ? exterior : interiors).push_back(std::move(ring).value());
  }
  if (exterior.size() != 1) {
    return FileError(where + " has " + std::to_string(exterior.size()) +
                     " exterior rings (LSG A=\"1\"); a polygon needs exactly one");
  }
  exterior.insert(exterior.end(), interiors.begin(), interiors.end());
  return exterior;
}

bool Contains(const LonLatRing& ring, const std::array<double, 2>& point) {
  bool inside = false;
  for (std::size_t i = 0, j = ring.size() - 1; i < ring.size(); j = i++) {
    const auto& a = ring[i];
    const auto& b = ring[j];
    if ((a[1] > point[1]) != (b[1] > point[1]) &&
        point[0] < (b[0] - a[0]) * (point[1] - a[1]) / (b[1] - a[1]) + a[0]) {
      inside = !inside;
    }
  }
  return inside;
}

ApiResult<FileFeature> ReadPartfield(const CPLXMLNode* partfield) {
  const std::string id = Attribute(partfield, "A");
  const std::string where = "partfield " + id;
  std::vector<std::vector<LonLatRing>> boundaries;
  std::vector<LonLatRing> obstacles;
  const std::vector<const CPLXMLNode*> polygons = Children(partfield, "PLN");
  for (std::size_t i = 0; i < polygons.size(); ++i) {
    const std::string polygon_where = where + ", PLN " + std::to_string(i);
    const std::string type_text = Attribute(polygons[i], "A");
    int type = 0;
    const char* type_end = type_text.data() + type_text.size();
    if (type_text.empty() || std::from_chars(type_text.data(), type_end, type).ptr != type_end) {
      return FileError(polygon_where + " needs an integer polygon type (attribute A), not \"" +
                       type_text + "\"");
    }
    const bool boundary = type == kPolygonBoundary;
    if (!boundary && kObstaclePolygonTypes.count(type) == 0) continue;
    ApiResult<std::vector<LonLatRing>> rings = ReadPolygon(polygons[i], polygon_where);
    if (!rings.ok()) return rings.error();
    if (boundary) {
      boundaries.push_back(std::move(rings).value());
    } else {
      obstacles.push_back(std::move(rings->front()));  // an island in an obstacle is not field
    }
  }
  if (boundaries.empty()) {
    return FileError(where + " has no boundary polygon (a PLN with A=\"1\")");
  }
  for (LonLatRing& obstacle : obstacles) {
    std::size_t holder = 0;  // none holds it: the first boundary's checks say it lies outside
    for (std::size_t b = 0; b < boundaries.size(); ++b) {
      if (Contains(boundaries[b].front(), obstacle.front())) holder = b;
    }
    boundaries[holder].push_back(std::move(obstacle));
  }
  FileFeature feature{Attribute(partfield, "C"), id, id, {}};
  for (const std::vector<LonLatRing>& rings : boundaries) {
    json coordinates = json::array();
    for (std::size_t r = 0; r < rings.size(); ++r) {
      coordinates.push_back(OrientedRing(rings[r], r == 0));
    }
    feature.polygons.push_back(std::move(coordinates));
  }
  return feature;
}

ApiResult<FieldCandidates> ReadPartfields(const std::string& xml,
                                          const ExternalFileReader& read_external) {
  ApiResult<TaskData> data = ReadTaskData(xml, read_external);
  if (!data.ok()) return data.error();
  const std::vector<const CPLXMLNode*> partfields = Elements(*data, "PFD");
  if (partfields.empty()) return FileError("the task data holds no partfield (PFD element)");
  for (std::size_t i = 0; i < partfields.size(); ++i) {
    if (Attribute(partfields[i], "A").empty()) {
      return FileError("PFD element " + std::to_string(i) + " has no id (attribute A)");
    }
  }
  if (auto error = CheckReferences(*data)) return *error;
  FieldCandidates found;
  found.container = "task data";
  found.feature_count = partfields.size();
  for (const CPLXMLNode* partfield : partfields) {
    ApiResult<FileFeature> feature = ReadPartfield(partfield);
    if (!feature.ok()) return feature.error();
    AddCandidates(std::move(feature).value(), "isoxml", &found);
  }
  return found;
}

}  // namespace

ApiResult<FieldCandidates> CandidatesFromIsoxml(std::string_view xml) {
  return ReadPartfields(std::string(xml), nullptr);
}

ApiResult<FieldCandidates> IsoxmlZipCandidates(const std::vector<ZipEntry>& entries) {
  const ZipEntry* taskdata = nullptr;
  for (const ZipEntry& entry : entries) {
    if (taskdata == nullptr && EQUAL(BaseName(entry.name).c_str(), "TASKDATA.XML")) {
      taskdata = &entry;
    }
  }
  if (taskdata == nullptr) return FileError("the zip holds no TASKDATA.XML");
  const std::string folder = taskdata->name.substr(0, taskdata->name.size() - 12);
  auto read_external = [&](const std::string& name) -> ApiResult<std::string> {
    for (const ZipEntry& entry : entries) {
      if (EQUAL(entry.name.c_str(), (folder + name).c_str())) return entry.bytes;
    }
    return FileError("TASKDATA.XML refers to the external file " + name +
                     " (XFR), which the zip does not hold beside it");
  };
  return ReadPartfields(taskdata->bytes, read_external);
}

ApiResult<FieldCandidates> CandidatesFromIsoxmlZip(std::string_view bytes) {
  ApiResult<std::vector<ZipEntry>> entries = UnpackZip(bytes);
  if (!entries.ok()) return entries.error();
  return IsoxmlZipCandidates(*entries);
}

}  // namespace furrow::api
