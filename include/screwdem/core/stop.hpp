#pragma once
/// \file
/// Stopping a process on request: SIGINT (Ctrl-C), SIGTERM and the wall-time limit
/// (`--max-wall-seconds`, delivered as SIGALRM by an interval timer). Outside the stepping loop
/// (set-up, fills, mesh generation, `check`) nothing is yet written that a stop could lose, so the
/// handler ends the process at once with the documented exit code. While a run steps, the loop
/// "defers" stops: the handler only records the signal, and the loop (which looks at it every
/// step) writes the last snapshot, a checkpoint and summary.json, then returns the same code.
/// A second signal while one is pending ends the process at once (run.h5 and checkpoints are
/// written so that a kill at any moment leaves them readable; docs/output.md).

#include <signal.h>
#include <sys/time.h>
#include <unistd.h>

#include <csignal>
#include <cstring>

namespace screwdem::stop {

/// Exit code after SIGINT (128 + 2, the shell convention).
inline constexpr int exit_interrupted = 130;
/// Exit code after SIGTERM (128 + 15).
inline constexpr int exit_terminated = 143;
/// Exit code after the `--max-wall-seconds` limit (EX_TEMPFAIL of sysexits.h: "try again",
/// here: continue with `--restart`).
inline constexpr int exit_wall_time = 75;

/// Signal received and not yet acted on (0: none; SIGALRM stands for the wall-time limit).
inline volatile std::sig_atomic_t requested = 0;
/// 1 while a loop polls `requested` (the handler then only records the signal).
inline volatile std::sig_atomic_t deferred = 0;

/// The exit code that stands for signal `sig` (SIGINT, SIGTERM, SIGALRM).
inline int exit_code(int sig) {
    return sig == SIGINT ? exit_interrupted : sig == SIGTERM ? exit_terminated : exit_wall_time;
}

/// What a stop by `sig` is called in messages and summary.json.
inline const char* reason(int sig) {
    return sig == SIGINT ? "interrupted (SIGINT)" : sig == SIGTERM ? "terminated (SIGTERM)" : "stopped (max wall time)";
}

/// The handler (async-signal-safe: write(2) and _exit(2) only).
inline void on_signal(int sig) {
    if (!deferred || requested) {
        const char* what = reason(sig);
        const char head[] = "\nscrewdem: ";
        const char tail[] = ", exiting now\n";
        [[maybe_unused]] ssize_t w = ::write(STDERR_FILENO, head, sizeof head - 1);
        w = ::write(STDERR_FILENO, what, std::strlen(what));
        w = ::write(STDERR_FILENO, tail, sizeof tail - 1);
        ::_exit(exit_code(sig));
    }
    requested = sig;
}

/// Installs the handler for SIGINT, SIGTERM and SIGALRM (SA_RESTART: interrupted system calls of
/// file writes are resumed) and, when max_wall_seconds > 0, arms the wall-time timer from now.
inline void install(double max_wall_seconds) {
    struct sigaction sa;
    std::memset(&sa, 0, sizeof sa);
    sa.sa_handler = on_signal;
    sigemptyset(&sa.sa_mask);
    sa.sa_flags = SA_RESTART;
    for (int s : {SIGINT, SIGTERM, SIGALRM}) sigaction(s, &sa, nullptr);
    if (max_wall_seconds > 0) {
        itimerval t{};
        const double whole = static_cast<double>(static_cast<long>(max_wall_seconds));
        t.it_value.tv_sec = static_cast<long>(whole);
        t.it_value.tv_usec = static_cast<long>((max_wall_seconds - whole) * 1e6);
        if (t.it_value.tv_sec == 0 && t.it_value.tv_usec == 0) t.it_value.tv_usec = 1;
        setitimer(ITIMER_REAL, &t, nullptr);
    }
}

/// Marks a region in which stops are deferred to the polling loop (RAII).
class Deferred {
public:
    Deferred() { deferred = 1; }
    ~Deferred() { deferred = 0; }
    Deferred(const Deferred&) = delete;
    Deferred& operator=(const Deferred&) = delete;
};

}  // namespace screwdem::stop
