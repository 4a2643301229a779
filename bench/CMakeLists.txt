# Benchmark programs (not tests): results go to docs/benchmarks.md.
add_executable(skelsym-bench-skeleton skeleton_bench.cpp)
target_link_libraries(skelsym-bench-skeleton PRIVATE skelsym CGAL::CGAL skelsym_warnings)
target_compile_definitions(skelsym-bench-skeleton PRIVATE SKELSYM_SHARED_DATA_DIR="${SKELSYM_SHARED_DATA_DIR}")
set_target_properties(skelsym-bench-skeleton PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

add_executable(skelsym-bench-backbone backbone_bench.cpp)
target_link_libraries(skelsym-bench-backbone PRIVATE skelsym skelsym_warnings)
set_target_properties(skelsym-bench-backbone PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

add_executable(skelsym-bench-symmetrize symmetrize_bench.cpp)
target_link_libraries(skelsym-bench-symmetrize PRIVATE skelsym skelsym_warnings)
target_compile_definitions(skelsym-bench-symmetrize PRIVATE SKELSYM_SHARED_DATA_DIR="${SKELSYM_SHARED_DATA_DIR}")
set_target_properties(skelsym-bench-symmetrize PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

add_executable(skelsym-bench-sdf sdf_bench.cpp)
target_link_libraries(skelsym-bench-sdf PRIVATE skelsym skelsym_warnings)
target_compile_definitions(skelsym-bench-sdf PRIVATE SKELSYM_SHARED_DATA_DIR="${SKELSYM_SHARED_DATA_DIR}")
set_target_properties(skelsym-bench-sdf PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)

add_executable(skelsym-bench-point-tree point_tree_bench.cpp)
target_link_libraries(skelsym-bench-point-tree PRIVATE skelsym nanoflann::nanoflann skelsym_warnings)
target_compile_definitions(skelsym-bench-point-tree PRIVATE SKELSYM_SHARED_DATA_DIR="${SKELSYM_SHARED_DATA_DIR}")
set_target_properties(skelsym-bench-point-tree PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
