// What the field-file readers share (field_files.cc, isoxml_import.cc); private to the api library.
//
// GDAL over request bytes held in memory, never a path a client controls: a MemoryFile names the
// bytes under /vsimem/ with a name no other call uses (calls run on many threads) and removes the
// name when it goes; zip entries are read through /vsizip/ over it. GDAL's errors go to the calling
// thread's QuietGdalErrors, not to stderr. GdalOnce() sets the process-wide options first: every
// driver registered (the readers name the few they allow), no network for GDAL's HTTP client or
// PROJ.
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
  // `extension` with its dot, e.g. ".zip": some drivers and /vsizip/ go by it.
  MemoryFile(std::string_view bytes, std::string_view extension);
  ~MemoryFile();
  MemoryFile(const MemoryFile&) = delete;
  MemoryFile& operator=(const MemoryFile&) = delete;

  const std::string& path() const { return path_; }
  // The /vsizip/ path of the archive's root, "/vsizip//vsimem/...zip".
  std::string ZipRoot() const { return "/vsizip/" + path_; }
  // `text` with this file's GDAL paths cut out, so that messages name entries only.
  std::string Scrub(std::string text) const;

 private:
  std::string bytes_;  // GDAL reads this copy: it wants a mutable buffer
  std::string path_;
};

// One file in a zip: its path inside the archive ("TASKDATA/TASKDATA.XML") and size unpacked.
struct ZipEntry {
  std::string name;
  std::size_t size_bytes = 0;
};

// The files of a zip (no directories). Errors: a body that is not a readable zip (truncated,
// corrupt, or not a zip at all), an entry whose name leaves the archive (".."), entries that
// expand beyond kMaxImportExpandedBytes in all.
ApiResult<std::vector<ZipEntry>> ListZip(const MemoryFile& zip);
// The bytes of one entry. Errors: the entry cannot be read (its compressed data is cut).
ApiResult<std::string> ReadZipEntry(const MemoryFile& zip, const std::string& name);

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
  std::string fallback;      // the label when the name is "" or not unique: index, id
  std::string default_name;  // properties.name when `name` is ""
  std::vector<nlohmann::json> polygons;
};
// One candidate per polygon, labelled as field_import.h says: the name when no other feature has
// it, else the fallback; ".<part>" appended for each part of a multi-part feature.
std::vector<FieldCandidate> LabelCandidates(std::vector<FileFeature> features,
                                            const std::string& source);

}  // namespace furrow::api
