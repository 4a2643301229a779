# End-to-end tests of the command-line tools (shell drivers; they run the built binaries).
if(SKELSYM_BUILD_TOOLS)
  add_test(NAME cli_skeleton
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/skeleton_cli_test.sh
            $<TARGET_FILE:skelsym-skeleton> ${SKELSYM_SHARED_DATA_DIR})
endif()

# The benchmark instantiates CGAL's MCF in its own executable next to the library's copy: it
# must run (hidden visibility keeps the two instantiations apart; they once clashed).
if(SKELSYM_BUILD_BENCH)
  add_test(NAME bench_skeleton_smoke
    COMMAND skelsym-bench-skeleton --runs 1 --baseline-runs 1 --no-subdivided
            ${SKELSYM_SHARED_DATA_DIR}/meshes/cgal/cactus.off)
endif()

if(SKELSYM_BUILD_TOOLS)
  add_test(NAME cli_backbone
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/backbone_cli_test.sh
            $<TARGET_FILE:skelsym-skeleton> $<TARGET_FILE:skelsym-backbone> ${SKELSYM_SHARED_DATA_DIR})
endif()

if(SKELSYM_BUILD_TOOLS)
  add_test(NAME cli_symmetrize
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/symmetrize_cli_test.sh
            $<TARGET_FILE:skelsym-skeleton> $<TARGET_FILE:skelsym-backbone> $<TARGET_FILE:skelsym-symmetrize>
            ${SKELSYM_SHARED_DATA_DIR})
endif()
