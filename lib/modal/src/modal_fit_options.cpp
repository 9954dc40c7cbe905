#include "drivecal/modal/modal_fit_options.hpp"

#include <cmath>
#include <string>

#include "drivecal/core/error.hpp"

namespace drivecal::modal {

namespace {
[[noreturn]] void option_error(const std::string& field, const std::string& what) {
  throw InputError("modal fit options: " + what, "SelectionOptions." + field);
}

// Runs one part's validate() and prefixes the field with the part's name.
template <typename Part>
void validate_part(const Part& part, const std::string& name) {
  try {
    part.validate();
  } catch (const InputError& e) {
    // "LscfOptions.max_order" → "ModalFitOptions.lscf.max_order"
    const std::string& where = e.where();
    const std::size_t dot = where.find('.');
    throw InputError(e.what_part(),
                     "ModalFitOptions." + name + "." +
                         (dot == std::string::npos ? where : where.substr(dot + 1)),
                     e.hint());
  }
}
}  // namespace

void SelectionOptions::validate() const {
  if (!(min_local_contribution >= 0 && min_local_contribution < 1)) {
    option_error("min_local_contribution", "must be in [0, 1)");
  }
  if (!(min_mode_coherence >= 0 && min_mode_coherence < 1)) {
    option_error("min_mode_coherence", "must be in [0, 1)");
  }
  if (!(min_bic_gain >= 0 && std::isfinite(min_bic_gain))) {
    option_error("min_bic_gain", "must be finite and ≥ 0");
  }
  if (!(max_relative_frequency_std > 0 && max_relative_frequency_std < 1)) {
    option_error("max_relative_frequency_std", "must be in (0, 1)");
  }
  if (!(max_relative_damping_std > 0 && std::isfinite(max_relative_damping_std))) {
    option_error("max_relative_damping_std", "must be finite and > 0");
  }
  if (max_added_terms < 0 || max_added_terms > 10) {
    option_error("max_added_terms", "must be in [0, 10]");
  }
  if (search_frequencies < 2) option_error("search_frequencies", "must be ≥ 2");
  for (std::size_t i = 0; i < search_damping_ratios.size(); ++i) {
    if (!(search_damping_ratios[i] > 0 && std::isfinite(search_damping_ratios[i]))) {
      option_error("search_damping_ratios[" + std::to_string(i) + "]", "must be finite and > 0");
    }
  }
  if (number_of_modes && *number_of_modes > 50) option_error("number_of_modes", "must be ≤ 50");
  for (std::size_t i = 0; i < include_frequencies_hz.size(); ++i) {
    if (!(include_frequencies_hz[i] > 0 && std::isfinite(include_frequencies_hz[i]))) {
      option_error("include_frequencies_hz[" + std::to_string(i) + "]", "must be finite and > 0");
    }
  }
  for (std::size_t i = 0; i < exclude_frequencies_hz.size(); ++i) {
    if (!(exclude_frequencies_hz[i] > 0 && std::isfinite(exclude_frequencies_hz[i]))) {
      option_error("exclude_frequencies_hz[" + std::to_string(i) + "]", "must be finite and > 0");
    }
  }
  if (number_of_modes && include_frequencies_hz.size() > *number_of_modes) {
    option_error("number_of_modes", "is less than the number of included frequencies");
  }
  if (!(override_frequency_tolerance > 0 && override_frequency_tolerance < 0.5)) {
    option_error("override_frequency_tolerance", "must be in (0, 0.5)");
  }
}

void ModalFitOptions::validate() const {
  validate_part(weighting, "weighting");
  validate_part(lscf, "lscf");
  validate_part(stabilisation, "stabilisation");
  validate_part(clusters, "clusters");
  validate_part(selection, "selection");
  validate_part(residues, "residues");
  validate_part(refinement, "refinement");
  for (std::size_t i = 0; i < selection.search_damping_ratios.size(); ++i) {
    if (selection.search_damping_ratios[i] > refinement.max_pair_damping) {
      throw InputError(
          "modal fit options: a search pair must be at most refinement.max_pair_damping",
          "ModalFitOptions.selection.search_damping_ratios[" + std::to_string(i) + "]");
    }
    if (selection.search_damping_ratios[i] < clusters.max_mode_damping) {
      throw InputError(
          "modal fit options: a search pair must be at least clusters.max_mode_damping",
          "ModalFitOptions.selection.search_damping_ratios[" + std::to_string(i) + "]");
    }
  }
  if (refinement.min_damping_ratio >= clusters.max_mode_damping) {
    throw InputError("modal fit options: must be below clusters.max_mode_damping",
                     "ModalFitOptions.refinement.min_damping_ratio");
  }
}

}  // namespace drivecal::modal
