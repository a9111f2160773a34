# SPDX-License-Identifier: Apache-2.0
# libFuzzer targets (clang only): the case parser, the CSV readers, the STL reader. Each runs as a
# ctest labelled "fuzz" for PDEM_FUZZ_SECONDS from the repository's own files as seeds:
#   cmake --preset fuzz && cmake --build --preset fuzz && ctest --preset fuzz
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "PDEM_FUZZ needs clang (libFuzzer): use the fuzz preset")
endif()
set(PDEM_FUZZ_SECONDS 60 CACHE STRING "seconds each fuzz test runs")

function(pdem_fuzz_target name)
  cmake_parse_arguments(F "" "" "SEEDS" ${ARGN})
  add_executable(${name} ${name}.cpp)
  target_link_libraries(${name} PRIVATE pelletdem_lib)
  target_link_options(${name} PRIVATE -fsanitize=fuzzer)
  target_compile_definitions(${name} PRIVATE PDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
  # libFuzzer adds what it finds to the first folder; the seeds are read only.
  set(corpus ${CMAKE_CURRENT_BINARY_DIR}/corpus_${name})
  file(MAKE_DIRECTORY ${corpus})
  add_test(NAME fuzz.${name}
           COMMAND ${name} -max_total_time=${PDEM_FUZZ_SECONDS} -rss_limit_mb=4096 -timeout=20
                   -print_final_stats=1 ${corpus} ${F_SEEDS})
  set_tests_properties(fuzz.${name} PROPERTIES LABELS fuzz TIMEOUT 0)
endfunction()

pdem_fuzz_target(fuzz_case SEEDS ${PROJECT_SOURCE_DIR}/tests/hostile ${PROJECT_SOURCE_DIR}/cases
                 ${PROJECT_SOURCE_DIR}/cases/calibration)
pdem_fuzz_target(fuzz_csv SEEDS ${PROJECT_SOURCE_DIR}/data)
pdem_fuzz_target(fuzz_stl SEEDS ${PROJECT_SOURCE_DIR}/cases/meshes)
