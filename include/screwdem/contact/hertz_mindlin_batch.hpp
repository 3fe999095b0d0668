#pragma once
/// \file
/// The Hertz–Mindlin contact with incremental tangential history (LIGGGHTS 3.8 `hertz
/// tangential history`, the law of the reference benchmarks), evaluated for a batch of touching
/// pairs held as structure of arrays, so that the compiler vectorises the arithmetic across
/// contacts (8 lanes with AVX-512, 4 with AVX2; the portable build selects the widest the CPU has
/// at run time through GCC target clones). The pair loop gathers touching pairs of one material
/// pair into the batch and scatters the results (pair_forces.hpp); everything else — other laws,
/// mixed materials — goes through the composed law.
///
/// One formula source: each lane calls ContactLaw<HertzTsuji, MindlinHistory<IncrementalProjection>,
/// NoRolling, NoCohesion>::evaluate and set_pair_geometry, the code of the scalar pair loop and of
/// the walls (normal_models.hpp, tangential_models.hpp, contact_law.hpp, contact_state.hpp). This
/// file alone is compiled with FMA contraction (CMakeLists.txt), so on a CPU with FMA its results
/// differ from the scalar loop's by the rounding of fused a·b + c (tests/contact/
/// hertz_mindlin_batch_test.cpp). The batch serves every step of that law, sampling steps
/// included (energies come from hertz_mindlin_batch_energy after the forces), so watching a run
/// never changes it.

#include <cstdint>

#include "screwdem/contact/contact_state.hpp"
#include "screwdem/contact/interaction_table.hpp"

namespace screwdem::contact {

/// Touching pairs of one force evaluation, structure of arrays. Inputs: separation d = x_i − x_j
/// (minimum image), |d|², radii, 1/m_i + 1/m_j, v_i − v_j, ω_i, ω_j, tangential history ξ.
/// Outputs: force on i, torques on i and j, updated ξ, overlap δ and δ / min(R_i, R_j).
struct HertzMindlinBatch {
    static constexpr int capacity = 64;
    alignas(64) double dx[capacity], dy[capacity], dz[capacity], dist2[capacity];
    alignas(64) double ri[capacity], rj[capacity], inv_mass_sum[capacity];
    alignas(64) double vx[capacity], vy[capacity], vz[capacity];
    alignas(64) double wix[capacity], wiy[capacity], wiz[capacity], wjx[capacity], wjy[capacity], wjz[capacity];
    alignas(64) double hx[capacity], hy[capacity], hz[capacity];
    alignas(64) double fx[capacity], fy[capacity], fz[capacity];
    alignas(64) double tix[capacity], tiy[capacity], tiz[capacity], tjx[capacity], tjy[capacity], tjz[capacity];
    alignas(64) double overlap[capacity], overlap_ratio[capacity];
    alignas(64) double contact_root[capacity];            ///< sqrt(R* δ) [m], for the elastic energy of sampling steps
    std::uint32_t i[capacity], j[capacity], k[capacity];  ///< slots and list position of each pair
};

/// Material and run constants of the batch (one material pair).
struct HertzMindlinConstants {
    PairCoefficients coefficients;  ///< the material pair's coefficients
    LawParams params;               ///< the run's options of the law
};

/// Evaluates pairs [0, n) of the batch (n <= capacity).
void evaluate_hertz_mindlin_batch(HertzMindlinBatch& b, int n, const HertzMindlinConstants& c);

/// Elastic energy [J] stored in pairs [0, n) of an evaluated batch: normal 2/5 k_n δ² with
/// k_n = 4/3 Y* sqrt(R* δ), tangential ½ k_t |ξ|² with k_t = 8 G* sqrt(R* δ) and the updated ξ
/// (the same terms as HertzTsuji::energy and MindlinHistory). Reads only the batch's outputs, so a
/// sampling step's forces are those of every other step, bit for bit.
double hertz_mindlin_batch_energy(const HertzMindlinBatch& b, int n, const HertzMindlinConstants& c);

}  // namespace screwdem::contact
