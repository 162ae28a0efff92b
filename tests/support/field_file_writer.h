// Small field files for the import tests, written with GDAL itself into /vsimem/: Shapefile,
// KML and GeoPackage through OGR's drivers, zips through CPLCreateZip, ISOXML as text.
#pragma once

#include <cpl_conv.h>
#include <cpl_vsi.h>
#include <gdal_priv.h>
#include <ogr_spatialref.h>
#include <ogrsf_frmts.h>

#include <array>
#include <atomic>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <vector>

namespace furrow::testing {

using TestRing = std::vector<std::array<double, 2>>;  // x, y in the file's CRS (lon, lat)

struct TestPolygon {
  std::string name;             // the "name" attribute; "" leaves it unset
  std::vector<TestRing> rings;  // outer first
};

struct TestLayer {
  std::string name;
  std::vector<TestPolygon> polygons;
  int epsg = 4326;  // 0: no CRS
};

inline std::string UniqueMemoryPath(const std::string& stem) {
  static std::atomic<int> next{0};
  return "/vsimem/furrow-test-" + std::to_string(next++) + "-" + stem;
}

// Takes the bytes of a /vsimem/ file, removing it.
inline std::string TakeMemoryFile(const std::string& path) {
  vsi_l_offset size = 0;
  GByte* data = VSIGetMemFileBuffer(path.c_str(), &size, TRUE);
  std::string bytes(reinterpret_cast<const char*>(data), static_cast<std::size_t>(size));
  CPLFree(data);
  return bytes;
}

// The rings of a GeoJSON Polygon Feature, [lon, lat].
inline std::vector<TestRing> FeatureRings(const nlohmann::json& feature) {
  std::vector<TestRing> rings;
  for (const nlohmann::json& ring : feature["geometry"]["coordinates"]) {
    TestRing positions;
    for (const nlohmann::json& p : ring)
      positions.push_back({p[0].get<double>(), p[1].get<double>()});
    rings.push_back(positions);
  }
  return rings;
}

inline bool WriteLayers(GDALDataset* dataset, const std::string& driver_name,
                        const std::vector<TestLayer>& layers) {
  for (const TestLayer& spec : layers) {
    OGRSpatialReference crs;
    if (spec.epsg != 0) {
      crs.importFromEPSG(spec.epsg);
      crs.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
    }
    OGRLayer* layer = dataset->CreateLayer(spec.name.c_str(), spec.epsg != 0 ? &crs : nullptr,
                                           wkbPolygon, nullptr);
    OGRFieldDefn name_field(driver_name == "ESRI Shapefile" ? "NAME" : "Name", OFTString);
    if (layer == nullptr || layer->CreateField(&name_field) != OGRERR_NONE) return false;
    for (const TestPolygon& spec_polygon : spec.polygons) {
      OGRPolygon polygon;
      for (const TestRing& spec_ring : spec_polygon.rings) {
        OGRLinearRing ring;
        for (const auto& [x, y] : spec_ring) ring.addPoint(x, y);
        ring.closeRings();
        if (polygon.addRing(&ring) != OGRERR_NONE) return false;
      }
      OGRFeature feature(layer->GetLayerDefn());
      if (!spec_polygon.name.empty()) feature.SetField(0, spec_polygon.name.c_str());
      if (feature.SetGeometry(&polygon) != OGRERR_NONE) return false;
      if (layer->CreateFeature(&feature) != OGRERR_NONE) return false;
    }
  }
  return true;
}

// Writes the layers with OGR driver `driver` to `file_name` in a fresh /vsimem/ folder and
// returns every file the driver made (a Shapefile's .shp, .shx, .dbf, .prj...), by name.
inline std::map<std::string, std::string> WriteOgrFiles(const char* driver_name,
                                                        const std::string& file_name,
                                                        const std::vector<TestLayer>& layers) {
  GDALAllRegister();
  const std::string folder = UniqueMemoryPath("dir");
  VSIMkdir(folder.c_str(), 0755);
  GDALDriver* driver = GetGDALDriverManager()->GetDriverByName(driver_name);
  if (driver == nullptr) return {};
  GDALDataset* dataset =
      driver->Create((folder + "/" + file_name).c_str(), 0, 0, 0, GDT_Unknown, nullptr);
  if (dataset == nullptr) return {};
  const bool written = WriteLayers(dataset, driver_name, layers);
  GDALClose(dataset);
  std::map<std::string, std::string> files;
  char** names = VSIReadDir(folder.c_str());
  for (char** name = names; name != nullptr && *name != nullptr; ++name) {
    files[*name] = TakeMemoryFile(folder + "/" + *name);
  }
  CSLDestroy(names);
  VSIRmdir(folder.c_str());
  return written ? files : std::map<std::string, std::string>{};
}

// One file the driver wrote (KML, GeoPackage).
inline std::string WriteOgrFile(const char* driver_name, const std::string& file_name,
                                const std::vector<TestLayer>& layers) {
  std::map<std::string, std::string> files = WriteOgrFiles(driver_name, file_name, layers);
  return files.count(file_name) != 0 ? files[file_name] : "";
}

// A zip archive holding `files` (name inside the archive -> bytes), deflated.
inline std::string ZipFiles(const std::map<std::string, std::string>& files) {
  const std::string path = UniqueMemoryPath("archive.zip");
  void* zip = CPLCreateZip(path.c_str(), nullptr);
  for (const auto& [name, bytes] : files) {
    CPLCreateFileInZip(zip, name.c_str(), nullptr);
    CPLWriteFileInZip(zip, bytes.data(), static_cast<int>(bytes.size()));
    CPLCloseFileInZip(zip);
  }
  CPLCloseZip(zip);
  return TakeMemoryFile(path);
}

// ISOXML: a PNT list of the ring, C north (lat) and D east (lon).
inline std::string IsoxmlLineString(const TestRing& ring, int type) {
  std::ostringstream xml;
  xml.precision(12);
  xml << "<LSG A=\"" << type << "\">";
  for (const auto& [lon, lat] : ring)
    xml << "<PNT A=\"2\" C=\"" << lat << "\" D=\"" << lon << "\"/>";
  xml << "</LSG>";
  return xml.str();
}

// A TASKDATA.XML with `body` (PFD, TSK... elements) under its root.
inline std::string IsoxmlTaskData(const std::string& body) {
  return "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
         "<ISO11783_TaskData VersionMajor=\"4\" VersionMinor=\"2\" DataTransferOrigin=\"1\">" +
         body + "</ISO11783_TaskData>";
}

// A partfield whose first ring is its boundary PLN (type 1) and each further ring an obstacle
// PLN (type 6).
inline std::string IsoxmlPartfield(const std::string& id, const std::string& name,
                                   const std::vector<TestRing>& rings) {
  std::string xml = "<PFD A=\"" + id + "\" C=\"" + name + "\" D=\"1\">";
  for (std::size_t r = 0; r < rings.size(); ++r) {
    xml += std::string("<PLN A=\"") + (r == 0 ? "1" : "6") + "\">" + IsoxmlLineString(rings[r], 1) +
           "</PLN>";
  }
  return xml + "</PFD>";
}

}  // namespace furrow::testing
