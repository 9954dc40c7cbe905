#include "sweep_kernels.hpp"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace drivecal::workpiece::detail {

namespace {

// Shorter XY paths than this (cells) are plunges.
constexpr double kPlungeLengthCells = 1e-9;

struct PathFrame {
  Eigen::Vector2d u{1.0, 0.0};  // unit direction of the XY path
  double length_cells = 0.0;
};

PathFrame path_frame(const LinearMove& move) {
  PathFrame f;
  const Eigen::Vector2d d = move.b_cells - move.a_cells;
  f.length_cells = d.norm();
  if (f.length_cells > kPlungeLengthCells) {
    f.u = d / f.length_cells;
  } else {
    f.length_cells = 0.0;
  }
  return f;
}

// s = (p − a)·u (along), c = (p − a)·u⊥ (across), u⊥ = (−u_y, u_x).
void along_across(const KernelScratch& k, const LinearMove& move, const PathFrame& f, cv::Mat& s,
                  cv::Mat& c) {
  const Eigen::Vector2d& a = move.a_cells;
  const Eigen::Vector2d& u = f.u;
  cv::addWeighted(k.gx, u.x(), k.gy, u.y(), -(u.x() * a.x() + u.y() * a.y()), s);
  cv::addWeighted(k.gx, -u.y(), k.gy, u.x(), u.y() * a.x() - u.x() * a.y(), c);
}

}  // namespace

void flat_cylinder_envelope(KernelScratch& k, const LinearMove& move, double radius_cells,
                            double bottom_offset_m, cv::Mat& env) {
  const PathFrame f = path_frame(move);
  cv::Mat& s = k.f[0];
  cv::Mat& c2 = k.f[1];
  cv::Mat& w = k.f[2];
  cv::Mat& s_hi = k.f[3];
  cv::Mat& s_lo = k.f[4];
  cv::Mat& outside = k.m[0];
  cv::Mat& tmp = k.m[1];
  const double r2 = radius_cells * radius_cells;
  const double length = f.length_cells;

  along_across(k, move, f, s, c2);
  cv::multiply(c2, c2, c2);
  c2.convertTo(w, CV_32F, -1.0, r2);
  cv::threshold(w, w, 0.0, 0.0, cv::THRESH_TOZERO);  // max(·, 0)
  cv::sqrt(w, w);  // half chord of the cylinder's circle on the line through the cell
  cv::add(s, w, s_hi);
  cv::subtract(s, w, s_lo);
  cv::compare(c2, r2, outside, cv::CMP_GT);
  cv::compare(s_hi, 0.0, tmp, cv::CMP_LT);
  cv::bitwise_or(outside, tmp, outside);
  cv::compare(s_lo, length, tmp, cv::CMP_GT);
  cv::bitwise_or(outside, tmp, outside);

  const double dz = move.zb_m - move.za_m;
  const double base_m = move.za_m + bottom_offset_m;
  // (Scalar forms of OpenCV's min/max/setTo allocate a small buffer per call: threshold and
  // convertTo with alpha = 0 do the same without.)
  if (length == 0.0) {
    s.convertTo(env, CV_32F, 0.0, std::min(move.za_m, move.zb_m) + bottom_offset_m);
  } else if (dz < 0.0) {
    // Descending: the lowest tip over the covering interval is at its far end s + w (≤ L).
    cv::threshold(s_hi, s_hi, length, 0.0, cv::THRESH_TRUNC);  // min(·, L)
    s_hi.convertTo(env, CV_32F, dz / length, base_m);
  } else if (dz > 0.0) {
    // Ascending: the lowest tip is at the near end s − w (≥ 0).
    cv::threshold(s_lo, s_lo, 0.0, 0.0, cv::THRESH_TOZERO);
    s_lo.convertTo(env, CV_32F, dz / length, base_m);
  } else {
    s.convertTo(env, CV_32F, 0.0, base_m);
  }
  k.far.copyTo(env, outside);
}

void capsule_mask(KernelScratch& k, const LinearMove& move, double radius_cells, cv::Mat& inside) {
  const PathFrame f = path_frame(move);
  cv::Mat& s = k.f[0];
  cv::Mat& c = k.f[1];
  cv::Mat& t = k.f[2];
  along_across(k, move, f, s, c);
  // d² = (s − clamp(s, 0, L))² + c² <= R².
  cv::threshold(s, t, 0.0, 0.0, cv::THRESH_TOZERO);
  cv::threshold(t, t, f.length_cells, 0.0, cv::THRESH_TRUNC);
  cv::subtract(s, t, t);
  cv::multiply(t, t, t);
  cv::multiply(c, c, c);
  cv::add(t, c, t);
  cv::compare(t, radius_cells * radius_cells, inside, cv::CMP_LE);
}

void bull_nose_level_envelope(KernelScratch& k, const LinearMove& move, double radius_cells,
                              double corner_radius_cells, double resolution_m, cv::Mat& env) {
  const PathFrame f = path_frame(move);
  cv::Mat& s = k.f[0];
  cv::Mat& c = k.f[1];
  cv::Mat& t = k.f[2];
  cv::Mat& d = k.f[3];
  cv::Mat& outside = k.m[0];
  const double r2 = radius_cells * radius_cells;
  const double rc = corner_radius_cells;

  along_across(k, move, f, s, c);
  // Distance to the segment: d² = (s − clamp(s, 0, L))² + c².
  cv::threshold(s, t, 0.0, 0.0, cv::THRESH_TOZERO);
  cv::threshold(t, t, f.length_cells, 0.0, cv::THRESH_TRUNC);
  cv::subtract(s, t, t);
  cv::multiply(t, t, t);
  cv::multiply(c, c, c);
  cv::add(t, c, d);
  cv::compare(d, r2, outside, cv::CMP_GT);
  cv::sqrt(d, d);
  // Radial position on the corner, then its height H(d) = r_c − √(r_c² − t²).
  d.convertTo(t, CV_32F, 1.0, -(radius_cells - rc));
  cv::threshold(t, t, 0.0, 0.0, cv::THRESH_TOZERO);
  cv::multiply(t, t, t);
  t.convertTo(t, CV_32F, -1.0, rc * rc);
  cv::threshold(t, t, 0.0, 0.0, cv::THRESH_TOZERO);
  cv::sqrt(t, t);
  t.convertTo(env, CV_32F, -resolution_m, move.za_m + rc * resolution_m);
  k.far.copyTo(env, outside);
}

}  // namespace drivecal::workpiece::detail
