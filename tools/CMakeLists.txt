# Thin executables: parse arguments, call the library, write outputs, map errors to exit codes.
add_library(skelsym_tool_common STATIC common/tool_common.cpp)
target_include_directories(skelsym_tool_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/common)
target_link_libraries(skelsym_tool_common PUBLIC skelsym CLI11::CLI11 nlohmann_json::nlohmann_json
                      PRIVATE skelsym_warnings)
target_compile_definitions(skelsym_tool_common PRIVATE SKELSYM_VERSION="${PROJECT_VERSION}")

function(skelsym_add_tool name)
  add_executable(${name} ${name}/main.cpp)
  target_link_libraries(${name} PRIVATE skelsym_tool_common skelsym_warnings)
  set_target_properties(${name} PROPERTIES
    RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin
    INSTALL_RPATH "$ORIGIN/../${CMAKE_INSTALL_LIBDIR}")
  install(TARGETS ${name} RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endfunction()

include(GNUInstallDirs)
skelsym_add_tool(skelsym-skeleton)
skelsym_add_tool(skelsym-backbone)
skelsym_add_tool(skelsym-symmetrize)
