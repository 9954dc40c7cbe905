#include "drivecal/estimation/kinematics.hpp"

#include "drivecal/core/error.hpp"

namespace drivecal::estimation {

CartesianKinematics::CartesianKinematics(const std::array<double, 3>& signs) : signs_(signs) {
  for (std::size_t k = 0; k < signs.size(); ++k) {
    if (signs[k] != 1.0 && signs[k] != -1.0) {
      throw InputError("axis sign must be +1 or -1", "kinematics.signs[" + std::to_string(k) + "]");
    }
  }
}

std::string CartesianKinematics::describe() const {
  std::string s = "three-axis Cartesian (axis k gives component k; signs";
  for (double sign : signs_) s += sign > 0.0 ? " +1" : " -1";
  return s + ")";
}

}  // namespace drivecal::estimation
