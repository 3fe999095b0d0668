#include "screwdem/sim/stage_times.hpp"

#include <algorithm>

namespace screwdem::sim {

std::vector<StageRow> stage_rows(const StageTimes& t, double total) {
    return {{"pair_forces", t.pair_forces},
            {"walls", t.walls},
            {"neighbour", t.neighbour},
            {"integration", t.integration},
            {"insertion_outlet", t.insertion_outlet},
            {"output", t.output},
            {"cg", t.cg},
            {"other", std::max(0.0, total - t.sum())}};
}

}  // namespace screwdem::sim
