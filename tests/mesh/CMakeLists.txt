# tests of skelsym/mesh
target_sources(skelsym_tests PRIVATE mesh_check_test.cpp repair_test.cpp mesh_data_test.cpp decimate_test.cpp
                                    shape_diameter_test.cpp triangle_bvh_test.cpp)
