// screwdem command-line entry point; all logic lives in the app module.
#include "screwdem/app/cli.hpp"
#include "screwdem/app/openmp_defaults.hpp"
int main(int argc, char** argv) {
    screwdem::app::apply_openmp_wait_default(argv);  // before any thread starts (openmp_defaults.hpp)
    return screwdem::app::main(argc, argv);
}
