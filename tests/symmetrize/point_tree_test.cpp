// The nearest-neighbour tree of the reflection stage and the pairing (private:
// src/detail/point_tree.h), and the deformation's ΔΔ (src/symmetrize/detail/sparse_square.h),
// against brute force and Eigen on real meshes.
#include <catch2/catch.hpp>

#include <cstring>
#include <random>

#include "../../src/detail/point_tree.h"
#include "../../src/symmetrize/detail/sparse_square.h"
#include "skelsym/io/mesh_io.h"
#include "skelsym/symmetrize/laplacian.h"
#include "support/data_paths.h"

using namespace skelsym;

namespace {

double brute_nearest(const MatX3d& P, const std::vector<int>& ids, const Vec3& q) {
  double best = std::numeric_limits<double>::infinity();
  for (const int i : ids) best = std::min(best, (P.row(i).transpose() - q).squaredNorm());
  return best;
}

// The k smallest squared distances from q to the rows ids of P, ascending.
std::vector<double> brute_knn(const MatX3d& P, const std::vector<int>& ids, const Vec3& q,
                              std::size_t k) {
  std::vector<double> d;
  for (const int i : ids) d.push_back((P.row(i).transpose() - q).squaredNorm());
  std::sort(d.begin(), d.end());
  d.resize(std::min(k, d.size()));
  return d;
}

}  // namespace

TEST_CASE("the point tree finds the nearest indexed vertex, as brute force does",
          "[symmetrize][point_tree]") {
  const SurfaceMesh mesh = read_mesh(skelsym::test::shared_data("meshes/cgal/camel.off"));
  const MatX3d& V = mesh.V;
  const double diagonal = (V.colwise().maxCoeff() - V.colwise().minCoeff()).norm();
  std::vector<int> all(static_cast<std::size_t>(V.rows())), subset;
  for (int i = 0; i < V.rows(); ++i) all[static_cast<std::size_t>(i)] = i;
  for (int i = 0; i < V.rows(); i += 3) subset.push_back(i);
  std::mt19937 rng(7);
  // Queries on the surface, near it (as mirror images land) and far from it.
  for (const double spread : {0.0, 0.002, 0.02, 0.5}) {
    std::normal_distribution<double> noise(0.0, spread * diagonal);
    for (const bool whole : {true, false}) {
      const std::vector<int>& ids = whole ? all : subset;
      const detail::PointTree tree(V, whole ? std::vector<int>{} : subset);
      REQUIRE(tree.size() == ids.size());
      int wrong = 0, wrong_knn = 0;
      for (int k = 0; k < 400; ++k) {
        const int v = static_cast<int>(rng() % static_cast<unsigned>(V.rows()));
        const Vec3 q = V.row(v).transpose() + Vec3(noise(rng), noise(rng), noise(rng));
        const int found = tree.nearest(q);
        REQUIRE(found >= 0);
        REQUIRE(std::find(ids.begin(), ids.end(), found) != ids.end());
        if ((V.row(found).transpose() - q).squaredNorm() != brute_nearest(V, ids, q)) ++wrong;
        std::vector<int> rows;
        std::vector<double> d2;
        const std::size_t want = 1 + static_cast<std::size_t>(rng() % 24);
        tree.knn(q, want, rows, d2);
        REQUIRE(rows.size() == want);
        bool same = d2 == brute_knn(V, ids, q, want);
        for (std::size_t j = 0; j < want; ++j)
          same = same && (V.row(rows[j]).transpose() - q).squaredNorm() == d2[j];
        if (!same) ++wrong_knn;
      }
      CHECK(wrong == 0);
      CHECK(wrong_knn == 0);
    }
  }
}

TEST_CASE("the point tree's bounded k nearest are the unbounded ones within the bound",
          "[symmetrize][point_tree]") {
  const SurfaceMesh mesh = read_mesh(skelsym::test::shared_data("meshes/cgal/camel.off"));
  const MatX3d& V = mesh.V;
  const double diagonal = (V.colwise().maxCoeff() - V.colwise().minCoeff()).norm();
  std::vector<int> sparse;  // sparse, as the reported map's left-overs are
  for (int i = 0; i < V.rows(); i += 7) sparse.push_back(i);
  std::mt19937 rng(11);
  std::normal_distribution<double> noise(0.0, 0.002 * diagonal);
  for (const bool whole : {true, false}) {
    const std::vector<int>& ids = whole ? std::vector<int>{} : sparse;
    const detail::PointTree tree(V, ids);
    int wrong = 0, bounded = 0, at_bound = 0;
    for (int n = 0; n < 300; ++n) {
      const int v = static_cast<int>(rng() % static_cast<unsigned>(V.rows()));
      const Vec3 q = V.row(v).transpose() + Vec3(noise(rng), noise(rng), noise(rng));
      const std::size_t k = std::size_t{16} << (rng() % 5);  // 16 .. 256, as the wide rounds
      std::vector<int> rows, brows;
      std::vector<double> d2, bd2;
      tree.knn(q, k, rows, d2);
      REQUIRE(!d2.empty());
      // Bounds inside the answers, exactly at one of them (it counts), and beyond them all.
      const std::size_t j = rng() % d2.size();
      const double bound = n % 3 == 0 ? d2[j] : n % 3 == 1 ? 0.5 * d2[j] : 4.0 * d2.back();
      tree.knn_within(q, k, bound, brows, bd2);
      std::size_t expect = 0;
      while (expect < d2.size() && d2[expect] <= bound) ++expect;
      rows.resize(expect), d2.resize(expect);
      if (brows != rows || bd2 != d2) ++wrong;
      bounded += expect < k;
      at_bound += n % 3 == 0;
    }
    CHECK(wrong == 0);
    CHECK(bounded > 100);  // the bound did cut most answers short
    CHECK(at_bound == 100);
  }
  std::vector<int> rows;
  std::vector<double> d2;
  const detail::PointTree tree(V);
  tree.knn_within(V.row(0).transpose() + Vec3(diagonal, 0, 0), 8, 1e-6 * diagonal, rows, d2);
  CHECK(rows.empty());  // nothing within the bound
  tree.knn_within(V.row(0).transpose(), 0, diagonal, rows, d2);
  CHECK(rows.empty());
}

TEST_CASE("the point tree's edge cases: empty, one point, duplicates, a non-finite query",
          "[symmetrize][point_tree]") {
  MatX3d P(4, 3);
  P << 0, 0, 0, 1, 0, 0, 1, 0, 0, 0, 2, 0;
  const detail::PointTree none(P, std::vector<int>{});  // empty ids index every row
  CHECK(none.size() == 4);
  const MatX3d empty(0, 3);
  const detail::PointTree nothing(empty);
  CHECK(nothing.nearest(Vec3(0, 0, 0)) == -1);
  const detail::PointTree one(P, {3});
  CHECK(one.nearest(Vec3(5, 5, 5)) == 3);
  std::vector<int> rows;
  std::vector<double> d2;
  one.knn(Vec3(5, 5, 5), 4, rows, d2);  // more asked for than there are
  CHECK(rows == std::vector<int>{3});
  nothing.knn(Vec3(0, 0, 0), 2, rows, d2);
  CHECK(rows.empty());
  const detail::PointTree all(P);
  const int twin = all.nearest(Vec3(0.9, 0, 0));
  CHECK((twin == 1 || twin == 2));
  CHECK(all.nearest(Vec3(std::nan(""), 0, 0)) == -1);
}

TEST_CASE("the deformation's DD is Eigen's sparse product, bit for bit",
          "[symmetrize][laplacian]") {
  for (const char* file : {"meshes/cgal/camel.off", "meshes/cgal/homer.off"}) {
    const SurfaceMesh mesh = read_mesh(skelsym::test::shared_data(file));
    const Eigen::SparseMatrix<double> D = cotangent_laplacian(mesh.V, mesh.F);
    const Eigen::SparseMatrix<double> eigen = D * D;
    const Eigen::SparseMatrix<double> ours = detail::symmetric_square(D);
    REQUIRE(ours.nonZeros() == eigen.nonZeros());
    REQUIRE(ours.isCompressed());
    CHECK(std::memcmp(ours.outerIndexPtr(), eigen.outerIndexPtr(),
                      sizeof(int) * static_cast<std::size_t>(D.cols() + 1)) == 0);
    CHECK(std::memcmp(ours.innerIndexPtr(), eigen.innerIndexPtr(),
                      sizeof(int) * static_cast<std::size_t>(eigen.nonZeros())) == 0);
    CHECK(std::memcmp(ours.valuePtr(), eigen.valuePtr(),
                      sizeof(double) * static_cast<std::size_t>(eigen.nonZeros())) == 0);
  }
}
