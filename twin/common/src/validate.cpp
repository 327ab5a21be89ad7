#include "railtwin/twin/validate.h"

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>

namespace railtwin::twin {

std::string ExactNumber(double value) {
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.15g", value);
  if (std::isfinite(value) && std::strtod(buf, nullptr) != value) {
    std::snprintf(buf, sizeof(buf), "%.17g", value);
  }
  return buf;
}

std::string FieldMessage(std::string_view prefix, std::string_view field, double value,
                         std::string_view rule) {
  std::string out(prefix);
  out += field;
  out += " = ";
  out += ExactNumber(value);
  out += ' ';
  out += rule;
  return out;
}

void Reject(std::string_view prefix, std::string_view field, double value, std::string_view rule) {
  throw std::invalid_argument(FieldMessage(prefix, field, value, rule));
}

void RequirePositive(std::string_view prefix, std::string_view field, double value) {
  if (!(std::isfinite(value) && value > 0.0)) {
    Reject(prefix, field, value, "(must be finite and > 0)");
  }
}

void RequireNonNegative(std::string_view prefix, std::string_view field, double value) {
  if (!(std::isfinite(value) && value >= 0.0)) {
    Reject(prefix, field, value, "(must be finite and >= 0)");
  }
}

}  // namespace railtwin::twin
