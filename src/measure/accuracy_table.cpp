#include "screwdem/measure/accuracy_table.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <map>
#include <set>
#include <sstream>

#include "screwdem/core/error.hpp"

namespace screwdem::measure {

namespace {

std::vector<std::string> split_csv(const std::string& line) {
    std::vector<std::string> out;
    std::string cell;
    std::istringstream in(line);
    while (std::getline(in, cell, ',')) {
        while (!cell.empty() && (cell.back() == '\r' || cell.back() == ' ')) cell.pop_back();
        while (!cell.empty() && cell.front() == ' ') cell.erase(cell.begin());
        out.push_back(cell);
    }
    if (!line.empty() && line.back() == ',') out.emplace_back();
    return out;
}

double number(const std::string& s, const SourceLocation& where, const std::string& column) {
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (s.empty() || end != s.c_str() + s.size() || !std::isfinite(v))
        throw InputError(where, column, "expected a finite number, found '" + s + "'",
                         "rewrite the table with tools/accuracy_cost --table");
    return v;
}

/// Interpolation weight of x between a and b on a log axis (the settings are spaced geometrically).
double log_weight(double a, double b, double x) {
    if (a == b) return 0.0;
    return (std::log(x) - std::log(a)) / (std::log(b) - std::log(a));
}

/// Rows of (knob, problem, observable) sorted by setting.
std::vector<const AccuracyRow*> series(const AccuracyTable& t, const std::string& knob, const std::string& problem,
                                       const std::string& observable) {
    std::vector<const AccuracyRow*> s;
    for (const auto& r : t.rows)
        if (r.knob == knob && r.problem == problem && r.observable == observable) s.push_back(&r);
    std::sort(s.begin(), s.end(), [](const AccuracyRow* a, const AccuracyRow* b) { return a->setting < b->setting; });
    return s;
}

/// CPU time of `problem` at `setting` (log-log between the bracketing settings); nullopt outside.
std::optional<double> cpu_at(const AccuracyTable& t, const std::string& knob, const std::string& problem, double setting) {
    std::map<double, double> cpu;  // one CPU time per setting (the observables of one run share it)
    for (const auto& r : t.rows)
        if (r.knob == knob && r.problem == problem && r.cpu_seconds > 0) cpu.emplace(r.setting, r.cpu_seconds);
    if (cpu.empty() || setting < cpu.begin()->first || setting > cpu.rbegin()->first) return std::nullopt;
    auto hi = cpu.lower_bound(setting);
    if (hi->first == setting) return hi->second;
    auto lo = std::prev(hi);
    const double w = log_weight(lo->first, hi->first, setting);
    return std::exp((1 - w) * std::log(lo->second) + w * std::log(hi->second));
}

}  // namespace

std::vector<std::pair<std::string, std::string>> AccuracyTable::observables(const std::string& knob) const {
    std::vector<std::pair<std::string, std::string>> out;
    for (const auto& r : rows)
        if (r.knob == knob && std::find(out.begin(), out.end(), std::pair{r.problem, r.observable}) == out.end())
            out.emplace_back(r.problem, r.observable);
    return out;
}

std::vector<double> AccuracyTable::settings(const std::string& knob) const {
    std::set<double> s;
    for (const auto& r : rows)
        if (r.knob == knob) s.insert(r.setting);
    return {s.begin(), s.end()};
}

namespace {

/// A comment line `# measured on: <problem> = <path>` into `out` (other comments: nothing).
void read_measured_on(const std::string& line, std::map<std::string, std::string>& out) {
    static const std::string tag = "# measured on:";
    if (line.compare(0, tag.size(), tag) != 0) return;
    const std::size_t eq = line.find('=', tag.size());
    if (eq == std::string::npos) return;
    const auto trim = [](std::string v) {
        v.erase(0, v.find_first_not_of(" \t"));
        v.erase(v.find_last_not_of(" \t\r") + 1);
        return v;
    };
    out[trim(line.substr(tag.size(), eq - tag.size()))] = trim(line.substr(eq + 1));
}

}  // namespace

AccuracyTable parse_accuracy_table(const std::string& csv_text, const std::string& source) {
    AccuracyTable t;
    t.source = source;
    std::istringstream in(csv_text);
    std::string line;
    int lineno = 0;
    std::map<std::string, std::size_t> col;
    const char* required[] = {"knob", "setting", "problem", "observable", "error", "noise", "cpu_seconds"};
    while (std::getline(in, line)) {
        ++lineno;
        if (!line.empty() && line[0] == '#') {
            read_measured_on(line, t.measured_on);
            continue;
        }
        if (line.find_first_not_of(" \r") == std::string::npos) continue;
        const auto cells = split_csv(line);
        const SourceLocation where{source, lineno, 0};
        if (col.empty()) {
            for (std::size_t k = 0; k < cells.size(); ++k) col[cells[k]] = k;
            for (const char* name : required)
                if (!col.count(name))
                    throw InputError(where, name, "the accuracy table's header has no column '" + std::string(name) + "'",
                                     "rewrite the table with tools/accuracy_cost --table");
            continue;
        }
        auto cell = [&](const char* name) -> const std::string& {
            const std::size_t k = col.at(name);
            if (k >= cells.size())
                throw InputError(where, name, "row has " + std::to_string(cells.size()) + " cells, no '" + name + "'",
                                 "rewrite the table with tools/accuracy_cost --table");
            return cells[k];
        };
        AccuracyRow r;
        r.line = lineno;
        r.knob = cell("knob");
        r.problem = cell("problem");
        r.observable = cell("observable");
        r.setting = number(cell("setting"), where, "setting");
        r.error = std::abs(number(cell("error"), where, "error"));
        r.noise = std::abs(number(cell("noise"), where, "noise"));
        r.cpu_seconds = number(cell("cpu_seconds"), where, "cpu_seconds");
        if (!(r.setting > 0))
            throw InputError(where, "setting", "a setting must be positive (the lookups interpolate on a log axis)",
                             "rewrite the table with tools/accuracy_cost --table");
        t.rows.push_back(r);
    }
    if (col.empty())
        throw InputError({source, 0, 0}, "", "the accuracy table is empty",
                         "rewrite it with tools/accuracy_cost --table");
    return t;
}

std::optional<ErrorBand> error_band(const AccuracyTable& t, const std::string& knob, const std::string& problem,
                                    const std::string& observable, double setting) {
    const auto s = series(t, knob, problem, observable);
    if (s.empty()) return std::nullopt;
    ErrorBand b;
    b.range_lo = s.front()->setting;
    b.range_hi = s.back()->setting;
    for (const auto* r : s) b.noise = std::max(b.noise, r->noise);
    // A relative tolerance for a case that sets exactly a measured value (e.g. 0.15 from 3 x 0.05).
    const double eps = 1e-9 * std::max(std::abs(b.range_lo), std::abs(b.range_hi));
    if (setting < b.range_lo - eps || setting > b.range_hi + eps) return b;  // in_range = false
    b.in_range = true;
    for (std::size_t k = 0; k < s.size(); ++k) {
        if (std::abs(s[k]->setting - setting) <= eps) {
            b.low = b.high = s[k]->error;
            return b;
        }
        if (k + 1 < s.size() && s[k]->setting < setting && setting < s[k + 1]->setting) {
            b.low = std::min(s[k]->error, s[k + 1]->error);
            b.high = std::max(s[k]->error, s[k + 1]->error);
            return b;
        }
    }
    return b;
}

std::optional<double> cost_ratio(const AccuracyTable& t, const std::string& knob, double from, double to) {
    std::set<std::string> problems;
    for (const auto& r : t.rows)
        if (r.knob == knob) problems.insert(r.problem);
    double log_sum = 0;
    int n = 0;
    for (const auto& p : problems) {
        const auto a = cpu_at(t, knob, p, from), b = cpu_at(t, knob, p, to);
        if (!a || !b) continue;
        log_sum += std::log(*b / *a);
        ++n;
    }
    if (n == 0) return std::nullopt;
    return std::exp(log_sum / n);
}

std::optional<Suggestion> cheapest_within(const AccuracyTable& t, const std::string& knob, double target, double current) {
    std::optional<Suggestion> best;
    const auto obs = t.observables(knob);
    for (double s : t.settings(knob)) {
        Suggestion c;
        c.setting = s;
        bool ok = !obs.empty();
        for (const auto& [problem, observable] : obs) {
            const auto b = error_band(t, knob, problem, observable, s);
            if (!b || !b->in_range) continue;  // not measured at this setting for this problem
            const double e = b->high <= b->noise ? 0.0 : b->high;
            c.worst_error = std::max(c.worst_error, e);
            if (e > target) ok = false;
        }
        if (!ok) continue;
        if (const auto r = cost_ratio(t, knob, current, s)) {
            c.cost_ratio = *r;
            c.cost_known = true;
        }
        if (!best || (c.cost_known && (!best->cost_known || c.cost_ratio < best->cost_ratio))) best = c;
    }
    return best;
}

}  // namespace screwdem::measure
