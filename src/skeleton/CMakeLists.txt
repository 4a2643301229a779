# sources of skelsym/skeleton
target_sources(skelsym PRIVATE mcf_skeleton.cpp)
target_sources(skelsym PRIVATE extract_skeleton.cpp)
target_sources(skelsym PRIVATE key_graph.cpp skeleton_paths.cpp prune.cpp bones.cpp)
target_link_libraries(skelsym PRIVATE nlohmann_json::nlohmann_json)
