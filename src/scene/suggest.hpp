#pragma once
/// \file
/// The scene reader's did-you-mean helpers: the shared ones of core/suggest.hpp.

#include "screwdem/core/suggest.hpp"

namespace screwdem::scene::detail {

using core::closest_match;
using core::quoted_list;
using core::suggestion;

}  // namespace screwdem::scene::detail
