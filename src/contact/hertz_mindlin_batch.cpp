#include "screwdem/contact/hertz_mindlin_batch.hpp"

#include <cmath>

namespace screwdem::contact {

// One clone per x86-64 micro-architecture level, chosen at load time (ifunc): the portable
// binary runs everywhere and uses AVX-512 or AVX2 where the CPU has them.
#if defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__) && !defined(__SANITIZE_ADDRESS__)
__attribute__((target_clones("arch=x86-64-v4", "arch=x86-64-v3", "default")))
#endif
void evaluate_hertz_mindlin_batch(HertzMindlinBatch& b, int n, const HertzMindlinConstants& c) {
    const double Y43 = (4.0 / 3.0) * c.youngs_eff, G8 = 8.0 * c.shear_eff;
    const double cn = c.normal_damping, ct = c.tangential_damping, mu = c.friction, dt = c.dt;
    const double hl = 0.5 * c.half_overlap_lever, damp = c.tangential_damping_on;
    const bool clamp = c.clamp_normal_force;
    for (int k = 0; k < n; ++k) {
        // Geometry: one sqrt and one division (see pair_forces.hpp, pair_range).
        const double dist = std::sqrt(b.dist2[k]);
        const double ri = b.ri[k], rj = b.rj[k], M = b.inv_mass_sum[k];
        const double P = ri * rj, S = ri + rj;
        const double q = 1.0 / (P * S * M * dist);
        const double inv_dist = P * S * M * q;
        const double nx = b.dx[k] * inv_dist, ny = b.dy[k] * inv_dist, nz = b.dz[k] * inv_dist;
        const double ov = S - dist;
        const double dq = dist * q;
        const double r_eff = P * P * M * dq, m_eff = P * S * dq;
        const double vx = b.vx[k], vy = b.vy[k], vz = b.vz[k];
        const double vn = vx * nx + vy * ny + vz * nz;
        // Normal: Hertz + Tsuji damping (normal_models.hpp, HertzTsuji).
        const double root = std::sqrt(r_eff * ov);
        const double damping_root = std::sqrt(m_eff * root);
        double fn = Y43 * root * ov - cn * damping_root * vn;
        fn = clamp ? (fn > 0.0 ? fn : 0.0) : fn;
        // Tangential velocity of the contact point (contact_law.hpp), lever arms R - λδ/2.
        const double shift = hl * ov, ci = ri - shift, cj = rj - shift;
        const double ax = b.wix[k] * ci + b.wjx[k] * cj, ay = b.wiy[k] * ci + b.wjy[k] * cj,
                     az = b.wiz[k] * ci + b.wjz[k] * cj;
        const double vtx = vx - nx * vn + (ny * az - nz * ay);
        const double vty = vy - ny * vn + (nz * ax - nx * az);
        const double vtz = vz - nz * vn + (nx * ay - ny * ax);
        // Mindlin spring, incremental projection, Coulomb cap (tangential_models.hpp).
        const double kt = G8 * root, gt = ct * damping_root;
        double hx = b.hx[k] + vtx * dt, hy = b.hy[k] + vty * dt, hz = b.hz[k] + vtz * dt;
        const double hn = hx * nx + hy * ny + hz * nz;
        hx -= hn * nx;
        hy -= hn * ny;
        hz -= hn * nz;
        const double cap = mu * std::fabs(fn);
        const double h2 = hx * hx + hy * hy + hz * hz;
        const bool slide = kt * kt * h2 > cap * cap;
        const double s = 1.0 / (std::sqrt(slide ? h2 : 1.0) * kt);
        const double a_f = slide ? -cap * kt * s : -kt;
        const double a_v = slide ? 0.0 : -damp * gt;
        const double a_h = slide ? cap * s : 1.0;
        const double ftx = hx * a_f + vtx * a_v, fty = hy * a_f + vty * a_v, ftz = hz * a_f + vtz * a_v;
        b.hx[k] = hx * a_h;
        b.hy[k] = hy * a_h;
        b.hz[k] = hz * a_h;
        b.fx[k] = nx * fn + ftx;
        b.fy[k] = ny * fn + fty;
        b.fz[k] = nz * fn + ftz;
        const double cx = ny * ftz - nz * fty, cy = nz * ftx - nx * ftz, cz = nx * fty - ny * ftx;
        b.tix[k] = -ci * cx;
        b.tiy[k] = -ci * cy;
        b.tiz[k] = -ci * cz;
        b.tjx[k] = -cj * cx;
        b.tjy[k] = -cj * cy;
        b.tjz[k] = -cj * cz;
        b.overlap[k] = ov;
        b.contact_root[k] = root;
        b.overlap_ratio[k] = ov * ((ri > rj ? ri : rj) * S * M * dq);
    }
}

}  // namespace screwdem::contact

namespace screwdem::contact {

double hertz_mindlin_batch_energy(const HertzMindlinBatch& b, int n, const HertzMindlinConstants& c) {
    const double Y43 = (4.0 / 3.0) * c.youngs_eff, G8 = 8.0 * c.shear_eff;
    double energy = 0.0;
    for (int k = 0; k < n; ++k) {
        const double root = b.contact_root[k], ov = b.overlap[k];
        const double h2 = b.hx[k] * b.hx[k] + b.hy[k] * b.hy[k] + b.hz[k] * b.hz[k];
        energy += 0.4 * (Y43 * root) * ov * ov + 0.5 * (G8 * root) * h2;
    }
    return energy;
}

}  // namespace screwdem::contact
