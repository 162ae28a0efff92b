#include "field_file_support.h"

#include <cpl_error.h>
#include <cpl_http.h>
#include <cpl_string.h>
#include <cpl_vsi.h>
#include <gdal.h>
#include <ogr_srs_api.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <map>
#include <mutex>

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

std::string Lower(std::string text) {
  for (char& c : text) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return text;
}

void ReplaceAll(std::string* text, const std::string& from) {
  for (std::size_t at = text->find(from); at != std::string::npos; at = text->find(from, at)) {
    text->erase(at, from.size());
  }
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

MemoryFile::MemoryFile(std::string_view bytes, std::string_view extension) : bytes_(bytes) {
  static std::atomic<std::uint64_t> next_id{0};
  path_ = "/vsimem/furrow-import-" + std::to_string(next_id++) + std::string(extension);
  VSILFILE* file = VSIFileFromMemBuffer(path_.c_str(), reinterpret_cast<GByte*>(bytes_.data()),
                                        bytes_.size(), FALSE);
  if (file != nullptr) VSIFCloseL(file);
}

MemoryFile::~MemoryFile() {
  VSIUnlink(path_.c_str());
}

std::string MemoryFile::Scrub(std::string text) const {
  ReplaceAll(&text, ZipRoot() + "/");
  ReplaceAll(&text, ZipRoot());
  ReplaceAll(&text, path_);
  return text;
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

ApiResult<std::vector<ZipEntry>> ListZip(const MemoryFile& zip) {
  GdalOnce();
  QuietGdalErrors errors;
  const std::string root = zip.ZipRoot();
  char** names = VSIReadDirRecursive(root.c_str());
  std::vector<ZipEntry> entries;
  std::size_t total_bytes = 0;
  for (char** name = names; name != nullptr && *name != nullptr; ++name) {
    const std::string entry = *name;
    VSIStatBufL stat;
    if (VSIStatL((root + "/" + entry).c_str(), &stat) != 0 || VSI_ISDIR(stat.st_mode)) continue;
    if (("/" + entry + "/").find("/../") != std::string::npos) {
      CSLDestroy(names);
      return FileError("the zip entry \"" + entry + "\" leaves the archive (\"..\")");
    }
    total_bytes += static_cast<std::size_t>(stat.st_size);
    entries.push_back({entry, static_cast<std::size_t>(stat.st_size)});
  }
  CSLDestroy(names);
  if (entries.empty()) {
    return FileError(
        "the body is not a zip archive that can be read (truncated, corrupt or empty)");
  }
  if (total_bytes > kMaxImportExpandedBytes) {
    return FileError("the zip's files expand to " + std::to_string(total_bytes) +
                     " bytes, more than the limit of " + std::to_string(kMaxImportExpandedBytes));
  }
  return entries;
}

ApiResult<std::string> ReadZipEntry(const MemoryFile& zip, const std::string& name) {
  QuietGdalErrors errors;
  GByte* data = nullptr;
  vsi_l_offset size = 0;
  const std::string path = zip.ZipRoot() + "/" + name;
  if (!VSIIngestFile(nullptr, path.c_str(), &data, &size,
                     static_cast<GIntBig>(kMaxImportExpandedBytes))) {
    VSIFree(data);
    return FileError("the zip entry \"" + name +
                     "\" cannot be read: " + zip.Scrub(errors.Last("its data is cut or corrupt")));
  }
  std::string bytes(reinterpret_cast<const char*>(data), static_cast<std::size_t>(size));
  VSIFree(data);
  return bytes;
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

std::vector<FieldCandidate> LabelCandidates(std::vector<FileFeature> features,
                                            const std::string& source) {
  std::map<std::string, int> name_counts;
  for (const FileFeature& feature : features) ++name_counts[feature.name];
  std::vector<FieldCandidate> candidates;
  for (FileFeature& feature : features) {
    const bool unique_name = !feature.name.empty() && name_counts[feature.name] == 1;
    const std::string label = unique_name ? feature.name : feature.fallback;
    const std::string name = feature.name.empty() ? feature.default_name : feature.name;
    for (std::size_t part = 0; part < feature.polygons.size(); ++part) {
      FieldCandidate candidate;
      candidate.label = feature.polygons.size() == 1 ? label : label + "." + std::to_string(part);
      candidate.feature = {
          {"type", "Feature"},
          {"properties", {{"name", name}}},
          {"geometry", {{"type", "Polygon"}, {"coordinates", std::move(feature.polygons[part])}}}};
      candidate.source = source;
      candidates.push_back(std::move(candidate));
    }
  }
  return candidates;
}

}  // namespace furrow::api
