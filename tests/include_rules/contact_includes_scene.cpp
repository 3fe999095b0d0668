// Must NOT compile with contact's include folders: contact takes its own plain structs
// (contact/materials.hpp) and sim converts the scene into them (src/sim/contact_inputs.cpp), so
// contact does not see scene/ (ctest include_rule_contact_not_scene).
#include "screwdem/scene/scene.hpp"
