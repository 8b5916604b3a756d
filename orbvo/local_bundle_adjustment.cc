#include "orbvo/local_bundle_adjustment.h"

#include <Eigen/Cholesky>

#include <algorithm>
#include <cmath>
#include <optional>
#include <unordered_map>
#include <utility>
#include <vector>

namespace maskfarm {

namespace {

constexpr double kChi2Stereo = 7.815, kChi2Mono = 5.991;

// One observation of the problem: which local pose it constrains (-1: a fixed keyframe's), which
// point, and what was measured.
struct Edge {
  int pose = -1;
  const Eigen::Isometry3d* fixed_pose = nullptr;
  int point = 0;
  Keyframe* keyframe = nullptr;
  size_t observation = 0;  // index into keyframe->observations
  // The observation's measurement (u, v, right u; -1: none), its level's information and gate,
  // copied here so the loops over the edges read them without following the keyframe.
  Eigen::Vector3d measured = Eigen::Vector3d::Zero();
  bool stereo = false;
  double information = 1, gate = kChi2Mono;
  bool inlier = true;
  double chi2 = 0;
  // At the current estimates, from Evaluate: the point in the camera and the residual, which the
  // next step linearises at.
  Eigen::Vector3d camera_point = Eigen::Vector3d::Zero(), residual = Eigen::Vector3d::Zero();
};

struct Problem {
  std::vector<Keyframe*> local;
  std::vector<Eigen::Isometry3d> poses;  // the local keyframes' world_to_camera, as optimised
  std::vector<MapPoint*> points;
  std::vector<Eigen::Vector3d> positions;
  std::vector<Edge> edges;         // sorted by point
  std::vector<size_t> first_edge;  // point i's edges: [first_edge[i], first_edge[i + 1])
};

// The normal equations' blocks, kept from step to step (allocated once per adjustment).
struct Workspace {
  Eigen::MatrixXd hcc, schur;
  Eigen::VectorXd bc, g;
  std::vector<Eigen::Matrix3d> hpp, hpp_inverse;
  std::vector<Eigen::Vector3d> bp;
  std::vector<Eigen::Matrix<double, 6, 3>> hcp;  // per edge
  std::vector<uint8_t> used;                     // per edge: a local pose's inlier
};

const Eigen::Isometry3d& PoseOf(const Problem& problem, const Edge& e) {
  return e.pose >= 0 ? problem.poses[static_cast<size_t>(e.pose)] : *e.fixed_pose;
}

// The edge's point in the camera and its residual, predicted minus measured (u, v and, with depth,
// ORB-SLAM2's right-camera u); false when the point is behind the camera.
bool Residual(const CameraModel& camera, const Eigen::Isometry3d& pose,
              const Eigen::Vector3d& world, Edge& e) {
  e.camera_point = pose * world;
  if (e.camera_point.z() <= 0) return false;
  const Eigen::Vector2d uv = camera.pinhole.Project(e.camera_point);
  e.residual.x() = uv.x() - e.measured.x();
  e.residual.y() = uv.y() - e.measured.y();
  e.residual.z() = e.stereo ? uv.x() - camera.bf / e.camera_point.z() - e.measured.z() : 0.0;
  return true;
}

// d residual / d camera point, for a point p in the camera.
Eigen::Matrix3d ProjectionJacobian(const CameraModel& camera, const Eigen::Vector3d& p) {
  const double fx = camera.pinhole.fx, fy = camera.pinhole.fy;
  const double iz = 1.0 / p.z(), iz2 = iz * iz;
  Eigen::Matrix3d projection;
  projection << fx * iz, 0, -fx * p.x() * iz2, 0, fy * iz, -fy * p.y() * iz2, fx * iz, 0,
      -fx * p.x() * iz2 + camera.bf * iz2;
  return projection;
}

// d residual / d (rotation, translation) of a left perturbation of the pose.
Eigen::Matrix<double, 3, 6> PoseJacobian(const Eigen::Matrix3d& projection,
                                         const Eigen::Vector3d& p) {
  Eigen::Matrix<double, 3, 6> motion;
  motion.leftCols<3>() << 0, p.z(), -p.y(), -p.z(), 0, p.x(), p.y(), -p.x(), 0;  // -[p]x
  motion.rightCols<3>().setIdentity();
  return projection * motion;
}

// Chi-square of every edge at the current estimates (inf behind the camera); the total over
// inliers, robust with the Huber kernel when `robust`.
double Evaluate(const CameraModel& camera, Problem& problem, bool robust) {
  double cost = 0;
  for (Edge& e : problem.edges) {
    if (!Residual(camera, PoseOf(problem, e), problem.positions[static_cast<size_t>(e.point)], e)) {
      e.chi2 = INFINITY;
    } else {
      const Eigen::Vector3d& r = e.residual;
      e.chi2 = (e.stereo ? r.squaredNorm() : r.head<2>().squaredNorm()) * e.information;
    }
    if (!e.inlier) continue;
    if (!std::isfinite(e.chi2)) {
      cost = INFINITY;  // an inlier behind the camera: a step that puts one there is refused
    } else if (robust && e.chi2 > e.gate) {
      cost += 2 * std::sqrt(e.gate * e.chi2) - e.gate;
    } else {
      cost += e.chi2;
    }
  }
  return cost;
}

// The damped normal equations at the current estimates, solved for the poses with the points
// eliminated (Schur complement) and then for the points. Returns false when singular.
bool Step(const CameraModel& camera, const Problem& problem, bool robust, double lambda,
          Workspace& w, Eigen::VectorXd& pose_step, std::vector<Eigen::Vector3d>& point_step,
          double& predicted_gain, double* max_diagonal = nullptr) {
  const int poses = static_cast<int>(problem.poses.size());
  const size_t points = problem.points.size();
  Eigen::MatrixXd& hcc = w.hcc;
  Eigen::VectorXd& bc = w.bc;
  std::vector<Eigen::Matrix3d>& hpp = w.hpp;
  std::vector<Eigen::Vector3d>& bp = w.bp;
  std::vector<Eigen::Matrix<double, 6, 3>>& hcp = w.hcp;
  hcc.setZero(6 * poses, 6 * poses);
  bc.setZero(6 * poses);
  hpp.assign(points, Eigen::Matrix3d::Zero());
  bp.assign(points, Eigen::Vector3d::Zero());
  hcp.resize(problem.edges.size());
  w.used.assign(problem.edges.size(), 0);
  for (size_t k = 0; k < problem.edges.size(); ++k) {
    const Edge& e = problem.edges[k];
    if (!e.inlier || !std::isfinite(e.chi2)) continue;
    const Eigen::Vector3d& r = e.residual;
    const Eigen::Matrix3d projection = ProjectionJacobian(camera, e.camera_point);
    Eigen::Matrix3d jp = projection * PoseOf(problem, e).linear();
    if (!e.stereo) jp.row(2).setZero();
    const double weight =
        e.information * (robust && e.chi2 > e.gate ? std::sqrt(e.gate / e.chi2) : 1.0);
    const auto i = static_cast<size_t>(e.point);
    const Eigen::Matrix3d weighted_jp = weight * jp.transpose();
    hpp[i] += weighted_jp * jp;
    bp[i] -= weighted_jp * r;
    if (e.pose < 0) continue;  // a fixed keyframe's pose has no Jacobian
    Eigen::Matrix<double, 3, 6> jc = PoseJacobian(projection, e.camera_point);
    if (!e.stereo) jc.row(2).setZero();
    const Eigen::Matrix<double, 6, 3> weighted_jc = weight * jc.transpose();
    hcc.block<6, 6>(6 * e.pose, 6 * e.pose).noalias() += weighted_jc * jc;
    bc.segment<6>(6 * e.pose).noalias() -= weighted_jc * r;
    hcp[k].noalias() = weighted_jc * jp;
    w.used[k] = 1;
  }
  if (max_diagonal) {
    *max_diagonal = poses > 0 ? hcc.diagonal().maxCoeff() : 0.0;
    for (const Eigen::Matrix3d& h : hpp)
      *max_diagonal = std::max(*max_diagonal, h.diagonal().maxCoeff());
    lambda = 1e-5 * *max_diagonal;
  }
  for (int d = 0; d < 6 * poses; ++d) hcc(d, d) += lambda;
  std::vector<Eigen::Matrix3d>& hpp_inverse = w.hpp_inverse;
  hpp_inverse.resize(points);
  Eigen::MatrixXd& schur = w.schur;
  Eigen::VectorXd& g = w.g;
  schur = hcc;
  g = bc;
  for (size_t i = 0; i < points; ++i) {
    const Eigen::Matrix3d damped = hpp[i] + lambda * Eigen::Matrix3d::Identity();
    hpp_inverse[i] = damped.inverse();
    for (size_t a = problem.first_edge[i]; a < problem.first_edge[i + 1]; ++a) {
      if (!w.used[a]) continue;
      const int ka = problem.edges[a].pose;
      Eigen::Matrix<double, 6, 3> left;
      left.noalias() = hcp[a] * hpp_inverse[i];
      g.segment<6>(6 * ka).noalias() -= left * bp[i];
      // The lower blocks only: the LDLT below reads the lower triangle alone.
      for (size_t b = problem.first_edge[i]; b < problem.first_edge[i + 1]; ++b) {
        const int kb = problem.edges[b].pose;
        if (w.used[b] && kb <= ka)
          schur.block<6, 6>(6 * ka, 6 * kb).noalias() -= left * hcp[b].transpose();
      }
    }
  }
  pose_step = poses > 0 ? Eigen::VectorXd(schur.ldlt().solve(g)) : Eigen::VectorXd();
  if (poses > 0 && !pose_step.allFinite()) return false;
  point_step.assign(points, Eigen::Vector3d::Zero());
  double gain = poses > 0 ? pose_step.dot(lambda * pose_step + bc) : 0.0;  // bc is never damped
  for (size_t i = 0; i < points; ++i) {
    Eigen::Vector3d rhs = bp[i];
    for (size_t a = problem.first_edge[i]; a < problem.first_edge[i + 1]; ++a) {
      if (w.used[a]) rhs -= hcp[a].transpose() * pose_step.segment<6>(6 * problem.edges[a].pose);
    }
    point_step[i] = hpp_inverse[i] * rhs;
    gain += point_step[i].dot(lambda * point_step[i] + bp[i]);
  }
  predicted_gain = gain;
  return std::all_of(point_step.begin(), point_step.end(),
                     [](const Eigen::Vector3d& s) { return s.allFinite(); });
}

void Apply(Problem& problem, const Eigen::VectorXd& pose_step,
           const std::vector<Eigen::Vector3d>& point_step) {
  for (size_t k = 0; k < problem.poses.size(); ++k) {
    const Eigen::Matrix<double, 6, 1> xi = pose_step.segment<6>(6 * static_cast<int>(k));
    Eigen::Isometry3d delta = Eigen::Isometry3d::Identity();
    const double angle = xi.head<3>().norm();
    if (angle > 0)
      delta.linear() = Eigen::AngleAxisd(angle, xi.head<3>() / angle).toRotationMatrix();
    delta.translation() = xi.tail<3>();
    problem.poses[k] = delta * problem.poses[k];
  }
  for (size_t i = 0; i < point_step.size(); ++i) problem.positions[i] += point_step[i];
}

// g2o's Levenberg-Marquardt: lambda from 1e-5 of the largest diagonal entry, a step kept only where
// the cost falls, lambda scaled by the gain ratio, up to 10 tries a step.
void Optimize(const CameraModel& camera, Problem& problem, int iterations, bool robust,
              Workspace& w) {
  double cost = Evaluate(camera, problem, robust);
  double lambda = 0, grow = 2;
  Eigen::VectorXd pose_step;
  std::vector<Eigen::Vector3d> point_step, positions;
  std::vector<Eigen::Isometry3d> poses;
  for (int it = 0; it < iterations; ++it) {
    bool accepted = false;
    for (int tries = 0; tries < 10 && !accepted; ++tries) {
      double gain = 0, max_diagonal = 0;
      const bool first = it == 0 && tries == 0;  // lambda from the system's largest diagonal entry
      const bool solved = Step(camera, problem, robust, lambda, w, pose_step, point_step, gain,
                               first ? &max_diagonal : nullptr);
      if (first) lambda = 1e-5 * max_diagonal;  // also when that first step is singular
      if (!solved) {
        lambda *= grow;
        grow *= 2;
        continue;
      }
      poses = problem.poses;
      positions = problem.positions;
      Apply(problem, pose_step, point_step);
      const double next = Evaluate(camera, problem, robust);
      if (next < cost && gain > 0) {
        const double rho = (cost - next) / gain;
        lambda *= std::max(1.0 / 3.0, 1.0 - std::pow(2 * rho - 1, 3));
        grow = 2;
        cost = next;
        accepted = true;
      } else {
        problem.poses = poses;
        problem.positions = positions;
        Evaluate(camera, problem, robust);
        lambda *= grow;
        grow *= 2;
      }
    }
    if (!accepted) break;
  }
}

// The problem of the newest `local_keyframes` keyframes: their poses, the points they observe,
// and every observation of those points by a keyframe of the map.
Problem BuildProblem(LocalMap& map, const CameraModel& camera,
                     const LocalBundleAdjustmentOptions& options, int& fixed_keyframes) {
  Problem problem;
  auto& keyframes = map.Keyframes();
  // A flat table of every map point's slot in the problem (-1: not in it), by keyframe position
  // and index; keyframes are in the order of their ids, so a maker is found by bisection.
  std::vector<size_t> offset(keyframes.size() + 1, 0);
  for (size_t k = 0; k < keyframes.size(); ++k)
    offset[k + 1] = offset[k] + keyframes[k].points.size();
  std::vector<int> point_slot(offset.back(), -1);
  // The observed point's keyframe position and index in the table; none for a point dropped with
  // its keyframe.
  auto locate = [&](const KeyframeObservation& o) -> std::optional<std::pair<size_t, size_t>> {
    const auto maker = std::lower_bound(keyframes.begin(), keyframes.end(), o.maker,
                                        [](const Keyframe& k, int id) { return k.id < id; });
    if (maker == keyframes.end() || maker->id != o.maker || o.index >= maker->points.size())
      return std::nullopt;
    const auto position = static_cast<size_t>(maker - keyframes.begin());
    return std::make_pair(position, offset[position] + o.index);
  };
  const size_t first_local = keyframes.size() > static_cast<size_t>(options.local_keyframes)
                                 ? keyframes.size() - static_cast<size_t>(options.local_keyframes)
                                 : 1;  // all but the oldest: it holds the gauge
  for (size_t k = first_local; k < keyframes.size(); ++k) {
    problem.local.push_back(&keyframes[k]);
    problem.poses.push_back(keyframes[k].world_to_camera);
    for (const KeyframeObservation& o : keyframes[k].observations) {
      const auto at = locate(o);
      if (!at || point_slot[at->second] >= 0) continue;
      point_slot[at->second] = static_cast<int>(problem.points.size());
      problem.points.push_back(&keyframes[at->first].points[o.index]);
      problem.positions.push_back(problem.points.back()->position);
    }
  }
  fixed_keyframes = 0;
  for (size_t k = 0; k < keyframes.size(); ++k) {
    const int pose = k >= first_local ? static_cast<int>(k - first_local) : -1;
    bool observes = false;
    for (size_t j = 0; j < keyframes[k].observations.size(); ++j) {
      const auto at = locate(keyframes[k].observations[j]);
      if (!at || point_slot[at->second] < 0) continue;
      Edge e;
      e.pose = pose;
      e.fixed_pose = &keyframes[k].world_to_camera;
      e.point = point_slot[at->second];
      e.keyframe = &keyframes[k];
      e.observation = j;
      const KeyframeObservation& o = keyframes[k].observations[j];
      e.measured = Eigen::Vector3d(o.pixel.x(), o.pixel.y(), o.right_u);
      e.stereo = o.right_u >= 0;
      e.information = camera.information[o.octave];
      e.gate = e.stereo ? kChi2Stereo : kChi2Mono;
      problem.edges.push_back(e);
      observes = true;
    }
    fixed_keyframes += observes && pose < 0;
  }
  // Grouped by point for the elimination: a counting sort, the edges of a point in keyframe order.
  problem.first_edge.assign(problem.points.size() + 1, 0);
  for (const Edge& e : problem.edges) ++problem.first_edge[static_cast<size_t>(e.point) + 1];
  for (size_t i = 0; i < problem.points.size(); ++i)
    problem.first_edge[i + 1] += problem.first_edge[i];
  std::vector<Edge> sorted(problem.edges.size());
  std::vector<size_t> next(problem.first_edge.begin(), problem.first_edge.end() - 1);
  for (const Edge& e : problem.edges) sorted[next[static_cast<size_t>(e.point)]++] = e;
  problem.edges = std::move(sorted);
  return problem;
}

}  // namespace

LocalBundleAdjustmentSummary LocalBundleAdjustment(LocalMap& map, const CameraModel& camera,
                                                   const LocalBundleAdjustmentOptions& options) {
  LocalBundleAdjustmentSummary summary;
  if (map.Keyframes().size() < 2) return summary;
  Problem problem = BuildProblem(map, camera, options, summary.fixed_keyframes);
  summary.keyframes = static_cast<int>(problem.local.size());
  summary.points = static_cast<int>(problem.points.size());
  summary.observations = static_cast<int>(problem.edges.size());
  if (problem.edges.empty()) return summary;
  Evaluate(camera, problem, true);
  for (Edge& e : problem.edges) e.inlier = std::isfinite(e.chi2);  // none behind the camera
  Workspace workspace;
  Optimize(camera, problem, options.first_iterations, true, workspace);
  for (Edge& e : problem.edges) {
    e.inlier = std::isfinite(e.chi2) && e.chi2 <= e.gate;
  }
  summary.initial_chi2 = Evaluate(camera, problem, false);
  Optimize(camera, problem, options.second_iterations, false, workspace);
  summary.final_chi2 = Evaluate(camera, problem, false);
  // Write back, and erase the observations still over the gate (ORB-SLAM2 erases them from the
  // keyframe and from the point; here the keyframes hold them).
  for (size_t k = 0; k < problem.local.size(); ++k)
    problem.local[k]->world_to_camera = problem.poses[k];
  for (size_t i = 0; i < problem.points.size(); ++i)
    problem.points[i]->position = problem.positions[i];
  std::unordered_map<Keyframe*, std::vector<uint8_t>> erase;
  for (const Edge& e : problem.edges) {
    if (std::isfinite(e.chi2) && e.chi2 <= e.gate) continue;
    auto& flags = erase[e.keyframe];
    flags.resize(e.keyframe->observations.size(), 0);
    flags[e.observation] = 1;
    ++summary.erased;
  }
  for (auto& [keyframe, flags] : erase) {
    std::vector<KeyframeObservation> kept;
    for (size_t j = 0; j < keyframe->observations.size(); ++j) {
      if (!flags[j]) kept.push_back(keyframe->observations[j]);
    }
    keyframe->observations = std::move(kept);
  }
  return summary;
}

}  // namespace maskfarm
