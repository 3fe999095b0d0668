#include "screwdem/neighbour/locality.hpp"

#include <cstddef>
#include <stdexcept>
#include <vector>

namespace screwdem::neighbour {

double far_pair_fraction(const NeighbourList& list, std::uint32_t window) {
    if (list.partner.empty()) return 0.0;
    std::size_t far = 0;
    const std::size_t rows = list.offset.empty() ? 0 : list.offset.size() - 1;
    for (std::size_t i = 0; i < rows; ++i)
        for (std::uint32_t k = list.offset[i]; k < list.offset[i + 1]; ++k)
            far += list.partner[k] > i + window;  // half list: partner > i
    return static_cast<double>(far) / static_cast<double>(list.partner.size());
}

Locality measure_locality(const NeighbourList& list, std::span<const std::uint32_t> order, const LocalityPolicy& policy) {
    const std::size_t rows = list.offset.empty() ? 0 : list.offset.size() - 1;
    if (order.size() != rows) throw std::invalid_argument("measure_locality: the order does not cover the list's rows");
    Locality l;
    if (list.partner.empty()) return l;
    std::vector<std::uint32_t> new_slot(rows);
    for (std::size_t k = 0; k < rows; ++k) new_slot[order[k]] = static_cast<std::uint32_t>(k);
    std::size_t far_now = 0, far_sorted = 0;
    const std::uint32_t w = policy.window;
    for (std::size_t i = 0; i < rows; ++i) {
        const std::uint32_t ni = new_slot[i];
        for (std::uint32_t k = list.offset[i]; k < list.offset[i + 1]; ++k) {
            const std::uint32_t j = list.partner[k];
            far_now += j > i + w;
            const std::uint32_t nj = new_slot[j];
            far_sorted += (ni > nj ? ni - nj : nj - ni) > w;
        }
    }
    const double n = static_cast<double>(list.partner.size());
    l.far_now = static_cast<double>(far_now) / n;
    l.far_sorted = static_cast<double>(far_sorted) / n;
    l.decayed = l.far_now > l.far_sorted + policy.tolerance;
    return l;
}

}  // namespace screwdem::neighbour
