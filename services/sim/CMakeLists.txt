# railtwin-sim: offline scenario runner (vehicle model, sensors, run/truth CSV, plots).
add_executable(railtwin_sim src/main.cpp src/runner.cpp src/closed_loop.cpp)
set_target_properties(railtwin_sim PROPERTIES OUTPUT_NAME railtwin-sim)
target_include_directories(railtwin_sim PRIVATE src)
target_link_libraries(railtwin_sim PRIVATE railtwin::config railtwin::vehicle railtwin::controller railtwin::io CLI11::CLI11)
railtwin_warnings(railtwin_sim)

railtwin_test(railtwin_sim_test
  SOURCES test/runner_test.cpp test/closed_loop_test.cpp src/runner.cpp src/closed_loop.cpp
  LIBS railtwin::config railtwin::vehicle railtwin::controller railtwin::io)
if(TARGET railtwin_sim_test)
  target_include_directories(railtwin_sim_test PRIVATE src)
endif()
if(TARGET railtwin_sim_test)
  target_compile_definitions(railtwin_sim_test PRIVATE RAILTWIN_SIM_EXE="$<TARGET_FILE:railtwin_sim>")
  add_dependencies(railtwin_sim_test railtwin_sim)
endif()
