#include "mpcde/neighbour_prediction/neighbour_predictor.hpp"

#include <gtest/gtest.h>

#include <cmath>

using namespace mpcde::neighbour_prediction;
using mpcde::track_list_t;
using mpcde::track_t;

namespace {

track_t track(int32_t id, int8_t status, Eigen::Vector3d p, Eigen::Vector3d v) {
  track_t t{};
  t.id = id;
  t.status = status;
  for (int a = 0; a < 3; ++a) {
    t.position[a] = p[a];
    t.velocity[a] = v[a];
  }
  // A full covariance with position-velocity correlation, row-major.
  Eigen::Matrix<double, 6, 6> l = Eigen::Matrix<double, 6, 6>::Identity();
  l(3, 0) = 0.5;
  l(4, 2) = -0.3;
  const Eigen::Matrix<double, 6, 6> c = 0.1 * l * l.transpose();
  for (int r = 0; r < 6; ++r) {
    for (int k = 0; k < 6; ++k) t.covariance[6 * r + k] = c(r, k);
  }
  t.last_seen_utime = 900000;
  t.hits = 10;
  return t;
}

track_list_t list_of(std::vector<track_t> tracks) {
  track_list_t list{};
  list.utime = 1000000;
  list.num_tracks = int32_t(tracks.size());
  list.tracks = std::move(tracks);
  return list;
}

}  // namespace

TEST(NeighbourPredictor, PredictsConfirmedTracksAlongTheirVelocityWithinTheHorizon) {
  const NeighbourPredictor predictor(
      list_of({track(1, track_t::STATUS_ACTIVE, {1, 2, 3}, {1, -1, 0.5}),
               track(2, track_t::STATUS_TENTATIVE, {0, 0, 0}, {0, 0, 0}),
               track(3, track_t::STATUS_UNSEEN, {-1, 0, 1}, {0, 2, 0})}));
  ASSERT_EQ(predictor.neighbours().size(), 2u);  // the tentative one may be clutter
  EXPECT_EQ(predictor.neighbours()[0].id, 1);
  EXPECT_FALSE(predictor.neighbours()[0].unseen);
  EXPECT_EQ(predictor.neighbours()[1].id, 3);
  EXPECT_TRUE(predictor.neighbours()[1].unseen);
  EXPECT_EQ(predictor.utime(), 1000000);

  EXPECT_TRUE(predictor.position_at(0, 1000000).isApprox(Eigen::Vector3d(1, 2, 3)));
  EXPECT_TRUE(predictor.position_at(0, 1500000).isApprox(Eigen::Vector3d(1.5, 1.5, 3.25)));
  // Held at the 1.2 s cap beyond it, and at the list's time before it.
  EXPECT_TRUE(predictor.position_at(1, 2200000).isApprox(Eigen::Vector3d(-1, 2.4, 1)));
  EXPECT_TRUE(predictor.position_at(1, 9000000).isApprox(Eigen::Vector3d(-1, 2.4, 1)));
  EXPECT_TRUE(predictor.position_at(1, 0).isApprox(Eigen::Vector3d(-1, 0, 1)));
  EXPECT_THROW(predictor.position_at(2, 0), std::out_of_range);
}

TEST(NeighbourPredictor, PredictionCovarianceIsThePropagatedPositionBlock) {
  const track_list_t list = list_of({track(4, track_t::STATUS_ACTIVE, {0, 0, 1}, {1, 0, 0})});
  const NeighbourPredictor predictor(list, 0.5);
  for (double h : {0.0, 0.3, 0.5, 2.0}) {
    const double clamped = std::min(h, 0.5);
    Eigen::Matrix<double, 6, 6> f = Eigen::Matrix<double, 6, 6>::Identity();
    f.topRightCorner<3, 3>() = Eigen::Matrix3d::Identity() * clamped;
    const Eigen::Matrix3d want =
        (f * predictor.neighbours()[0].covariance * f.transpose()).topLeftCorner<3, 3>();
    const NeighbourPrediction got = predictor.predict(0, list.utime + int64_t(h * 1e6));
    EXPECT_LT((got.position_covariance - want).norm(), 1e-12);
    EXPECT_TRUE(got.position.isApprox(Eigen::Vector3d(clamped, 0, 1)));
  }
}

TEST(NeighbourPredictor, RefusesNonFiniteTracksAndHorizons) {
  track_list_t list = list_of({track(1, track_t::STATUS_ACTIVE, {0, 0, 1}, {1, 0, 0})});
  EXPECT_THROW(NeighbourPredictor(list, 0.0), std::invalid_argument);
  list.tracks[0].velocity[1] = std::nan("");
  EXPECT_THROW(NeighbourPredictor{list}, std::invalid_argument);
}
