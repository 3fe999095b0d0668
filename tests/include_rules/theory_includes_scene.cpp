// Must NOT compile with theory's include folders: theory depends on core alone (CMakeLists.txt),
// so scene/ is not in its include tree (ctest include_rule_theory_not_scene).
#include "screwdem/scene/scene.hpp"
