# railtwin::twin: the vehicle model (railtwin::vehicle), the wheel-rail estimator
# (railtwin::estimator) and the fleet rail-condition map (railtwin::map), all pure libraries, and
# the validation messages they share (railtwin::twin_validate).
add_subdirectory(common)
add_subdirectory(vehicle)
add_subdirectory(estimator)
add_subdirectory(map)
