#pragma once
// Where tests find their data: compile definitions set by tests/CMakeLists.txt, never the
// working directory.

#include <filesystem>
#include <fstream>
#include <string>

namespace skelsym::test {

/// Path of a file under ../shared/data (the public meshes, silhouettes and clouds).
inline std::string shared_data(const std::string& relative) {
  return std::string(SKELSYM_SHARED_DATA_DIR) + "/" + relative;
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
