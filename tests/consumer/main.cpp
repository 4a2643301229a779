// Reads a mesh and extracts its skeleton through the installed headers and library only.
#include <cstdio>

#include "skelsym/core/version.h"
#include "skelsym/io/mesh_io.h"
#include "skelsym/skeleton/extract_skeleton.h"
#include "skelsym/skeleton/key_graph.h"

int main(int argc, char** argv) {
  if (argc != 2) return 2;
  const skelsym::SurfaceMesh mesh = skelsym::read_mesh(argv[1]);
  const auto result = skelsym::extract_skeleton(mesh);
  const auto kg = skelsym::key_graph(result.skeleton);
  std::printf("skelsym %s: %d nodes, %zu end nodes\n", skelsym::version(),
              result.skeleton.num_nodes(), kg.end_nodes.size());
  return kg.end_nodes.size() >= 2 ? 0 : 1;
}
