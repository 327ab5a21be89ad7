// Validation messages of the twin/ libraries: every rejected value is named with its field and
// printed exactly (the shortest decimal that reads back as the same double), as contact/ does.
#pragma once

#include <string>
#include <string_view>

namespace railtwin::twin {

/// The shortest of %.15g and %.17g that reads back as `value` ("0.3", not
/// "0.29999999999999999"; "0.30000000000000004" for 0.1 + 0.2); "inf", "-inf", "nan".
std::string ExactNumber(double value);

/// "<prefix><field> = <ExactNumber(value)> <rule>", e.g.
/// FieldMessage("EstimatorConfig.", "max_gap_s", -1, "(must be finite and > 0)").
std::string FieldMessage(std::string_view prefix, std::string_view field, double value,
                         std::string_view rule);

/// Throws std::invalid_argument(FieldMessage(...)).
[[noreturn]] void Reject(std::string_view prefix, std::string_view field, double value,
                         std::string_view rule);

/// Reject unless finite and > 0 (RequirePositive) or >= 0 (RequireNonNegative).
void RequirePositive(std::string_view prefix, std::string_view field, double value);
void RequireNonNegative(std::string_view prefix, std::string_view field, double value);

}  // namespace railtwin::twin
