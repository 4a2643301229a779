#pragma once
/// \file
/// The symmetrization report: backbone, pairs with branch lengths and tip SDF before and
/// after, the skeleton edits, timings, and the dense symmetric vertex map of the output
/// (schema: docs/symmetrize_report.md).

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

#include "skelsym/symmetrize/copy_symmetrize.h"
#include "skelsym/symmetrize/extrinsic.h"
#include "skelsym/symmetrize/symmetrize.h"

namespace skelsym {

/// Provenance and extra figures written with the report.
struct SymmetrizeReportInfo {
  std::string input_path, output_path, skeleton_path, backbone_path;
  std::string generator;
  std::uint64_t seed = 0;
  std::string mode = "average";
  std::vector<std::pair<std::string, double>> seconds;  ///< extra stage timings
  /// Warnings of the stages run before (the backbone detection's), listed before the
  /// symmetrization's own in the report's `warnings`.
  std::vector<std::string> warnings;
};

/// Writes the report as JSON, atomically; with `extrinsic`, also its `"extrinsic"` section
/// (the output is then that result's mesh; the symmetric map is unchanged).
/// \throw IoError if the file cannot be written.
void write_symmetrize_report(const std::string& path, const SymmetrizeResult& result, const SkeletonGraph& skeleton,
                             const SymmetrizeOptions& options, const SymmetrizeReportInfo& info,
                             const ExtrinsicResult* extrinsic = nullptr);

/// Writes the report of copy mode (same schema; `mode` "copy", with `copied` and
/// `vertex_map_old_to_new`), atomically.
/// \param input_vertices #V of the input mesh
/// \throw IoError if the file cannot be written.
void write_copy_report(const std::string& path, const CopyResult& result, int input_vertices,
                       const SkeletonGraph& skeleton, const CopyOptions& options, const SymmetrizeReportInfo& info);

}  // namespace skelsym
