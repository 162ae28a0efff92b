// What a failed Store call's Status says beyond its code, for callers that answer each kind of
// failure differently (the HTTP API: 507, 503 with Retry-After, 500).
//
// Contract:
//  - kResourceExhausted from the Store means that the file system holding the database is full:
//    SQLITE_FULL, an I/O error with errno ENOSPC or EDQUOT, or an I/O error (or a file that
//    cannot be opened) while that file system has no room left. Its message starts with
//    "disk full: ". Nothing of the failed call was stored; the same call can succeed once space
//    is freed.
//  - kUnavailable means a failure that may pass by itself and where the store cannot tell more:
//    the database stayed locked past busy_timeout (SQLITE_BUSY, SQLITE_LOCKED) or an I/O error
//    on a file system that still has room. The message carries SQLite's; nothing of the failed
//    call was stored; a retry later may work.
//  - kInternal is anything else SQLite reports.
#pragma once

#include "engine/status.h"
