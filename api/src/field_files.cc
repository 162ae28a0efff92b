// Shapefile, KML/KMZ and GeoPackage fields through GDAL/OGR (field_import.h).
#include <gdal_priv.h>
#include <ogr_spatialref.h>
#include <ogrsf_frmts.h>

#include <memory>

#include "api/field_import.h"
#include "field_file_support.h"

namespace furrow::api {
namespace {

using nlohmann::json;

// How one format is opened and named in messages.
struct OgrFormat {
  const char* source;            // FieldCandidate::source
  const char* title;             // in messages: "the Shapefile fields.shp ..."
  const char* container;         // FieldCandidates::container: "... in the KML file"
  const char* const* drivers;    // the only GDAL drivers allowed to open it
  const char* missing_crs_hint;  // the detail for a layer without a CRS: why, what to do
};

constexpr const char* kShapefileDrivers[] = {"ESRI Shapefile", nullptr};
constexpr const char* kKmlDrivers[] = {"LIBKML", "KML", nullptr};
constexpr const char* kGeoPackageDrivers[] = {"GPKG", nullptr};

// A missing .prj is refused before GDAL opens the file: a layer without a CRS has one GDAL cannot
// read.
constexpr OgrFormat kShapefile = {"shapefile", "Shapefile", "zipped Shapefile", kShapefileDrivers,
                                  "its .prj does not describe a CRS that GDAL reads"};
constexpr OgrFormat kKml = {"kml", "KML", "KML file", kKmlDrivers, "KML is WGS 84 by definition"};
constexpr OgrFormat kKmz = {"kmz", "KML", "KMZ", kKmlDrivers, "KML is WGS 84 by definition"};
constexpr OgrFormat kGeoPackage = {"geopackage", "GeoPackage", "GeoPackage", kGeoPackageDrivers,
                                   "give the layer an srs_id from gpkg_spatial_ref_sys"};

struct DatasetCloser {
  void operator()(GDALDataset* dataset) const { GDALClose(dataset); }
};

// What a file's layers hold so far, over every layer read.
struct Reading {
  FieldCandidates found;  // feature_count: the features seen, with or without polygons
  std::size_t vertices = 0;
};

// The polygons of a geometry (a Polygon, the parts of a MultiPolygon or a collection).
void CollectPolygons(const OGRGeometry& geometry, std::vector<const OGRPolygon*>* polygons) {
  const OGRwkbGeometryType type = wkbFlatten(geometry.getGeometryType());
  if (type == wkbPolygon) {
    if (!geometry.IsEmpty()) polygons->push_back(geometry.toPolygon());
  } else if (OGR_GT_IsSubClassOf(type, wkbGeometryCollection)) {
    for (const OGRGeometry* member : *geometry.toGeometryCollection()) {
      CollectPolygons(*member, polygons);
    }
  }
}

LonLatRing RingPositions(const OGRLinearRing& ring) {
  LonLatRing positions;
  for (int i = 0; i < ring.getNumPoints(); ++i) positions.push_back({ring.getX(i), ring.getY(i)});
  return positions;
}

json PolygonCoordinates(const OGRPolygon& polygon, std::size_t* vertices) {
  json rings = json::array();
  for (int i = 0; i <= polygon.getNumInteriorRings(); ++i) {
    const OGRLinearRing& ring =
        i == 0 ? *polygon.getExteriorRing() : *polygon.getInteriorRing(i - 1);
    *vertices += static_cast<std::size_t>(ring.getNumPoints());
    rings.push_back(OrientedRing(RingPositions(ring), i == 0));
  }
  return rings;
}

std::string NameAttribute(const OGRFeature& feature) {
  const OGRFeatureDefn& definition = *feature.GetDefnRef();
  for (int i = 0; i < definition.GetFieldCount(); ++i) {
    if (EQUAL(definition.GetFieldDefn(i)->GetNameRef(), "name") &&
        feature.IsFieldSetAndNotNull(i)) {
      return feature.GetFieldAsString(i);
    }
  }
  return "";
}

// The transformation from the layer's CRS to WGS 84 lon/lat (x = lon).
ApiResult<std::unique_ptr<OGRCoordinateTransformation>> ToLonLat(OGRLayer& layer,
                                                                 const OgrFormat& format,
                                                                 const std::string& what) {
  const OGRSpatialReference* layer_crs = layer.GetSpatialRef();
  if (layer_crs == nullptr) {
    return FileError("the file's CRS is unknown: " + std::string(format.missing_crs_hint) + " (" +
                     what + ", layer \"" + layer.GetName() + "\", has none)");
  }
  OGRSpatialReference source(*layer_crs);
  source.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  OGRSpatialReference wgs84;
  wgs84.SetWellKnownGeogCS("WGS84");
  wgs84.SetAxisMappingStrategy(OAMS_TRADITIONAL_GIS_ORDER);
  QuietGdalErrors errors;
  std::unique_ptr<OGRCoordinateTransformation> transform(
      OGRCreateCoordinateTransformation(&source, &wgs84));
  if (!transform) {
    return FileError("layer \"" + std::string(layer.GetName()) + "\" of " + what + ": its CRS \"" +
                     (source.GetName() ? source.GetName() : "?") +
                     "\" does not transform to WGS 84: " + errors.Last("PROJ gave no reason"));
  }
  return transform;
}

// Adds the polygons of every layer of the dataset at `path` to *reading.
std::optional<ApiError> ReadDataset(const std::string& path, const std::string& what,
                                    const OgrFormat& format, Reading* reading) {
  GdalOnce();
  QuietGdalErrors errors;
  std::unique_ptr<GDALDataset, DatasetCloser> dataset(
      GDALDataset::Open(path.c_str(), GDAL_OF_VECTOR | GDAL_OF_READONLY, format.drivers));
  if (!dataset) {
    return FileError(what + " cannot be read as " + format.title + ": " +
                     ScrubMemoryPaths(errors.Last("GDAL does not recognise it")));
  }
  CPLErrorReset();  // what the open noted but survived is no reason to refuse the file
  for (OGRLayer* layer : dataset->GetLayers()) {
    std::unique_ptr<OGRCoordinateTransformation> transform;
    for (const OGRFeatureUniquePtr& feature : *layer) {
      const std::size_t index = reading->found.feature_count++;
      const OGRGeometry* geometry = feature->GetGeometryRef();
      if (geometry == nullptr || geometry->IsEmpty()) {
        ++reading->found.skipped["no geometry"];
        continue;
      }
      std::unique_ptr<OGRGeometry> linear(
          geometry->hasCurveGeometry() ? geometry->getLinearGeometry() : geometry->clone());
      std::vector<const OGRPolygon*> polygons;
      CollectPolygons(*linear, &polygons);
      if (polygons.empty()) {
        ++reading->found.skipped[OGRGeometryTypeToName(wkbFlatten(geometry->getGeometryType()))];
        continue;
      }
      if (!transform) {
        ApiResult<std::unique_ptr<OGRCoordinateTransformation>> made =
            ToLonLat(*layer, format, what);
        if (!made.ok()) return made.error();
        transform = std::move(made).value();
      }
      if (linear->transform(transform.get()) != OGRERR_NONE) {
        return FileError(
            "feature " + std::to_string(index) + " of " + what + " does not transform to WGS 84: " +
            ScrubMemoryPaths(errors.Last("its coordinates are outside the CRS's area")));
      }
      FileFeature read{NameAttribute(*feature),
                       std::to_string(index),
                       std::string(layer->GetName()) + " " + std::to_string(index),
                       {}};
      for (const OGRPolygon* polygon : polygons) {
        read.polygons.push_back(PolygonCoordinates(*polygon, &reading->vertices));
      }
      if (reading->vertices > kMaxImportVertices) {
        return FileError(what + " holds more than " + std::to_string(kMaxImportVertices) +
                         " polygon vertices; send a file with the field alone");
      }
      AddCandidates(std::move(read), format.source, &reading->found);
    }
  }
  // A driver may stop a layer on a bad record without failing the open.
  if (CPLGetLastErrorType() >= CE_Failure) {
    return FileError(what + " is damaged: " + ScrubMemoryPaths(errors.Last("")));
  }
  return std::nullopt;
}

// A whole file in one dataset: KML, GeoPackage.
ApiResult<FieldCandidates> ReadWholeFile(std::string_view bytes, const char* extension,
                                         const OgrFormat& format) {
  MemoryFile file(bytes, extension);
  Reading reading;
  reading.found.container = format.container;
  if (auto error = ReadDataset(file.path(), "the " + reading.found.container, format, &reading)) {
    return *error;
  }
  return std::move(reading.found);
}

bool HasEntry(const std::vector<ZipEntry>& entries, const std::string& name) {
  for (const ZipEntry& entry : entries) {
    if (EQUAL(entry.name.c_str(), name.c_str())) return true;
  }
  return false;
}

}  // namespace

ApiResult<FieldCandidates> ShapefileCandidates(const std::vector<ZipEntry>& entries) {
  MemoryFolder folder(entries);
  Reading reading;
  reading.found.container = kShapefile.container;
  std::size_t shapefiles = 0;
  for (const ZipEntry& entry : entries) {
    if (LowerExtension(entry.name) != ".shp") continue;
    ++shapefiles;
    const std::string stem = entry.name.substr(0, entry.name.size() - 4);
    if (!HasEntry(entries, stem + ".prj")) {
      return FileError("the file's CRS is unknown: add the .prj (" + entry.name + " has no " +
                       BaseName(stem) + ".prj beside it)");
    }
    if (auto error = ReadDataset(folder.Path(entry.name), "the Shapefile " + entry.name, kShapefile,
                                 &reading)) {
      return *error;
    }
  }
  if (shapefiles == 0) {
    std::string names;
    for (const ZipEntry& entry : entries) names += (names.empty() ? "" : ", ") + entry.name;
    return FileError("the zip holds no Shapefile (.shp) nor ISOXML TASKDATA.XML; its files: " +
                     names);
  }
  return std::move(reading.found);
}

ApiResult<FieldCandidates> CandidatesFromShapefileZip(std::string_view bytes) {
  ApiResult<std::vector<ZipEntry>> entries = UnpackZip(bytes);
  if (!entries.ok()) return entries.error();
  return ShapefileCandidates(*entries);
}

ApiResult<FieldCandidates> CandidatesFromKml(std::string_view bytes) {
  return ReadWholeFile(bytes, ".kml", kKml);
}

ApiResult<FieldCandidates> CandidatesFromKmz(std::string_view bytes) {
  ApiResult<std::vector<ZipEntry>> entries = UnpackZip(bytes);
  if (!entries.ok()) return entries.error();
  const ZipEntry* document = nullptr;
  for (const ZipEntry& entry : *entries) {
    if (LowerExtension(entry.name) != ".kml") continue;
    if (document == nullptr || EQUAL(entry.name.c_str(), "doc.kml")) document = &entry;
  }
  if (document == nullptr) return FileError("the KMZ holds no .kml file");
  return ReadWholeFile(document->bytes, ".kml", kKmz);
}

ApiResult<FieldCandidates> CandidatesFromGeoPackage(std::string_view bytes) {
  return ReadWholeFile(bytes, ".gpkg", kGeoPackage);
}

ApiResult<FieldCandidates> CandidatesFromZip(std::string_view bytes) {
  ApiResult<std::vector<ZipEntry>> entries = UnpackZip(bytes);
  if (!entries.ok()) return entries.error();
  for (const ZipEntry& entry : *entries) {
    if (EQUAL(BaseName(entry.name).c_str(), "TASKDATA.XML")) return IsoxmlZipCandidates(*entries);
  }
  return ShapefileCandidates(*entries);
}

}  // namespace furrow::api
