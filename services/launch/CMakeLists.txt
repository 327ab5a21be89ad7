# railtwin::launch: launch descriptions and the process supervisor behind railtwin-launch
# (yaml-cpp and POSIX only, no DDS).
add_library(railtwin_launch_lib
  src/description.cpp
  src/output.cpp
  src/supervisor.cpp)
add_library(railtwin::launch ALIAS railtwin_launch_lib)
target_include_directories(railtwin_launch_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(railtwin_launch_lib PUBLIC cxx_std_20)
target_link_libraries(railtwin_launch_lib PRIVATE railtwin::yaml yaml-cpp)
railtwin_warnings(railtwin_launch_lib)

add_executable(railtwin_launch src/main.cpp)
set_target_properties(railtwin_launch PROPERTIES OUTPUT_NAME railtwin-launch)
target_link_libraries(railtwin_launch PRIVATE railtwin::launch CLI11::CLI11)
railtwin_warnings(railtwin_launch)

railtwin_test(railtwin_launch_test
  SOURCES
    test/description_test.cpp
    test/output_test.cpp
  LIBS railtwin::launch)

# Runs the real railtwin-launch binary on launch files made of /bin/sh commands.
railtwin_test(railtwin_launch_integration_test
  SOURCES test/launch_integration_test.cpp
  LIBS railtwin::launch
  LABELS launch)
if(TARGET railtwin_launch_integration_test)
  add_dependencies(railtwin_launch_integration_test railtwin_launch)
  target_compile_definitions(railtwin_launch_integration_test PRIVATE
    RAILTWIN_LAUNCH_EXE="$<TARGET_FILE:railtwin_launch>")
endif()
