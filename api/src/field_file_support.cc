#include "field_file_support.h"

#include <cpl_error.h>
#include <cpl_http.h>
#include <cpl_string.h>
#include <cpl_vsi.h>
#include <gdal.h>
#include <ogr_srs_api.h>
#include <zip.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <map>
#include <memory>
#include <mutex>
#include <regex>

namespace furrow::api {
namespace {

using nlohmann::json;

// GDAL's HTTP client asks this instead of the network: every fetch fails.
CPLHTTPResult* RefuseFetch(const char*, CSLConstList, GDALProgressFunc, void*,
                           CPLHTTPFetchWriteFunc, void*, void*) {
  auto* result = static_cast<CPLHTTPResult*>(CPLCalloc(1, sizeof(CPLHTTPResult)));
  result->nStatus = 1;
  result->pszErrBuf = CPLStrdup("furrowd reads field files without network access");
  return result;
}

// A /vsimem/ path no other call uses.
std::string UniqueMemoryPath() {
  static std::atomic<std::uint64_t> next_id{0};
  return "/vsimem/furrow-import-" + std::to_string(next_id++);
}

std::string Lower(std::string text) {
  for (char& c : text) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return text;
}

}  // namespace

void GdalOnce() {
  static std::once_flag once;
  std::call_once(once, [] {
    GDALAllRegister();
    CPLHTTPSetFetchCallback(RefuseFetch, nullptr);
    OSRSetPROJEnableNetwork(FALSE);
    // /vsicurl/ and the cloud file systems open only names with these extensions: none.
    CPLSetConfigOption("CPL_VSIL_CURL_ALLOWED_EXTENSIONS", ".furrow-no-network");
  });
}

MemoryFile::MemoryFile(std::string_view bytes, std::string_view extension)
    : bytes_(bytes), path_(UniqueMemoryPath() + std::string(extension)) {
  VSILFILE* file = VSIFileFromMemBuffer(path_.c_str(), reinterpret_cast<GByte*>(bytes_.data()),
                                        bytes_.size(), FALSE);
  if (file != nullptr) VSIFCloseL(file);
}

MemoryFile::~MemoryFile() {
  VSIUnlink(path_.c_str());
}

MemoryFolder::MemoryFolder(const std::vector<ZipEntry>& entries) : path_(UniqueMemoryPath()) {
  VSIMkdir(path_.c_str(), 0755);
  for (const ZipEntry& entry : entries) {
    const std::string path = Path(entry.name);
    VSIMkdirRecursive(CPLGetPath(path.c_str()), 0755);
    VSILFILE* file = VSIFOpenL(path.c_str(), "wb");
    if (file == nullptr) continue;  // the driver then says what it misses
    VSIFWriteL(entry.bytes.data(), 1, entry.bytes.size(), file);
    VSIFCloseL(file);
  }
}

MemoryFolder::~MemoryFolder() {
  VSIRmdirRecursive(path_.c_str());
}

std::string ScrubMemoryPaths(const std::string& text) {
  static const std::regex kMemoryPath(R"(/vsimem/furrow-import-[0-9]+(/|\.[A-Za-z]+)?)");
  return std::regex_replace(text, kMemoryPath, "");
}

std::string LowerExtension(std::string_view name) {
  const std::string base = BaseName(name);
  const std::size_t dot = base.rfind('.');
  return dot == std::string::npos ? "" : Lower(base.substr(dot));
}

std::string BaseName(std::string_view name) {
  const std::size_t slash = name.find_last_of("/\\");
  return std::string(slash == std::string_view::npos ? name : name.substr(slash + 1));
}

ApiResult<std::vector<ZipEntry>> UnpackZip(std::string_view bytes) {
  zip_error_t error;
  zip_error_init(&error);
  zip_source_t* source = zip_source_buffer_create(bytes.data(), bytes.size(), 0, &error);
  zip_t* archive = source == nullptr
                       ? nullptr
                       : zip_open_from_source(source, ZIP_RDONLY | ZIP_CHECKCONS, &error);
  if (archive == nullptr) {
    const std::string reason = zip_error_strerror(&error);
    if (source != nullptr) zip_source_free(source);
    zip_error_fini(&error);
    return FileError("the body is not a zip archive that can be read (truncated or corrupt): " +
                     reason);
  }
  zip_error_fini(&error);
  std::unique_ptr<zip_t, void (*)(zip_t*)> closer(archive, zip_discard);
  std::vector<ZipEntry> entries;
  std::size_t total_bytes = 0;
  const zip_int64_t count = zip_get_num_entries(archive, 0);
  for (zip_int64_t i = 0; i < count; ++i) {
    zip_stat_t stat;
    if (zip_stat_index(archive, static_cast<zip_uint64_t>(i), 0, &stat) != 0) continue;
    const std::string name = stat.name;
    if (name.empty() || name.back() == '/') continue;  // a directory
    if (name.front() == '/' || ("/" + name + "/").find("/../") != std::string::npos) {
      return FileError("the zip entry \"" + name + "\" leaves the archive");
    }
    std::unique_ptr<zip_file_t, int (*)(zip_file_t*)> file(
        zip_fopen_index(archive, static_cast<zip_uint64_t>(i), 0), zip_fclose);
    if (!file) {
      return FileError("the zip entry \"" + name +
                       "\" cannot be unpacked: " + zip_strerror(archive));
    }
    ZipEntry entry{name, ""};
    char buffer[64 * 1024];
    for (;;) {
      const zip_int64_t read = zip_fread(file.get(), buffer, sizeof buffer);
      if (read < 0) {
        return FileError("the zip entry \"" + name +
                         "\" cannot be unpacked: " + zip_file_strerror(file.get()));
      }
      if (read == 0) break;
      total_bytes += static_cast<std::size_t>(read);
      if (total_bytes > kMaxImportExpandedBytes) {
        return FileError("the zip's files expand to more than the limit of " +
                         std::to_string(kMaxImportExpandedBytes) + " bytes");
      }
      entry.bytes.append(buffer, static_cast<std::size_t>(read));
    }
    entries.push_back(std::move(entry));
  }
  if (entries.empty()) return FileError("the zip holds no file");
  return entries;
}

QuietGdalErrors::QuietGdalErrors() {
  CPLPushErrorHandler(CPLQuietErrorHandler);
  CPLErrorReset();
}

QuietGdalErrors::~QuietGdalErrors() {
  CPLPopErrorHandler();
}

std::string QuietGdalErrors::Last(const std::string& fallback) const {
  const char* message = CPLGetLastErrorMsg();
  return CPLGetLastErrorType() == CE_None || message == nullptr || *message == '\0' ? fallback
                                                                                    : message;
}

json OrientedRing(LonLatRing ring, bool outer) {
  if (!ring.empty() && ring.front() != ring.back()) ring.push_back(ring.front());
  double twice_area = 0;  // shoelace: positive for counter-clockwise
  for (std::size_t i = 0; i + 1 < ring.size(); ++i) {
    twice_area += ring[i][0] * ring[i + 1][1] - ring[i + 1][0] * ring[i][1];
  }
  if (twice_area != 0 && (twice_area > 0) != outer) std::reverse(ring.begin(), ring.end());
  json positions = json::array();
  for (const auto& [lon, lat] : ring) positions.push_back({lon, lat});
  return positions;
}

void AddCandidates(FileFeature feature, const std::string& source, FieldCandidates* found) {
  const std::string label = feature.name.empty() ? feature.index : feature.name;
  const bool one_part = feature.polygons.size() == 1;
  for (std::size_t part = 0; part < feature.polygons.size(); ++part) {
    const std::string suffix = one_part ? "" : "." + std::to_string(part);
    FieldCandidate candidate;
    candidate.label = label + suffix;
    candidate.index = feature.index + suffix;
    const std::string name = feature.name.empty() ? feature.default_name : candidate.label;
    candidate.feature = {
        {"type", "Feature"},
        {"properties", {{"name", name}}},
        {"geometry", {{"type", "Polygon"}, {"coordinates", std::move(feature.polygons[part])}}}};
    candidate.source = source;
    found->candidates.push_back(std::move(candidate));
  }
}

}  // namespace furrow::api
