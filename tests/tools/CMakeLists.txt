# End-to-end tests of the command-line tools (shell drivers; they run the built binaries).
if(SKELSYM_BUILD_TOOLS)
  add_test(NAME cli_skeleton
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/skeleton_cli_test.sh
            $<TARGET_FILE:skelsym-skeleton> ${SKELSYM_SHARED_DATA_DIR})
endif()
