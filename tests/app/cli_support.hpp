#pragma once
// Runs the built screwdem binary as a child process (stdout and stderr to files), optionally acts
// on it while it runs (sends a signal once a line appears), and waits with a generous limit, so a
// hang shows as a failed test (timed_out) instead of a stuck suite. Not a timing test: the limit
// only tells "stopped" from "hangs".
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace cli_test {

/// Path of the binary built next to the tests (SCREWDEM_TEST_BINARY overrides it, e.g. to see
/// these tests fail on an older build).
inline std::string binary() {
    if (const char* b = std::getenv("SCREWDEM_TEST_BINARY")) return b;
    return std::string(SCREWDEM_BINARY_DIR) + "/screwdem";
}

/// A scratch folder for one test (emptied).
inline std::filesystem::path scratch(const std::string& name) {
    auto d = std::filesystem::temp_directory_path() / ("screwdem_cli_" + name + "_" + std::to_string(::getpid()));
    std::filesystem::remove_all(d);
    std::filesystem::create_directories(d);
    return d;
}

inline std::string slurp(const std::filesystem::path& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

/// How a child ended.
struct Result {
    bool timed_out = false;
    int exit_code = -1;  ///< when it exited
    int signal = 0;      ///< when a signal ended it
    std::string out, err;
};

/// Waits until `file` contains `marker` (or the child ended, or `limit_s` passed); true if found.
inline bool wait_for_text(pid_t pid, const std::filesystem::path& file, const std::string& marker, double limit_s) {
    const auto t0 = std::chrono::steady_clock::now();
    while (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < limit_s) {
        if (slurp(file).find(marker) != std::string::npos) return true;
        int status = 0;
        if (::waitpid(pid, &status, WNOHANG | WNOWAIT) == pid) return false;
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    return false;
}

/// Runs `argv` (argv[0] is the program; "screwdem" means the built binary) in `dir`; `during`
/// is called with the child's pid and its stdout/stderr files while it runs. Kills the child
/// after `limit_s` seconds (timed_out).
inline Result run(std::vector<std::string> argv, const std::filesystem::path& dir, double limit_s = 60.0,
                  const std::function<void(pid_t, const std::filesystem::path&, const std::filesystem::path&)>& during = {}) {
    if (!argv.empty() && argv[0] == "screwdem") argv[0] = binary();
    const auto out = dir / "stdout.txt", err = dir / "stderr.txt";
    const pid_t pid = ::fork();
    if (pid == 0) {
        if (!freopen(out.c_str(), "w", stdout) || !freopen(err.c_str(), "w", stderr)) _exit(120);
        if (::chdir(dir.c_str()) != 0) _exit(121);
        std::vector<char*> a;
        for (auto& s : argv) a.push_back(s.data());
        a.push_back(nullptr);
        ::execv(a[0], a.data());
        _exit(122);
    }
    if (during) during(pid, out, err);
    Result r;
    const auto t0 = std::chrono::steady_clock::now();
    int status = 0;
    while (::waitpid(pid, &status, WNOHANG) != pid) {
        if (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() > limit_s) {
            ::kill(pid, SIGKILL);
            ::waitpid(pid, &status, 0);
            r.timed_out = true;
            break;
        }
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (!r.timed_out) {
        if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
        if (WIFSIGNALED(status)) r.signal = WTERMSIG(status);
    }
    r.out = slurp(out);
    r.err = slurp(err);
    return r;
}

/// Number of lines of `text` that contain `what`.
inline int count_lines_with(const std::string& text, const std::string& what) {
    std::istringstream in(text);
    int n = 0;
    for (std::string line; std::getline(in, line);) n += line.find(what) != std::string::npos;
    return n;
}

/// A small settling bed (periodic x, y; walls in z) of `count` beads; `output` is the body of its
/// [output] table, `extra` is appended after it.
inline std::string small_case(int count = 200, const std::string& output = "timeseries_interval = 0.01\n",
                              const std::string& extra = "") {
    return R"(title = "fault test bed"
[domain]
lo = [0.0, 0.0, 0.0]
hi = [0.03, 0.03, 0.04]
boundary = ["periodic", "periodic", "walls"]
wall_material = "glass"
gravity = [0.0, 0.0, -9.81]

[[materials]]
name = "glass"
youngs_modulus = 5e6
poisson_ratio = 0.3
density = 2500.0

[[interactions]]
a = "glass"
b = "glass"
restitution = 0.5
friction = 0.5

[[insertion]]
kind = "fill"
method = "random"
material = "glass"
size = { kind = "monodisperse", radius = 0.002 }
region = { kind = "box", lo = [0.0, 0.0, 0.0], hi = [0.03, 0.03, 0.04] }
count = )" +
           std::to_string(count) + R"(
seed = 1

[time]
rayleigh_fraction = 0.15
end_time = 1000.0

[output]
)" + output +
           extra;
}

}  // namespace cli_test
