# The one library target. Each module adds its sources in its own CMakeLists.txt.
# Shared by default: CGAL, OpenMesh and nanoflann are private, so a consumer needs only Eigen.
add_library(skelsym SHARED)
add_library(skelsym::skelsym ALIAS skelsym)
set_target_properties(skelsym PROPERTIES
  VERSION ${PROJECT_VERSION} SOVERSION ${PROJECT_VERSION_MAJOR}
  INSTALL_RPATH "$ORIGIN")
target_include_directories(skelsym PUBLIC
  $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_definitions(skelsym PRIVATE SKELSYM_VERSION="${PROJECT_VERSION}")
target_link_libraries(skelsym
  PUBLIC Eigen3::Eigen
  PRIVATE CGAL::CGAL CGAL::Eigen3_support OpenMeshCore OpenMeshTools nanoflann::nanoflann
          $<BUILD_INTERFACE:skelsym_warnings>)

find_package(nlohmann_json REQUIRED CONFIG)
add_subdirectory(core)
add_subdirectory(io)
add_subdirectory(mesh)
add_subdirectory(skeleton)
add_subdirectory(matching)
add_subdirectory(backbone)
add_subdirectory(symmetrize)
