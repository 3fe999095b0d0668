#pragma once
// Private to the sim module: the one place where the validated case (scene/) becomes the plain
// inputs of the contact module (contact/materials.hpp), so contact/ does not see the case format.

#include "screwdem/contact/contact_state.hpp"
#include "screwdem/contact/effects.hpp"
#include "screwdem/contact/interaction_table.hpp"
#include "screwdem/contact/materials.hpp"
#include "screwdem/scene/scene.hpp"

namespace screwdem::sim {

/// The [contact] block's slot choices.
contact::LawChoice law_choice_of(const scene::ContactSpec& contact);
/// Run-time law options from the [contact] block and the time step dt [s].
contact::LawParams law_params_of(const scene::ContactSpec& contact, double dt);
/// The material-pair table of the case: particle materials from insertions and imports, wall
/// materials from meshes and (when some axis has walls) the box walls (InteractionTable checks
/// that every pair of them that can meet has an interaction).
contact::InteractionTable interaction_table_of(const scene::Scene& s);
/// The effects of the case with its table.
contact::Effects effects_of(const scene::Scene& s, const contact::InteractionTable& table);

}  // namespace screwdem::sim
