// Choosing one field among a file's candidates (field_import.h). A minimal version for the field
// files; the GeoJSON reader's choice is the same rule.
#include "api/field_import.h"

namespace furrow::api {
namespace {

constexpr std::size_t kLabelsListed = 20;  // a farm's file may hold hundreds

std::string Labels(const std::vector<FieldCandidate>& candidates) {
  std::string labels;
  for (std::size_t i = 0; i < candidates.size() && i < kLabelsListed; ++i) {
    labels += (i == 0 ? "\"" : ", \"") + candidates[i].label + "\"";
  }
  if (candidates.size() > kLabelsListed) {
    labels += " and " + std::to_string(candidates.size() - kLabelsListed) + " more";
  }
  return labels;
}

ApiError ChoiceError(std::string detail) {
  return ApiError{StatusCode::kInvalidArgument, "", std::move(detail)};
}

}  // namespace

ApiResult<FieldCandidate> ChooseFieldCandidate(std::vector<FieldCandidate> candidates,
                                               const std::optional<std::string>& choice) {
  if (candidates.empty()) return ChoiceError("the file holds no polygon");
  if (!choice) {
    if (candidates.size() == 1) return std::move(candidates.front());
    return ChoiceError("the file holds " + std::to_string(candidates.size()) +
                       " polygons: choose one with ?feature=<label>, one of " + Labels(candidates));
  }
  for (FieldCandidate& candidate : candidates) {
    if (candidate.label == *choice) return std::move(candidate);
  }
  return ChoiceError("no polygon of the file is labelled \"" + *choice + "\" (?feature=); its " +
                     "labels: " + Labels(candidates));
}

}  // namespace furrow::api
