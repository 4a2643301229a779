# tests of skelsym/backbone
target_sources(skelsym_tests PRIVATE backbone_real_test.cpp backbone_unit_test.cpp backbone_generated_test.cpp)
