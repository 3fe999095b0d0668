#pragma once
/// \file
/// The one exception type users see. Every input problem (case file, mesh file, CLI) is reported as
/// an InputError that names where it came from and how to fix it; main() prints it and exits 2.

#include <stdexcept>
#include <string>

namespace screwdem {

/// Where in an input a value came from (file, 1-based line and column; 0 when unknown).
struct SourceLocation {
    std::string file;
    int line = 0;
    int column = 0;
    /// "file:line:col" (or fewer parts when unknown).
    std::string str() const {
        std::string s = file.empty() ? std::string("<input>") : file;
        if (line > 0) s.append(1, ':').append(std::to_string(line));
        if (column > 0) s.append(1, ':').append(std::to_string(column));
        return s;
    }
};

/// An error in user input: message = "<where>: <what> (key '<key>'). <fix>".
class InputError : public std::runtime_error {
public:
    InputError(const SourceLocation& where, const std::string& key, const std::string& what, const std::string& fix = {})
        : std::runtime_error(compose(where, key, what, fix)), where_(where), key_(key) {}

    const SourceLocation& where() const { return where_; }
    const std::string& key() const { return key_; }

private:
    static std::string compose(const SourceLocation& w, const std::string& key, const std::string& what,
                               const std::string& fix) {
        std::string s = w.str();
        s.append(": error: ").append(what);
        if (!key.empty()) s.append(" (key '").append(key).append("')");
        if (!fix.empty()) s.append("\n  fix: ").append(fix);
        return s;
    }
    SourceLocation where_;
    std::string key_;
};

/// A run that went numerically wrong (NaN, runaway overlap); carries the step and particle.
class SimulationError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// An output file that could not be written (disk full, quota, permissions): the message names
/// the file and the system error, e.g. "cannot write 'runs/x/run.h5': no space left on device".
class OutputError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

}  // namespace screwdem
