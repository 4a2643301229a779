# One test executable; each module adds its *_test.cpp files in tests/<module>/CMakeLists.txt.
include(Catch)
add_executable(skelsym_tests support/catch_main.cpp)
target_include_directories(skelsym_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(skelsym_tests PRIVATE
  SKELSYM_SHARED_DATA_DIR="${SKELSYM_SHARED_DATA_DIR}"
  SKELSYM_DATA_DIR="${SKELSYM_DATA_DIR}"
  SKELSYM_TEST_TMP_DIR="${CMAKE_CURRENT_BINARY_DIR}/tmp")
target_link_libraries(skelsym_tests PRIVATE skelsym Catch2::Catch2 skelsym_warnings)
add_subdirectory(support)
add_subdirectory(core)
add_subdirectory(io)
add_subdirectory(mesh)
add_subdirectory(skeleton)
add_subdirectory(matching)
add_subdirectory(backbone)
add_subdirectory(symmetrize)
add_subdirectory(tools)
catch_discover_tests(skelsym_tests
  PROPERTIES ENVIRONMENT "SKELSYM_TEST_TMP_DIR=${CMAKE_CURRENT_BINARY_DIR}/tmp")

# The installed package works for a downstream project (find_package(skelsym)).
add_test(NAME install_consumer
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/consumer/run_consumer_test.sh
          ${PROJECT_BINARY_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/consumer
          ${SKELSYM_SHARED_DATA_DIR}/meshes/cgal/cactus.off)
