// The MPI implementation of Communicator (MPI_COMM_WORLD). Compiled into the parallel module
// only when CMake found MPI and SCREWDEM_MPI is on.
#ifdef SCREWDEM_HAVE_MPI
#include <mpi.h>

#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <stdexcept>
#include <string>

#include "screwdem/parallel/communicator.hpp"

namespace screwdem::parallel {

namespace {

void check(int rc, const char* what) {
    if (rc != MPI_SUCCESS) throw std::runtime_error(std::string("MPI call failed: ") + what);
}

class MpiCommunicator final : public Communicator {
public:
    MpiCommunicator() {
        int initialised = 0;
        MPI_Initialized(&initialised);
        if (!initialised) {
            // OpenMP threads inside a rank never call MPI: FUNNELED is all that is needed.
            int provided = 0;
            check(MPI_Init_thread(nullptr, nullptr, MPI_THREAD_FUNNELED, &provided), "MPI_Init_thread");
            owns_ = true;
        }
        MPI_Comm_rank(MPI_COMM_WORLD, &rank_);
        MPI_Comm_size(MPI_COMM_WORLD, &size_);
    }
    ~MpiCommunicator() override {
        int finalised = 0;
        MPI_Finalized(&finalised);
        if (owns_ && !finalised) MPI_Finalize();
    }
    MpiCommunicator(const MpiCommunicator&) = delete;
    MpiCommunicator& operator=(const MpiCommunicator&) = delete;

    int rank() const override { return rank_; }
    int size() const override { return size_; }

    // Gather to rank 0, sum in rank order there, broadcast: the same bits on every rank and run.
    void sum(std::span<double> values) override { ordered_reduce(values, false); }
    void sum(std::span<std::uint64_t> values) override {
        check(MPI_Allreduce(MPI_IN_PLACE, values.data(), static_cast<int>(values.size()), MPI_UINT64_T, MPI_SUM,
                            MPI_COMM_WORLD),
              "MPI_Allreduce");
    }
    void max(std::span<double> values) override { ordered_reduce(values, true); }

    void exchange(const std::vector<std::vector<double>>& send, std::vector<std::vector<double>>& received,
                  bool known_counts) override {
        const int p = size_;
        if (static_cast<int>(send.size()) != p) throw std::logic_error("exchange: one send buffer per rank expected");
        if (known_counts && static_cast<int>(received.size()) == p) {
            // Sizes known on both sides (the per-step ghost exchanges): messages only between the
            // ranks that have something for each other — the neighbouring boxes — so the cost
            // does not grow with the rank count as an all-to-all's does. Same bytes as below.
            requests_.clear();
            start_each(received, MPI_Irecv, "MPI_Irecv");
            start_each(send, MPI_Isend, "MPI_Isend");
            received[rank_] = send[rank_];
            check(MPI_Waitall(static_cast<int>(requests_.size()), requests_.data(), MPI_STATUSES_IGNORE), "MPI_Waitall");
            return;
        }
        std::vector<int> scount(p), rcount(p), sdispl(p), rdispl(p);
        for (int r = 0; r < p; ++r) scount[r] = static_cast<int>(send[r].size());
        check(MPI_Alltoall(scount.data(), 1, MPI_INT, rcount.data(), 1, MPI_INT, MPI_COMM_WORLD), "MPI_Alltoall");
        std::size_t st = 0, rt = 0;
        for (int r = 0; r < p; ++r) {
            sdispl[r] = static_cast<int>(st);
            rdispl[r] = static_cast<int>(rt);
            st += static_cast<std::size_t>(scount[r]);
            rt += static_cast<std::size_t>(rcount[r]);
        }
        sbuf_.resize(st);
        rbuf_.resize(rt);
        for (int r = 0; r < p; ++r) std::copy(send[r].begin(), send[r].end(), sbuf_.begin() + sdispl[r]);
        check(MPI_Alltoallv(sbuf_.data(), scount.data(), sdispl.data(), MPI_DOUBLE, rbuf_.data(), rcount.data(),
                            rdispl.data(), MPI_DOUBLE, MPI_COMM_WORLD),
              "MPI_Alltoallv");
        received.resize(p);
        for (int r = 0; r < p; ++r)
            received[r].assign(rbuf_.begin() + rdispl[r], rbuf_.begin() + rdispl[r] + rcount[r]);
    }

    [[noreturn]] void abort(int code) override {
        std::cout.flush();
        std::cerr.flush();
        std::fflush(nullptr);
        MPI_Abort(MPI_COMM_WORLD, code);
        std::_Exit(code);
    }

    std::string describe() const override {
        char version[MPI_MAX_LIBRARY_VERSION_STRING];
        int len = 0;
        MPI_Get_library_version(version, &len);
        std::string v(version, static_cast<std::size_t>(len));
        if (const auto cut = v.find_first_of(",\n"); cut != std::string::npos) v.resize(cut);
        return "MPI, " + std::to_string(size_) + " ranks (" + v + ")";
    }

private:
    /// Starts `start` (MPI_Irecv or MPI_Isend) of buffers[r] with every other rank r whose buffer
    /// is not empty, adding its request to requests_.
    template <class Buffers, class Start>
    void start_each(Buffers& buffers, Start start, const char* what) {
        for (int r = 0; r < size_; ++r) {
            if (r == rank_ || buffers[r].empty()) continue;
            requests_.emplace_back();
            check(start(buffers[r].data(), static_cast<int>(buffers[r].size()), MPI_DOUBLE, r, exchange_tag,
                        MPI_COMM_WORLD, &requests_.back()),
                  what);
        }
    }

    void ordered_reduce(std::span<double> values, bool take_max) {
        const int n = static_cast<int>(values.size());
        std::vector<double> all(rank_ == 0 ? static_cast<std::size_t>(n) * static_cast<std::size_t>(size_) : 0);
        check(MPI_Gather(values.data(), n, MPI_DOUBLE, all.data(), n, MPI_DOUBLE, 0, MPI_COMM_WORLD), "MPI_Gather");
        if (rank_ == 0)
            for (int k = 0; k < n; ++k) {
                double a = all[static_cast<std::size_t>(k)];
                for (int r = 1; r < size_; ++r) {
                    const double b = all[static_cast<std::size_t>(r) * static_cast<std::size_t>(n) + k];
                    a = take_max ? (b > a ? b : a) : a + b;
                }
                values[static_cast<std::size_t>(k)] = a;
            }
        check(MPI_Bcast(values.data(), n, MPI_DOUBLE, 0, MPI_COMM_WORLD), "MPI_Bcast");
    }

    int rank_ = 0, size_ = 1;
    bool owns_ = false;
    std::vector<double> sbuf_, rbuf_;
    std::vector<MPI_Request> requests_;     ///< the point-to-point exchange's requests (kept between calls)
    static constexpr int exchange_tag = 7;  ///< tag of the point-to-point exchange's messages
};

}  // namespace

Communicator& mpi_world() {
    // A function-local static: constructed on first use, destroyed (MPI_Finalize) at exit.
    static MpiCommunicator world;
    return world;
}

}  // namespace screwdem::parallel
#endif
