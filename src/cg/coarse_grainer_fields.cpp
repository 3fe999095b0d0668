// CoarseGrainer::fields(): turns the accumulated sums into averaged fields and their metadata.
#include "screwdem/cg/coarse_grainer.hpp"

namespace screwdem::cg {

Fields CoarseGrainer::fields() const {
    Fields out;
    const GridSpec& s = grid_.spec();
    out.system = s.system;
    out.axis_names = grid_.axis_names();
    out.axis_units = grid_.axis_units();
    out.kernel = kernel_.type;
    out.width = kernel_.width;
    out.cutoff = kernel_.cutoff();
    out.samples = samples_;
    out.pitch = s.pitch;
    for (int a = 0; a < 3; ++a) {
        out.shape[a] = grid_.cells(a);
        out.averaged[a] = s.axes[a].averaged;
        for (std::size_t j = 0; j <= grid_.cells(a); ++j) out.edges[a].push_back(grid_.edge(a, j));
        for (std::size_t j = 0; j < grid_.cells(a); ++j) out.centres[a].push_back(grid_.centre(a, j));
    }
    for (std::size_t i = 0; i <= out.shape[0]; ++i)
        for (std::size_t j = 0; j <= out.shape[1]; ++j)
            for (std::size_t k = 0; k <= out.shape[2]; ++k) {
                const Vec3 x = grid_.to_cartesian({out.edges[0][i], out.edges[1][j], out.edges[2][k]});
                out.nodes.insert(out.nodes.end(), {x.x, x.y, x.z});
            }

    const std::size_t n = grid_.size();
    auto make = [n](const char* name, const char* unit, std::size_t comps) {
        return Field{name, unit, comps, std::vector<double>(n * comps, 0.0)};
    };
    Field nd = make("number_density", "1/m^3", 1), phi = make("volume_fraction", "1", 1),
          rho = make("density", "kg/m^3", 1), vel = make("velocity", "m/s", 3), kin = make("kinetic_stress", "Pa", 9),
          con = make("contact_stress", "Pa", 9), tot = make("stress", "Pa", 9),
          coord = make("coordination_number", "1", 1), fab = make("fabric", "1", 9);
    out.cell_volume.resize(n);
    const double samples = samples_ > 0 ? double(samples_) : 1.0;
    for (std::size_t i0 = 0; i0 < out.shape[0]; ++i0)
        for (std::size_t i1 = 0; i1 < out.shape[1]; ++i1)
            for (std::size_t i2 = 0; i2 < out.shape[2]; ++i2) {
                const std::size_t c = grid_.index(i0, i1, i2);
                const double volume = grid_.cell_volume(i0, i1, i2);
                out.cell_volume[c] = volume;
                const double inv = 1.0 / (volume * samples);
                const double* a = &particle_acc_[c * stride_];
                nd.values[c] = a[0] * inv;
                phi.values[c] = a[1] * inv;
                rho.values[c] = a[2] * inv;
                // u = <p>/<ρ> (Goldhirsch 2010, momentum density / density); left 0 where no particle contributes.
                double u[3] = {0.0, 0.0, 0.0};
                if (a[2] > 0.0)
                    for (int k = 0; k < 3; ++k) u[k] = a[3 + k] / a[2];
                for (int k = 0; k < 3; ++k) vel.values[3 * c + k] = u[k];
                // σᵏ = Σ m v'v' W = <Σ m v v W> - ρ u u (Goldhirsch 2010, kinetic stress): fluctuations are
                // taken about the time-averaged u, so temporal fluctuations count as kinetic stress.
                const double flux[3][3] = {{a[6], a[7], a[8]}, {a[7], a[9], a[10]}, {a[8], a[10], a[11]}};
                for (int p = 0; p < 3; ++p)
                    for (int q = 0; q < 3; ++q) {
                        const double k = flux[p][q] * inv - rho.values[c] * u[p] * u[q];
                        const double cs = contact_acc_[c * 9 + 3 * p + q] * inv;
                        kin.values[9 * c + 3 * p + q] = k;
                        con.values[9 * c + 3 * p + q] = cs;
                        tot.values[9 * c + 3 * p + q] = k + cs;
                    }
                if (options_.fabric) {
                    // Z = Σ n_c,i W / Σ W (number-weighted); F = Σ V_i Σ_c n⊗n W, tr F = Σ V_i Z_i W ≈ φ Z.
                    coord.values[c] = a[0] > 0.0 ? a[12] / a[0] : 0.0;
                    const double f[3][3] = {{a[13], a[14], a[15]}, {a[14], a[16], a[17]}, {a[15], a[17], a[18]}};
                    for (int p = 0; p < 3; ++p)
                        for (int q = 0; q < 3; ++q) fab.values[9 * c + 3 * p + q] = f[p][q] * inv;
                }
            }
    out.fields = {std::move(nd),  std::move(phi), std::move(rho), std::move(vel),
                  std::move(kin), std::move(con), std::move(tot)};
    if (options_.fabric) {
        out.fields.push_back(std::move(coord));
        out.fields.push_back(std::move(fab));
    }
    return out;
}

}  // namespace screwdem::cg
