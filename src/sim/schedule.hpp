#pragma once
// Private to the sim module: output times on the absolute grid k·interval.

#include <cmath>

namespace screwdem::sim {

/// Periodic output times on the absolute grid k·interval, k = 0, 1, ... (interval 0: never), so a
/// restarted run writes at the times the uninterrupted one would. Closed form: no loop can hang,
/// whatever the interval.
struct Schedule {
    double interval = 0.0;
    double next = 0.0;  ///< next grid time [s]
    /// Starts with the first grid time at or after t (`after`: strictly after t, for a restart
    /// whose step t had its outputs written by the run that wrote the checkpoint).
    Schedule(double interval_, double t, double dt, bool after) : interval(interval_) {
        if (interval <= 0) return;
        if (after) advance(t, dt);
        else next = std::ceil((t - 0.5 * dt) / interval) * interval;
    }
    /// True when the step at time t [s] is the one nearest to the next grid time (or past it).
    bool due(double t, double dt) const { return interval > 0 && t >= next - 0.5 * dt; }
    /// Moves to the first grid time after the step at t.
    void advance(double t, double dt) {
        if (interval > 0) next = (std::floor((t + 0.5 * dt) / interval) + 1.0) * interval;
    }
    /// due(t, dt), and when it is, advance(t, dt): the step at t takes its grid time.
    bool take(double t, double dt) {
        if (!due(t, dt)) return false;
        advance(t, dt);
        return true;
    }
};

}  // namespace screwdem::sim
