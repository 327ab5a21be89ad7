// The Foxglove WebSocket server alone (no DDS): messages per second from Server::Publish to a
// websocketpp client over loopback TCP, and the one-way time of one message (docs/benchmarks.md,
// "Foxglove bridge"). The payload is a real AxleState in CDR (115 bytes), as the bridge sends.
#include <benchmark/benchmark.h>

#include <string>
#include <vector>

#include "railtwin/mcap/cdr.h"
#include "ws_client.h"
#include "ws_server.h"

namespace fg = railtwin::foxglove;

namespace {

struct Setup {
  fg::Server server;
  fg::test::WsClient client;
  std::vector<std::uint8_t> payload;

  static fg::ServerOptions Options() {
    fg::ServerOptions o;
    o.port = 0;
    return o;
  }
  Setup()
      : server(Options(),
               {fg::ChannelInfo{1, "railtwin/axle_state", "cdr", "railtwin::msg::AxleState",
                                "omgidl", std::string(railtwin::mcap::RailtwinIdl())}}),
        client("ws://127.0.0.1:" + std::to_string(server.port())) {
    client.WaitFor([](const auto& f) { return f.size() >= 2; }, 5);
    client.SendText(R"({"op":"subscribe","subscriptions":[{"id":1,"channelId":1}]})");
    while (server.subscribers(1) == 0) client.WaitFor([](const auto&) { return false; }, 0.001);
    railtwin::msg::AxleState s;
    s.vehicle_id(1);
    s.axle_index(2);
    s.time_s(12.345);
    s.wheel_speed_radps(27.1);
    s.torque_Nm(31000.0);
    railtwin::mcap::EncodeCdr(s, payload);
  }
};

// Bursts of `batch` messages, each waited for until the client has all of them.
void BM_PublishToClient(benchmark::State& state) {
  Setup s;
  const auto batch = static_cast<std::size_t>(state.range(0));
  std::size_t want = s.client.frame_count();
  std::uint64_t t = 0;
  for (auto _ : state) {
    for (std::size_t k = 0; k < batch; ++k) {
      s.server.Publish(1, ++t, s.payload.data(), s.payload.size());
    }
    want += batch;
    if (!s.client.WaitFor([&](const auto& f) { return f.size() >= want; }, 10)) {
      state.SkipWithError("messages did not arrive");
      break;
    }
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * batch));
  state.counters["dropped"] = static_cast<double>(s.server.stats().frames_dropped);
}
BENCHMARK(BM_PublishToClient)->Arg(1)->Arg(100)->Arg(1000)->UseRealTime();

}  // namespace

BENCHMARK_MAIN();
