// JSON reading and writing of the machine profile (docs/profile-format.md).
#include "drivecal/profile/profile_io.hpp"

#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <limits>
#include <system_error>

#include "drivecal/core/error.hpp"
#include "drivecal/core/json_fields.hpp"

namespace drivecal::profile {
namespace {

using nlohmann::json;
using nlohmann::ordered_json;

// Ranges are checked by Profile::validate; here only type, presence and finiteness.
constexpr double kAnyFinite = std::numeric_limits<double>::max();

const std::vector<std::string> kFrictionKeys = {
    "coulomb_Nm",          "static_Nm",         "stribeck_velocity_rad_s",
    "viscous_Nms_per_rad", "sigma0_Nm_per_rad", "sigma1_Nms_per_rad"};

[[noreturn]] void fail(const JsonFields& object, const std::string& key, const std::string& what,
                       const std::string& hint = {}) {
  throw InputError(what, object.source() + ": field '" + object.field(key) + "'", hint);
}

double any_number(const JsonFields& object, const std::string& key) {
  return object.number(key, -kAnyFinite, kAnyFinite);
}

std::optional<double> optional_number(const JsonFields& object, const std::string& key) {
  if (!object.has(key)) return std::nullopt;
  return any_number(object, key);
}

physics::LuGreParameters read_friction(const JsonFields& object, const ReadOptions& options) {
  if (options.reject_unknown_fields) object.reject_unknown(kFrictionKeys);
  physics::LuGreParameters p;
  p.coulomb_Nm = any_number(object, "coulomb_Nm");
  p.static_Nm = any_number(object, "static_Nm");
  p.stribeck_velocity_rad_s = any_number(object, "stribeck_velocity_rad_s");
  p.viscous_Nms_per_rad = any_number(object, "viscous_Nms_per_rad");
  p.sigma0_Nm_per_rad = any_number(object, "sigma0_Nm_per_rad");
  p.sigma1_Nms_per_rad = any_number(object, "sigma1_Nms_per_rad");
  return p;
}

std::optional<physics::LuGreParameters> optional_friction(const JsonFields& axis,
                                                          const std::string& key,
                                                          const ReadOptions& options) {
  const auto object = axis.object_if(key);
  if (!object) return std::nullopt;
  return read_friction(*object, options);
}

// A row-major nested array. `rows` < 0: any row count ≥ 1 (A, whose row count sets the states);
// `cols` < 0: as many columns as rows (square).
Eigen::MatrixXd read_matrix(const JsonFields& object, const std::string& key, Eigen::Index rows,
                            Eigen::Index cols, const std::string& hint) {
  if (!object.has(key)) fail(object, key, "missing required field");
  const json& value = object.json().at(key);
  if (!value.is_array()) fail(object, key, "expected an array of rows (row-major nested arrays)");
  const auto found_rows = static_cast<Eigen::Index>(value.size());
  if (rows < 0) {
    if (found_rows < 1 || found_rows > kMaxCompensatorStates) {
      fail(object, key,
           "has " + std::to_string(found_rows) + " rows, expected 1 to " +
               std::to_string(kMaxCompensatorStates),
           hint);
    }
    rows = found_rows;
  } else if (found_rows != rows) {
    fail(object, key,
         "has " + std::to_string(found_rows) + " rows, expected " + std::to_string(rows), hint);
  }
  if (cols < 0) cols = rows;
  Eigen::MatrixXd m(rows, cols);
  for (Eigen::Index i = 0; i < rows; ++i) {
    const std::string row_key = key + "[" + std::to_string(i) + "]";
    const json& row = value[static_cast<std::size_t>(i)];
    if (!row.is_array()) fail(object, row_key, "expected an array of numbers (a matrix row)");
    if (static_cast<Eigen::Index>(row.size()) != cols) {
      fail(object, row_key,
           "row has " + std::to_string(row.size()) + " columns, expected " + std::to_string(cols),
           hint);
    }
    for (Eigen::Index j = 0; j < cols; ++j) {
      const json& element = row[static_cast<std::size_t>(j)];
      const std::string element_key = row_key + "[" + std::to_string(j) + "]";
      if (!element.is_number()) {
        fail(object, element_key, "expected a number, found " + std::string(element.type_name()));
      }
      m(i, j) = element.get<double>();
      if (!std::isfinite(m(i, j))) fail(object, element_key, "value is not finite");
    }
  }
  return m;
}

nlohmann::json read_provenance(const JsonFields& object) {
  if (!object.has("provenance")) return json::object();
  const json& value = object.json().at("provenance");
  if (!value.is_object()) fail(object, "provenance", "expected a JSON object");
  return value;
}

Compensator read_compensator(const JsonFields& object, const ReadOptions& options) {
  if (options.reject_unknown_fields) {
    object.reject_unknown(
        {"sample_time_s", "A", "B", "C", "D", "process_noise_Nm2", "measurement_noise_Nm2"});
  }
  Compensator c;
  c.sample_time_s = any_number(object, "sample_time_s");
  c.A = read_matrix(object, "A", -1, -1, "A is square, one row and column per state");
  const Eigen::Index n = c.A.rows();
  c.B = read_matrix(object, "B", n, 1, "B has one row per state (as A) and one column");
  c.C = read_matrix(object, "C", 1, n, "C has one row and one column per state (as A)");
  c.D = read_matrix(object, "D", 1, 1, "D is 1×1, written [[d]]");
  c.process_noise_Nm2 = optional_number(object, "process_noise_Nm2");
  c.measurement_noise_Nm2 = optional_number(object, "measurement_noise_Nm2");
  return c;
}

std::vector<Mode> read_modes(const std::vector<JsonFields>& objects, const ReadOptions& options) {
  std::vector<Mode> modes;
  for (const JsonFields& m : objects) {
    if (options.reject_unknown_fields) {
      m.reject_unknown({"frequency_hz", "damping_ratio", "residue", "residue_s"});
    }
    Mode mode;
    mode.frequency_hz = any_number(m, "frequency_hz");
    mode.damping_ratio = any_number(m, "damping_ratio");
    mode.residue = any_number(m, "residue");
    mode.residue_s = m.number_or("residue_s", 0.0, -kAnyFinite, kAnyFinite);
    modes.push_back(mode);
  }
  return modes;
}

AxisProfile read_axis(const JsonFields& object, const ReadOptions& options) {
  if (options.reject_unknown_fields) {
    object.reject_unknown({"torque_constant_Nm_per_A", "screw_lead_mm", "efficiency",
                           "inertia_kgm2", "inertia_std_kgm2", "friction", "friction_std",
                           "friction_negative", "friction_negative_std", "load_torque_Nm",
                           "load_torque_std_Nm", "modes", "damped_pairs", "real_poles",
                           "direct_term", "compensator", "validation", "provenance"});
  }
  AxisProfile a;
  a.torque_constant_Nm_per_A = any_number(object, "torque_constant_Nm_per_A");
  a.screw_lead_mm = any_number(object, "screw_lead_mm");
  a.efficiency = any_number(object, "efficiency");
  a.inertia_kgm2 = any_number(object, "inertia_kgm2");
  a.inertia_std_kgm2 = optional_number(object, "inertia_std_kgm2");
  a.friction = read_friction(object.object("friction"), options);
  a.friction_std = optional_friction(object, "friction_std", options);
  a.friction_negative = optional_friction(object, "friction_negative", options);
  a.friction_negative_std = optional_friction(object, "friction_negative_std", options);
  a.load_torque_Nm = optional_number(object, "load_torque_Nm");
  a.load_torque_std_Nm = optional_number(object, "load_torque_std_Nm");
  a.modes = read_modes(object.objects("modes"), options);
  if (object.has("damped_pairs")) {
    a.damped_pairs = read_modes(object.objects("damped_pairs"), options);
  }
  if (object.has("real_poles")) {
    for (const JsonFields& p : object.objects("real_poles")) {
      if (options.reject_unknown_fields) p.reject_unknown({"frequency_hz", "residue"});
      a.real_poles.push_back({any_number(p, "frequency_hz"), any_number(p, "residue")});
    }
  }
  a.direct_term = object.number_or("direct_term", 0.0, -kAnyFinite, kAnyFinite);
  a.compensator = read_compensator(object.object("compensator"), options);
  const JsonFields validation = object.object("validation");
  if (options.reject_unknown_fields) {
    validation.reject_unknown({"bandwidth_hz", "uncompensated_bandwidth_hz", "noise_rms_gain"});
  }
  a.validation.bandwidth_hz = any_number(validation, "bandwidth_hz");
  a.validation.uncompensated_bandwidth_hz =
      optional_number(validation, "uncompensated_bandwidth_hz");
  a.validation.noise_rms_gain = optional_number(validation, "noise_rms_gain");
  a.provenance = read_provenance(object);
  return a;
}

SpindleProfile read_spindle(const JsonFields& object, const ReadOptions& options) {
  if (options.reject_unknown_fields) {
    object.reject_unknown({"torque_constant_Nm_per_A", "inertia_kgm2", "friction"});
  }
  SpindleProfile s;
  s.torque_constant_Nm_per_A = any_number(object, "torque_constant_Nm_per_A");
  s.inertia_kgm2 = optional_number(object, "inertia_kgm2");
  s.friction = optional_friction(object, "friction", options);
  return s;
}

ordered_json matrix_to_json(const Eigen::MatrixXd& m) {
  ordered_json rows = ordered_json::array();
  for (Eigen::Index i = 0; i < m.rows(); ++i) {
    ordered_json row = ordered_json::array();
    for (Eigen::Index j = 0; j < m.cols(); ++j) row.push_back(m(i, j));
    rows.push_back(std::move(row));
  }
  return rows;
}

ordered_json modes_to_json(const std::vector<Mode>& modes) {
  ordered_json out = ordered_json::array();
  for (const Mode& m : modes) {
    ordered_json mode = ordered_json::object();
    mode["frequency_hz"] = m.frequency_hz;
    mode["damping_ratio"] = m.damping_ratio;
    mode["residue"] = m.residue;
    mode["residue_s"] = m.residue_s;
    out.push_back(std::move(mode));
  }
  return out;
}

ordered_json axis_to_json(const AxisProfile& a) {
  ordered_json j = ordered_json::object();
  j["torque_constant_Nm_per_A"] = a.torque_constant_Nm_per_A;
  j["screw_lead_mm"] = a.screw_lead_mm;
  j["efficiency"] = a.efficiency;
  j["inertia_kgm2"] = a.inertia_kgm2;
  if (a.inertia_std_kgm2) j["inertia_std_kgm2"] = *a.inertia_std_kgm2;
  j["friction"] = friction_to_json(a.friction);
  if (a.friction_std) j["friction_std"] = friction_to_json(*a.friction_std);
  if (a.friction_negative) j["friction_negative"] = friction_to_json(*a.friction_negative);
  if (a.friction_negative_std) {
    j["friction_negative_std"] = friction_to_json(*a.friction_negative_std);
  }
  if (a.load_torque_Nm) j["load_torque_Nm"] = *a.load_torque_Nm;
  if (a.load_torque_std_Nm) j["load_torque_std_Nm"] = *a.load_torque_std_Nm;
  j["modes"] = modes_to_json(a.modes);
  if (!a.damped_pairs.empty()) j["damped_pairs"] = modes_to_json(a.damped_pairs);
  if (!a.real_poles.empty()) {
    ordered_json poles = ordered_json::array();
    for (const RealPole& p : a.real_poles) {
      ordered_json pole = ordered_json::object();
      pole["frequency_hz"] = p.frequency_hz;
      pole["residue"] = p.residue;
      poles.push_back(std::move(pole));
    }
    j["real_poles"] = std::move(poles);
  }
  j["direct_term"] = a.direct_term;
  ordered_json c = ordered_json::object();
  c["sample_time_s"] = a.compensator.sample_time_s;
  c["A"] = matrix_to_json(a.compensator.A);
  c["B"] = matrix_to_json(a.compensator.B);
  c["C"] = matrix_to_json(a.compensator.C);
  c["D"] = matrix_to_json(a.compensator.D);
  if (a.compensator.process_noise_Nm2) c["process_noise_Nm2"] = *a.compensator.process_noise_Nm2;
  if (a.compensator.measurement_noise_Nm2) {
    c["measurement_noise_Nm2"] = *a.compensator.measurement_noise_Nm2;
  }
  j["compensator"] = std::move(c);
  ordered_json v = ordered_json::object();
  v["bandwidth_hz"] = a.validation.bandwidth_hz;
  if (a.validation.uncompensated_bandwidth_hz) {
    v["uncompensated_bandwidth_hz"] = *a.validation.uncompensated_bandwidth_hz;
  }
  if (a.validation.noise_rms_gain) v["noise_rms_gain"] = *a.validation.noise_rms_gain;
  j["validation"] = std::move(v);
  if (!a.provenance.empty()) j["provenance"] = ordered_json(a.provenance);
  return j;
}

}  // namespace

Profile profile_from_json(const nlohmann::json& document, const std::string& source,
                          const ReadOptions& options) {
  const JsonFields root(document, source);
  const std::string format = root.string("format");
  if (format != kFormatName) {
    fail(root, "format", "expected \"" + std::string(kFormatName) + "\", found \"" + format + "\"",
         "this is not a drivecal machine profile");
  }
  const long long version = root.integer("format_version", std::numeric_limits<long long>::min(),
                                         std::numeric_limits<long long>::max());
  if (version != kFormatVersion) {
    fail(root, "format_version",
         "format version " + std::to_string(version) + " is not supported (this reader reads " +
             std::to_string(kFormatVersion) + ")",
         version > kFormatVersion ? "the profile was written by a newer drivecal" : "");
  }
  if (options.reject_unknown_fields) {
    root.reject_unknown(
        {"format", "format_version", "sample_rate_hz", "axes", "spindle", "provenance"});
  }
  Profile p;
  p.sample_rate_hz = any_number(root, "sample_rate_hz");
  const JsonFields axes = root.object("axes");
  for (const auto& item : axes.json().items()) {
    p.axes.emplace(item.key(), read_axis(axes.object(item.key()), options));
  }
  if (const auto spindle = root.object_if("spindle")) p.spindle = read_spindle(*spindle, options);
  p.provenance = read_provenance(root);
  p.validate(source);
  return p;
}

// drivecal::parse_json reports syntax errors; nlohmann's other parse exceptions (a number too large
// for a double: out_of_range.406) become InputError here too.
template <class Parse>
nlohmann::json parse_document(Parse parse, const std::string& source) {
  try {
    return parse();
  } catch (const nlohmann::json::exception& e) {
    throw InputError(std::string("invalid JSON: ") + e.what(), source);
  }
}

Profile parse_profile(const std::string& text, const std::string& source,
                      const ReadOptions& options) {
  return profile_from_json(parse_document([&] { return parse_json(text, source); }, source), source,
                           options);
}

Profile read_profile_file(const std::string& file_name, const ReadOptions& options) {
  return profile_from_json(parse_document([&] { return read_json_file(file_name); }, file_name),
                           file_name, options);
}

nlohmann::ordered_json friction_to_json(const physics::LuGreParameters& p) {
  ordered_json f = ordered_json::object();
  f["coulomb_Nm"] = p.coulomb_Nm;
  f["static_Nm"] = p.static_Nm;
  f["stribeck_velocity_rad_s"] = p.stribeck_velocity_rad_s;
  f["viscous_Nms_per_rad"] = p.viscous_Nms_per_rad;
  f["sigma0_Nm_per_rad"] = p.sigma0_Nm_per_rad;
  f["sigma1_Nms_per_rad"] = p.sigma1_Nms_per_rad;
  return f;
}

ordered_json profile_to_json(const Profile& profile) {
  profile.validate("profile");
  ordered_json j = ordered_json::object();
  j["format"] = kFormatName;
  j["format_version"] = kFormatVersion;
  j["sample_rate_hz"] = profile.sample_rate_hz;
  ordered_json axes = ordered_json::object();
  for (const auto& [name, axis] : profile.axes) axes[name] = axis_to_json(axis);
  j["axes"] = std::move(axes);
  if (profile.spindle) {
    ordered_json spindle = ordered_json::object();
    spindle["torque_constant_Nm_per_A"] = profile.spindle->torque_constant_Nm_per_A;
    if (profile.spindle->inertia_kgm2) spindle["inertia_kgm2"] = *profile.spindle->inertia_kgm2;
    if (profile.spindle->friction)
      spindle["friction"] = friction_to_json(*profile.spindle->friction);
    j["spindle"] = std::move(spindle);
  }
  if (!profile.provenance.empty()) j["provenance"] = ordered_json(profile.provenance);
  return j;
}

std::string profile_to_text(const Profile& profile) {
  return profile_to_json(profile).dump(2) + "\n";
}

void write_profile_file(const Profile& profile, const std::string& file_name) {
  write_profile_text(profile_to_text(profile), file_name);
}

void write_profile_text(const std::string& text, const std::string& file_name) {
  const std::string temporary = file_name + ".tmp-" + std::to_string(::getpid());
  {
    std::ofstream out(temporary, std::ios::binary | std::ios::trunc);
    if (!out) throw IoError("cannot open file for writing", temporary);
    out << text;
    out.flush();
    if (!out) throw IoError("write failed", temporary, "is the disk full?");
  }
  std::error_code error;
  std::filesystem::rename(temporary, file_name, error);
  if (error) {
    const std::string reason = error.message();
    std::filesystem::remove(temporary, error);
    throw IoError("cannot rename the temporary file into place: " + reason, file_name);
  }
}

}  // namespace drivecal::profile
