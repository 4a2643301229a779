#pragma once
/// \file
/// The skeleton file pair (docs/skeleton_format.md): an OBJ polyline that any mesh viewer opens,
/// plus a JSON document with everything else (radius, SDF, shape samples, normalization, key
/// nodes, branches, provenance). Also a reader for libigl's TGF rig skeletons.
///
/// Writing is deterministic (same graph and info → same bytes) and exact (doubles round-trip
/// bit for bit). Reading validates everything and throws instead of returning a broken graph.

#include <string>
#include <utility>
#include <vector>

#include "skelsym/skeleton/skeleton_graph.h"

namespace skelsym {

/// Provenance stored in the JSON's "source" object.
struct SkeletonFileInfo {
  std::string source_path;   ///< the shape the skeleton was extracted from ("" = unknown)
  int source_vertices = -1;  ///< number of samples of that shape, -1 = unknown; ids are below it
  std::string generator;     ///< program and version that wrote the file ("" = not recorded)
  /// Further text entries ("mcf.w_H" → "0.1", ...); keys must differ from "path", "vertices",
  /// "generator" and from each other. Read back sorted by key.
  std::vector<std::pair<std::string, std::string>> strings;
  /// Further numeric entries; same key rules (shared with `strings`). Finite values only.
  std::vector<std::pair<std::string, double>> numbers;
};

/// A skeleton file as read.
struct SkeletonFile {
  SkeletonGraph skeleton;
  SkeletonFileInfo info;
};

/// Writes the OBJ polyline and the JSON document, each atomically (a temporary file renamed
/// over the target), the JSON first.
/// \param obj_path  `v x y z` per node in id order, `l a b` per edge (1-based)
/// \param json_path the full description (format "skelsym-skeleton", version 1)
/// \throw InvalidInput if `g` is malformed (see `check_skeleton_graph`), a sample id is not
///        below `info.source_vertices`, or `info` has a reserved, repeated or non-finite entry.
/// \throw IoError if a file cannot be written (the target is then left unchanged).
void write_skeleton(const std::string& obj_path, const std::string& json_path,
                    const SkeletonGraph& g, const SkeletonFileInfo& info = {});

/// The JSON half of `write_skeleton` alone. Same preconditions and errors.
void write_skeleton_json(const std::string& json_path, const SkeletonGraph& g,
                         const SkeletonFileInfo& info = {});

/// The OBJ half of `write_skeleton` alone. Same preconditions and errors.
void write_skeleton_obj(const std::string& obj_path, const SkeletonGraph& g);

/// Reads a skeleton JSON document and its provenance.
/// \throw IoError if the file is missing or unreadable, is not JSON, is not a
///        "skelsym-skeleton" document of a version this library reads, or a field has the
///        wrong type; the message starts with the path.
/// \throw InvalidInput if the content is inconsistent: node ids not 0..N-1 in order, NaN or
///        infinite positions, edges to nonexistent nodes, self-loops, duplicate edges, sample
///        lists unsorted, shared between nodes or not below source.vertices, or stored
///        end nodes / junctions / branches / loop count that disagree with the edges.
SkeletonFile read_skeleton_file(const std::string& json_path);

/// `read_skeleton_file(json_path).skeleton`.
SkeletonGraph read_skeleton(const std::string& json_path);

/// Reads the JSON document and checks that the OBJ beside it describes the same polyline:
/// same node count, positions equal up to 1e-9 of the bounding-box diagonal (a viewer may
/// re-save with fewer digits), same edge set.
/// \throw IoError as `read_skeleton_file`, and for an unreadable or malformed OBJ.
/// \throw InvalidInput as `read_skeleton_file`, and when the two files disagree.
SkeletonGraph read_skeleton_pair(const std::string& obj_path, const std::string& json_path);

/// Reads a libigl TGF skeleton: joint lines `id x y z [ignored...]` up to a `#` line, then bone
/// lines `a b [ignored...]` up to the next `#`. Joints become nodes in file order (ids may be
/// any distinct integers), bones become edges. No samples, radius or sdf; `normalization` is
/// the unit-cube normalization of the joints themselves (identity if they have no extent).
/// \throw IoError if the file is missing or a line cannot be parsed.
/// \throw InvalidInput for repeated joint ids, bones to unknown joints, self-loops, repeated
///        bones or non-finite coordinates.
SkeletonGraph read_tgf(const std::string& path);

}  // namespace skelsym
