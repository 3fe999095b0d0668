cmake_minimum_required(VERSION 3.25)
project(screwdem VERSION 0.1.0 LANGUAGES C CXX)
include(GNUInstallDirs)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

option(SCREWDEM_OPENMP "Build with OpenMP threading" ON)
option(SCREWDEM_BUILD_TESTS "Build the GoogleTest suites" ON)
option(SCREWDEM_BUILD_BENCH "Build the Google Benchmark programs in bench/" OFF)
option(SCREWDEM_SANITIZE "Build with address and undefined-behaviour sanitizers" OFF)
option(SCREWDEM_NATIVE "Compile with -march=native (not portable)" OFF)
# MPI domain decomposition (docs/parallel.md): on when Open MPI (libopenmpi-dev) or another MPI
# is found; OFF builds the same program with one rank (the parallel module's serial communicator).
find_package(MPI QUIET COMPONENTS CXX)
option(SCREWDEM_MPI "Build the MPI domain decomposition (mpirun -np N screwdem run CASE)" ${MPI_CXX_FOUND})
if(SCREWDEM_MPI)
  find_package(MPI REQUIRED COMPONENTS CXX)
endif()
# The Python module (python/) is built when Debian's pybind11 is found; OFF skips it. It is built
# for Debian's /usr/bin/python3 (which has numpy and h5py) unless PYTHON_EXECUTABLE says otherwise.
if(EXISTS /usr/bin/python3)
  set(PYTHON_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "Python the screwdem module is built for")
endif()
find_package(pybind11 CONFIG QUIET)
if(pybind11_FOUND)
  set(screwdem_python_default ON)
else()
  set(screwdem_python_default OFF)
endif()
option(SCREWDEM_PYTHON "Build the Python module screwdem (needs pybind11-dev, python3-dev)" ${screwdem_python_default})

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(CGAL REQUIRED)
find_package(HDF5 REQUIRED COMPONENTS C)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(ZLIB REQUIRED)
if(SCREWDEM_OPENMP)
  find_package(OpenMP REQUIRED)
endif()

add_library(screwdem_options INTERFACE)
# -fno-math-errno: std::sqrt need not set errno, so it compiles to one instruction without a
# libm fallback branch in the contact loops (nothing in screwdem reads errno).
# -ffp-contract=off: a*b+c is never fused into one FMA behind the source's back. Whether GCC fuses
# depends on how often a product is used, so the energy-computing instance of a contact law (sampling
# steps) could otherwise round its forces differently from the plain one, and watching a run would
# change it (docs/output.md, "Reproducibility"). The batch kernel keeps FMA: it is the one path of
# its law on every step (src/contact/hertz_mindlin_batch.cpp, set below).
# Warnings and code-generation flags are for screwdem's own build only (BUILD_INTERFACE): a
# program using the installed package keeps its own.
target_compile_options(screwdem_options INTERFACE $<BUILD_INTERFACE:-Wall -Wextra -fno-math-errno -ffp-contract=off>)
if(SCREWDEM_PYTHON)
  # The Python module is a shared object that links the static module libraries, so they are
  # position-independent (screwdem_module below); -fno-semantic-interposition keeps GCC inlining
  # and calling their global functions directly, as in a non-PIC build. Executables are unchanged.
  target_compile_options(screwdem_options INTERFACE
    $<BUILD_INTERFACE:$<$<STREQUAL:$<TARGET_PROPERTY:TYPE>,STATIC_LIBRARY>:-fno-semantic-interposition>>)
endif()
if(SCREWDEM_NATIVE)
  target_compile_options(screwdem_options INTERFACE $<BUILD_INTERFACE:-march=native>)
endif()
if(SCREWDEM_SANITIZE)
  target_compile_options(screwdem_options INTERFACE $<BUILD_INTERFACE:-fsanitize=address,undefined -fno-omit-frame-pointer>)
  target_link_options(screwdem_options INTERFACE $<BUILD_INTERFACE:-fsanitize=address,undefined>)
endif()
if(SCREWDEM_OPENMP)
  target_link_libraries(screwdem_options INTERFACE OpenMP::OpenMP_CXX)
  target_compile_definitions(screwdem_options INTERFACE SCREWDEM_HAVE_OPENMP=1)
endif()

# One library per module: sources in src/<module>/, public headers in include/screwdem/<module>/.
# A module may only include the modules it names in DEPS (and theirs), so a wrong include fails to
# compile: each module's include folder is its own tree <build>/module_include/<module>/screwdem/
# holding one link, to include/screwdem/<module>, and the trees of its DEPS reach it through the
# PUBLIC links below. The installed package keeps the one include/ folder (cmake/install.cmake).
# PRIVATE_LIBS are used by the module's sources only: their compile options do not reach the
# modules that depend on it (CGAL's -frounding-math would otherwise stop constant folding and
# cost a division per contact in the pair loop of src/sim).
function(screwdem_module name)
  cmake_parse_arguments(M "" "" "DEPS;LIBS;PRIVATE_LIBS" ${ARGN})
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/src/${name}/*.cpp)
  set(tree ${PROJECT_BINARY_DIR}/module_include/${name})
  file(MAKE_DIRECTORY ${tree}/screwdem)
  file(CREATE_LINK ${PROJECT_SOURCE_DIR}/include/screwdem/${name} ${tree}/screwdem/${name} SYMBOLIC)
  if(srcs)
    add_library(screwdem_${name} STATIC ${srcs})
    if(SCREWDEM_PYTHON)
      set_target_properties(screwdem_${name} PROPERTIES POSITION_INDEPENDENT_CODE ON)
    endif()
    target_include_directories(screwdem_${name} PUBLIC $<BUILD_INTERFACE:${tree}>
                                                       $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
    target_link_libraries(screwdem_${name} PUBLIC screwdem_options ${M_LIBS})
    if(M_PRIVATE_LIBS)
      target_link_libraries(screwdem_${name} PRIVATE ${M_PRIVATE_LIBS})
    endif()
    foreach(d IN LISTS M_DEPS)
      target_link_libraries(screwdem_${name} PUBLIC screwdem_${d})
    endforeach()
  else()
    add_library(screwdem_${name} INTERFACE)
    target_include_directories(screwdem_${name} INTERFACE $<BUILD_INTERFACE:${tree}>
                                                          $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
    target_link_libraries(screwdem_${name} INTERFACE screwdem_options ${M_LIBS})
    foreach(d IN LISTS M_DEPS)
      target_link_libraries(screwdem_${name} INTERFACE screwdem_${d})
    endforeach()
  endif()
  # Installed as screwdem::<module> (e.g. screwdem::theory); screwdem::screwdem aggregates all.
  set_target_properties(screwdem_${name} PROPERTIES EXPORT_NAME ${name})
  add_library(screwdem::${name} ALIAS screwdem_${name})
  set_property(GLOBAL APPEND PROPERTY screwdem_modules screwdem_${name})
endfunction()

screwdem_module(core)
screwdem_module(theory     DEPS core LIBS Eigen3::Eigen)
screwdem_module(particles  DEPS core)
screwdem_module(domain     DEPS core)
screwdem_module(neighbour  DEPS particles domain)
screwdem_module(scene      DEPS domain LIBS tomlplusplus::tomlplusplus)
screwdem_module(contact    DEPS particles neighbour domain)
set_source_files_properties(${PROJECT_SOURCE_DIR}/src/contact/hertz_mindlin_batch.cpp
                            PROPERTIES COMPILE_OPTIONS -ffp-contract=fast)
screwdem_module(geometry   DEPS core PRIVATE_LIBS CGAL::CGAL)
screwdem_module(walls      DEPS contact neighbour)
screwdem_module(integrate  DEPS particles)
screwdem_module(io         DEPS particles scene LIBS hdf5::hdf5 ZLIB::ZLIB)
screwdem_module(cg         DEPS particles domain)
screwdem_module(measure    DEPS core)
# parallel: the Communicator interface (serial and MPI); MPI stays private to it.
if(SCREWDEM_MPI)
  screwdem_module(parallel DEPS domain PRIVATE_LIBS MPI::MPI_CXX)
  target_compile_definitions(screwdem_parallel PRIVATE SCREWDEM_HAVE_MPI=1)
else()
  screwdem_module(parallel DEPS domain)
endif()
screwdem_module(sim        DEPS scene neighbour contact walls integrate io cg geometry measure parallel)
screwdem_module(app        DEPS sim theory LIBS CLI11::CLI11)

# Version, commit, build type and compiler compiled into the program (summary.json "program",
# run.h5 root attributes, --version): written at configure time and refreshed before every build.
set(screwdem_build_info_args -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
    -DOUTPUT=${PROJECT_BINARY_DIR}/generated/screwdem_build_info.h -DVERSION=${PROJECT_VERSION}
    -DBUILD_TYPE=${CMAKE_BUILD_TYPE} "-DCOMPILER=${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}"
    -P ${PROJECT_SOURCE_DIR}/cmake/build_info.cmake)
file(MAKE_DIRECTORY ${PROJECT_BINARY_DIR}/generated)
execute_process(COMMAND ${CMAKE_COMMAND} ${screwdem_build_info_args})
add_custom_target(screwdem_build_info COMMAND ${CMAKE_COMMAND} ${screwdem_build_info_args}
                  BYPRODUCTS ${PROJECT_BINARY_DIR}/generated/screwdem_build_info.h VERBATIM)
add_dependencies(screwdem_sim screwdem_build_info)
target_include_directories(screwdem_sim PRIVATE $<BUILD_INTERFACE:${PROJECT_BINARY_DIR}/generated>)

# The measured accuracy-cost table `screwdem check` looks settings up in (docs/accuracy-cost.md;
# written by tools/accuracy_cost --table), compiled in so the installed program needs no data files.
set(screwdem_accuracy_csv ${PROJECT_SOURCE_DIR}/docs/data/accuracy_table.csv)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS ${screwdem_accuracy_csv})
file(READ ${screwdem_accuracy_csv} screwdem_accuracy_text)
file(CONFIGURE OUTPUT ${PROJECT_BINARY_DIR}/generated/screwdem_accuracy_table.h
     CONTENT "// Generated from docs/data/accuracy_table.csv by CMakeLists.txt: do not edit.\n#pragma once\ninline constexpr const char* screwdem_accuracy_table_csv = R\"csv(@screwdem_accuracy_text@)csv\";\n"
     @ONLY)

add_library(screwdem_all INTERFACE)
target_link_libraries(screwdem_all INTERFACE screwdem_app)
set_target_properties(screwdem_all PROPERTIES EXPORT_NAME screwdem)
add_library(screwdem::screwdem ALIAS screwdem_all)

add_executable(screwdem src/main.cpp)
target_link_libraries(screwdem PRIVATE screwdem_app)
set_target_properties(screwdem PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR} EXPORT_NAME cli)

# Install: headers, module libraries, the CLI and a CMake package (find_package(screwdem); see
# examples/ and docs/library.md).
include(cmake/install.cmake)

# bench/step0_forces: step-0 forces of a case as CSV for bench/step0_vs_liggghts (no Google
# Benchmark, so it is built with the normal build).
add_executable(step0_forces bench/step0_forces.cpp)
target_link_libraries(step0_forces PRIVATE screwdem_all)
set_target_properties(step0_forces PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})

if(SCREWDEM_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  include(GoogleTest)
  # tests/<module>/*_test.cpp -> one executable per module, which sees that module's headers and
  # those of its dependencies only (the folders that are not modules see all); tests/verification
  # and tests/stability hold the physics benchmarks and hard cases and are labelled as such.
  file(GLOB test_dirs LIST_DIRECTORIES true ${PROJECT_SOURCE_DIR}/tests/*)
  foreach(dir IN LISTS test_dirs)
    if(IS_DIRECTORY ${dir})
      get_filename_component(group ${dir} NAME)
      file(GLOB_RECURSE test_srcs CONFIGURE_DEPENDS ${dir}/*_test.cpp)
      if(test_srcs)
        add_executable(test_${group} ${test_srcs})
        if(TARGET screwdem_${group})
          set(under_test screwdem_${group})
        else()
          set(under_test screwdem_all)
        endif()
        target_link_libraries(test_${group} PRIVATE ${under_test} GTest::gtest GTest::gtest_main)
        target_compile_definitions(test_${group} PRIVATE
          SCREWDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}" SCREWDEM_BINARY_DIR="${PROJECT_BINARY_DIR}")
        if(group STREQUAL "verification" OR group STREQUAL "stability")
          set(label ${group})
        else()
          set(label unit)
        endif()
        gtest_discover_tests(test_${group} PROPERTIES LABELS ${label} DISCOVERY_TIMEOUT 60)
      endif()
    endif()
  endforeach()
  # The include rules: a file compiled with a module's include folders may include the headers of
  # the module and its dependencies only (tests/include_rules/). A forbidden include must fail with
  # "No such file" for that header; the allowed ones must compile. Each probe is an object library
  # outside `all`, built by its test.
  function(screwdem_include_rule test module source)
    cmake_parse_arguments(R "" "REFUSES" "" ${ARGN})
    add_library(include_probe_${test} OBJECT EXCLUDE_FROM_ALL ${PROJECT_SOURCE_DIR}/tests/include_rules/${source})
    target_link_libraries(include_probe_${test} PRIVATE screwdem_${module})
    add_test(NAME include_rule_${test}
             COMMAND ${CMAKE_COMMAND} --build ${PROJECT_BINARY_DIR} --target include_probe_${test})
    set_tests_properties(include_rule_${test} PROPERTIES LABELS unit RUN_SERIAL ON)
    if(R_REFUSES)
      string(REPLACE "." "\\." header_regex "${R_REFUSES}")
      set_tests_properties(include_rule_${test} PROPERTIES
                           PASS_REGULAR_EXPRESSION "${header_regex}: No such file or directory")
    endif()
  endfunction()
  screwdem_include_rule(theory_not_scene theory theory_includes_scene.cpp REFUSES screwdem/scene/scene.hpp)
  screwdem_include_rule(walls_not_sim walls walls_includes_sim.cpp REFUSES screwdem/sim/simulation.hpp)
  screwdem_include_rule(contact_not_scene contact contact_includes_scene.cpp REFUSES screwdem/scene/scene.hpp)
  screwdem_include_rule(walls_dependencies walls walls_includes_dependencies.cpp)
  # Command-line checks: the Chung & Ooi cases through the real binary, and the plotting tools.
  add_test(NAME verify_chung_ooi_cli
           COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tools/verify_chung_ooi --binary $<TARGET_FILE:screwdem>)
  set_tests_properties(verify_chung_ooi_cli PROPERTIES LABELS verification)
  add_test(NAME plot_profile_self_test COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tools/plot_profile --self-test)
  set_tests_properties(plot_profile_self_test PROPERTIES LABELS unit)
  add_test(NAME janssen_compare_self_test COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tools/janssen_compare
           --self-test --screwdem $<TARGET_FILE:screwdem>)
  set_tests_properties(janssen_compare_self_test PROPERTIES LABELS unit)
  add_test(NAME feed_rate_self_test COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tools/feed_rate --self-test)
  set_tests_properties(feed_rate_self_test PROPERTIES LABELS unit)
  # The LIGGGHTS twin of the feeder cases (data-file writer, mesh clean-up, log parsing) and the cases' check.
  add_test(NAME feeder_twin_test COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/bench/feeder_twin_test.py
           --binary $<TARGET_FILE:screwdem>)
  set_tests_properties(feeder_twin_test PROPERTIES LABELS unit)
  # DEM of the dense periodic feeder against the screw-channel model: one short run through the chain.
  add_test(NAME screw_model_compare_smoke COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tools/screw_model_compare
           --smoke --out ${PROJECT_BINARY_DIR}/screw_model_smoke --screwdem $<TARGET_FILE:screwdem>)
  set_tests_properties(screw_model_compare_smoke PROPERTIES LABELS verification)
  # Partly filled periodic screw with gravity: one short run at F = 1 against the plug formula,
  # mass conservation of the periodic cell (tools/screw_fill_study, docs/validation.md §9).
  add_test(NAME screw_fill_study_smoke COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tools/screw_fill_study
           --smoke --out ${PROJECT_BINARY_DIR}/screw_fill_smoke --screwdem $<TARGET_FILE:screwdem>)
  set_tests_properties(screw_fill_study_smoke PROPERTIES LABELS verification)
  add_test(NAME accuracy_feeder_smoke COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tools/accuracy_feeder
           --smoke --binary $<TARGET_FILE:screwdem>)
  set_tests_properties(accuracy_feeder_smoke PROPERTIES LABELS verification)
  # The decomposed simulation under mpirun (tests/parallel/mpi_decomposition.cpp): 2 ranks, 3 and
  # 4 ranks on 2 cores (--oversubscribe), and one rank without mpirun. The Open MPI root permissions are
  # set for these tests only, never in the user's environment.
  if(SCREWDEM_MPI)
    add_executable(test_mpi_decomposition tests/parallel/mpi_decomposition.cpp)
    target_link_libraries(test_mpi_decomposition PRIVATE screwdem_all GTest::gtest)
    target_compile_definitions(test_mpi_decomposition PRIVATE SCREWDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    set(screwdem_mpi_env OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1)
    add_test(NAME mpi_decomposition_np2 COMMAND ${MPIEXEC_EXECUTABLE} -np 2 $<TARGET_FILE:test_mpi_decomposition>)
    add_test(NAME mpi_decomposition_np3
             COMMAND ${MPIEXEC_EXECUTABLE} -np 3 --oversubscribe $<TARGET_FILE:test_mpi_decomposition>)
    add_test(NAME mpi_decomposition_np1 COMMAND $<TARGET_FILE:test_mpi_decomposition>)
    # 4 ranks: a 2 x 1 x 2 grid of rank boxes (the tests that run quickly on 2 cores).
    add_test(NAME mpi_decomposition_np4
             COMMAND ${MPIEXEC_EXECUTABLE} -np 4 --oversubscribe $<TARGET_FILE:test_mpi_decomposition>
                     --gtest_filter=Distributed.GridOfRanks*:Distributed.PairAcrossTheEdge*:Distributed.PairStraddling*:Distributed.MeshContactHistory*)
    add_test(NAME mpi_cli COMMAND /usr/bin/python3 ${PROJECT_SOURCE_DIR}/tests/parallel/mpi_cli_test.py
             --binary $<TARGET_FILE:screwdem> --mpiexec ${MPIEXEC_EXECUTABLE})
    set_tests_properties(mpi_decomposition_np2 mpi_decomposition_np3 mpi_decomposition_np1 mpi_decomposition_np4 mpi_cli PROPERTIES
                         LABELS unit ENVIRONMENT "${screwdem_mpi_env}" TIMEOUT 300)
    # Two ranks each: run them one at a time on the 2-core machine.
    set_tests_properties(mpi_decomposition_np2 mpi_decomposition_np3 mpi_decomposition_np4 mpi_cli PROPERTIES RUN_SERIAL ON)
  endif()
  # The tools import the screwdem Python module from this build (tools/use_screwdem.py).
  set_tests_properties(verify_chung_ooi_cli plot_profile_self_test janssen_compare_self_test feed_rate_self_test PROPERTIES
                       ENVIRONMENT SCREWDEM_BUILD_DIR=${PROJECT_BINARY_DIR})
endif()

if(SCREWDEM_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  file(GLOB bench_srcs CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/bench/*.cpp)
  list(FILTER bench_srcs EXCLUDE REGEX "/step0_forces\\.cpp$")  # a plain program, built above
  foreach(src IN LISTS bench_srcs)
    get_filename_component(bname ${src} NAME_WE)
    add_executable(bench_${bname} ${src})
    target_link_libraries(bench_${bname} PRIVATE screwdem_all benchmark::benchmark)
  endforeach()
endif()

if(SCREWDEM_BUILD_TESTS)
  # The installed package: install to a scratch prefix, build examples/ against it, run it.
  add_test(NAME install_find_package_example
           COMMAND ${CMAKE_COMMAND} -DBINARY_DIR=${PROJECT_BINARY_DIR} -DSOURCE_DIR=${PROJECT_SOURCE_DIR}
                   -DWORK_DIR=${PROJECT_BINARY_DIR}/install_test -P ${PROJECT_SOURCE_DIR}/tests/install/find_package_example.cmake)
  set_tests_properties(install_find_package_example PROPERTIES LABELS unit TIMEOUT 300)
endif()

# The Python module (after enable_testing(), so its pytest suite is registered with ctest).
if(SCREWDEM_PYTHON)
  add_subdirectory(python)
endif()
