#include "evaluation/trajectory_plot.h"

#include "core/image_file.h"

#include <Eigen/Eigenvalues>
#include <opencv2/imgproc.hpp>

#include <cmath>
#include <stdexcept>

namespace maskfarm {

namespace {

// Orthonormal 2-D frame: the first two principal directions of `points` around their mean.
Eigen::Matrix<double, 2, 3> GroundPlane(const std::vector<Eigen::Vector3d>& points,
                                        Eigen::Vector3d& mean) {
  mean.setZero();
  for (const auto& p : points) mean += p;
  if (!points.empty()) mean /= static_cast<double>(points.size());
  Eigen::Matrix3d covariance = Eigen::Matrix3d::Zero();
  for (const auto& p : points) covariance += (p - mean) * (p - mean).transpose();
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> solver(covariance);
  Eigen::Matrix<double, 2, 3> plane;
  plane.row(0) = solver.eigenvectors().col(2).transpose();  // largest eigenvalue last
  plane.row(1) = solver.eigenvectors().col(1).transpose();
  return plane;
}

double NiceStep(double span) {
  const double raw = span / 6.0;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0}) {
    if (raw <= m * magnitude) return m * magnitude;
  }
  return 10.0 * magnitude;
}

std::string FormatLength(double metres) {
  char text[32];
  if (metres >= 1.0) std::snprintf(text, sizeof text, "%g m", metres);
  else std::snprintf(text, sizeof text, "%g cm", metres * 100.0);
  return text;
}

}  // namespace

void WriteTopViewPng(const std::string& path, const std::vector<PlotSeries>& series,
                     const std::string& title) {
  constexpr int kSize = 800, kMargin = 60;
  cv::Mat image(kSize, kSize, CV_8UC3, cv::Scalar(255, 255, 255));
  Eigen::Vector3d mean;
  const auto plane = GroundPlane(series.empty() ? std::vector<Eigen::Vector3d>{}
                                                : series.front().positions, mean);
  std::vector<std::vector<Eigen::Vector2d>> projected;
  Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
  for (const PlotSeries& s : series) {
    projected.emplace_back();
    for (const auto& p : s.positions) {
      const Eigen::Vector2d q = plane * (p - mean);
      projected.back().push_back(q);
      lo = lo.cwiseMin(q);
      hi = hi.cwiseMax(q);
    }
  }
  if (!(hi.x() >= lo.x())) lo = hi = Eigen::Vector2d::Zero();
  const double span = std::max({hi.x() - lo.x(), hi.y() - lo.y(), 1e-3});
  const double scale = (kSize - 2 * kMargin) / span;
  const Eigen::Vector2d centre = 0.5 * (lo + hi);
  auto pixel = [&](const Eigen::Vector2d& q) {
    return cv::Point(static_cast<int>(std::lround(kSize / 2 + (q.x() - centre.x()) * scale)),
                     static_cast<int>(std::lround(kSize / 2 - (q.y() - centre.y()) * scale)));
  };
  // Metric grid.
  const double step = NiceStep(span);
  const double half = 0.5 * kSize / scale;
  for (double g = std::floor((centre.x() - half) / step) * step; g <= centre.x() + half; g += step) {
    const int x = pixel({g, 0}).x;
    cv::line(image, {x, 0}, {x, kSize}, cv::Scalar(230, 230, 230), 1);
  }
  for (double g = std::floor((centre.y() - half) / step) * step; g <= centre.y() + half; g += step) {
    const int y = pixel({0, g}).y;
    cv::line(image, {0, y}, {kSize, y}, cv::Scalar(230, 230, 230), 1);
  }
  for (size_t i = 0; i < series.size(); ++i) {
    const cv::Scalar colour(series[i].bgr.x(), series[i].bgr.y(), series[i].bgr.z());
    std::vector<cv::Point> points;
    for (const auto& q : projected[i]) points.push_back(pixel(q));
    if (points.size() == 1) cv::circle(image, points[0], 3, colour, cv::FILLED, cv::LINE_AA);
    cv::polylines(image, points, false, colour, 2, cv::LINE_AA);
    if (!points.empty()) cv::circle(image, points.front(), 5, colour, 2, cv::LINE_AA);
    cv::putText(image, series[i].label + " (" + std::to_string(points.size()) + " poses)",
                {20, 50 + 22 * static_cast<int>(i)}, cv::FONT_HERSHEY_SIMPLEX, 0.55, colour, 1,
                cv::LINE_AA);
  }
  cv::putText(image, title, {20, 24}, cv::FONT_HERSHEY_SIMPLEX, 0.6, cv::Scalar(0, 0, 0), 1,
              cv::LINE_AA);
  cv::putText(image, "grid: " + FormatLength(step) + "  (top view, start = circle)",
              {20, kSize - 16}, cv::FONT_HERSHEY_SIMPLEX, 0.5, cv::Scalar(90, 90, 90), 1,
              cv::LINE_AA);
  bool written = false;
  try {
    written = WriteImageFile(path, image);
  } catch (const cv::Exception&) {
    written = false;
  }
  if (!written) throw std::runtime_error(path + ": cannot write PNG");
}

}  // namespace maskfarm
