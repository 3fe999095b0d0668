#include "cg_output.hpp"

#include <chrono>
#include <filesystem>
#include <sstream>

#include "screwdem/io/atomic_file.hpp"
#include "screwdem/io/xdmf.hpp"

namespace screwdem::sim {

namespace {

cg::GridAxis axis_of(const Vec3& v) {
    cg::GridAxis a;
    a.lo = v.x;
    a.hi = v.y;
    a.averaged = v.z == 0;
    a.cells = a.averaged ? 1 : static_cast<std::size_t>(v.z);
    return a;
}

cg::GridSpec grid_of(const scene::CoarseGrainingSpec& c) {
    using G = scene::CoarseGrainingSpec::Grid;
    const cg::GridAxis a0 = axis_of(c.axes[0]), a1 = axis_of(c.axes[1]), a2 = axis_of(c.axes[2]);
    if (c.grid == G::cartesian)
        return cg::GridSpec::cartesian({a0.lo, a1.lo, a2.lo}, {a0.hi, a1.hi, a2.hi}, {a0.cells, a1.cells, a2.cells},
                                       {a0.averaged, a1.averaged, a2.averaged});
    if (c.grid == G::cylindrical) return cg::GridSpec::cylindrical(c.origin, c.axis, c.reference, a0, a1, a2);
    return cg::GridSpec::helical(c.origin, c.axis, c.reference, c.pitch, a0, a1, a2);
}

}  // namespace

CoarseGrainingOutput::CoarseGrainingOutput(const scene::Scene& scene, const Simulation& sim) {
    for (const auto& c : scene.coarse_graining) {
        Block b;
        b.spec = c;
        try {
            b.grainer = std::make_unique<cg::CoarseGrainer>(grid_of(c),
                                                            c.kernel == scene::CoarseGrainingSpec::Kernel::lucy
                                                                ? cg::KernelType::lucy
                                                                : cg::KernelType::gaussian,
                                                            c.width, cg::FieldOptions{c.fabric});
        } catch (const InputError& e) {
            throw InputError(c.where, "cg", e.what(), "check the [[cg]] block");
        }
        if (!c.follow_mesh.empty())
            for (std::size_t k = 0; k < sim.mesh_count(); ++k)
                if (sim.mesh_name(k) == c.follow_mesh) {
                    b.mesh = static_cast<int>(k);
                    b.phase_sign = dot(sim.mesh_axis(k), c.axis) >= 0 ? 1.0 : -1.0;
                }
        blocks_.push_back(std::move(b));
    }
}

bool CoarseGrainingOutput::due_next(const Simulation& sim) const {
    const std::uint64_t step = sim.step_count() + 1;
    const double t = static_cast<double>(step) * sim.dt();
    for (const auto& b : blocks_)
        if (t >= b.spec.start && t <= b.spec.end && step % b.spec.every == 0) return true;
    return false;
}

void CoarseGrainingOutput::sample(const Simulation& sim) {
    const auto t0 = std::chrono::steady_clock::now();
    std::vector<cg::ContactSample> contacts;
    const auto& rec = sim.recorded_contacts();
    contacts.reserve(rec.size());
    for (const auto& r : rec) contacts.push_back({r.i, r.j, r.point, r.force_on_i});
    bool any = false;
    for (auto& b : blocks_) {
        const double t = sim.time();
        if (!(t >= b.spec.start && t <= b.spec.end && sim.step_count() % b.spec.every == 0)) continue;
        // A rotating screw advances its flight by the rotation angle: the helix phase follows it.
        if (b.mesh >= 0) b.grainer->grid().set_phase(b.phase_sign * sim.mesh_angle(static_cast<std::size_t>(b.mesh)));
        b.grainer->accumulate(sim.particles(), contacts, sim.scene().box);
        any = true;
    }
    if (any) ++samples_;
    seconds_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

void CoarseGrainingOutput::save(io::Checkpoint& c) const {
    c.accumulators["cg.samples"] = static_cast<double>(samples_);
    for (const auto& b : blocks_) {
        const std::string p = "cg." + b.spec.name + ".";
        c.accumulators[p + "samples"] = static_cast<double>(b.grainer->samples());
        c.arrays[p + "particle_sums"] = b.grainer->particle_sums();
        c.arrays[p + "contact_sums"] = b.grainer->contact_sums();
    }
}

void CoarseGrainingOutput::load(const io::Checkpoint& c, std::ostream& warn) {
    if (auto it = c.accumulators.find("cg.samples"); it != c.accumulators.end())
        samples_ = static_cast<std::uint64_t>(it->second);
    for (auto& b : blocks_) {
        const std::string p = "cg." + b.spec.name + ".";
        const auto n = c.accumulators.find(p + "samples");
        const auto ps = c.arrays.find(p + "particle_sums"), cs = c.arrays.find(p + "contact_sums");
        if (n == c.accumulators.end() || ps == c.arrays.end() || cs == c.arrays.end() ||
            !b.grainer->restore_sums(static_cast<std::uint64_t>(n->second), ps->second, cs->second))
            warn << "warning: [[cg]] '" << b.spec.name << "': the checkpoint holds no sums for this grid (written "
                 << "by an older screwdem, or the block changed): its averages cover only the samples after the "
                    "restart, t >= "
                 << c.time << " s\n";
    }
}

void CoarseGrainingOutput::write(io::RunFile& file, const std::string& folder, double time) const {
    // XDMF 3: each field grid as a structured curvilinear mesh (3DSMesh) on its node positions,
    // fields cell-centred (layout: docs/coarse-graining.md §5–6).
    std::ostringstream x;
    x << "<?xml version=\"1.0\" ?>\n<Xdmf Version=\"3.0\">\n  <Domain>\n";
    for (const auto& b : blocks_) {
        const cg::Fields f = b.grainer->fields();
        const std::string g = "/fields/" + b.spec.name + "/";
        std::vector<io::Attribute> common = {{"coordinate_system", std::string(cg::coordinate_system_name(f.system))},
                                             {"kernel",
                                              std::string(f.kernel == cg::KernelType::lucy ? "lucy" : "gaussian")},
                                             {"width", f.width},
                                             {"cutoff", f.cutoff},
                                             {"samples", static_cast<std::int64_t>(f.samples)},
                                             {"window_start", b.spec.start},
                                             {"window_end", b.spec.end},
                                             {"window_every", static_cast<std::int64_t>(b.spec.every)},
                                             {"stress_sign", std::string("compression positive")}};
        if (f.system == cg::CoordinateSystem::helical) common.push_back({"pitch", f.pitch});
        const std::vector<std::size_t> shape = {f.shape[0], f.shape[1], f.shape[2]};
        for (int a = 0; a < 3; ++a) {
            file.write_dataset(g + f.axis_names[a], {f.centres[a].size()}, f.centres[a], {{"units", f.axis_units[a]}});
            file.write_dataset(g + f.axis_names[a] + "_edges", {f.edges[a].size()}, f.edges[a],
                               {{"units", f.axis_units[a]}});
        }
        file.write_dataset(g + "cell_volume", shape, f.cell_volume, {{"units", std::string("m^3")}});
        file.write_dataset(g + "nodes", {f.shape[0] + 1, f.shape[1] + 1, f.shape[2] + 1, 3}, f.nodes,
                           {{"units", std::string("m")}});
        for (const auto& field : f.fields) {
            std::vector<std::size_t> dims = shape;
            if (field.components > 1) dims.push_back(field.components);
            std::vector<io::Attribute> attrs = common;
            attrs.push_back({"units", field.unit});
            attrs.push_back({"components", static_cast<std::int64_t>(field.components)});
            file.write_dataset(g + field.name, dims, field.values, attrs);
        }
        const std::size_t p0 = f.shape[0] + 1, p1 = f.shape[1] + 1, p2 = f.shape[2] + 1;
        auto item = [&](const std::string& dims, const std::string& path) {
            return "<DataItem Dimensions=\"" + dims +
                   "\" NumberType=\"Float\" Precision=\"8\" Format=\"HDF\">run.h5:" + path + "</DataItem>";
        };
        const std::string n3 = std::to_string(f.shape[0]) + " " + std::to_string(f.shape[1]) + " " +
                               std::to_string(f.shape[2]);
        x << "    <Grid Name=\"" << io::xml_escape(b.spec.name) << "\" GridType=\"Uniform\">\n"
          << "      <Time Value=\"" << time << "\"/>\n"
          << "      <Topology TopologyType=\"3DSMesh\" Dimensions=\"" << p0 << " " << p1 << " " << p2 << "\"/>\n"
          << "      <Geometry GeometryType=\"XYZ\">\n        "
          << item(std::to_string(p0) + " " + std::to_string(p1) + " " + std::to_string(p2) + " 3", g + "nodes")
          << "\n      </Geometry>\n";
        for (const auto& field : f.fields) {
            const char* type = field.components == 1 ? "Scalar" : field.components == 3 ? "Vector" : "Tensor";
            const std::string dims = field.components == 1 ? n3 : n3 + " " + std::to_string(field.components);
            x << "      <Attribute Name=\"" << io::xml_escape(field.name) << "\" AttributeType=\"" << type
              << "\" Center=\"Cell\">\n        " << item(dims, g + field.name) << "\n      </Attribute>\n";
        }
        x << "    </Grid>\n";
    }
    x << "  </Domain>\n</Xdmf>\n";
    if (!blocks_.empty()) io::write_file_atomically((std::filesystem::path(folder) / "fields.xmf").string(), x.str());
}

}  // namespace screwdem::sim
