# railtwin-estimate: the wheel-rail estimator over a measured-run CSV (offline tool).
add_library(railtwin_estimate_lib src/estimate_run.cpp)
add_library(railtwin::estimate ALIAS railtwin_estimate_lib)
target_include_directories(railtwin_estimate_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(railtwin_estimate_lib PUBLIC railtwin::estimator PRIVATE railtwin::io railtwin::yaml yaml-cpp
  railtwin::track_position)
railtwin_warnings(railtwin_estimate_lib)

add_executable(railtwin_estimate src/main.cpp)
set_target_properties(railtwin_estimate PROPERTIES OUTPUT_NAME railtwin-estimate)
target_link_libraries(railtwin_estimate PRIVATE railtwin::estimate CLI11::CLI11)
railtwin_warnings(railtwin_estimate)

# The synthetic plant of the estimator tests writes the runs this test reads.
railtwin_test(railtwin_estimate_test
  SOURCES test/estimate_run_test.cpp ${CMAKE_CURRENT_SOURCE_DIR}/../../twin/estimator/test/plant.cpp
  LIBS railtwin::estimate railtwin::io)
if(TARGET railtwin_estimate_test)
  target_include_directories(railtwin_estimate_test PRIVATE
    ${CMAKE_CURRENT_SOURCE_DIR}/../../twin/estimator/test ${PROJECT_SOURCE_DIR}/tests/support)
endif()
if(TARGET railtwin_estimate_test)
  target_compile_definitions(railtwin_estimate_test PRIVATE
    RAILTWIN_ESTIMATE_EXE="$<TARGET_FILE:railtwin_estimate>")
  add_dependencies(railtwin_estimate_test railtwin_estimate)
endif()
