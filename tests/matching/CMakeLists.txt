# tests of skelsym/matching
target_sources(skelsym_tests PRIVATE matching_test.cpp)
