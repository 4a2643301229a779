#include "skelsym/symmetrize/skeleton_symmetrization.h"

#include <algorithm>
#include <cmath>
#include <queue>

#include "skelsym/core/exceptions.h"
#include "skelsym/skeleton/skeleton_paths.h"

namespace skelsym {

SymmetrizedSkeleton symmetrize_skeleton(const SkeletonGraph& g, const SkeletonCorrespondence& c,
                                        const SkeletonEditOptions& opt,
                                        const std::vector<std::array<double, 2>>* stretch) {
  const int N = g.num_nodes();
  if (static_cast<int>(c.role.size()) != N) throw InvalidInput("symmetrize_skeleton: correspondence of another skeleton");
  if (stretch && stretch->size() != c.chains.size())
    throw InvalidInput("symmetrize_skeleton: one stretch pair per chain expected");
  SymmetrizedSkeleton out;
  out.skeleton = g;
  MatX3d& X = out.skeleton.positions;
  std::vector<char> placed(N, 0);
  for (int v = 0; v < N; ++v) placed[v] = c.role[v] == NodeRole::Centre;

  // Arc position of every backbone node, and the point at an arc position.
  std::vector<double> s(c.backbone.size(), 0.0);
  std::vector<int> pos(N, -1);
  for (std::size_t i = 0; i < c.backbone.size(); ++i) {
    pos[c.backbone[i]] = static_cast<int>(i);
    if (i > 0) s[i] = s[i - 1] + edge_length(g, c.backbone[i - 1], c.backbone[i]);
  }
  auto point_on_backbone = [&](double t) -> Vec3 {
    std::size_t i = 0;
    while (i + 2 < s.size() && s[i + 1] < t) ++i;
    if (s.size() < 2) return g.positions.row(c.backbone[0]).transpose();
    const double len = s[i + 1] - s[i];
    const double f = len > 0 ? std::clamp((t - s[i]) / len, 0.0, 1.0) : 0.0;
    return (1 - f) * g.positions.row(c.backbone[i]).transpose() + f * g.positions.row(c.backbone[i + 1]).transpose();
  };

  out.stretch_a.assign(c.chains.size(), 1.0);
  out.stretch_b.assign(c.chains.size(), 1.0);
  for (std::size_t k = 0; k < c.chains.size(); ++k) {
    const MatchedChain& ch = c.chains[k];
    Vec3 base_a = X.row(ch.a[0]).transpose(), base_b = X.row(ch.b[0]).transpose();
    if (ch.parent < 0 && opt.move_joins && ch.a[0] != ch.b[0] && pos[ch.a[0]] >= 0 && pos[ch.b[0]] >= 0) {
      const double sa = s[pos[ch.a[0]]], sb = s[pos[ch.b[0]]];
      const double mid = 0.5 * (sa + sb);
      base_a = base_b = point_on_backbone(mid);
      out.edits.push_back({"move_join", ch.pair, static_cast<int>(k), sa, sb, mid});
    }
    // Where the stretch starts on each side: the chain's inner end, or for a chain leaving the
    // backbone its first node outside the body.
    auto free_start = [&](const std::vector<int>& chain) {
      if (!opt.stretch_outside_body || ch.parent >= 0 || g.radius.size() != N || chain.size() < 4)
        return std::size_t{0};
      std::vector<double> outer;
      for (std::size_t i = chain.size() / 2; i < chain.size(); ++i) outer.push_back(g.radius[chain[i]]);
      std::nth_element(outer.begin(), outer.begin() + static_cast<long>(outer.size() / 2), outer.end());
      const double limit = opt.body_radius_factor * outer[outer.size() / 2];
      std::size_t i = chain.size() - 2;
      while (i > 0 && g.radius[chain[i]] <= limit) --i;
      return i;
    };
    std::size_t ia = free_start(ch.a), ib = free_start(ch.b);
    auto outside = [&](const std::vector<int>& chain, double whole, std::size_t start) {
      return whole - path_length(g, std::vector<int>(chain.begin(), chain.begin() + static_cast<long>(start) + 1));
    };
    double la = outside(ch.a, ch.length_a, ia), lb = outside(ch.b, ch.length_b, ib);
    if ((ia > 0 || ib > 0) && la > 0 && lb > 0 && ch.length_a > 0 && ch.length_b > 0 &&
        std::abs(std::log((la / lb) / (ch.length_a / ch.length_b))) > std::log1p(opt.body_exit_tolerance)) {
      ia = ib = 0;  // inconsistent body exits: stretch the whole chains
      la = ch.length_a, lb = ch.length_b;
    }
    out.stretch_start.push_back({static_cast<int>(ia), static_cast<int>(ib)});
    double ka = 1.0, kb = 1.0;
    if (opt.equalize_lengths && la > 0 && lb > 0 && std::abs(la - lb) > opt.length_tolerance * 0.5 * (la + lb)) {
      const double target = 0.5 * (la + lb);
      ka = target / la;
      kb = target / lb;
    }
    if (stretch) ka = (*stretch)[k][0], kb = (*stretch)[k][1];
    // Recorded when it is made (the given factors may leave a pair alone).
    if (ka != 1.0 || kb != 1.0)
      out.edits.push_back(
          {"stretch", ch.pair, static_cast<int>(k), la, lb, 0.5 * (ka * la + kb * lb)});
    out.stretch_a[k] = ka, out.stretch_b[k] = kb;
    // Translation up to the stretch start (the parent chain or the join edit has moved the inner
    // end), uniform stretch about it beyond.
    auto place = [&](const std::vector<int>& chain, std::size_t start, const Vec3& base, double kk) {
      const Vec3 c0 = g.positions.row(chain[0]).transpose();
      const Vec3 cs = g.positions.row(chain[start]).transpose();
      const Vec3 moved_start = base + (cs - c0);
      for (std::size_t i = 1; i < chain.size(); ++i) {
        const Vec3 p = g.positions.row(chain[i]).transpose();
        X.row(chain[i]) = (i <= start ? Vec3(base + (p - c0)) : Vec3(moved_start + kk * (p - cs))).transpose();
        placed[chain[i]] = 1;
      }
    };
    place(ch.a, ia, base_a, ka);
    place(ch.b, ib, base_b, kb);
  }

  // Unused segments translate with the placed node they hang from (breadth-first outwards).
  const auto adj = adjacency_lists(g);
  std::queue<int> q;
  for (int v = 0; v < N; ++v)
    if (placed[v]) q.push(v);
  while (!q.empty()) {
    const int v = q.front();
    q.pop();
    for (const int w : adj[v]) {
      if (placed[w]) continue;
      X.row(w) = X.row(v) + (g.positions.row(w) - g.positions.row(v));
      placed[w] = 1;
      q.push(w);
    }
  }
  return out;
}

}  // namespace skelsym
