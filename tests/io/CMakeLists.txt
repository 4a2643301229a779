# tests of skelsym/io
target_sources(skelsym_tests PRIVATE
  atomic_file_test.cpp
  mesh_io_errors_test.cpp
  mesh_io_formats_test.cpp
  mesh_io_roundtrip_test.cpp)
target_sources(skelsym_tests PRIVATE skeleton_io_test.cpp)
