// Must NOT compile with walls' include folders: no module below sim/ sees sim/ (CMakeLists.txt),
// so a header-only use is refused too (ctest include_rule_walls_not_sim).
#include "screwdem/sim/simulation.hpp"
