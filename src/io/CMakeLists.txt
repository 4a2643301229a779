# sources of skelsym/io
target_sources(skelsym PRIVATE
  atomic_file.cpp
  mesh_io.cpp
  mesh_io_obj.cpp
  mesh_io_off.cpp
  mesh_io_ply.cpp
  mesh_io_stl.cpp
  mesh_io_medit.cpp)
target_sources(skelsym PRIVATE skeleton_io.cpp)
