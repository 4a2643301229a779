#pragma once
/// \file
/// The backbone report: a JSON document with the backbone, the matched end-node pairs and the
/// end nodes matched to themselves, in the input's coordinates (schema: docs/backbone_report.md).

#include <string>
#include <utility>
#include <vector>

#include "skelsym/backbone/backbone.h"

namespace skelsym {

/// Provenance and extra figures written with the report.
struct BackboneReportInfo {
  std::string mesh_path;       ///< the shape ("" = unknown)
  std::string skeleton_path;   ///< the skeleton file read, "" if extracted in the same run
  std::string generator;       ///< program and version
  std::uint64_t seed = 0;
  std::vector<std::pair<std::string, double>> seconds;  ///< extra stage timings (e.g. "skeleton")
};

/// Writes `result` as JSON, atomically. Doubles are written exactly; keys in fixed order.
/// \throw IoError if the file cannot be written.
void write_backbone_report(const std::string& path, const BackboneResult& result,
                           const BackboneOptions& options, const BackboneReportInfo& info = {});

/// What a report says, read back: the backbone as node ids and points, and the pairs.
struct BackboneReport {
  std::vector<int> backbone_nodes;
  std::vector<Vec3> backbone_points;
  std::vector<EndNodePair> pairs;
  std::vector<std::array<Vec3, 2>> pair_points;
  std::vector<int> self_nodes;
  double score = 0.0;
  bool confident = true;
  std::vector<std::string> warnings;  ///< the detection's (empty when the report has none)
};

/// \throw IoError for a missing or malformed file; InvalidInput for inconsistent content.
BackboneReport read_backbone_report(const std::string& path);

/// The skeleton as OBJ with the backbone and the pair links as separate groups
/// (`g skeleton`, `g backbone`, `g pairs`), for MeshLab/Blender.
void write_backbone_obj(const std::string& path, const BackboneResult& result);

}  // namespace skelsym
