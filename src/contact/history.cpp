#include "screwdem/contact/history.hpp"

namespace screwdem::contact {

void ContactHistory::prepare(std::size_t entries, bool need_tangential, bool need_rolling) {
    if (need_tangential) tangential.resize(entries);
    else std::vector<Vec3>().swap(tangential);
    if (need_rolling) rolling.resize(entries);
    else std::vector<Vec3>().swap(rolling);
}

void ContactHistory::transfer(const neighbour::HistoryRemap& remap) {
    const bool has_t = !tangential.empty(), has_r = !rolling.empty();
    if (!has_t && !has_r) return;
    if (remap.identity()) {
        if (has_t) tangential.resize(remap.target_size());
        if (has_r) rolling.resize(remap.target_size());
        return;
    }
    if (has_t) remap.check_source(tangential.size());
    if (has_r) remap.check_source(rolling.size());
    std::vector<Vec3> t(has_t ? remap.target_size() : 0), r(has_r ? remap.target_size() : 0);
    const bool live_only = remap.live_only();
    remap.for_each([&](std::size_t k, std::uint32_t s, bool flipped) {
        if (live_only && !(has_t && !(tangential[s] == Vec3{})) && !(has_r && !(rolling[s] == Vec3{}))) return;
        const double sign = flipped ? -1.0 : 1.0;
        if (has_t) t[k] = tangential[s] * sign;
        if (has_r) r[k] = rolling[s] * sign;
    });
    tangential.swap(t);
    rolling.swap(r);
}

void ContactHistory::append_record(std::size_t k, std::vector<double>& out) const {
    if (!tangential.empty()) out.insert(out.end(), {tangential[k].x, tangential[k].y, tangential[k].z});
    if (!rolling.empty()) out.insert(out.end(), {rolling[k].x, rolling[k].y, rolling[k].z});
}

ContactHistory ContactHistory::of_records(const std::vector<double>& values, std::size_t per, std::size_t records,
                                          bool need_tangential, bool need_rolling) {
    ContactHistory h;
    h.prepare(records, need_tangential, need_rolling);
    for (std::size_t k = 0; k < records; ++k) {
        const double* v = &values[per * k];
        if (need_tangential) h.tangential[k] = {v[0], v[1], v[2]};
        if (need_rolling)
            h.rolling[k] = {v[3 * need_tangential], v[3 * need_tangential + 1], v[3 * need_tangential + 2]};
    }
    return h;
}

}  // namespace screwdem::contact
