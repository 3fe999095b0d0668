#pragma once
/// \file
/// What program wrote an output: version (the CMake project version), git commit of the sources
/// and build settings, as compiled in by cmake/build_info.cmake; and the current date in ISO 8601.

#include <string>

namespace screwdem::sim {

/// Description of this build.
struct BuildInfo {
    std::string version;     ///< project version, e.g. "0.1.0"
    std::string commit;      ///< full git commit hash of the sources, or "unknown" (no git checkout)
    std::string dirty;       ///< "yes" when tracked files differed from the commit at build time, "no", or "unknown"
    std::string build_type;  ///< CMAKE_BUILD_TYPE, e.g. "Release"
    std::string compiler;    ///< compiler id and version, e.g. "GNU 12.2.0"
    bool openmp = false;     ///< built with OpenMP threading
};

/// The build this program is.
const BuildInfo& build_info();

/// The current time as ISO 8601 UTC with seconds, e.g. "2026-12-19T23:40:07Z".
std::string iso8601_utc_now();

}  // namespace screwdem::sim
