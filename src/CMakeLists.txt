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

# CHOLMOD (SuiteSparse) for the deformation's normal equations, when present: Debian 12's
# SuiteSparse 5 has no CMake package, so it is found by header and library.
option(SKELSYM_WITH_CHOLMOD "Use CHOLMOD's supernodal Cholesky for the Laplacian deformation if found" ON)
if(SKELSYM_WITH_CHOLMOD)
  find_path(SKELSYM_CHOLMOD_INCLUDE_DIR cholmod.h PATH_SUFFIXES suitesparse)
  find_library(SKELSYM_CHOLMOD_LIBRARY cholmod)
  if(SKELSYM_CHOLMOD_INCLUDE_DIR AND SKELSYM_CHOLMOD_LIBRARY)
    message(STATUS "skelsym: CHOLMOD found (${SKELSYM_CHOLMOD_LIBRARY})")
    target_include_directories(skelsym SYSTEM PRIVATE ${SKELSYM_CHOLMOD_INCLUDE_DIR})
    target_link_libraries(skelsym PRIVATE ${SKELSYM_CHOLMOD_LIBRARY})
    target_compile_definitions(skelsym PRIVATE SKELSYM_HAVE_CHOLMOD)
  else()
    message(STATUS "skelsym: CHOLMOD not found; the deformation uses Eigen's SimplicialLDLT")
  endif()
endif()

find_package(nlohmann_json REQUIRED CONFIG)
add_subdirectory(core)
add_subdirectory(io)
add_subdirectory(mesh)
add_subdirectory(skeleton)
add_subdirectory(matching)
add_subdirectory(backbone)
add_subdirectory(symmetrize)
