#include "hdf5_support.hpp"

#include <type_traits>
#include <variant>

#include "drivecal/core/error.hpp"

namespace drivecal::capture::detail {

std::optional<AttributeValue> read_attribute_value(hid_t obj, std::string_view name,
                                                   const GlobalHeapGuard& heap) {
  try {
    const OpenedAttribute a = open_single(obj, name, "");
    switch (H5Tget_class(a.type.get())) {
      case H5T_STRING:
        return AttributeValue(read_string_value(a, name, "", heap));
      case H5T_INTEGER: {
        std::int64_t value = 0;
        if (H5Aread(a.attribute.get(), H5T_NATIVE_INT64, &value) < 0) return std::nullopt;
        return AttributeValue(value);
      }
      case H5T_FLOAT: {
        double value = 0.0;
        if (H5Aread(a.attribute.get(), H5T_NATIVE_DOUBLE, &value) < 0) return std::nullopt;
        return AttributeValue(value);
      }
      default:
        return std::nullopt;
    }
  } catch (const InputError&) {
    return std::nullopt;
  }
}

void write_attribute_value(hid_t obj, std::string_view name, const AttributeValue& value,
                           const std::string& where) {
  std::visit(
      [&](const auto& v) {
        using T = std::decay_t<decltype(v)>;
        if constexpr (std::is_same_v<T, std::string>) {
          write_string_attribute(obj, name, v, where);
        } else if constexpr (std::is_same_v<T, double>) {
          write_double_attribute(obj, name, v, where);
        } else {
          write_integer_attribute(obj, name, v, where);
        }
      },
      value);
}

}  // namespace drivecal::capture::detail
