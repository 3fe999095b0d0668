#include "screwdem/app/openmp_defaults.hpp"

#include <unistd.h>

#include <cstdlib>
#include <fstream>

namespace screwdem::app {

void apply_openmp_wait_default(char** argv) {
    if (std::getenv("OMP_WAIT_POLICY") != nullptr || std::getenv("GOMP_SPINCOUNT") != nullptr) return;
    if (std::getenv("SCREWDEM_OPENMP_DEFAULTS") != nullptr) return;  // "0": opted out; "1": already re-executed
    double load = 0.0;
    std::ifstream in("/proc/loadavg");
    const long cores = sysconf(_SC_NPROCESSORS_ONLN);
    if (!(in >> load) || load < static_cast<double>(cores > 0 ? cores : 1) - passive_below_cores) return;
    if (setenv("OMP_WAIT_POLICY", "passive", 1) != 0 || setenv("SCREWDEM_OPENMP_DEFAULTS", "1", 1) != 0) return;
    execv("/proc/self/exe", argv);
    // Not re-executed: continue with libgomp's own defaults (results do not depend on them).
    unsetenv("OMP_WAIT_POLICY");
}

}  // namespace screwdem::app
