#pragma once
/// \file
/// The OpenMP wait policy screwdem runs with unless the user chose one.
///
/// GNU libgomp's default lets a thread that waits at a barrier spin (~300,000 iterations) before
/// it sleeps. On a quiet machine that is the fastest choice (a waiting thread wakes at once). On
/// a machine whose cores are also busy with other processes the spinning takes the time slices
/// that the thread being waited for needs, and two threads then run several times slower than
/// one; sleeping at once (OMP_WAIT_POLICY=passive) avoids that (measured: docs/performance.md,
/// "Threads and the OpenMP wait policy"). So when the 1-minute load average at start says other
/// processes keep at least half a core busy, screwdem runs with the passive policy. libgomp reads
/// its settings when it is loaded, before main(), so the program sets the variable and executes
/// itself again, once. The policy changes only how threads wait, never what they compute: results
/// are the same with any policy and any load.

namespace screwdem::app {

/// Load average [processes] from which screwdem chooses the passive wait policy.
inline constexpr double passive_from_load = 0.5;

/// When neither OMP_WAIT_POLICY nor GOMP_SPINCOUNT is set, SCREWDEM_OPENMP_DEFAULTS is unset
/// (set it to 0 to keep libgomp's defaults) and the 1-minute load average (/proc/loadavg) is at
/// least passive_from_load: sets OMP_WAIT_POLICY=passive and re-executes the program (same pid,
/// arguments and, otherwise, environment). Returns when there is nothing to do, or when the
/// re-execution failed (the run then continues with libgomp's defaults).
void apply_openmp_wait_default(char** argv);

}  // namespace screwdem::app
