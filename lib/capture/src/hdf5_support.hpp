#pragma once
// Internal: the shared HDF5 support (lib/hdf5) under the name the capture sources use, plus the
// attribute helpers for capture's AttributeValue.

#include <optional>
#include <string>
#include <string_view>

#include "drivecal/capture/attribute_value.hpp"
#include "drivecal/hdf5/support.hpp"

namespace drivecal::capture::detail {
using namespace drivecal::hdf5;

// Reads any attribute as an AttributeValue when it is a single string, integer or float;
// nothing for other shapes and types.
std::optional<AttributeValue> read_attribute_value(hid_t obj, std::string_view name,
                                                   const GlobalHeapGuard& heap);
void write_attribute_value(hid_t obj, std::string_view name, const AttributeValue& value,
                           const std::string& where);

}  // namespace drivecal::capture::detail
