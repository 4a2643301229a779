# sources of skelsym/mesh
target_sources(skelsym PRIVATE shape_diameter.cpp triangle_bvh.cpp)
target_sources(skelsym PRIVATE decimate.cpp)
target_sources(skelsym PRIVATE mesh_check.cpp repair.cpp)
target_sources(skelsym PRIVATE self_intersection.cpp)
