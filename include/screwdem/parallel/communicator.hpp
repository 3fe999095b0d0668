#pragma once
/// \file
/// The few collective operations the distributed simulation needs, behind one small interface:
/// a serial implementation (one rank, no MPI) and an MPI one (MPI_COMM_WORLD, built when
/// SCREWDEM_MPI is on). Everything above this header is MPI-free, so the non-MPI build is the
/// same program with one rank.
///
/// Determinism: sums are formed on rank 0 in rank order and broadcast, never with MPI_Allreduce
/// (whose order of summation is the library's choice), so a run reruns bit-identically for a
/// given rank count and every rank holds the same bits.

#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

namespace screwdem::parallel {

/// Collective operations over the ranks of one run. Every call is collective: all ranks must
/// make it, in the same order.
class Communicator {
public:
    virtual ~Communicator() = default;
    /// This process's rank, 0 .. size() - 1.
    virtual int rank() const = 0;
    /// Number of ranks.
    virtual int size() const = 0;
    /// Element-wise sum over ranks, in rank order; every rank receives the same result.
    virtual void sum(std::span<double> values) = 0;
    /// Element-wise sum over ranks (exact).
    virtual void sum(std::span<std::uint64_t> values) = 0;
    /// Element-wise maximum over ranks.
    virtual void max(std::span<double> values) = 0;
    /// Personalised all-to-all exchange: send[r] goes to rank r (send.size() == size()); on return
    /// received[r] holds what rank r sent here (received[rank()] = send[rank()]). The values are
    /// moved as bytes, so ids bit-cast into doubles travel unchanged. `known_counts`: the caller
    /// already sized received[r] to what rank r sends; then only the ranks with something to
    /// send or receive exchange messages (point to point: the neighbouring boxes), otherwise the
    /// counts go all-to-all first and the data follows all-to-all.
    virtual void exchange(const std::vector<std::vector<double>>& send, std::vector<std::vector<double>>& received,
                          bool known_counts = false) = 0;
    /// Ends the whole run at once with this exit code (after an error on one rank, which the
    /// others would otherwise wait for forever).
    [[noreturn]] virtual void abort(int code) = 0;
    /// E.g. "serial" or "MPI, 4 ranks (Open MPI v4.1.4)".
    virtual std::string describe() const = 0;
};

/// One rank, no MPI: every operation is a copy or nothing.
class SerialCommunicator final : public Communicator {
public:
    int rank() const override { return 0; }
    int size() const override { return 1; }
    void sum(std::span<double>) override {}
    void sum(std::span<std::uint64_t>) override {}
    void max(std::span<double>) override {}
    void exchange(const std::vector<std::vector<double>>& send, std::vector<std::vector<double>>& received,
                  bool known_counts = false) override;
    [[noreturn]] void abort(int code) override;
    std::string describe() const override { return "serial"; }
};

/// True when this build has the MPI implementation (CMake option SCREWDEM_MPI).
bool mpi_built();

/// True when the process was started by an MPI launcher (mpirun / mpiexec / srun: Open MPI's
/// OMPI_COMM_WORLD_SIZE, PMIx's PMIX_RANK or PMI's PMI_SIZE is set). A plain start never
/// initialises MPI, so the serial program stays exactly what it was (and runs as root).
bool launched_by_mpi();

/// Number of processes the MPI launcher started (OMPI_COMM_WORLD_SIZE or PMI_SIZE; 1 when not
/// launched by one, or when the launcher does not say).
int launched_size();

/// The process-wide communicator: MPI_COMM_WORLD when the build has MPI and the process was
/// launched by an MPI launcher (MPI is initialised on the first call, with threads funnelled
/// for OpenMP inside each rank, and finalised at exit), else a SerialCommunicator.
Communicator& world();

}  // namespace screwdem::parallel
