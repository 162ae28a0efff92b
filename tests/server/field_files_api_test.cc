// POST /v1/fields with the field files farm software writes, against a real furrowd: zipped
// Shapefile (WGS 84 and projected), KML, KMZ, GeoPackage and ISOXML TASKDATA (plain and zipped)
// give the same field as the equivalent GeoJSON; bad files are precise 422s that store nothing.
#include <ogr_spatialref.h>

#include "server/api_fixture.h"
#include "support/field_file_writer.h"

namespace furrow::testing {
namespace {

using nlohmann::json;

constexpr char kZip[] = "application/zip";
constexpr char kKml[] = "application/vnd.google-earth.kml+xml";
constexpr char kKmz[] = "application/vnd.google-earth.kmz";
constexpr char kGeoPackage[] = "application/geopackage+sqlite3";
constexpr char kXml[] = "application/xml";

// The same field as GeoFieldFeature() posted as GeoJSON: a 24 m x 15 m rectangle with one
// obstacle, as the file's polygons.
TestPolygon GeoFieldPolygon() {
  return {"geo-field", FeatureRings(GeoFieldFeature())};
}

// The rings in EPSG:25832 (ETRS89 / UTM 32N) easting/northing.
TestPolygon ProjectedTo25832(TestPolygon polygon) {
  OGRSpatialReference wgs84, utm;
  wgs84.importFromEPSG(4326);
  wgs84.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  utm.importFromEPSG(25832);
  utm.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  std::unique_ptr<OGRCoordinateTransformation> transform(
      OGRCreateCoordinateTransformation(&wgs84, &utm));
  for (TestRing& ring : polygon.rings) {
    for (auto& [x, y] : ring) EXPECT_TRUE(transform->Transform(1, &x, &y));
  }
  return polygon;
}

std::string ShapefileZip(const TestLayer& layer, const std::string& without_extension = "") {
  std::map<std::string, std::string> files = WriteOgrFiles("ESRI Shapefile", "fields.shp", {layer});
  EXPECT_EQ(files.count("fields.prj"), layer.epsg != 0 ? 1u : 0u);
  if (!without_extension.empty()) files.erase("fields" + without_extension);
  return ZipFiles(files);
}

std::string KmlFile(const std::vector<TestPolygon>& polygons) {
  return WriteOgrFile("KML", "fields.kml", {{"fields", polygons}});
}

class FieldFilesApiTest : public ApiTest {
 protected:
  ClientResponse Post(const std::string& body, const std::string& content_type,
                      const std::string& query = "") {
    return Call("POST", "/v1/fields" + query, operator_, body, {{"Content-Type", content_type}});
  }

  // The free area of GeoFieldFeature() posted as GeoJSON, the reference for every format.
  double GeoJsonArea() {
    ClientResponse created = Call("POST", "/v1/fields", operator_, GeoFieldFeature().dump(),
                                  {{"Content-Type", "application/geo+json"}});
    EXPECT_EQ(created.status, 201) << created.body;
    return Json(created).value("area_m2", 0.0);
  }

  // Posts the file and checks it gives the GeoJSON field: its name, area (within 0.1 m^2),
  // source and stored lon/lat Feature.
  void ExpectTheGeoField(const std::string& body, const std::string& content_type,
                         const std::string& source, const std::string& query = "") {
    const double reference_m2 = GeoJsonArea();
    ClientResponse created = Post(body, content_type, query);
    ASSERT_EQ(created.status, 201) << created.body;
    const json field = Json(created);
    EXPECT_EQ(field["source"], source);
    EXPECT_EQ(field["name"], "geo-field");
    EXPECT_NEAR(field["area_m2"].get<double>(), reference_m2, 0.1);
    EXPECT_EQ(field["field"]["obstacles"].size(), 1u);
    const json corner = field["geojson"]["geometry"]["coordinates"][0][0];
    EXPECT_NEAR(corner[0].get<double>(), 11.0, 1e-7);
    EXPECT_NEAR(corner[1].get<double>(), 48.0, 1e-7);
    EXPECT_FALSE(field.contains("warnings")) << field["warnings"];  // rings oriented as RFC 7946
    ClientResponse read = Call("GET", created.Header("Location"), viewer_);
    EXPECT_EQ(Json(read)["source"], source);
  }

  // A 422 naming the problem, and nothing stored.
  void ExpectRefused(const ClientResponse& response, const std::string& detail_part) {
    ExpectProblem(response, 422, "", detail_part);
    EXPECT_EQ(Count("fields"), 0u);
  }
};

TEST_F(FieldFilesApiTest, ZippedShapefileGivesTheGeoJsonField) {
  ExpectTheGeoField(ShapefileZip({"fields", {GeoFieldPolygon()}}), kZip, "shapefile");
}

TEST_F(FieldFilesApiTest, ProjectedShapefileIsReprojectedFromItsPrj) {
  ExpectTheGeoField(ShapefileZip({"fields", {ProjectedTo25832(GeoFieldPolygon())}, 25832}), kZip,
                    "shapefile");
}

TEST_F(FieldFilesApiTest, KmlGivesTheGeoJsonField) {
  ExpectTheGeoField(KmlFile({GeoFieldPolygon()}), kKml, "kml");
}

TEST_F(FieldFilesApiTest, KmzGivesTheGeoJsonField) {
  ExpectTheGeoField(ZipFiles({{"doc.kml", KmlFile({GeoFieldPolygon()})}}), kKmz, "kmz");
}

TEST_F(FieldFilesApiTest, GeoPackageGivesTheGeoJsonField) {
  ExpectTheGeoField(WriteOgrFile("GPKG", "fields.gpkg", {{"fields", {GeoFieldPolygon()}}}),
                    kGeoPackage, "geopackage");
}

TEST_F(FieldFilesApiTest, IsoxmlPartfieldWithAnObstaclePolygonGivesTheGeoJsonField) {
  const std::string xml =
      IsoxmlTaskData(IsoxmlPartfield("PFD1", "geo-field", GeoFieldPolygon().rings));
  ExpectTheGeoField(xml, kXml, "isoxml");
  ExpectTheGeoField(xml, "text/xml", "isoxml");
}

TEST_F(FieldFilesApiTest, ZippedTaskDataDirectoryGivesTheGeoJsonField) {
  const std::string xml =
      IsoxmlTaskData(IsoxmlPartfield("PFD1", "geo-field", GeoFieldPolygon().rings));
  ExpectTheGeoField(ZipFiles({{"TASKDATA/TASKDATA.XML", xml}}), kZip, "isoxml");
}

TEST_F(FieldFilesApiTest, IsoxmlInteriorRingOfTheBoundaryIsAnObstacle) {
  const std::vector<TestRing> rings = GeoFieldPolygon().rings;
  const std::string xml = IsoxmlTaskData("<PFD A=\"PFD1\" C=\"geo-field\" D=\"1\"><PLN A=\"1\">" +
                                         IsoxmlLineString(rings[0], 1) +
                                         IsoxmlLineString(rings[1], 2) + "</PLN></PFD>");
  ExpectTheGeoField(xml, kXml, "isoxml");
}

TEST_F(FieldFilesApiTest, TwoPolygonsNeedAChoiceByFeatureLabel) {
  TestPolygon other = GeoFieldPolygon();
  other.name = "other";
  other.rings.pop_back();
  const std::string gpkg =
      WriteOgrFile("GPKG", "farm.gpkg", {{"north", {GeoFieldPolygon()}}, {"south", {other}}});
  ExpectRefused(Post(gpkg, kGeoPackage),
                "the GeoPackage has 2 polygons: \"geo-field\" (0), \"other\" (1); choose one");
  ExpectRefused(Post(gpkg, kGeoPackage, "?feature=nothing"),
                "?feature=\"nothing\" matches no polygon of the GeoPackage");
  ExpectTheGeoField(gpkg, kGeoPackage, "geopackage", "?feature=geo-field");
}

TEST_F(FieldFilesApiTest, AllTrueMakesOneFieldPerPolygonOfTheFile) {
  TestPolygon other = GeoFieldPolygon();
  other.name = "other";
  other.rings.pop_back();
  ClientResponse created =
      Post(WriteOgrFile("GPKG", "farm.gpkg", {{"north", {GeoFieldPolygon()}}, {"south", {other}}}),
           kGeoPackage, "?all=true");
  ASSERT_EQ(created.status, 201) << created.body;
  const json fields = Json(created)["fields"];
  ASSERT_EQ(fields.size(), 2u);
  EXPECT_EQ(fields[0]["name"], "geo-field");
  EXPECT_EQ(fields[1]["name"], "other");
  EXPECT_EQ(fields[1]["field"]["obstacles"].size(), 0u);
  EXPECT_EQ(Count("fields"), 2u);
}

TEST_F(FieldFilesApiTest, TruncatedZipIsRefused) {
  const std::string zip = ShapefileZip({"fields", {GeoFieldPolygon()}});
  ExpectRefused(Post(zip.substr(0, zip.size() / 2), kZip), "not a zip archive that can be read");
}

TEST_F(FieldFilesApiTest, ZipWithoutShapefileIsRefused) {
  ExpectRefused(Post(ZipFiles({{"readme.txt", "fields"}}), kZip),
                "holds no Shapefile (.shp) nor ISOXML TASKDATA.XML; its files: readme.txt");
}

TEST_F(FieldFilesApiTest, ShapefileWithoutPrjIsRefused) {
  ExpectRefused(Post(ShapefileZip({"fields", {GeoFieldPolygon()}}, ".prj"), kZip),
                "the file's CRS is unknown: add the .prj");
}

TEST_F(FieldFilesApiTest, KmlWithoutPolygonIsRefused) {
  const std::string kml =
      "<?xml version=\"1.0\"?><kml xmlns=\"http://www.opengis.net/kml/2.2\"><Document>"
      "<Placemark><name>gate</name><Point><coordinates>11,48</coordinates></Point></Placemark>"
      "</Document></kml>";
  ExpectRefused(Post(kml, kKml), "no Polygon feature in the KML file (1 feature: 1 Point)");
}

TEST_F(FieldFilesApiTest, InvalidPolygonInAFileNamesTheCandidate) {
  TestPolygon bow_tie{"bow", {{{11.0, 48.0}, {11.001, 48.001}, {11.001, 48.0}, {11.0, 48.001}}}};
  ExpectRefused(Post(KmlFile({bow_tie}), kKml), "bow: ");
}

TEST_F(FieldFilesApiTest, IsoxmlWithoutPartfieldIsRefused) {
  ExpectRefused(Post(IsoxmlTaskData("<CTR A=\"CTR1\" B=\"farmer\"/>"), kXml),
                "holds no partfield (PFD element)");
}

TEST_F(FieldFilesApiTest, IsoxmlLineStringWithoutPointsIsRefused) {
  ExpectRefused(Post(IsoxmlTaskData("<PFD A=\"PFD1\" C=\"f\" D=\"1\"><PLN A=\"1\"><LSG A=\"1\"/>"
                                    "</PLN></PFD>"),
                     kXml),
                "partfield PFD1, PLN 0, LSG 0 has no points (PNT)");
}

TEST_F(FieldFilesApiTest, IsoxmlTaskReferringToAMissingPartfieldIsRefused) {
  const std::string xml =
      IsoxmlTaskData(IsoxmlPartfield("PFD1", "geo-field", GeoFieldPolygon().rings) +
                     "<TSK A=\"TSK1\" E=\"PFD9\" G=\"1\"/>");
  ExpectRefused(Post(xml, kXml), "TSK TSK1 refers to the partfield PFD \"PFD9\" (attribute E)");
}

TEST_F(FieldFilesApiTest, IsoxmlPartfieldWithoutBoundaryIsRefused) {
  const std::string xml =
      IsoxmlTaskData("<PFD A=\"PFD1\" C=\"f\" D=\"1\"><PLN A=\"6\">" +
                     IsoxmlLineString(GeoFieldPolygon().rings[1], 1) + "</PLN></PFD>");
  ExpectRefused(Post(xml, kXml), "partfield PFD1 has no boundary polygon (a PLN with A=\"1\")");
}

TEST_F(FieldFilesApiTest, IsoxmlExternalFileOfALoneTaskDataIsRefused) {
  ExpectRefused(Post(IsoxmlTaskData("<XFR A=\"PFD00001\" B=\"1\"/>"), kXml),
                "send the zipped TASKDATA directory");
}

TEST_F(FieldFilesApiTest, ZippedTaskDataReadsItsExternalFiles) {
  const std::string external = "<?xml version=\"1.0\"?><XFC>" +
                               IsoxmlPartfield("PFD1", "geo-field", GeoFieldPolygon().rings) +
                               "</XFC>";
  ExpectTheGeoField(
      ZipFiles({{"TASKDATA/TASKDATA.XML", IsoxmlTaskData("<XFR A=\"PFD00001\" B=\"1\"/>")},
                {"TASKDATA/PFD00001.XML", external}}),
      kZip, "isoxml");
}

TEST_F(FieldFilesApiTest, MalformedXmlIsRefused) {
  ExpectRefused(Post("<ISO11783_TaskData><PFD A=\"PFD1\">", kXml), "is not well-formed XML");
}

TEST_F(FieldFilesApiTest, UnknownMediaTypeIs415ListingTheFormats) {
  ExpectProblem(Post(ShapefileZip({"fields", {GeoFieldPolygon()}}), "application/x-shapefile"), 415,
                "", "application/zip, application/vnd.google-earth.kml+xml");
  EXPECT_EQ(Count("fields"), 0u);
}

class SmallBodyFieldFilesApiTest : public FieldFilesApiTest {
 protected:
  FurrowdOptions Options() const override {
    FurrowdOptions options;
    options.args = {"--max-body-bytes", "4096"};
    return options;
  }
};

TEST_F(SmallBodyFieldFilesApiTest, FileOverTheBodyLimitIs413) {
  ExpectProblem(Post(std::string(4097, 'x'), kZip), 413);
  EXPECT_EQ(Count("fields"), 0u);
}

}  // namespace
}  // namespace furrow::testing
