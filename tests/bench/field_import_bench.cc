// Field-file reading: time per read of each format and the daemon's memory growth over many
// reads (no /vsimem/ file or archive listing may stay behind), in-process through the readers.
//
// Run: build/tests/field_import_bench [reads]   (default 5000 per format, a hundredth of that for
// the files at the vertex limit)
// Prints one line per format: microseconds per read and resident-set growth per read in bytes.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <iostream>
#include <string>

#include "api/field_import.h"
#include "support/field_file_writer.h"

namespace {

using furrow::api::ApiResult;
using furrow::api::FieldCandidates;
using Reader = std::function<ApiResult<FieldCandidates>(std::string_view)>;

long ResidentKiB() {
  std::ifstream status("/proc/self/status");
  for (std::string line; std::getline(status, line);) {
    if (line.rfind("VmRSS:", 0) == 0) return std::stol(line.substr(6));
  }
  return 0;
}

bool Measure(const std::string& format, const std::string& file, const Reader& read, int reads) {
  for (int i = 0; i < reads / 10; ++i) read(file);  // GDAL's and PROJ's one-time set-up
  const long before_kib = ResidentKiB();
  const auto start = std::chrono::steady_clock::now();
  for (int i = 0; i < reads; ++i) {
    ApiResult<FieldCandidates> candidates = read(file);
    if (!candidates.ok()) {
      std::cerr << format << ": " << candidates.error().detail << "\n";
      return false;
    }
  }
  const double elapsed_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const long growth_kib = ResidentKiB() - before_kib;
  std::cout << format << ": " << elapsed_s / reads * 1e6 << " us/read, "
            << growth_kib * 1024.0 / reads << " B/read resident growth over " << reads
            << " reads\n";
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  using namespace furrow::testing;
  const int reads = argc > 1 ? std::atoi(argv[1]) : 5000;
  // A 100 m square with a 64-vertex obstacle near 11 E, 48 N.
  TestPolygon field{"bench",
                    {{{11.0, 48.0}, {11.00134, 48.0}, {11.00134, 48.0009}, {11.0, 48.0009}}}};
  TestRing obstacle;
  for (int i = 0; i < 64; ++i) {
    const double angle = -2 * 3.14159265358979 * i / 64;
    obstacle.push_back({11.00067 + 0.0002 * std::cos(angle), 48.00045 + 0.0001 * std::sin(angle)});
  }
  field.rings.push_back(obstacle);
  const std::vector<TestLayer> layers = {{"fields", {field}}};
  const std::string kml = WriteOgrFile("KML", "fields.kml", layers);
  const std::string taskdata = IsoxmlTaskData(IsoxmlPartfield("PFD1", "bench", field.rings));
  bool ok = Measure("shapefile zip", ZipFiles(WriteOgrFiles("ESRI Shapefile", "f.shp", layers)),
                    furrow::api::CandidatesFromZip, reads);
  ok = Measure("kml", kml, furrow::api::CandidatesFromKml, reads) && ok;
  ok = Measure("kmz", ZipFiles({{"doc.kml", kml}}), furrow::api::CandidatesFromKmz, reads) && ok;
  ok = Measure("geopackage", WriteOgrFile("GPKG", "f.gpkg", layers),
               furrow::api::CandidatesFromGeoPackage, reads) &&
       ok;
  ok = Measure("isoxml", taskdata, furrow::api::CandidatesFromIsoxml, reads) && ok;
  ok = Measure("isoxml zip", ZipFiles({{"TASKDATA/TASKDATA.XML", taskdata}}),
               furrow::api::CandidatesFromZip, reads) &&
       ok;
  // A boundary at the vertex limit (FieldLimits::max_vertices, 20,000), fewer reads.
  TestRing big;
  for (int i = 0; i < 19999; ++i) {
    const double angle = 2 * 3.14159265358979 * i / 19999;
    big.push_back({11.0 + 0.01 * std::cos(angle), 48.0 + 0.007 * std::sin(angle)});
  }
  const std::vector<TestLayer> big_layers = {{"fields", {{"big", {big}}}}};
  ok = Measure("shapefile zip, 20000 vertices",
               ZipFiles(WriteOgrFiles("ESRI Shapefile", "f.shp", big_layers)),
               furrow::api::CandidatesFromZip, std::max(10, reads / 100)) &&
       ok;
  ok = Measure("geopackage, 20000 vertices", WriteOgrFile("GPKG", "f.gpkg", big_layers),
               furrow::api::CandidatesFromGeoPackage, std::max(10, reads / 100)) &&
       ok;
  return ok ? 0 : 1;
}
