# tests of skelsym/skeleton
target_sources(skelsym_tests PRIVATE key_graph_test.cpp skeleton_paths_test.cpp prune_test.cpp tgf_test.cpp)
target_sources(skelsym_tests PRIVATE extract_skeleton_test.cpp)
