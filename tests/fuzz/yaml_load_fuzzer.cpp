// Fuzzes the YAML loader every railtwin description goes through (railtwin::config::LoadYaml:
// yaml-cpp plus the duplicate-key check and the bounded walk). Documented failure:
// std::invalid_argument. An accepted document must have no mapping with a scalar key twice,
// checked here independently (pairwise comparison) over the first nodes of the walk.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "fuzz_util.h"
#include "railtwin/config/yaml_load.h"

namespace {

void CheckUnique(const YAML::Node& node, int depth, std::size_t& budget) {
  if (depth > 64 || budget == 0) return;
  --budget;
  if (node.IsMap()) {
    std::size_t i = 0;
    for (auto a = node.begin(); a != node.end(); ++a, ++i) {
      std::size_t j = 0;
      for (auto b = node.begin(); j < i; ++b, ++j) {
        if (a->first.IsScalar() && b->first.IsScalar() && a->first.Scalar() == b->first.Scalar()) {
          std::fprintf(stderr, "yaml_load fuzzer: duplicate key '%s' accepted\n",
                       a->first.Scalar().c_str());
          std::abort();
        }
      }
      CheckUnique(a->second, depth + 1, budget);
    }
  } else if (node.IsSequence()) {
    for (const auto& e : node) CheckUnique(e, depth + 1, budget);
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  YAML::Node root;
  try {
    root = railtwin::config::LoadYaml(text, "fuzz.yaml");
  } catch (const std::invalid_argument&) {
    return 0;
  } catch (...) {
    railtwin::fuzz::UndocumentedException("yaml_load fuzzer");
  }
  std::size_t budget = 10000;
  CheckUnique(root, 0, budget);
  return 0;
}
