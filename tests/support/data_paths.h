#pragma once
// Where tests find their data: compile definitions set by tests/CMakeLists.txt, never the
// working directory.

#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

namespace skelsym::test {

/// Path of a file under ../shared/data (the public meshes, silhouettes and clouds).
inline std::string shared_data(const std::string& relative) {
  return std::string(SKELSYM_SHARED_DATA_DIR) + "/" + relative;
}

/// The human and animal meshes of ../shared/data that tests and surveys go through one by one,
/// apart from homer (tested on its own, more strictly), KIDS 0001 (open, no symmetric rest
/// pose) and the TOSCA sets (tested against their ground truth). Paths relative to it.
inline const std::vector<std::string>& animal_meshes() {
  static const std::vector<std::string> files = {
      "meshes/cgal/armadillo.off",       "meshes/cgal/bear.off",           "meshes/cgal/bull.off",
      "meshes/cgal/camel.off",           "meshes/cgal/cow.off",            "meshes/cgal/dino.off",
      "meshes/cgal/diplodocus.off",      "meshes/cgal/elephant.off",       "meshes/cgal/elk.off",
      "meshes/cgal/man.off",             "meshes/cgal/triceratops.off",    "meshes/common3d/horse.ply",
      "meshes/common3d/spot.obj",        "meshes/hsis_rigged/wolf_clean.obj", "meshes/hsis_rigged/cow_clean.obj",
      "meshes/hsis_rigged/cheburashka.obj", "meshes/libigl/elephant.obj", "meshes/libigl/camel_b.obj",
      "meshes/libigl/horse_quad.obj",    "meshes/libigl/armadillo.obj"};
  return files;
}

/// Path of a file under the repository's data/ folder.
inline std::string bundled_data(const std::string& relative) {
  return std::string(SKELSYM_DATA_DIR) + "/" + relative;
}

/// A fresh scratch folder for one test (removed and recreated).
inline std::string scratch_dir(const std::string& name) {
  const std::filesystem::path p = std::filesystem::path(SKELSYM_TEST_TMP_DIR) / name;
  std::filesystem::remove_all(p);
  std::filesystem::create_directories(p);
  return p.string();
}

/// Writes `bytes` to `dir/name` (binary) and returns the path: small broken files for tests.
inline std::string write_file(const std::string& dir, const std::string& name, const std::string& bytes) {
  const std::string path = dir + "/" + name;
  std::ofstream(path, std::ios::binary) << bytes;
  return path;
}

}  // namespace skelsym::test
