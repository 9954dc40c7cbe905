#include "report_test_support.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <numbers>
#include <opencv2/imgcodecs.hpp>
#include <random>

namespace drivecal::report::test {
namespace {
constexpr double kTwoPi = 2.0 * std::numbers::pi;
}  // namespace

ScratchDirectory::ScratchDirectory(const std::string& name)
    : path_(std::filesystem::temp_directory_path() /
            ("drivecal_report_test_" + std::to_string(::getpid()) + "_" + name)) {
  std::filesystem::remove_all(path_);
  std::filesystem::create_directories(path_);
}

ScratchDirectory::~ScratchDirectory() {
  if (std::getenv("DRIVECAL_KEEP_TEST_FILES") != nullptr) return;  // to look at the plots
  std::error_code ec;
  std::filesystem::remove_all(path_, ec);
}

cv::Mat read_png(const std::filesystem::path& path) {
  return cv::imread(path.string(), cv::IMREAD_COLOR);
}

double ink_fraction(const cv::Mat& image) {
  int ink = 0;
  for (int r = 0; r < image.rows; ++r) {
    for (int c = 0; c < image.cols; ++c) {
      const cv::Vec3b& p = image.at<cv::Vec3b>(r, c);
      if (p[0] < 240 || p[1] < 240 || p[2] < 240) ++ink;
    }
  }
  return static_cast<double>(ink) / (static_cast<double>(image.rows) * image.cols);
}

cv::Mat colour_mask(const cv::Mat& image, Colour colour, int tolerance) {
  const Rgb c = rgb(colour);
  cv::Mat mask(image.rows, image.cols, CV_8U, cv::Scalar(0));
  for (int r = 0; r < image.rows; ++r) {
    for (int col = 0; col < image.cols; ++col) {
      const cv::Vec3b& p = image.at<cv::Vec3b>(r, col);  // BGR
      if (std::abs(p[2] - c.r) <= tolerance && std::abs(p[1] - c.g) <= tolerance &&
          std::abs(p[0] - c.b) <= tolerance) {
        mask.at<unsigned char>(r, col) = 255;
      }
    }
  }
  return mask;
}

int count(const cv::Mat& mask) { return cv::countNonZero(mask); }

cv::Rect bounds(const cv::Mat& mask) {
  int r0 = mask.rows, r1 = -1, c0 = mask.cols, c1 = -1;
  for (int r = 0; r < mask.rows; ++r) {
    for (int c = 0; c < mask.cols; ++c) {
      if (mask.at<unsigned char>(r, c) == 0) continue;
      r0 = std::min(r0, r);
      r1 = std::max(r1, r);
      c0 = std::min(c0, c);
      c1 = std::max(c1, c);
    }
  }
  if (r1 < 0) return {};
  return {c0, r0, c1 - c0 + 1, r1 - r0 + 1};
}

double mean_column(const cv::Mat& mask) {
  double sum = 0.0;
  int n = 0;
  for (int r = 0; r < mask.rows; ++r) {
    for (int c = 0; c < mask.cols; ++c) {
      if (mask.at<unsigned char>(r, c) != 0) {
        sum += c;
        ++n;
      }
    }
  }
  return n > 0 ? sum / n : NAN;
}

double mean_row(const cv::Mat& mask) {
  double sum = 0.0;
  int n = 0;
  for (int r = 0; r < mask.rows; ++r) {
    for (int c = 0; c < mask.cols; ++c) {
      if (mask.at<unsigned char>(r, c) != 0) {
        sum += r;
        ++n;
      }
    }
  }
  return n > 0 ? sum / n : NAN;
}

modal::ModalModel seed_like_model() {
  modal::ModalModel model;
  const double frequency_hz[] = {40.0, 64.0, 175.0};
  const double damping[] = {0.05, 0.06, 0.08};
  const double static_contribution[] = {1.5, -0.6, 0.1};
  for (int k = 0; k < 3; ++k) {
    modal::Mode m;
    m.frequency_hz = frequency_hz[k];
    m.damping_ratio = damping[k];
    const double w = kTwoPi * frequency_hz[k];
    m.residue = static_contribution[k] * w * w;
    model.modes.push_back(m);
  }
  return model;
}

frf::FrfResult synthetic_frf(const modal::ModalModel& model, double noise_psd) {
  constexpr std::size_t kAverages = 10;
  constexpr double kInputCorner_hz = 400.0;  // hammer roll-off: S_xx = 1/(1 + (f/f_c)⁴)
  frf::FrfResult result;
  frf::FrfData& d = result.frf;
  std::mt19937_64 rng(7);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (int line = 1; line <= 500; ++line) {
    const double f = line;
    const std::complex<double> g = model.evaluate(f);
    const double sxx = 1.0 / (1.0 + std::pow(f / kInputCorner_hz, 4));
    const double variance = noise_psd / (static_cast<double>(kAverages) * sxx);
    const std::complex<double> e =
        std::complex<double>(normal(rng), normal(rng)) * std::sqrt(variance / 2.0);
    const double coherence = std::norm(g) * sxx / (std::norm(g) * sxx + noise_psd);
    d.frequency_hz.push_back(f);
    d.h1.push_back(g + e);
    d.h2.push_back((g + e) / coherence);
    d.coherence.push_back(coherence);
  }
  d.averages = kAverages;
  d.output_noise_psd = noise_psd;
  d.sample_rate_hz = 10000.0;
  result.frequency_resolution_hz = 1.0;
  result.max_frequency_hz = 500.0;
  return result;
}

identify::SweepIdentification synthetic_sweep() {
  identify::SweepIdentification s;
  std::mt19937_64 rng(11);
  std::normal_distribution<double> normal(0.0, 1.0);
  // Static map per direction (eq. S1) with known parameters; plateaus at log-spaced speeds.
  const auto fill = [&](identify::DirectionFrictionFit& d, int direction, double tc, double ts) {
    const double vs = 0.05, sigma2 = 0.002;
    const auto map = [&](double v) {
      return (tc + (ts - tc) * std::exp(-(v / vs) * (v / vs))) * (v > 0 ? 1.0 : -1.0) + sigma2 * v;
    };
    d.direction = direction;
    d.identified = true;
    d.coulomb_Nm = {tc, 0.002};
    d.static_Nm = {ts, 0.004};
    d.stribeck_velocity_rad_s = {vs, 0.004};
    d.viscous_Nms_per_rad = {sigma2, 0.0001};
    for (int i = 0; i < 12; ++i) {
      const double v = direction * 0.01 * std::pow(10.0, 3.0 * i / 11.0);  // 0.01 … 10 rad/s
      identify::FrictionPoint p;
      p.velocity_rad_per_s = v;
      p.fitted_Nm = map(v);
      p.torque_std_Nm = 0.004;
      p.torque_Nm = p.fitted_Nm + 0.003 * normal(rng);
      p.residual_Nm = p.torque_Nm - p.fitted_Nm;
      d.points.push_back(p);
    }
    for (int i = 0; i < 100; ++i) {
      const double v = direction * 0.01 * std::pow(10.0, 3.0 * i / 99.0);
      d.curve.push_back({v, map(v)});
    }
    d.plateaus = 12;
  };
  fill(s.friction.positive, +1, 0.40, 0.55);
  fill(s.friction.negative, -1, 0.42, 0.58);

  // Inertia: four ramps of ±200 rad/s² with J_e = 0.004 kg·m², 1 ms samples, gaps between.
  identify::InertiaFit& j = s.inertia;
  j.identified = true;
  j.inertia_kgm2 = {0.004, 0.00002};
  j.ramps = 4;
  for (int ramp = 0; ramp < 4; ++ramp) {
    for (int k = 0; k < 100; ++k) {
      identify::InertiaSample x;
      x.t_s = ramp * 1.0 + 0.001 * k;
      x.acceleration_rad_per_s2 = (ramp % 2 == 0 ? 1.0 : -1.0) * 200.0 * std::sin(0.0314 * k);
      x.fitted_Nm = 0.004 * x.acceleration_rad_per_s2;
      x.torque_minus_friction_Nm = x.fitted_Nm + 0.01 * normal(rng);
      j.series.push_back(x);
    }
  }
  j.samples = static_cast<int>(j.series.size());
  j.rms_residual_Nm = 0.01;

  // Pre-sliding: strokes of ±20 µrad, friction rising as σ0·x saturating at 0.3 N·m.
  identify::PreslidingFit& p = s.presliding;
  p.identified = true;
  p.sigma0_Nm_per_rad = {2.0e4, 3.0e3};
  p.sigma1_Nms_per_rad = {5.0, 2.5};
  p.strokes = 4;
  for (int stroke = 0; stroke < 4; ++stroke) {
    const double sign = stroke % 2 == 0 ? 1.0 : -1.0;
    for (int k = 0; k < 200; ++k) {
      identify::PreslidingSample x;
      x.t_s = 10.0 + stroke * 2.0 + 0.0005 * k;
      x.angle_rad = sign * 20e-6 * k / 199.0;
      x.fitted_Nm = sign * 0.3 * (1.0 - std::exp(-2.0e4 * std::abs(x.angle_rad) / 0.3));
      x.measured_Nm = x.fitted_Nm + 0.005 * normal(rng);
      p.series.push_back(x);
    }
  }
  p.steps = static_cast<int>(p.series.size());
  p.rms_residual_Nm = 0.005;
  s.summary.axis = "X";
  s.summary.inertia_identified = s.summary.friction_identified = true;
  s.summary.presliding_identified = true;
  return s;
}

}  // namespace drivecal::report::test
