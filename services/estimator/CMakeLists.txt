# railtwin-estimator: DDS service around railtwin::estimator (issue 6, "The service").
# The adapter (config, validator, sample assembly, message mapping) has no DDS entity and is
# unit-tested alone.
# The track position of the estimates (dead reckoning, CSV names) on its own: railtwin-estimate
# and railtwin-record use it too, so that files and DDS say the same.
add_library(railtwin_track_position STATIC src/track_position.cpp)
add_library(railtwin::track_position ALIAS railtwin_track_position)
target_include_directories(railtwin_track_position PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/src")
target_link_libraries(railtwin_track_position PUBLIC railtwin::idl)
railtwin_warnings(railtwin_track_position)

add_library(railtwin_estimator_adapter STATIC src/estimator_adapter.cpp src/resume_state.cpp)
add_library(railtwin::estimator_adapter ALIAS railtwin_estimator_adapter)
target_include_directories(railtwin_estimator_adapter PUBLIC "${CMAKE_CURRENT_SOURCE_DIR}/src")
target_link_libraries(railtwin_estimator_adapter
  PUBLIC railtwin::estimator railtwin::idl railtwin::track_position
  PRIVATE railtwin::config yaml-cpp nlohmann_json::nlohmann_json)
railtwin_warnings(railtwin_estimator_adapter)

add_executable(railtwin-estimator src/main.cpp)
target_link_libraries(railtwin-estimator PRIVATE railtwin::estimator_adapter railtwin::runtime)
railtwin_warnings(railtwin-estimator)

railtwin_test(railtwin_estimator_adapter_test
  SOURCES test/estimator_adapter_test.cpp
  LIBS railtwin::estimator_adapter yaml-cpp)

railtwin_test(railtwin_estimator_track_position_test
  SOURCES test/track_position_test.cpp
  LIBS railtwin::estimator_adapter yaml-cpp)

railtwin_test(railtwin_estimator_resume_test
  SOURCES test/resume_state_test.cpp
  LIBS railtwin::estimator_adapter yaml-cpp)

# Loopback DDS test of the real process (domains 60..61: TestDomain(20..21) of
# tests/dds/harness.h).
railtwin_test(railtwin_estimator_service_test
  SOURCES test/estimator_service_test.cpp
  LIBS railtwin::runtime railtwin::estimator railtwin::contact
  LABELS dds)
if(TARGET railtwin_estimator_service_test)
  target_include_directories(railtwin_estimator_service_test PRIVATE
    "${PROJECT_SOURCE_DIR}/tests/dds" "${PROJECT_SOURCE_DIR}/tests/support")
  target_compile_definitions(railtwin_estimator_service_test PRIVATE
    RAILTWIN_ESTIMATOR_EXE="$<TARGET_FILE:railtwin-estimator>")
  add_dependencies(railtwin_estimator_service_test railtwin-estimator)
endif()

# Loopback DDS test of the process's resume: state file, stale file, latched estimate of another
# writer, rejected axle states logged once per burst (domains 112..114 and 176, UDP only).
railtwin_test(railtwin_estimator_resume_service_test
  SOURCES test/estimator_resume_service_test.cpp
  LIBS railtwin::runtime railtwin::estimator_adapter railtwin::contact
  LABELS dds)
if(TARGET railtwin_estimator_resume_service_test)
  target_include_directories(railtwin_estimator_resume_service_test PRIVATE
    "${PROJECT_SOURCE_DIR}/tests/dds")
  target_compile_definitions(railtwin_estimator_resume_service_test PRIVATE
    RAILTWIN_ESTIMATOR_EXE="$<TARGET_FILE:railtwin-estimator>")
  add_dependencies(railtwin_estimator_resume_service_test railtwin-estimator)
endif()
