// Atomic replacement: the target is either the old or the complete new file, never a mix, and
// no temporary file is left behind.

#include <catch2/catch.hpp>

#include <sys/stat.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <ostream>
#include <stdexcept>
#include <string>

#include "skelsym/core/exceptions.h"
#include "skelsym/io/atomic_file.h"
#include "skelsym/io/mesh_io.h"
#include "support/data_paths.h"

using skelsym::ensure_not_same_file;
using skelsym::write_file_atomically;
using skelsym::test::scratch_dir;
namespace fs = std::filesystem;

namespace {

std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

int count_entries(const std::string& dir) {
  int n = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++n;
  return n;
}

}  // namespace

TEST_CASE("write_file_atomically creates and replaces files", "[io]") {
  const std::string dir = scratch_dir("io_atomic_ok");
  const std::string path = dir + "/out.txt";
  write_file_atomically(path, [](std::ostream& os) { os << "first"; }, false);
  CHECK(file_bytes(path) == "first");
  ::chmod(path.c_str(), 0640);
  write_file_atomically(path, [](std::ostream& os) { os << "second\n"; }, true);
  CHECK(file_bytes(path) == "second\n");
  CHECK((fs::status(path).permissions() & fs::perms::all) ==
        (fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read));
  CHECK(count_entries(dir) == 1);

  // Through a symbolic link: the pointed-to file is replaced, the link stays a link.
  fs::create_symlink("out.txt", dir + "/link.txt");
  write_file_atomically(dir + "/link.txt", [](std::ostream& os) { os << "third"; }, true);
  CHECK(fs::is_symlink(dir + "/link.txt"));
  CHECK(file_bytes(path) == "third");
}

TEST_CASE("a failing writer leaves the old file intact and no temporary", "[io]") {
  const std::string dir = scratch_dir("io_atomic_fail");
  const std::string path = dir + "/keep.txt";
  write_file_atomically(path, [](std::ostream& os) { os << "old content"; }, true);

  SECTION("the writer throws a std::exception half-way") {
    CHECK_THROWS_AS(write_file_atomically(path, [](std::ostream& os) {
      os << "half of the new";
      throw std::runtime_error("disk on fire");
    }, true), skelsym::IoError);
  }
  SECTION("the writer throws a skelsym error: passed through unchanged") {
    CHECK_THROWS_AS(write_file_atomically(path, [](std::ostream& os) {
      os << "partial";
      throw skelsym::InvalidInput("bad mesh");
    }, true), skelsym::InvalidInput);
  }
  SECTION("the stream goes bad") {
    CHECK_THROWS_AS(write_file_atomically(path, [](std::ostream& os) {
      os << "partial";
      os.setstate(std::ios::badbit);
    }, true), skelsym::IoError);
  }
  CHECK(file_bytes(path) == "old content");
  CHECK(count_entries(dir) == 1);
}

TEST_CASE("write_file_atomically reports unwritable targets", "[io]") {
  const std::string dir = scratch_dir("io_atomic_unwritable");
  CHECK_THROWS_AS(write_file_atomically(dir + "/missing/dir/x.txt",
                                        [](std::ostream& os) { os << "x"; }, true),
                  skelsym::IoError);
  fs::create_directories(dir + "/sub");
  CHECK_THROWS_WITH(write_file_atomically(dir + "/sub", [](std::ostream& os) { os << "x"; }, true),
                    Catch::Contains("is a directory"));
  CHECK(count_entries(dir) == 1);
}

TEST_CASE("write_mesh keeps the old file when the mesh is invalid", "[io]") {
  const std::string dir = scratch_dir("io_atomic_mesh");
  const std::string path = dir + "/m.off";
  std::ofstream(path) << "previous";
  skelsym::SurfaceMesh bad;
  bad.V.resize(3, 3);
  bad.V.setZero();
  bad.F.resize(1, 3);
  bad.F << 0, 1, 5;
  CHECK_THROWS_AS(skelsym::write_mesh(path, bad), skelsym::InvalidInput);
  CHECK(file_bytes(path) == "previous");
  CHECK(count_entries(dir) == 1);
}

TEST_CASE("ensure_not_same_file refuses to overwrite the input", "[io]") {
  const std::string dir = scratch_dir("io_same_file");
  const std::string in = dir + "/in.off";
  std::ofstream(in) << "x";
  CHECK_THROWS_WITH(ensure_not_same_file(in, in),
                    "refusing to overwrite input file " + in + " (choose another output)");
  CHECK_THROWS_AS(ensure_not_same_file(dir + "/./in.off", in), skelsym::InvalidInput);
  fs::create_symlink("in.off", dir + "/alias.off");
  CHECK_THROWS_AS(ensure_not_same_file(dir + "/alias.off", in), skelsym::InvalidInput);
  fs::create_hard_link(in, dir + "/hard.off");
  CHECK_THROWS_AS(ensure_not_same_file(dir + "/hard.off", in), skelsym::InvalidInput);
  CHECK_NOTHROW(ensure_not_same_file(dir + "/out.off", in));
  std::ofstream(dir + "/other.off") << "y";
  CHECK_NOTHROW(ensure_not_same_file(dir + "/other.off", in));
}
