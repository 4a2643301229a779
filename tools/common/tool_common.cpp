#include "tool_common.h"

#include <cstdio>
#include <iostream>
#include <new>

#include "skelsym/core/exceptions.h"
#include "skelsym/core/version.h"
#include "skelsym/io/atomic_file.h"

namespace skelsym::tool {

int run(CLI::App& app, int argc, char** argv, const std::function<int()>& body) {
  const std::string name = app.get_name();
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    std::cerr << name << ": " << e.what() << " (see --help)\n";
    return kUsage;
  }
  try {
    return body();
  } catch (const InvalidInput& e) {
    std::cerr << name << ": " << e.what() << "\n";
    return kBadInput;
  } catch (const IoError& e) {
    std::cerr << name << ": " << e.what() << "\n";
    return kBadInput;
  } catch (const SolverError& e) {
    std::cerr << name << ": solver failed: " << e.what() << "\n";
    return kBadInput;
  } catch (const std::bad_alloc&) {
    std::cerr << name << ": out of memory\n";
    return kInternal;
  } catch (const std::exception& e) {
    std::cerr << name << ": internal error: " << e.what() << "\n";
    return kInternal;
  } catch (...) {
    std::cerr << name << ": internal error (unknown exception)\n";
    return kInternal;
  }
}

ProgressCallback stderr_progress(const std::string& tool, bool quiet) {
  if (quiet) return {};
  // One line when a stage starts, then at most one per 10% for stages that report progress;
  // nothing at completion (the summary line follows).
  struct State {
    std::string stage;
    int last_decile = -1;
  };
  auto state = std::make_shared<State>();
  return [tool, state](std::string_view stage, double fraction) {
    if (stage != state->stage) {
      state->stage = std::string(stage);
      state->last_decile = 0;
      std::fprintf(stderr, "%s: %.*s...\n", tool.c_str(), static_cast<int>(stage.size()), stage.data());
      return;
    }
    const int decile = static_cast<int>(fraction * 10.0);
    if (fraction >= 1.0 || decile <= state->last_decile) return;
    state->last_decile = decile;
    std::fprintf(stderr, "%s: %.*s %d%%\n", tool.c_str(), static_cast<int>(stage.size()), stage.data(),
                 10 * decile);
  };
}

void write_json(const std::string& path, const nlohmann::json& doc) {
  write_file_atomically(path, [&](std::ostream& out) { out << doc.dump(2) << '\n'; }, false);
}

void add_version_flag(CLI::App& app) {
  app.set_version_flag("--version", std::string(app.get_name()) + " (skelsym) " + version());
}

void add_fork_options(CLI::Option_group& group, ForkOptions& forks) {
  group.add_option("--fork-reach", forks.max_reach_ratio,
                   "collapse an end fork whose branches stay within this many junction radii (0 = off)")
      ->capture_default_str();
  group.add_option("--fork-digits", forks.max_digit_ratio,
                   "collapse an end fork shorter than this fraction of its stem (0 = off)")
      ->capture_default_str();
}

void add_proxy_options(CLI::Option_group& group, SkeletonExtractionOptions& options) {
  group.add_option("--proxy-above-faces", options.proxy_above_faces,
                   "contract a decimated proxy when the mesh has more faces (0 = never)")
      ->capture_default_str();
  group.add_option("--proxy-faces", options.proxy.target_faces, "faces of the proxy")->capture_default_str();
}

}  // namespace skelsym::tool
