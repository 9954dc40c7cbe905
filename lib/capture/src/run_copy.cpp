#include "drivecal/capture/run_copy.hpp"

#include <vector>

#include "drivecal/capture/format.hpp"
#include "drivecal/capture/run_spec.hpp"
#include "drivecal/capture/run_writer.hpp"
#include "drivecal/core/error.hpp"

namespace drivecal::capture {

void write_run(CaptureWriter& writer, const Run& run, const std::string& name) {
  const std::string run_name = name.empty() ? run.name : name;
  RunSpec spec;
  spec.kind = run.kind;
  spec.axis = run.axis;
  spec.sample_rate_hz = run.sample_rate_hz;
  std::vector<const std::vector<double>*> columns;
  const Dataset& time = run.dataset(kTime);
  spec.datasets.push_back({std::string(kTime), time.unit});
  columns.push_back(&time.values);
  for (const auto& [dataset_name, dataset] : run.datasets) {
    if (dataset_name == kTime) continue;
    if (dataset.values.size() != time.values.size()) {
      throw InputError("dataset has " + std::to_string(dataset.values.size()) +
                           " values, time has " + std::to_string(time.values.size()),
                       "run '" + run.name + "' dataset '" + dataset_name + "'");
    }
    spec.datasets.push_back({dataset_name, dataset.unit});
    columns.push_back(&dataset.values);
  }
  for (const auto& [key, value] : run.attributes) {
    if (!is_reserved_run_attribute(key)) spec.attributes[key] = value;
  }
  RunWriter out = writer.begin_run(run_name, spec);
  std::vector<double> row(columns.size());
  for (std::size_t i = 0; i < time.values.size(); ++i) {
    for (std::size_t j = 0; j < columns.size(); ++j) row[j] = (*columns[j])[i];
    out.append_row(row);
  }
  RunEnd end;
  end.complete = run.complete;
  end.stop_reason = run.stop_reason.empty() ? std::string("finished") : run.stop_reason;
  out.finish(end);
}

}  // namespace drivecal::capture
