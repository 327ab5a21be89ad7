# railtwin::twin: the vehicle model (railtwin::vehicle) and the wheel-rail estimator
# (railtwin::estimator), both pure libraries, and the validation messages they share
# (railtwin::twin_validate).
add_subdirectory(common)
add_subdirectory(vehicle)
add_subdirectory(estimator)
