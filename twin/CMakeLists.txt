# railtwin::twin: the vehicle model (railtwin::vehicle), the wheel-rail estimator
# (railtwin::estimator) and the fleet rail-condition map (railtwin::map), all pure libraries.
add_subdirectory(vehicle)
add_subdirectory(estimator)
add_subdirectory(map)
