# Test support: fixtures, the articulated-figure generator and the symmetry evaluation helpers
# (tests and benchmarks link them).
add_library(skelsym_test_support STATIC figure_generator.cpp symmetry_eval.cpp)
target_include_directories(skelsym_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(skelsym_test_support PUBLIC skelsym PRIVATE skelsym_warnings)

target_link_libraries(skelsym_tests PRIVATE skelsym_test_support)
target_sources(skelsym_tests PRIVATE figure_generator_test.cpp symmetry_eval_test.cpp)
