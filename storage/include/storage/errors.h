// What a failed Store call's Status says beyond its code, for callers that answer each kind of
// failure differently (the HTTP API: 507, 503 with Retry-After, 500).
//
// Contract:
//  - kResourceExhausted from the Store means that the file system holding the database is full:
//    SQLITE_FULL, an I/O error with errno ENOSPC or EDQUOT, or an I/O error (or a file that
//    cannot be opened) while that file system has no room left. Its message starts with
//    "disk full: ". Nothing of the failed call was stored; the same call can succeed once space
//    is freed.
//  - IsUnavailable(status) is true for a failure that may pass by itself and where the store
//    cannot tell more: the database stayed locked past busy_timeout (SQLITE_BUSY, SQLITE_LOCKED)
//    or an I/O error on a file system that still has room. The code stays kInternal (the
//    message carries SQLite's); nothing of the failed call was stored; a retry later may work.
#pragma once

#include <string>

#include "engine/status.h"

namespace furrow::storage {

// A kInternal status that IsUnavailable() recognises; `message` names the cause.
Status UnavailableError(std::string message);
bool IsUnavailable(const Status& status);

}  // namespace furrow::storage
