#include "screwdem/contact/hertz_mindlin_batch.hpp"

#include <cmath>

#include "screwdem/contact/contact_law.hpp"

namespace screwdem::contact {

namespace {

using Law = ContactLaw<HertzTsuji, MindlinHistory<IncrementalProjection>, NoRolling, NoCohesion>;

}  // namespace

// One clone per x86-64 micro-architecture level, chosen at load time (ifunc): the portable
// binary runs everywhere and uses AVX-512 or AVX2 where the CPU has them.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(__SANITIZE_ADDRESS__)
__attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#endif
void evaluate_hertz_mindlin_batch(HertzMindlinBatch& b, int n, const HertzMindlinConstants& constants) {
    // Local copies: the compiler then knows the batch's stores do not change them.
    const PairCoefficients c = constants.coefficients;
    const LawParams p = constants.params;
    for (int k = 0; k < n; ++k) {
        // Each lane is the composed law's evaluation of one contact (the same inline code as the
        // scalar pair loop); the select form of its Coulomb cap lets the loop vectorise.
        ContactState cs;
        const double inv_min_radius = set_pair_geometry(cs, Vec3{b.dx[k], b.dy[k], b.dz[k]}, b.dist2[k], b.ri[k],
                                                        b.rj[k], b.inv_mass_sum[k]);
        cs.relative_velocity = Vec3{b.vx[k], b.vy[k], b.vz[k]};
        cs.omega_i = Vec3{b.wix[k], b.wiy[k], b.wiz[k]};
        cs.omega_j = Vec3{b.wjx[k], b.wjy[k], b.wjz[k]};
        Vec3 xi{b.hx[k], b.hy[k], b.hz[k]};
        const ContactResult r = Law::evaluate<false>(cs, c, p, &xi, nullptr);
        b.hx[k] = xi.x;
        b.hy[k] = xi.y;
        b.hz[k] = xi.z;
        b.fx[k] = r.force.x;
        b.fy[k] = r.force.y;
        b.fz[k] = r.force.z;
        b.tix[k] = r.torque_i.x;
        b.tiy[k] = r.torque_i.y;
        b.tiz[k] = r.torque_i.z;
        b.tjx[k] = r.torque_j.x;
        b.tjy[k] = r.torque_j.y;
        b.tjz[k] = r.torque_j.z;
        b.overlap[k] = cs.overlap;
        b.contact_root[k] = std::sqrt(cs.effective_radius * cs.overlap);  // HertzTsuji's root (same value)
        b.overlap_ratio[k] = cs.overlap * inv_min_radius;
    }
}

double hertz_mindlin_batch_energy(const HertzMindlinBatch& b, int n, const HertzMindlinConstants& constants) {
    const PairCoefficients& c = constants.coefficients;
    double energy = 0.0;
    for (int k = 0; k < n; ++k) {
        // HertzTsuji::energy (2/5 k_n δ²) and MindlinHistory's ½ k_t |ξ|² with the stiffnesses of
        // HertzTsuji::evaluate and ::tangential at the stored sqrt(R* δ).
        NormalOutput no;
        no.root = b.contact_root[k];
        no.stiffness = (4.0 / 3.0) * c.youngs_eff * no.root;
        const TangentialCoefficients t = HertzTsuji::tangential(c, no, 0.0);
        const Vec3 xi{b.hx[k], b.hy[k], b.hz[k]};
        energy += HertzTsuji::energy(no, b.overlap[k]) + 0.5 * t.stiffness * norm2(xi);
    }
    return energy;
}

}  // namespace screwdem::contact
