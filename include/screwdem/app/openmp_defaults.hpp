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
/// processes keep all cores but half of one busy (load >= cores - 0.5: 1.5 on 2 cores), screwdem
/// runs with the passive policy. (Measured on 2 cores: at load 4.2-9 passive made 2 threads
/// 6-8x faster; at load 0.73 — an idle machine whose average still counted the runs just before —
/// it made them 1.37x slower, 0.79x against 1.08x of one thread on the screw bench.) libgomp reads
/// its settings when it is loaded, before main(), so the program sets the variable and executes
/// itself again, once. The policy changes only how threads wait, never what they compute: results
/// are the same with any policy and any load.

namespace screwdem::app {

/// Load average [processes] below the number of cores from which screwdem chooses the passive
/// wait policy: passive when load >= cores - passive_below_cores.
inline constexpr double passive_below_cores = 0.5;

/// When neither OMP_WAIT_POLICY nor GOMP_SPINCOUNT is set, SCREWDEM_OPENMP_DEFAULTS is unset
/// (set it to 0 to keep libgomp's defaults) and the 1-minute load average (/proc/loadavg) is at
/// least the number of online cores minus passive_below_cores: sets OMP_WAIT_POLICY=passive and
/// re-executes the program (same pid, arguments and, otherwise, environment). Returns when there is nothing to do, or when the
/// re-execution failed (the run then continues with libgomp's defaults).
void apply_openmp_wait_default(char** argv);

}  // namespace screwdem::app
