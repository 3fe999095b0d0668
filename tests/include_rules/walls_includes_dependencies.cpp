// Must compile with walls' include folders: its own headers, those of its DEPS (contact,
// neighbour) and theirs (particles, core) (ctest include_rule_walls_dependencies).
#include "screwdem/contact/contact_law.hpp"
#include "screwdem/core/vec3.hpp"
#include "screwdem/neighbour/verlet_neighbours.hpp"
#include "screwdem/particles/particle_store.hpp"
#include "screwdem/walls/mesh_wall.hpp"
