#include "api/isoxml_export.h"

#include <gtest/gtest.h>
#include <zip.h>

#include <boost/property_tree/ptree.hpp>
#include <boost/property_tree/xml_parser.hpp>
#include <cmath>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "api/geojson.h"
#include "engine/planner.h"

namespace furrow::api {
namespace {

using json = nlohmann::json;
using boost::property_tree::ptree;

constexpr char kProjection[] = "EPSG:32632 +e0=649000 +n0=5318000";

struct Planned {
  Field field;
  Mission mission;
  json document;
};

// A 30 m x 20 m field near 11 E 48 N with two obstacles, planned with the default parameters.
Planned PlanPlot() {
  Planned p;
  p.field.name = "plot";
  p.field.boundary = {Vec2(0, 0), Vec2(30, 0), Vec2(30, 20), Vec2(0, 20)};
  p.field.obstacles = {{Vec2(8, 6), Vec2(8, 10), Vec2(12, 10), Vec2(12, 6)},
                       {Vec2(20, 12), Vec2(20, 14), Vec2(22, 14), Vec2(22, 12)}};
  StatusOr<Mission> mission = Plan(p.field, PlanParams{});
  EXPECT_TRUE(mission.ok()) << mission.status().message();
  p.mission = *mission;
  MissionJsonOptions options;
  options.field = &p.field;
  p.document = MissionToJson(p.mission, options);
  return p;
}

ptree ParseXml(const std::string& xml) {
  std::istringstream in(xml);
  ptree tree;
  boost::property_tree::read_xml(in, tree);
  return tree;
}

std::string Attr(const ptree& element, const std::string& name) {
  return element.get<std::string>("<xmlattr>." + name, "<missing " + name + ">");
}

std::vector<const ptree*> Children(const ptree& element, const std::string& tag) {
  std::vector<const ptree*> out;
  for (const auto& [name, child] : element) {
    if (name == tag) out.push_back(&child);
  }
  return out;
}

// A PNT is at `local` (C latitude, D longitude, 9 decimals).
void ExpectPointAt(const ptree& point, const Vec2& local) {
  ApiResult<std::pair<double, double>> ll = UnprojectToLonLat(kProjection, local);
  ASSERT_TRUE(ll.ok());
  EXPECT_NEAR(std::stod(Attr(point, "C")), ll->second, 0.51e-9);
  EXPECT_NEAR(std::stod(Attr(point, "D")), ll->first, 0.51e-9);
  EXPECT_EQ(Attr(point, "C").size() - Attr(point, "C").find('.') - 1, 9u) << "9 decimals";
}

// A PLN of `type` with one closed exterior LSG along `ring`.
void ExpectPolygon(const ptree& polygon, const std::string& type, const Ring& ring) {
  EXPECT_EQ(Attr(polygon, "A"), type);
  const std::vector<const ptree*> lines = Children(polygon, "LSG");
  ASSERT_EQ(lines.size(), 1u);
  EXPECT_EQ(Attr(*lines[0], "A"), "1");
  const std::vector<const ptree*> points = Children(*lines[0], "PNT");
  ASSERT_EQ(points.size(), ring.size() + 1) << "closed";
  for (std::size_t k = 0; k < points.size(); ++k) {
    EXPECT_EQ(Attr(*points[k], "A"), "2");
    ExpectPointAt(*points[k], ring[k % ring.size()]);
  }
}

TEST(MissionTaskDataXml, FieldObstaclesAndOneAbLinePerRowWithConsistentIds) {
  const Planned p = PlanPlot();
  ApiResult<std::string> xml = MissionTaskDataXml(p.document, kProjection);
  ASSERT_TRUE(xml.ok()) << xml.error().ToString();
  const ptree doc = ParseXml(*xml);
  const ptree& root = doc.get_child("ISO11783_TaskData");
  EXPECT_EQ(Attr(root, "VersionMajor"), "4");
  EXPECT_EQ(Attr(root, "DataTransferOrigin"), "1");
  EXPECT_EQ(Attr(root, "ManagementSoftwareManufacturer"), "Furrow");
  EXPECT_EQ(Attr(root.get_child("CTR"), "A"), "CTR1");
  EXPECT_EQ(Attr(root.get_child("FRM"), "A"), "FRM1");
  EXPECT_EQ(Attr(root.get_child("FRM"), "I"), "CTR1");
  const ptree& pfd = root.get_child("PFD");
  EXPECT_EQ(Attr(pfd, "A"), "PFD1");
  EXPECT_EQ(Attr(pfd, "C"), "plot");
  EXPECT_EQ(Attr(pfd, "E"), "CTR1");
  EXPECT_EQ(Attr(pfd, "F"), "FRM1");
  // The worked area: the field less its obstacles.
  EXPECT_EQ(Attr(pfd, "D"), std::to_string(30 * 20 - 16 - 4));

  const std::vector<const ptree*> polygons = Children(pfd, "PLN");
  ASSERT_EQ(polygons.size(), 1 + p.field.obstacles.size());
  ExpectPolygon(*polygons[0], "1", p.field.boundary);
  for (std::size_t i = 0; i < p.field.obstacles.size(); ++i) {
    ExpectPolygon(*polygons[1 + i], "6", p.field.obstacles[i]);
    EXPECT_EQ(Attr(*polygons[1 + i], "B"), "obstacle " + std::to_string(i + 1));
  }

  // The rows in driving order, grouped by cell.
  std::vector<const Segment*> rows;
  std::vector<int> cells;
  for (const Segment& s : p.mission.segments) {
    if (s.type != SegmentType::kSwath) continue;
    rows.push_back(&s);
    if (cells.empty() || cells.back() != s.cell) cells.push_back(s.cell);
  }
  ASSERT_GT(rows.size(), 5u);
  ASSERT_EQ(std::set<int>(cells.begin(), cells.end()).size(), cells.size())
      << "each cell's rows are driven together";
  const std::vector<const ptree*> groups = Children(pfd, "GGP");
  ASSERT_EQ(groups.size(), cells.size());
  std::size_t row = 0;
  for (std::size_t g = 0; g < groups.size(); ++g) {
    EXPECT_EQ(Attr(*groups[g], "A"), "GGP" + std::to_string(g + 1));
    EXPECT_EQ(Attr(*groups[g], "B"), "cell " + std::to_string(cells[g]));
    const std::vector<const ptree*> patterns = Children(*groups[g], "GPN");
    ASSERT_FALSE(patterns.empty());
    for (std::size_t r = 0; r < patterns.size(); ++r, ++row) {
      ASSERT_LT(row, rows.size());
      const ptree& gpn = *patterns[r];
      EXPECT_EQ(Attr(gpn, "A"), "GPN" + std::to_string(row + 1));
      EXPECT_EQ(Attr(gpn, "B"),
                "cell " + std::to_string(cells[g]) + " row " + std::to_string(r + 1));
      EXPECT_EQ(Attr(gpn, "C"), "1") << "an AB line";
      EXPECT_EQ(Attr(gpn, "E"), "4") << "no propagation";
      EXPECT_EQ(rows[row]->cell, cells[g]);
      const ptree& line = gpn.get_child("LSG");
      EXPECT_EQ(Attr(line, "A"), "5");
      const std::vector<const ptree*> ab = Children(line, "PNT");
      ASSERT_EQ(ab.size(), 2u);
      EXPECT_EQ(Attr(*ab[0], "A"), "6");
      EXPECT_EQ(Attr(*ab[1], "A"), "7");
      ExpectPointAt(*ab[0], rows[row]->start);
      ExpectPointAt(*ab[1], rows[row]->end);
    }
  }
  EXPECT_EQ(row, rows.size()) << "every row is a guidance pattern";
}

TEST(MissionTaskDataXml, DesignatorsAreEscapedAndCutTo32Characters) {
  Planned p = PlanPlot();
  p.document["field"]["name"] = "a \"b\" & <c>\n\td\x01";
  ApiResult<std::string> xml = MissionTaskDataXml(p.document, kProjection);
  ASSERT_TRUE(xml.ok()) << xml.error().ToString();
  EXPECT_NE(xml->find("C=\"a &quot;b&quot; &amp; &lt;c&gt;&#10;&#9;d\xEF\xBF\xBD\""),
            std::string::npos);
  EXPECT_EQ(Attr(ParseXml(*xml).get_child("ISO11783_TaskData.PFD"), "C"),
            "a \"b\" & <c>\n\td\xEF\xBF\xBD");

  std::string umlauts;
  for (int i = 0; i < 40; ++i) umlauts += "\xC3\x84";  // "Ä", two bytes
  p.document["field"]["name"] = umlauts;
  xml = MissionTaskDataXml(p.document, kProjection);
  ASSERT_TRUE(xml.ok());
  EXPECT_EQ(Attr(ParseXml(*xml).get_child("ISO11783_TaskData.PFD"), "C"), umlauts.substr(0, 64));

  p.document["field"]["name"] = "";
  xml = MissionTaskDataXml(p.document, kProjection);
  ASSERT_TRUE(xml.ok());
  EXPECT_EQ(Attr(ParseXml(*xml).get_child("ISO11783_TaskData.PFD"), "C"), "Furrow field");
}

TEST(MissionTaskDataXml, BadInputIsAnError) {
  Planned p = PlanPlot();
  ApiResult<std::string> native = MissionTaskDataXml(p.document, "");
  ASSERT_FALSE(native.ok());
  EXPECT_EQ(native.error().code, StatusCode::kFailedPrecondition);
  EXPECT_NE(native.error().detail.find("geo-reference"), std::string::npos);

  ApiResult<std::string> bad_projection = MissionTaskDataXml(p.document, "utm somewhere");
  ASSERT_FALSE(bad_projection.ok());
  EXPECT_EQ(bad_projection.error().code, StatusCode::kInvalidArgument);
  EXPECT_EQ(bad_projection.error().pointer, "");

  json no_field = p.document;
  no_field.erase("field");
  ApiResult<std::string> missing = MissionTaskDataXml(no_field, kProjection);
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().pointer, "/field");

  p.document.erase("segments");
  ApiResult<std::string> bad_document = MissionTaskDataXml(p.document, kProjection);
  ASSERT_FALSE(bad_document.ok());
  EXPECT_EQ(bad_document.error().pointer, "/segments");
}

// The archive read back with libzip: the folder, then TASKDATA.XML as given, both stamped.
TEST(TaskDataZip, HoldsTaskDataXmlInTheTaskDataFolder) {
  const std::string xml = "<?xml version=\"1.0\"?>\n<ISO11783_TaskData/>\n";
  const int64_t modified_unix_s = 1767225600;  // 2026-01-01T00:00:00Z
  ApiResult<std::string> zip = TaskDataZip(xml, modified_unix_s);
  ASSERT_TRUE(zip.ok()) << zip.error().ToString();
  EXPECT_EQ(TaskDataZip(xml, modified_unix_s)->size(), zip->size());
  EXPECT_EQ(*TaskDataZip(xml, modified_unix_s), *zip) << "the same input, the same bytes";

  zip_error_t error;
  zip_error_init(&error);
  zip_source_t* source = zip_source_buffer_create(zip->data(), zip->size(), 0, &error);
  ASSERT_NE(source, nullptr);
  zip_t* archive = zip_open_from_source(source, ZIP_RDONLY | ZIP_CHECKCONS, &error);
  ASSERT_NE(archive, nullptr) << zip_error_strerror(&error);
  ASSERT_EQ(zip_get_num_entries(archive, 0), 2);
  EXPECT_STREQ(zip_get_name(archive, 0, 0), "TASKDATA/");
  EXPECT_STREQ(zip_get_name(archive, 1, 0), "TASKDATA/TASKDATA.XML");
  zip_stat_t stat;
  ASSERT_EQ(zip_stat_index(archive, 1, 0, &stat), 0);
  EXPECT_EQ(stat.size, xml.size());
  EXPECT_EQ(stat.comp_method, ZIP_CM_DEFLATE);
  // DOS times have 2 s steps and are local time: within a day of the stamp.
  EXPECT_LT(std::abs(static_cast<double>(stat.mtime - modified_unix_s)), 86400.0);
  std::string read(stat.size, '\0');
  zip_file_t* file = zip_fopen_index(archive, 1, 0);
  ASSERT_NE(file, nullptr);
  EXPECT_EQ(zip_fread(file, read.data(), stat.size), static_cast<zip_int64_t>(stat.size));
  zip_fclose(file);
  EXPECT_EQ(read, xml);
  zip_close(archive);
}

}  // namespace
}  // namespace furrow::api
