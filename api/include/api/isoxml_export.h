// ISO 11783-10 (ISOXML) version 4 TASKDATA for a tractor terminal: a mission's field and its rows
// as guidance lines, the way a farm management system hands them over on a USB stick.
//
// Contract: nothing here throws; fallible calls return an ApiResult (codec.h).
//
// MissionTaskDataXml() writes TASKDATA.XML (UTF-8, VersionMajor 4, VersionMinor 3,
// DataTransferOrigin 1 = from a farm management system) holding, with ids numbered from 1 in
// document order:
//  - CTR1 (customer) and FRM1 (farm), both designated "Furrow": the field's owner is not known;
//  - PFD1, the partfield: C = the field's name (or "Furrow field" when it has none), D = the
//    mission's worked area (the sum of its cells, whole square metres), E = CTR1, F = FRM1;
//    - the boundary: PLN A=1 (partfield boundary) with one LSG A=1 (exterior ring);
//    - each obstacle, in the field's order: PLN A=6 (obstacle) B="obstacle N" with one LSG A=1;
//    - for each cell, in driving order: GGP<k> B="cell C" holding one GPN per row (swath
//      segment) of the cell in driving order: A=GPN<n>, B="cell C row R", C=1 (AB line), E=4
//      (no propagation: the rows are given one by one, at the mission's spacing, not the
//      terminal's implement width), with an LSG A=5 (guidance pattern) of two PNTs, A=6 at the
//      row's start and A=7 at its end.
// Rings are closed (the first point repeated at the end) in the field's vertex order. Every PNT
// is C = latitude, D = longitude in degrees with 9 decimals (1e-9 degrees, about 0.1 mm), A=2
// (other) on rings. Designators are cut to ISOXML's 32 characters; attribute values are escaped
// (& < > " and control characters). Turns, headland passes and transits are not exported.
// Errors: the document's decoding error (pointer into the document); kInvalidArgument at
// "/field" when the document has no `field`; kFailedPrecondition with pointer "" when
// `projection` is "" (a native field has no geo-reference, and ISOXML positions are WGS 84);
// kInvalidArgument with pointer "" for a projection that does not parse.
//
// TaskDataZip() packs TASKDATA.XML as TASKDATA/TASKDATA.XML in a zip archive (deflated, the
// folder entry first, both stamped `modified_unix_s`), the layout a terminal reads from the root
// of a USB stick once unpacked. Errors: kInternal when libzip fails.
#pragma once

#include <cstdint>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>

#include "api/codec.h"

namespace furrow::api {

ApiResult<std::string> MissionTaskDataXml(const nlohmann::json& mission_document,
                                          std::string_view projection);

ApiResult<std::string> TaskDataZip(std::string_view taskdata_xml, int64_t modified_unix_s);

}  // namespace furrow::api
