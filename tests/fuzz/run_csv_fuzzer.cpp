// Fuzzes the measured-run CSV reader (railtwin::io::RunReader, run-format.md) the way
// railtwin-estimate reads a run: from a stream, row by row, catching RunFormatError. The first
// input byte selects ReadOptions::skip_bad (bit 0) and small line and size limits (bit 1). Every
// accepted run must satisfy the format contract (strictly increasing finite time, axles sized to
// the layout, values finite or NaN) and must survive a RunWriter round trip unchanged; a violation
// aborts, which libFuzzer reports.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <sstream>
#include <string>
#include <vector>

#include "fuzz_util.h"
#include "railtwin/io/run_csv.h"

namespace {

using railtwin::io::RunSample;

void Check(bool ok, const char* what) {
  if (!ok) {
    std::fprintf(stderr, "run_csv fuzzer: contract violated: %s\n", what);
    std::abort();
  }
}

bool FiniteOrMissing(double v) { return std::isnan(v) || std::isfinite(v); }

bool Same(double a, double b) { return (std::isnan(a) && std::isnan(b)) || a == b; }

bool Same(const RunSample& a, const RunSample& b) {
  if (a.axles.size() != b.axles.size()) return false;
  for (std::size_t i = 0; i < a.axles.size(); ++i) {
    const auto& x = a.axles[i];
    const auto& y = b.axles[i];
    if (!Same(x.speed_radps, y.speed_radps) || !Same(x.torque_Nm, y.torque_Nm) ||
        !Same(x.rotor_speed_radps, y.rotor_speed_radps) || !Same(x.true_force_N, y.true_force_N))
      return false;
  }
  return Same(a.time_s, b.time_s) && Same(a.vehicle_speed_mps, b.vehicle_speed_mps) &&
         Same(a.position_m, b.position_m) &&
         Same(a.true_vehicle_speed_mps, b.true_vehicle_speed_mps) &&
         Same(a.true_mu_max, b.true_mu_max);
}

void CheckSample(const RunSample& s, std::size_t axles, double previous_time_s) {
  Check(std::isfinite(s.time_s), "time_s finite");
  Check(s.time_s > previous_time_s, "time_s strictly increasing");
  Check(s.axles.size() == axles, "axles.size() == layout.axle_count");
  Check(FiniteOrMissing(s.vehicle_speed_mps) && FiniteOrMissing(s.position_m) &&
            FiniteOrMissing(s.true_vehicle_speed_mps) && FiniteOrMissing(s.true_mu_max),
        "vehicle values finite or missing");
  for (const auto& a : s.axles) {
    Check(FiniteOrMissing(a.speed_radps) && FiniteOrMissing(a.torque_Nm) &&
              FiniteOrMissing(a.rotor_speed_radps) && FiniteOrMissing(a.true_force_N),
          "axle values finite or missing");
  }
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size == 0) return 0;
  railtwin::io::ReadOptions options;
  options.skip_bad = (data[0] & 1U) != 0;
  options.max_messages = 8;
  // Bit 1: small line and size limits, so that the bounded line reader's limits are reached
  // within libFuzzer's input sizes.
  if ((data[0] & 2U) != 0) {
    options.max_line_bytes = 64;
    options.max_bytes = 1024;
  }
  std::istringstream in(std::string(reinterpret_cast<const char*>(data) + 1, size - 1));

  std::vector<RunSample> samples;
  railtwin::io::RunMetadata metadata;
  railtwin::io::RunLayout layout;
  try {
    railtwin::io::RunReader reader(in, "fuzz.csv", options);
    layout = reader.layout();
    metadata = reader.metadata();
    Check(layout.axle_count >= 1 && layout.axle_count <= 64, "axle_count in [1, 64]");
    if (metadata.train_mass_kg) {
      Check(std::isfinite(*metadata.train_mass_kg) && *metadata.train_mass_kg > 0.0,
            "train_mass_kg finite and positive");
    }
    RunSample s;
    double previous = -INFINITY;
    while (reader.Next(s)) {
      CheckSample(s, layout.axle_count, previous);
      previous = s.time_s;
      samples.push_back(s);
    }
    Check(reader.rows_read() == samples.size(), "rows_read() counts the rows returned");
    Check(reader.messages().size() <= options.max_messages, "messages capped");
  } catch (const railtwin::io::RunFormatError&) {
    return 0;
  } catch (...) {
    railtwin::fuzz::UndocumentedException("run_csv fuzzer");
  }

  // What was read must be written and read back unchanged (unknown columns are dropped).
  std::ostringstream out;
  try {
    railtwin::io::RunWriter writer(out, layout, metadata);
    for (const auto& s : samples) writer.Write(s);
  } catch (const std::invalid_argument& e) {
    std::fprintf(stderr, "run_csv fuzzer: writer rejected what the reader accepted: %s\n",
                 e.what());
    std::abort();
  }
  std::istringstream back(out.str());
  try {
    railtwin::io::RunReader reader(back, "roundtrip.csv");
    Check(reader.layout().axle_count == layout.axle_count, "round trip: axle count");
    RunSample s;
    std::size_t i = 0;
    while (reader.Next(s)) {
      Check(i < samples.size() && Same(s, samples[i]), "round trip: same sample");
      ++i;
    }
    Check(i == samples.size(), "round trip: same row count");
    Check(reader.metadata().entries == metadata.entries, "round trip: same metadata");
  } catch (const railtwin::io::RunFormatError& e) {
    std::fprintf(stderr, "run_csv fuzzer: written run does not read back: %s\n", e.what());
    std::abort();
  }
  return 0;
}
