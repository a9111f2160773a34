find_package(GTest REQUIRED)
include(GoogleTest)

# Every tests/<kind>/*.cpp is one test executable; files in tests/support are shared helpers.
file(GLOB PDEM_TEST_SUPPORT CONFIGURE_DEPENDS support/*.cpp)
add_library(pelletdem_test_support STATIC ${PDEM_TEST_SUPPORT})
target_include_directories(pelletdem_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pelletdem_test_support PUBLIC pelletdem_lib GTest::gtest)
target_compile_definitions(pelletdem_test_support PRIVATE PDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

foreach(kind unit validation regression)
  file(GLOB_RECURSE srcs CONFIGURE_DEPENDS ${kind}/*.cpp)
  foreach(src ${srcs})
    get_filename_component(name ${src} NAME_WE)
    add_executable(${name} ${src})
    target_link_libraries(${name} PRIVATE pelletdem_test_support GTest::gtest_main)
    target_compile_definitions(${name} PRIVATE
      PDEM_EXE="$<TARGET_FILE:pelletdem>" PDEM_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
    add_dependencies(${name} pelletdem)
    # Files named *_long.cpp hold the long validations: label "long", which CI leaves out.
    if(name MATCHES "_long$")
      # One label only: a list here would be split into separate properties.
      gtest_discover_tests(${name} PROPERTIES LABELS long DISCOVERY_TIMEOUT 60)
    else()
      gtest_discover_tests(${name} PROPERTIES LABELS ${kind} DISCOVERY_TIMEOUT 60)
    endif()
  endforeach()
endforeach()

# Every command of the README and the tutorial (their ```sh blocks), run in order on a scratch
# folder: label "docs" (about 10 minutes; left out under the sanitizers).
find_package(Python3 REQUIRED COMPONENTS Interpreter)
add_test(NAME DocsCommands.ReadmeAndTutorial
  COMMAND Python3::Interpreter ${CMAKE_CURRENT_SOURCE_DIR}/docs/run_doc_commands.py
    --exe $<TARGET_FILE:pelletdem> --source ${PROJECT_SOURCE_DIR}
    --work ${CMAKE_CURRENT_BINARY_DIR}/docs_commands README.md docs/tutorial.md)
set_tests_properties(DocsCommands.ReadmeAndTutorial PROPERTIES LABELS docs TIMEOUT 2400)
