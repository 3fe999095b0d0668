#include "screwdem/sim/build_info.hpp"

#include <ctime>

#include "screwdem_build_info.h"  // generated into the build tree by cmake/build_info.cmake

namespace screwdem::sim {

const BuildInfo& build_info() {
    static const BuildInfo info = [] {
        BuildInfo b;
        b.version = SCREWDEM_BUILD_VERSION;
        b.commit = SCREWDEM_BUILD_COMMIT;
        b.dirty = SCREWDEM_BUILD_DIRTY;
        b.build_type = SCREWDEM_BUILD_TYPE;
        b.compiler = SCREWDEM_BUILD_COMPILER;
#ifdef SCREWDEM_HAVE_OPENMP
        b.openmp = true;
#endif
        return b;
    }();
    return info;
}

std::string iso8601_utc_now() {
    const std::time_t now = std::time(nullptr);
    std::tm utc{};
    gmtime_r(&now, &utc);
    char buf[32];
    std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%SZ", &utc);
    return buf;
}

}  // namespace screwdem::sim
