#include "skelsym/io/atomic_file.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <system_error>

#include "skelsym/core/exceptions.h"

namespace skelsym {
namespace {

namespace fs = std::filesystem;

std::string errno_text(int err) { return std::strerror(err); }

// Creates the temporary file exclusively (O_EXCL), so two writers in one folder -- threads or
// processes -- never share a temporary name.
fs::path reserve_temp_file(const fs::path& target) {
  static std::atomic<unsigned> counter{0};
  const fs::path dir = target.has_parent_path() ? target.parent_path() : fs::path(".");
  const std::string base = "." + target.filename().string() + "." + std::to_string(::getpid());
  for (int attempt = 0; attempt < 100; ++attempt) {
    const fs::path candidate = dir / (base + "." + std::to_string(counter++) + ".tmp");
    const int fd = ::open(candidate.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd >= 0) {
      ::close(fd);
      return candidate;
    }
    if (errno != EEXIST) {
      throw IoError(target.string() + ": cannot create a temporary file in '" + dir.string() +
                    "' (" + errno_text(errno) + ")");
    }
  }
  throw IoError(target.string() + ": cannot find a free temporary file name in '" +
                dir.string() + "'");
}

// The data must be on disk before the rename publishes it, or a crash could leave an empty
// file under the target name on some file systems.
bool sync_file(const fs::path& p) {
  const int fd = ::open(p.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return false;
  const bool ok = ::fsync(fd) == 0;
  ::close(fd);
  return ok;
}

void remove_quietly(const fs::path& p) {
  std::error_code ec;
  fs::remove(p, ec);
}

}  // namespace

void write_file_atomically(const std::string& path,
                           const std::function<void(std::ostream&)>& writer, bool binary) {
  if (path.empty()) throw IoError("cannot write a file with an empty name");
  fs::path target(path);
  std::error_code ec;
  // Replace the file a link points to, not the link itself.
  if (fs::is_symlink(target, ec)) {
    const fs::path resolved = fs::weakly_canonical(target, ec);
    if (!ec) target = resolved;
  }
  if (fs::is_directory(target, ec)) throw IoError(path + ": is a directory");

  const fs::path temp = reserve_temp_file(target);
  try {
    {
      std::ofstream out(temp, binary ? std::ios::out | std::ios::binary | std::ios::trunc
                                     : std::ios::out | std::ios::trunc);
      if (!out) throw IoError(path + ": cannot open temporary file " + temp.string());
      writer(out);
      out.flush();
      if (!out) throw IoError(path + ": write failed (disk full or I/O error)");
      out.close();
      if (out.fail()) throw IoError(path + ": write failed when closing the file");
    }
    if (!sync_file(temp)) throw IoError(path + ": cannot sync the written data to disk");
    const fs::file_status old = fs::status(target, ec);
    if (!ec && fs::exists(old)) fs::permissions(temp, old.permissions(), ec);
    fs::rename(temp, target, ec);
    if (ec) throw IoError(path + ": cannot replace the file (" + ec.message() + ")");
  } catch (const Error&) {
    remove_quietly(temp);
    throw;
  } catch (const std::exception& e) {
    remove_quietly(temp);
    throw IoError(path + ": " + e.what());
  } catch (...) {
    remove_quietly(temp);
    throw IoError(path + ": write aborted by an unknown exception");
  }
}

void ensure_not_same_file(const std::string& output, const std::string& input) {
  std::error_code ec;
  bool same = false;
  if (fs::exists(output, ec) && fs::exists(input, ec)) {
    same = fs::equivalent(output, input, ec) && !ec;
  } else {
    const fs::path a = fs::weakly_canonical(output, ec);
    const fs::path b = ec ? fs::path() : fs::weakly_canonical(input, ec);
    same = !ec && a == b;
  }
  if (same) {
    throw InvalidInput("refusing to overwrite input file " + input + " (choose another output)");
  }
}

}  // namespace skelsym
