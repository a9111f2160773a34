cmake_minimum_required(VERSION 3.25)
project(pelletdem VERSION 0.1.0 LANGUAGES CXX)

# `cmake --install build/release` puts pelletdem in ~/.local/bin unless a prefix is given
# (cmake --install build/release --prefix /opt/pelletdem).
if(CMAKE_INSTALL_PREFIX_INITIALIZED_TO_DEFAULT AND DEFINED ENV{HOME})
  set(CMAKE_INSTALL_PREFIX "$ENV{HOME}/.local" CACHE PATH "install prefix" FORCE)
endif()

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

option(PDEM_WERROR "Treat warnings as errors" OFF)
option(PDEM_BUILD_TESTS "Build the test suite" ON)
option(PDEM_BUILD_BENCH "Build the benchmarks" ON)
option(PDEM_FUZZ "Build the libFuzzer targets (clang; the fuzz preset)" OFF)

find_package(OpenMP REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(Eigen3 REQUIRED)
find_package(Boost REQUIRED)
find_package(NLopt REQUIRED CONFIG)
# Studies spread their runs over MPI ranks when MPI is there (Debian: libopenmpi-dev openmpi-bin);
# without it `doe run` still runs N at a time on one machine.
# FindMPI's C component needs the C language, which the rest of the build does not.
include(CheckLanguage)
check_language(C)
if(CMAKE_C_COMPILER)
  enable_language(C)
  find_package(MPI COMPONENTS C)
endif()
option(PDEM_WITH_MPI "Spread study runs over MPI ranks (mpirun -np K pelletdem doe run ...)"
  ${MPI_C_FOUND})
if(PDEM_WITH_MPI AND NOT MPI_C_FOUND)
  message(FATAL_ERROR "PDEM_WITH_MPI is ON but no MPI was found (apt-get install libopenmpi-dev)")
endif()

add_compile_options(-Wall -Wextra -Wpedantic -Wshadow -Wconversion -Wno-sign-conversion)
# Floating point: no FMA contraction, so that a vectorised loop and its scalar twin give the same
# bits on every CPU (core/pair_block.hpp); no errno from sqrt and no trapping arithmetic, which
# lets the compiler vectorise loops that select between two computed values. Neither changes a
# result: pelletdem never reads errno nor enables floating-point traps.
add_compile_options(-ffp-contract=off -fno-math-errno -fno-trapping-math)
# The contact law's coefficients (dashpot roots, Coulomb and rolling limits) are rounded to float
# (src/physics/precision.hpp); ON keeps them in double: the reference the error is measured against.
option(PDEM_LAW_DOUBLE "Contact-law coefficients in double precision (reference build)" OFF)
if(PDEM_LAW_DOUBLE)
  add_compile_definitions(PDEM_LAW_DOUBLE)
endif()
if(CMAKE_CXX_COMPILER_ID STREQUAL "GNU" AND CMAKE_CXX_COMPILER_VERSION VERSION_LESS 13)
  # GCC 12 reports false -Wrestrict overlaps inside std::string concatenation at -O3 (GCC bug
  # 105329, fixed in 13); the code it points at is libstdc++'s own.
  add_compile_options(-Wno-restrict)
endif()
if(PDEM_WERROR)
  add_compile_options(-Werror)
endif()

configure_file(src/core/version.hpp.in ${CMAKE_BINARY_DIR}/generated/pelletdem/version.hpp @ONLY)

file(GLOB_RECURSE PDEM_LIB_SOURCES CONFIGURE_DEPENDS
  src/core/*.cpp src/physics/*.cpp src/geometry/*.cpp src/io/*.cpp src/scene/*.cpp
  src/machines/*.cpp src/analysis/*.cpp src/study/*.cpp src/report/*.cpp)
add_library(pelletdem_lib STATIC ${PDEM_LIB_SOURCES})
set_target_properties(pelletdem_lib PROPERTIES OUTPUT_NAME pelletdem)
target_include_directories(pelletdem_lib PUBLIC src ${CMAKE_BINARY_DIR}/generated)
target_link_libraries(pelletdem_lib PUBLIC OpenMP::OpenMP_CXX fmt::fmt
  tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json)
target_link_libraries(pelletdem_lib PRIVATE Eigen3::Eigen Boost::headers NLopt::nlopt)
# The reports find the chart libraries in <source dir>/node_modules (PDEM_JS_DIR overrides).
target_compile_definitions(pelletdem_lib PRIVATE PDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
if(PDEM_WITH_MPI)
  target_link_libraries(pelletdem_lib PRIVATE MPI::MPI_C)
  set_property(SOURCE src/study/cluster.cpp APPEND PROPERTY COMPILE_DEFINITIONS PDEM_WITH_MPI)
endif()

add_executable(pelletdem src/cli/main.cpp src/cli/doe_command.cpp src/cli/screen_output.cpp
  src/cli/study_command.cpp src/cli/calibrate_command.cpp src/cli/bed_command.cpp)
target_link_libraries(pelletdem PRIVATE pelletdem_lib CLI11::CLI11 NLopt::nlopt)
# The calibration rigs' case files and the laboratory values, by default from the source tree.
target_compile_definitions(pelletdem PRIVATE PDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

if(PDEM_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(PDEM_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(PDEM_FUZZ)
  enable_testing()
  add_subdirectory(fuzz)
endif()

install(TARGETS pelletdem RUNTIME DESTINATION bin)
