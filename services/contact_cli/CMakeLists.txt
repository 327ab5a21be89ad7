# railtwin-contact: command-line adapter over railtwin::contact (curves, plots, batch CSV).
add_library(railtwin_contact_cli_lib
  src/batch.cpp
  src/curve.cpp
  src/params_file.cpp
  src/plot.cpp)
add_library(railtwin::contact_cli ALIAS railtwin_contact_cli_lib)
target_include_directories(railtwin_contact_cli_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(railtwin_contact_cli_lib PUBLIC railtwin::contact PRIVATE railtwin::yaml yaml-cpp)
railtwin_warnings(railtwin_contact_cli_lib)

add_executable(railtwin_contact_cli src/main.cpp)
set_target_properties(railtwin_contact_cli PROPERTIES OUTPUT_NAME railtwin-contact)
target_link_libraries(railtwin_contact_cli PRIVATE railtwin::contact_cli railtwin::io CLI11::CLI11)
railtwin_warnings(railtwin_contact_cli)

railtwin_test(railtwin_contact_cli_test
  SOURCES
    test/batch_test.cpp
    test/curve_test.cpp
    test/params_file_test.cpp
    test/cli_test.cpp
  LIBS railtwin::contact_cli)
if(TARGET railtwin_contact_cli_test)
  target_compile_definitions(railtwin_contact_cli_test PRIVATE
    RAILTWIN_CONTACT_EXE="$<TARGET_FILE:railtwin_contact_cli>")
  add_dependencies(railtwin_contact_cli_test railtwin_contact_cli)
endif()

# The README's main job end to end (needs gnuplot, which the quick start installs).
if(RAILTWIN_BUILD_TESTS)
  add_test(NAME railtwin_contact_demo
    COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/test/demo_test.sh ${PROJECT_SOURCE_DIR}/deploy/demo.sh
            ${CMAKE_BINARY_DIR} ${CMAKE_CURRENT_BINARY_DIR}/demo-test)
  set_tests_properties(railtwin_contact_demo PROPERTIES LABELS unit TIMEOUT 120)
endif()
