// Output helpers of the theory commands; see command_output.hpp.
#include "command_output.hpp"

#include "screwdem/core/error.hpp"

#include <algorithm>
#include <cstdlib>
#include <ostream>
#include <sstream>

namespace screwdem::theory {
namespace {

void bind_law(ParameterTable& t, CriticalStateLaw& law) {
    t.add_real("alpha", law.alpha, "Pa", "prefactor of Pi(phi), seed eq. 4.1", 0.0);
    t.add_real("phi_min", law.phi_min, "-", "loose packing fraction of Pi(phi)", 0.0, 1.0);
    t.add_real("phi_max", law.phi_max, "-", "dense packing fraction of Pi(phi)", 0.0, 1.0);
    t.add_real("n1", law.n1, "-", "exponent of (phi - phi_min)", 0.0);
    t.add_real("n2", law.n2, "-", "exponent of (phi_max - phi)", 0.0);
}

}  // namespace

void kv(std::ostream& out, const std::string& key, double value) {
    std::ostringstream s;
    s.precision(10);
    s << value;
    out << key << '=' << s.str() << '\n';
}

void kv(std::ostream& out, std::initializer_list<std::pair<const char*, double>> pairs) {
    for (const auto& [key, value] : pairs) kv(out, key, value);
}

std::ofstream open_csv(const std::string& path, const std::string& key) {
    std::ofstream f(path);
    if (!f)
        throw InputError(SourceLocation{key == "out" ? "--out" : "--set", 0, 0}, key,
                         "cannot open '" + path + "' for writing", "check that the directory exists and is writable");
    f.precision(12);
    return f;
}

std::vector<double> parse_number_list(const std::string& text, const std::string& key, bool allow_zero,
                                      const std::string& what, const std::string& fix) {
    std::string list = text;
    std::replace(list.begin(), list.end(), ',', ' ');
    std::istringstream ls(list);
    std::vector<double> v;
    std::string word;
    while (ls >> word) {
        char* end = nullptr;
        const double x = std::strtod(word.c_str(), &end);
        if (end == word.c_str() || *end != '\0' || !(allow_zero ? x >= 0.0 : x > 0.0))
            throw InputError(SourceLocation{"--set", 0, 0}, key, "'" + word + "' is not " + what, fix);
        v.push_back(x);
    }
    return v;
}

void bind_material(ParameterTable& t, double& d_p, double& ell_over_dp, CriticalStateLaw& law,
                   const std::string& dp_text) {
    t.add_real("d_p", d_p, "m", dp_text, 0.0);
    t.add_real("ell_over_dp", ell_over_dp, "-", "mesoscopic length l in units of d_p", 0.0);
    bind_law(t, law);
}

}  // namespace screwdem::theory
