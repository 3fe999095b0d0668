// Pi(phi) of Nott & Jackson (1992), seed eq. (4.1), with its first two derivatives.
#include "screwdem/theory/critical_state.hpp"

#include <cmath>
#include <limits>

namespace screwdem::theory {
namespace {

// c * a^e that is 0 when c == 0 (avoids 0 * inf at a == 0 for exponents below 0).
double term(double c, double a, double e) {
    if (c == 0.0) return 0.0;
    if (e == 0.0) return c;
    return c * std::pow(a, e);
}

}  // namespace

double critical_pressure(const CriticalStateLaw& m, double phi) {
    if (phi < m.phi_min) return 0.0;
    const double a = phi - m.phi_min;
    const double b = m.phi_max - phi;
    if (b <= 0.0) return std::numeric_limits<double>::infinity();
    return m.alpha * term(1.0, a, m.n1) * term(1.0, b, -m.n2);
}

double critical_pressure_d1(const CriticalStateLaw& m, double phi) {
    if (phi < m.phi_min) return 0.0;
    const double a = phi - m.phi_min;
    const double b = m.phi_max - phi;
    if (b <= 0.0) return std::numeric_limits<double>::infinity();
    // d/dphi [a^n1 b^-n2] = n1 a^(n1-1) b^-n2 + n2 a^n1 b^(-n2-1)
    return m.alpha * (term(m.n1, a, m.n1 - 1.0) * term(1.0, b, -m.n2) + term(m.n2, b, -m.n2 - 1.0) * term(1.0, a, m.n1));
}

double critical_pressure_d2(const CriticalStateLaw& m, double phi) {
    if (phi < m.phi_min) return 0.0;
    const double a = phi - m.phi_min;
    const double b = m.phi_max - phi;
    if (b <= 0.0) return std::numeric_limits<double>::infinity();
    return m.alpha * (term(m.n1 * (m.n1 - 1.0), a, m.n1 - 2.0) * term(1.0, b, -m.n2) +
                      2.0 * term(m.n1 * m.n2, a, m.n1 - 1.0) * term(1.0, b, -m.n2 - 1.0) +
                      term(m.n2 * (m.n2 + 1.0), b, -m.n2 - 2.0) * term(1.0, a, m.n1));
}

double critical_packing_fraction(const CriticalStateLaw& m, double p) {
    if (p <= 0.0) return m.phi_min;
    // Pi is monotone increasing on (phi_min, phi_max) for n1, n2 >= 0: bisection is robust.
    double lo = m.phi_min;
    double hi = m.phi_max;
    for (int it = 0; it < 200 && hi - lo > 1e-15; ++it) {
        const double mid = 0.5 * (lo + hi);
        if (critical_pressure(m, mid) < p) lo = mid;
        else hi = mid;
    }
    return 0.5 * (lo + hi);
}

}  // namespace screwdem::theory
