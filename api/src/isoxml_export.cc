#include "api/isoxml_export.h"

#include <zip.h>

#include <cmath>
#include <cstdio>
#include <ctime>
#include <initializer_list>
#include <map>
#include <utility>
#include <vector>

#include "api/geojson.h"
#include "engine/mission.h"
#include "guard.h"
#include "markup.h"

namespace furrow::api {

namespace {

using json = nlohmann::json;

constexpr std::size_t kMaxDesignatorChars = 32;  // ISO 11783-10 designators
constexpr char kOwnerDesignator[] = "Furrow";
constexpr char kUnnamedField[] = "Furrow field";
constexpr char kZipFolder[] = "TASKDATA";
constexpr char kZipEntry[] = "TASKDATA/TASKDATA.XML";

// The first kMaxDesignatorChars characters (code points) of UTF-8 `text`.
std::string Designator(const std::string& text) {
  std::size_t chars = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const bool starts_char = (static_cast<unsigned char>(text[i]) & 0xC0) != 0x80;
    if (starts_char && ++chars > kMaxDesignatorChars) return text.substr(0, i);
  }
  return text;
}

using Attributes = std::initializer_list<std::pair<const char*, std::string>>;

// Writes elements with attributes only (ISOXML has no text content), indented by depth.
class XmlWriter {
 public:
  XmlWriter() { out_ = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"; }

  void Open(const char* tag, Attributes attributes) {
    Start(tag, attributes);
    out_ += ">\n";
    open_.push_back(tag);
  }
  void Leaf(const char* tag, Attributes attributes) {
    Start(tag, attributes);
    out_ += "/>\n";
  }
  void Close() {
    Indent(open_.size() - 1);
    out_ += "</";
    out_ += open_.back();
    out_ += ">\n";
    open_.pop_back();
  }
  std::string Finish() && { return std::move(out_); }

 private:
  void Indent(std::size_t depth) { out_.append(depth, ' '); }
  void Start(const char* tag, Attributes attributes) {
    Indent(open_.size());
    out_ += '<';
    out_ += tag;
    for (const auto& [name, value] : attributes) {
      out_ += ' ';
      out_ += name;
      out_ += "=\"";
      out_ += EscapeMarkup(value);
      out_ += '"';
    }
  }

  std::string out_;
  std::vector<const char*> open_;
};

std::string Degrees(double value) {
  char text[32];
  std::snprintf(text, sizeof text, "%.9f", value);
  return text;
}

// ISO 11783-10 codes: PLN A, LSG A, PNT A, GPN C and E.
constexpr char kPolygonBoundary[] = "1";
constexpr char kPolygonObstacle[] = "6";
constexpr char kLineExterior[] = "1";
constexpr char kLineGuidance[] = "5";
constexpr char kPointOther[] = "2";
constexpr char kPointGuidanceA[] = "6";
constexpr char kPointGuidanceB[] = "7";
constexpr char kPatternAb[] = "1";
constexpr char kPropagationNone[] = "4";

class TaskDataBuilder {
 public:
  explicit TaskDataBuilder(std::string_view projection) : projection_(projection) {}

  // PNT C = latitude, D = longitude of a local point.
  ApiResult<bool> Point(const Vec2& local, const char* type) {
    ApiResult<std::pair<double, double>> lon_lat = UnprojectToLonLat(projection_, local);
    if (!lon_lat.ok()) return lon_lat.error();
    xml_.Leaf("PNT",
              {{"A", type}, {"C", Degrees(lon_lat->second)}, {"D", Degrees(lon_lat->first)}});
    return true;
  }

  // A PLN of `type` with its ring as one closed exterior LSG.
  ApiResult<bool> Polygon(const char* type, const std::string& designator, const Ring& ring) {
    if (designator.empty()) {
      xml_.Open("PLN", {{"A", type}});
    } else {
      xml_.Open("PLN", {{"A", type}, {"B", Designator(designator)}});
    }
    xml_.Open("LSG", {{"A", kLineExterior}});
    for (std::size_t k = 0; k <= ring.size(); ++k) {
      ApiResult<bool> point = Point(ring[k % ring.size()], kPointOther);
      if (!point.ok()) return point;
    }
    xml_.Close();
    xml_.Close();
    return true;
  }

  // The cells' rows, each cell a guidance group, in driving order.
  ApiResult<bool> Guidance(const std::vector<Segment>& segments) {
    std::vector<std::pair<int, std::vector<const Segment*>>> cells;
    std::map<int, std::size_t> cell_index;
    for (const Segment& s : segments) {
      if (s.type != SegmentType::kSwath) continue;
      auto [it, added] = cell_index.emplace(s.cell, cells.size());
      if (added) cells.push_back({s.cell, {}});
      cells[it->second].second.push_back(&s);
    }
    int pattern_id = 0;
    for (std::size_t g = 0; g < cells.size(); ++g) {
      const std::string cell = "cell " + std::to_string(cells[g].first);
      xml_.Open("GGP", {{"A", "GGP" + std::to_string(g + 1)}, {"B", Designator(cell)}});
      const std::vector<const Segment*>& rows = cells[g].second;
      for (std::size_t r = 0; r < rows.size(); ++r) {
        xml_.Open("GPN", {{"A", "GPN" + std::to_string(++pattern_id)},
                          {"B", Designator(cell + " row " + std::to_string(r + 1))},
                          {"C", kPatternAb},
                          {"E", kPropagationNone}});
        xml_.Open("LSG", {{"A", kLineGuidance}});
        if (ApiResult<bool> a = Point(rows[r]->start, kPointGuidanceA); !a.ok()) return a;
        if (ApiResult<bool> b = Point(rows[r]->end, kPointGuidanceB); !b.ok()) return b;
        xml_.Close();
        xml_.Close();
      }
      xml_.Close();
    }
    return true;
  }

  XmlWriter& xml() { return xml_; }

 private:
  std::string_view projection_;
  XmlWriter xml_;
};

ApiResult<std::string> MissionTaskDataXmlImpl(const json& document, std::string_view projection) {
  ApiResult<Mission> mission = MissionFromJson(document);
  if (!mission.ok()) return mission.error();
  auto field_member = document.find("field");
  if (field_member == document.end()) {
    return ApiError{StatusCode::kInvalidArgument, "/field",
                    "the mission document has no field: ISOXML needs its boundary"};
  }
  ApiResult<Field> field = FieldFromJsonUnchecked(*field_member);
  if (!field.ok()) {
    ApiError e = field.error();
    e.pointer = "/field" + e.pointer;
    return e;
  }
  if (field->boundary.empty()) {
    return ApiError{StatusCode::kInvalidArgument, "/field/boundary", "the field has no boundary"};
  }
  if (projection.empty()) {
    return ApiError{StatusCode::kFailedPrecondition, "",
                    "the field is in local metres without a geo-reference, and ISOXML positions "
                    "are WGS 84 latitude and longitude"};
  }
  // Fails early, and with its own message, on a projection that does not parse.
  if (ApiResult<std::pair<double, double>> probe =
          UnprojectToLonLat(projection, field->boundary.front());
      !probe.ok()) {
    return probe.error();
  }

  double area_m2 = 0;
  for (const Cell& cell : mission->cells) area_m2 += cell.area_m2;
  TaskDataBuilder builder(projection);
  XmlWriter& xml = builder.xml();
  xml.Open("ISO11783_TaskData", {{"VersionMajor", "4"},
                                 {"VersionMinor", "3"},
                                 {"ManagementSoftwareManufacturer", "Furrow"},
                                 {"ManagementSoftwareVersion", FURROW_VERSION},
                                 {"DataTransferOrigin", "1"}});
  xml.Leaf("CTR", {{"A", "CTR1"}, {"B", kOwnerDesignator}});
  xml.Leaf("FRM", {{"A", "FRM1"}, {"B", kOwnerDesignator}, {"I", "CTR1"}});
  xml.Open("PFD", {{"A", "PFD1"},
                   {"C", Designator(field->name.empty() ? kUnnamedField : field->name)},
                   {"D", std::to_string(static_cast<long long>(std::llround(area_m2)))},
                   {"E", "CTR1"},
                   {"F", "FRM1"}});
  if (ApiResult<bool> b = builder.Polygon(kPolygonBoundary, "", field->boundary); !b.ok())
    return b.error();
  for (std::size_t i = 0; i < field->obstacles.size(); ++i) {
    if (field->obstacles[i].empty()) continue;
    ApiResult<bool> o =
        builder.Polygon(kPolygonObstacle, "obstacle " + std::to_string(i + 1), field->obstacles[i]);
    if (!o.ok()) return o.error();
  }
  if (ApiResult<bool> g = builder.Guidance(mission->segments); !g.ok()) return g.error();
  xml.Close();
  xml.Close();
  return std::move(xml).Finish();
}

ApiError ZipFailure(const std::string& what, zip_error_t* error) {
  return ApiError{StatusCode::kInternal, "", what + ": " + zip_error_strerror(error)};
}

// The bytes a zip source holds (after the archive on it was closed).
ApiResult<std::string> ReadSource(zip_source_t* source) {
  zip_stat_t stat;
  zip_stat_init(&stat);
  if (zip_source_stat(source, &stat) < 0 || (stat.valid & ZIP_STAT_SIZE) == 0 ||
      zip_source_open(source) < 0) {
    return ZipFailure("cannot read the archive back", zip_source_error(source));
  }
  std::string out(stat.size, '\0');
  const zip_int64_t read = zip_source_read(source, out.data(), stat.size);
  zip_source_close(source);
  if (read != static_cast<zip_int64_t>(stat.size)) {
    return ZipFailure("cannot read the archive back", zip_source_error(source));
  }
  return out;
}

ApiResult<std::string> TaskDataZipImpl(std::string_view xml, int64_t modified_unix_s) {
  zip_error_t error;
  zip_error_init(&error);
  zip_source_t* buffer = zip_source_buffer_create(nullptr, 0, 0, &error);
  if (buffer == nullptr) return ZipFailure("cannot create the archive buffer", &error);
  zip_t* archive = zip_open_from_source(buffer, ZIP_TRUNCATE, &error);
  if (archive == nullptr) {
    zip_source_free(buffer);
    return ZipFailure("cannot open the archive", &error);
  }
  zip_source_keep(buffer);  // the archive's close would free it; its bytes are read after
  auto fail = [&](const std::string& what) {
    ApiError e = ZipFailure(what, zip_get_error(archive));
    zip_discard(archive);
    zip_source_free(buffer);
    return e;
  };
  const zip_int64_t folder = zip_dir_add(archive, kZipFolder, ZIP_FL_ENC_UTF_8);
  if (folder < 0) return fail("cannot add the TASKDATA folder");
  zip_source_t* file = zip_source_buffer(archive, xml.data(), xml.size(), 0);
  if (file == nullptr) return fail("cannot add TASKDATA.XML");
  const zip_int64_t entry = zip_file_add(archive, kZipEntry, file, ZIP_FL_ENC_UTF_8);
  if (entry < 0) {
    zip_source_free(file);
    return fail("cannot add TASKDATA.XML");
  }
  const auto mtime = static_cast<std::time_t>(modified_unix_s);
  if (zip_file_set_mtime(archive, folder, mtime, 0) < 0 ||
      zip_file_set_mtime(archive, entry, mtime, 0) < 0 ||
      zip_set_file_compression(archive, entry, ZIP_CM_DEFLATE, 0) < 0) {
    return fail("cannot set TASKDATA.XML's time and compression");
  }
  if (zip_close(archive) < 0) return fail("cannot write the archive");
  ApiResult<std::string> bytes = ReadSource(buffer);
  zip_source_free(buffer);
  return bytes;
}

}  // namespace

ApiResult<std::string> MissionTaskDataXml(const json& mission_document,
                                          std::string_view projection) {
  return GuardExceptions("internal error while writing TASKDATA.XML",
                         [&] { return MissionTaskDataXmlImpl(mission_document, projection); });
}

ApiResult<std::string> TaskDataZip(std::string_view taskdata_xml, int64_t modified_unix_s) {
  return GuardExceptions("internal error while zipping TASKDATA.XML",
                         [&] { return TaskDataZipImpl(taskdata_xml, modified_unix_s); });
}

}  // namespace furrow::api
