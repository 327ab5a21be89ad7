# railtwin::twin_validate: the validation messages shared by the twin/ libraries (pure).
add_library(railtwin_twin_validate src/validate.cpp)
add_library(railtwin::twin_validate ALIAS railtwin_twin_validate)
target_include_directories(railtwin_twin_validate PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(railtwin_twin_validate PUBLIC cxx_std_20)
railtwin_warnings(railtwin_twin_validate)

railtwin_test(railtwin_twin_validate_test
  SOURCES test/validate_test.cpp
  LIBS railtwin::twin_validate)
