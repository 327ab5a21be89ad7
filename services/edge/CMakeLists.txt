# railtwin-edge: the site's standard-discovery edge, a read-only relay of the public topics onto a
# simple-discovery domain for DDS clients of other implementations (docs/deployment.md). Tested
# with Cyclone DDS in tests/interop (label interop).
add_executable(railtwin-edge main.cpp)
target_link_libraries(railtwin-edge PRIVATE railtwin::runtime CLI11::CLI11 yaml-cpp)
railtwin_warnings(railtwin-edge)
