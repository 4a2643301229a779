# tests of skelsym/symmetrize
target_sources(skelsym_tests PRIVATE symmetrize_test.cpp symmetrize_tosca_test.cpp symmetrize_explore_test.cpp
                                    copy_symmetrize_test.cpp extrinsic_test.cpp unused_segments_test.cpp
                                    laplacian_test.cpp map_refinement_test.cpp skinning_test.cpp
                                    subtree_ldlt_test.cpp point_tree_test.cpp)
