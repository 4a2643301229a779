# sources of skelsym/symmetrize
target_sources(skelsym PRIVATE skeleton_correspondence.cpp skeleton_symmetrization.cpp skeleton_mirror.cpp
                               skinning.cpp laplacian.cpp symmetrize.cpp symmetrize_report.cpp
                               copy_symmetrize.cpp extrinsic.cpp untangle.cpp map_refinement.cpp
                               subtree_ldlt.cpp)
