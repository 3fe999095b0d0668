#pragma once
// Private to the sim module: the [[cg]] blocks of a case, sampled on their steps during the run
// and written to run.h5 /fields/<name>/ (layout: docs/coarse-graining.md §5).

#include <memory>
#include <ostream>
#include <string>
#include <vector>

#include "screwdem/cg/coarse_grainer.hpp"
#include "screwdem/io/checkpoint.hpp"
#include "screwdem/io/run_file.hpp"
#include "screwdem/scene/scene.hpp"
#include "screwdem/sim/simulation.hpp"

namespace screwdem::sim {

class CoarseGrainingOutput {
public:
    CoarseGrainingOutput(const scene::Scene& scene, const Simulation& sim);
    /// True when some [[cg]] samples at the step after the current one (call before stepping, then
    /// Simulation::request_contacts()).
    bool due_next(const Simulation& sim) const;
    /// Accumulates every [[cg]] due at the current step (call right after the recording step).
    void sample(const Simulation& sim);
    /// Writes the averaged fields of every [[cg]] to run.h5 (replacing earlier writes) and
    /// <folder>/fields.xmf, which shows them in ParaView on their (curvilinear) grids.
    void write(io::RunFile& file, const std::string& folder, double time) const;
    bool empty() const { return blocks_.empty(); }
    /// Saves every block's running sums and the sample count into a checkpoint.
    void save(io::Checkpoint& c) const;
    /// Continues the sums of a checkpoint written by the same case; warns on `warn` for a block
    /// whose sums are missing or do not fit (its average then covers the time after the restart).
    void load(const io::Checkpoint& c, std::ostream& warn);
    /// Wall seconds spent accumulating, and samples taken (for the cost report).
    double seconds() const { return seconds_; }
    std::uint64_t samples() const { return samples_; }

private:
    struct Block {
        scene::CoarseGrainingSpec spec;
        std::unique_ptr<cg::CoarseGrainer> grainer;
        int mesh = -1;            // mesh whose rotation the helix phase follows
        double phase_sign = 1.0;  // +1 when the mesh axis and the grid axis agree
    };
    std::vector<Block> blocks_;
    double seconds_ = 0.0;
    std::uint64_t samples_ = 0;
};

}  // namespace screwdem::sim
