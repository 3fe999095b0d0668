#include "screwdem/parallel/communicator.hpp"

#include <cstdio>
#include <algorithm>
#include <cstdlib>
#include <iostream>

namespace screwdem::parallel {

#ifdef SCREWDEM_HAVE_MPI
/// Defined in mpi_communicator.cpp (MPI builds only).
Communicator& mpi_world();
#endif

void SerialCommunicator::exchange(const std::vector<std::vector<double>>& send,
                                  std::vector<std::vector<double>>& received, bool) {
    received.resize(1);
    received[0] = send.at(0);
}

void SerialCommunicator::abort(int code) {
    std::cout.flush();
    std::cerr.flush();
    std::fflush(nullptr);
    std::_Exit(code);
}

bool mpi_built() {
#ifdef SCREWDEM_HAVE_MPI
    return true;
#else
    return false;
#endif
}

bool launched_by_mpi() {
    for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMIX_RANK", "PMI_SIZE"})
        if (std::getenv(v) != nullptr) return true;
    return false;
}

int launched_size() {
    for (const char* v : {"OMPI_COMM_WORLD_SIZE", "PMI_SIZE"})
        if (const char* n = std::getenv(v)) return std::max(1, std::atoi(n));
    return 1;
}

Communicator& world() {
#ifdef SCREWDEM_HAVE_MPI
    if (launched_by_mpi()) return mpi_world();
#endif
    static SerialCommunicator serial;
    return serial;
}

}  // namespace screwdem::parallel
