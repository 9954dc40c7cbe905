#pragma once
// Internal: the shared HDF5 support (lib/hdf5) under the name the process sources use.

#include "drivecal/hdf5/support.hpp"

namespace drivecal::process::detail {
using namespace drivecal::hdf5;
}  // namespace drivecal::process::detail
