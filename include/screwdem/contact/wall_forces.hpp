#pragma once
/// \file
/// Particle-wall contacts with the same composed law as particle pairs. A wall is the body j with
/// R* = R_i, m* = m_i (infinitely large and heavy), ω_j = 0 and a given velocity at the contact
/// point. evaluate_wall_contact() is the per-contact entry point that triangle-mesh walls call;
/// compute_box_wall_forces() applies it to the box faces of axes with Boundary::walls (at rest).

#include <algorithm>
#include <array>
#include <cstdint>
#include <stdexcept>

#include "screwdem/contact/contact_law.hpp"
#include "screwdem/contact/history.hpp"
#include "screwdem/contact/interaction_table.hpp"
#include "screwdem/contact/pair_forces.hpp"
#include "screwdem/domain/box.hpp"
#include "screwdem/particles/particle_store.hpp"

namespace screwdem::contact {

/// The ContactState of one particle-wall contact, the one wall state of box faces and meshes.
/// `normal` is the unit vector from the wall contact point towards the particle centre, `overlap`
/// δ = R_i - distance(centre, wall) > 0 [m], `wall_velocity` the wall's velocity at the contact
/// point [m/s] (a moving wall's rotation is already in it). Wall conventions: R_j = 0, ω_j = 0,
/// R* = R_i, m* = m_i, and for EPSD rolling I_r = I_i + m_i R_i² (Ai et al. 2011, eq. 32 with an
/// infinitely heavy wall).
template <class Law>
[[gnu::always_inline]] inline ContactState wall_contact_state(const Vec3& normal, double overlap, const Vec3& velocity_i,
                                                              const Vec3& omega_i, const Vec3& wall_velocity,
                                                              double radius_i, double mass_i, double inertia_i) {
    ContactState cs;
    cs.normal = normal;
    cs.overlap = overlap;
    cs.distance = radius_i - overlap;
    cs.relative_velocity = velocity_i - wall_velocity;
    cs.omega_i = omega_i;
    cs.radius_i = radius_i;
    cs.radius_j = 0.0;
    cs.effective_radius = radius_i;
    cs.effective_mass = mass_i;
    if constexpr (Law::needs_rolling_inertia) cs.rolling_inertia = inertia_i + mass_i * radius_i * radius_i;
    (void)inertia_i;
    return cs;
}

/// One particle-wall contact (wall_contact_state for the arguments): the force and torque on the
/// particle (torque_j is meaningless). Histories may be null when the law needs none.
template <class Law, bool WantEnergy = false>
inline ContactResult evaluate_wall_contact(const Vec3& normal, double overlap, const Vec3& velocity_i,
                                           const Vec3& omega_i, const Vec3& wall_velocity, double radius_i,
                                           double mass_i, double inertia_i, const PairCoefficients& c,
                                           const LawParams& p, Vec3* tangential_history, Vec3* rolling_history) {
    const ContactState cs = wall_contact_state<Law>(normal, overlap, velocity_i, omega_i, wall_velocity, radius_i,
                                                    mass_i, inertia_i);
    return Law::template evaluate<WantEnergy>(cs, c, p, tangential_history, rolling_history);
}

namespace detail {

/// A box face: axis, side (0: lower face, normal +e_axis; 1: upper face, normal -e_axis), position.
struct BoxFace {
    int axis;
    int side;
    double position;
};

/// Particles [b, e) of `slots` (or slots b..e-1 themselves when slots is null).
template <class Law, bool WantEnergy>
void wall_range(particles::ParticleStore& s, const std::array<BoxFace, 6>& faces, int face_count,
                std::uint32_t wall_material, WallHistory& h, const InteractionTable& table, const LawParams& p,
                const std::uint32_t* slots, std::int64_t b, std::int64_t e, ContactStats& st) {
    for (std::int64_t k = b; k < e; ++k) {
        const std::int64_t i = slots ? static_cast<std::int64_t>(slots[k]) : k;
        const double r = s.radius[i];
        for (int q = 0; q < face_count; ++q) {
            const BoxFace& face = faces[q];
            const double gap = face.side == 0 ? s.position[i][face.axis] - face.position
                                              : face.position - s.position[i][face.axis];
            const std::size_t slot = box_faces * static_cast<std::size_t>(i) + 2 * face.axis + face.side;
            const double overlap = r - gap;
            if (overlap <= 0.0) {
                if constexpr (Law::needs_tangential_history) h.tangential[slot] = Vec3{};
                if constexpr (Law::needs_rolling_history) h.rolling[slot] = Vec3{};
                continue;
            }
            Vec3 n;
            n[face.axis] = face.side == 0 ? 1.0 : -1.0;
            const ContactResult c =
                evaluate_wall_contact<Law, WantEnergy>(n, overlap, s.velocity[i], s.angular_velocity[i], Vec3{}, r,
                                                       s.mass[i], s.inertia[i], table.pair(s.material[i], wall_material),
                                                       p, Law::needs_tangential_history ? &h.tangential[slot] : nullptr,
                                                       Law::needs_rolling_history ? &h.rolling[slot] : nullptr);
            s.force[i] += c.force;
            if constexpr (Law::exerts_torque) s.torque[i] += c.torque_i;
            ++st.contacts;
            st.max_overlap = std::max(st.max_overlap, overlap);
            st.max_overlap_ratio = std::max(st.max_overlap_ratio, overlap / r);
            st.wall_force -= c.force;
            if constexpr (WantEnergy) {
                st.elastic_energy += c.energy;
                if (st.record)
                    st.record->push_back({static_cast<std::uint32_t>(i), -1, s.position[i] - n * (r - overlap), c.force,
                                          overlap, 2 * face.axis + face.side});
            }
        }
    }
}

}  // namespace detail

/// Slots of the particles that can touch a plane wall of `box` before the next neighbour rebuild:
/// those within `reach` [m] of a wall face (reach = the Verlet skin, since no particle moves more
/// than the skin between rebuilds). The others have zero wall history (see zero_far_wall_history).
std::vector<std::uint32_t> wall_candidates(const particles::ParticleStore& store, const domain::Box& box, double reach);

/// Zeroes the wall history of every particle not in `candidates` (sorted): a contact that ended
/// while the particle was still a candidate was zeroed then; this makes it true for all.
void zero_far_wall_history(WallHistory& history, const std::vector<std::uint32_t>& candidates, std::size_t n);

/// The forces of the box's plane walls (faces of axes with Boundary::walls, at rest, material
/// `wall_material`) on every particle, or only on `candidates` (sorted slots, from wall_candidates)
/// when given: this keeps the cost proportional to the wall area rather than the particle count.
/// Each particle is independent, so a pass can be split over threads without buffers:
/// add_entries() takes a range of entries (candidates, or slots), add_slots() the entries whose
/// slots lie in [b, e) (for compute_pair_forces' rows_done, which owns those slots).
/// `history` must be prepared for store.size() particles.
template <class Law>
class BoxWallPass {
public:
    BoxWallPass(particles::ParticleStore& store, const domain::Box& box, std::uint32_t wall_material,
                WallHistory& history, const InteractionTable& table, const LawParams& p, bool want_energy,
                const std::vector<std::uint32_t>* candidates)
        : store_(store),
          wall_material_(wall_material),
          history_(history),
          table_(table),
          p_(p),
          want_energy_(want_energy),
          slots_(candidates ? candidates->data() : nullptr),
          entries_(candidates ? static_cast<std::int64_t>(candidates->size()) : static_cast<std::int64_t>(store.size())) {
        for (int a = 0; a < 3; ++a)
            if (box.boundary[a] == domain::Boundary::walls) {
                faces_[face_count_++] = {a, 0, box.lo[a]};
                faces_[face_count_++] = {a, 1, box.hi[a]};
            }
        if (empty()) return;
        const std::size_t need = box_faces * store.size();
        if ((Law::needs_tangential_history && history.tangential.size() != need) ||
            (Law::needs_rolling_history && history.rolling.size() != need))
            throw std::logic_error("BoxWallPass: WallHistory not prepared for this store and law");
    }

    /// No wall faces or no particles to visit.
    bool empty() const { return face_count_ == 0 || entries_ == 0; }
    std::int64_t entries() const { return entries_; }

    /// Entries [b, e) (indices into the candidates, or slots when there are none).
    void add_entries(std::int64_t b, std::int64_t e, ContactStats& st) const {
        if (empty() || b >= e) return;
        if (want_energy_)
            detail::wall_range<Law, true>(store_, faces_, face_count_, wall_material_, history_, table_, p_, slots_, b,
                                          e, st);
        else
            detail::wall_range<Law, false>(store_, faces_, face_count_, wall_material_, history_, table_, p_, slots_, b,
                                           e, st);
    }

    /// The entries whose slots lie in [b, e).
    void add_slots(std::uint32_t b, std::uint32_t e, ContactStats& st) const {
        if (!slots_) return add_entries(b, std::min<std::int64_t>(e, entries_), st);
        const std::uint32_t* first = std::lower_bound(slots_, slots_ + entries_, b);
        const std::uint32_t* last = std::lower_bound(first, slots_ + entries_, e);
        add_entries(first - slots_, last - slots_, st);
    }

private:
    particles::ParticleStore& store_;
    std::array<detail::BoxFace, 6> faces_{};
    int face_count_ = 0;
    std::uint32_t wall_material_;
    WallHistory& history_;
    const InteractionTable& table_;
    const LawParams& p_;
    bool want_energy_;
    const std::uint32_t* slots_;
    std::int64_t entries_;
};

/// Adds the forces of the box's plane walls to the particles (see BoxWallPass), on the calling
/// thread. The engine adds them inside its pair-force region instead (compute_pair_forces'
/// rows_done), split by the ranges that own the slots.
template <class Law>
ContactStats compute_box_wall_forces(particles::ParticleStore& store, const domain::Box& box, std::uint32_t wall_material,
                                     WallHistory& history, const InteractionTable& table, const LawParams& p,
                                     bool want_energy = false, std::vector<RecordedContact>* record = nullptr,
                                     const std::vector<std::uint32_t>* candidates = nullptr) {
    const BoxWallPass<Law> pass(store, box, wall_material, history, table, p, want_energy, candidates);
    ContactStats total;
    total.record = want_energy ? record : nullptr;
    pass.add_entries(0, pass.entries(), total);
    total.record = nullptr;
    return total;
}

}  // namespace screwdem::contact
