#pragma once
// Shared plumbing of the skelsym command-line tools: exit codes, error mapping, progress on
// stderr, atomic JSON output. No algorithm lives here.

#include <functional>
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "skelsym/core/progress.h"
#include "skelsym/skeleton/extract_skeleton.h"
#include "skelsym/skeleton/prune.h"

namespace skelsym::tool {

/// Exit codes shared by every tool (documented in docs/tools.md).
enum ExitCode : int {
  kOk = 0,        ///< success
  kBadInput = 1,  ///< the input (file or content) was unusable, or an output could not be written
  kUsage = 2,     ///< wrong command line
  kInternal = 3,  ///< a bug or resource exhaustion; the message says what
};

/// Parses the command line into `app`, then runs `body`; maps every exception to an exit code
/// and a one-line message "<tool>: <reason>" on stderr. Never lets an exception escape.
int run(CLI::App& app, int argc, char** argv, const std::function<int()>& body);

/// A progress callback that prints "tool: stage NN%" lines on stderr (throttled), or nothing
/// when `quiet`.
ProgressCallback stderr_progress(const std::string& tool, bool quiet);

/// Writes `doc` to `path` atomically, pretty-printed, with a trailing newline.
void write_json(const std::string& path, const nlohmann::json& doc);

/// Adds the common --version flag.
void add_version_flag(CLI::App& app);

/// Adds --fork-reach and --fork-digits (collapse_end_forks) to a tool's skeleton options.
void add_fork_options(CLI::Option_group& group, ForkOptions& forks);

/// Adds --proxy-above-faces and --proxy-faces (the decimated proxy of extract_skeleton).
void add_proxy_options(CLI::Option_group& group, SkeletonExtractionOptions& options);

}  // namespace skelsym::tool
