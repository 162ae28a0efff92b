// What the field-file readers share (field_files.cc, isoxml_import.cc); private to the api library.
//
// Request bytes stay in memory, never at a path a client controls: zips are unpacked with libzip
// (their entries' true sizes counted), and GDAL reads files under /vsimem/ with names no other
// call uses (calls run on many threads), removed when the MemoryFile or MemoryFolder goes. Not
// GDAL's /vsizip/: it caches each archive's listing by name for the life of the process, about
// 1.2 kB per request with unique names. GDAL's errors go to the calling thread's
// QuietGdalErrors, not to stderr. GdalOnce() sets the process-wide options first: every driver
// registered (the readers name the few they allow), no network for GDAL's HTTP client, its
// /vsicurl/ file systems or PROJ.
#pragma once

#include <array>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "api/codec.h"
#include "api/field_import.h"

namespace furrow::api {

void GdalOnce();

class MemoryFile {
 public:
  // `extension` with its dot, e.g. ".kml": some drivers go by it.
  MemoryFile(std::string_view bytes, std::string_view extension);
  ~MemoryFile();
  MemoryFile(const MemoryFile&) = delete;
  MemoryFile& operator=(const MemoryFile&) = delete;

  const std::string& path() const { return path_; }

 private:
  std::string bytes_;  // GDAL reads this copy: it wants a mutable buffer
  std::string path_;
};

// One file of a zip: its path inside the archive ("TASKDATA/TASKDATA.XML") and its bytes.
struct ZipEntry {
  std::string name;
  std::string bytes;
};

// The files of a zip (no directories), unpacked. Errors: a body that is not a readable zip
// (truncated, corrupt, or not a zip at all), an entry that cannot be unpacked, an entry whose
// name leaves the archive (absolute or with ".."), entries that expand beyond
// kMaxImportExpandedBytes in all.
ApiResult<std::vector<ZipEntry>> UnpackZip(std::string_view bytes);

// The entries of a zip as files in a fresh /vsimem/ folder, for drivers that read several files.
class MemoryFolder {
 public:
  explicit MemoryFolder(const std::vector<ZipEntry>& entries);
  ~MemoryFolder();
  MemoryFolder(const MemoryFolder&) = delete;
  MemoryFolder& operator=(const MemoryFolder&) = delete;

  // The GDAL path of entry `name`.
  std::string Path(const std::string& name) const { return path_ + "/" + name; }

 private:
  std::string path_;
};

// `text` (a GDAL message) without the /vsimem/ names of MemoryFile and MemoryFolder: messages
// name the entries the client sent, nothing of the server.
std::string ScrubMemoryPaths(const std::string& text);

// The candidates of an unpacked zip: a Shapefile's (field_files.cc), a TASKDATA's
// (isoxml_import.cc); as CandidatesFromShapefileZip and CandidatesFromIsoxmlZip say.
ApiResult<FieldCandidates> ShapefileCandidates(const std::vector<ZipEntry>& entries);
ApiResult<FieldCandidates> IsoxmlZipCandidates(const std::vector<ZipEntry>& entries);

// A file name's extension, lower-cased, with its dot ("" when it has none).
std::string LowerExtension(std::string_view name);
std::string BaseName(std::string_view name);

// Collects GDAL errors of the calling thread while alive instead of printing them.
class QuietGdalErrors {
 public:
  QuietGdalErrors();
  ~QuietGdalErrors();
  QuietGdalErrors(const QuietGdalErrors&) = delete;
  QuietGdalErrors& operator=(const QuietGdalErrors&) = delete;
  // The last error's message, or `fallback` when GDAL said nothing.
  std::string Last(const std::string& fallback) const;
};

inline ApiError FileError(std::string detail) {
  return ApiError{StatusCode::kInvalidArgument, "", std::move(detail)};
}

// A ring as read, [lon, lat] positions, closed or not.
using LonLatRing = std::vector<std::array<double, 2>>;
// The ring as RFC 7946 coordinates: closed, counter-clockwise when `outer`, else clockwise.
nlohmann::json OrientedRing(LonLatRing ring, bool outer);

// A feature of a file before labelling: one or more polygons (GeoJSON Polygon coordinates).
struct FileFeature {
  std::string name;          // the file's own name for it, "" when it has none
  std::string index;         // its position in the file ("3"), or its id (ISOXML "PFD1")
  std::string default_name;  // properties.name when `name` is ""
  std::vector<nlohmann::json> polygons;
};
// One candidate per polygon (field_import.h): index the feature's, label its name or else the
// index, ".<part>" appended to both for each part of a multi-part feature.
void AddCandidates(FileFeature feature, const std::string& source, FieldCandidates* found);

}  // namespace furrow::api
