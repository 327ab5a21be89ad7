// In-process tests of railtwin::runtime: inbox, QoS profiles, config validation, filters.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <thread>
#include <vector>

#include "harness.h"
#include "railtwin/runtime/inbox.h"
#include "railtwin/runtime/lockstep.h"
#include "railtwin/runtime/participant.h"
#include "railtwin/runtime/phase_times.h"
#include "railtwin/runtime/pubsub.h"
#include "railtwin/runtime/topics.h"

namespace railtwin::dds_test {
namespace {

namespace rt = railtwin::runtime;
namespace msg = railtwin::msg;
using namespace std::chrono_literals;

TEST(Inbox, KeepsFifoOrderAndDropsOldestWhenFull) {
  rt::Inbox<int> inbox(3);
  for (int i = 0; i < 5; ++i) inbox.Push(i);
  EXPECT_EQ(inbox.overflowed(), 2u);
  EXPECT_EQ(inbox.TakeAll(), (std::vector<int>{2, 3, 4}));
  EXPECT_FALSE(inbox.TryTake().has_value());
  EXPECT_THROW(rt::Inbox<int>(0), std::invalid_argument);
}

// Back-pressure instead of loss (issue 18, item 5): a full inbox makes Push wait for the
// consumer; Close() releases a waiting Push.
TEST(Inbox, BlockWhenFullWaitsForTheConsumerInsteadOfDropping) {
  rt::Inbox<int> inbox(2, nullptr, /*block_when_full=*/true);
  std::thread producer([&] {
    for (int i = 0; i < 100; ++i) inbox.Push(i);
  });
  std::vector<int> got;
  while (got.size() < 100) {
    for (int v : inbox.TakeAll()) got.push_back(v);
    std::this_thread::sleep_for(1ms);
  }
  producer.join();
  EXPECT_EQ(inbox.overflowed(), 0u);
  EXPECT_GT(inbox.blocked(), 0u);
  for (int i = 0; i < 100; ++i) ASSERT_EQ(got[static_cast<std::size_t>(i)], i);
  inbox.Push(1);
  inbox.Push(2);
  std::thread stuck([&] { inbox.Push(3); });  // waits: full, nobody takes
  std::this_thread::sleep_for(20ms);
  inbox.Close();
  stuck.join();
  EXPECT_EQ(inbox.overflowed(), 1u);  // dropped at the close, and counted
}

TEST(PhaseTimes, MeansPerIterationOfEachPhase) {
  rt::PhaseTimes<2> p({"wait", "compute"});
  EXPECT_EQ(p.Summary(), "");
  for (int i = 0; i < 3; ++i) {
    p.Start();
    std::this_thread::sleep_for(2ms);
    p.End(0);
    p.End(1);
  }
  EXPECT_EQ(p.count(), 3u);
  const std::string s = p.Summary();
  // "wait W us, compute C us per step": W >= 2000 (sleep_for sleeps at least that long).
  ASSERT_EQ(s.rfind("wait ", 0), 0u) << s;
  EXPECT_GE(std::stod(s.substr(5)), 2000.0) << s;
  const auto c = s.find(", compute ");
  ASSERT_NE(c, std::string::npos) << s;
  EXPECT_LT(std::stod(s.substr(c + 10)), 1000.0) << s;
  EXPECT_NE(s.find(" us per step"), std::string::npos) << s;
}

TEST(Inbox, WakesAWaiterOnAnotherThreadThroughItsSignal) {
  auto signal = std::make_shared<rt::Signal>();
  rt::Inbox<int> inbox(8, signal);
  std::thread producer([&] { inbox.Push(42); });
  int got = 0;
  const bool ok = signal->WaitFor(
      [&] {
        if (auto v = inbox.TryTake()) got = *v;
        return got != 0;
      },
      10s);
  producer.join();
  EXPECT_TRUE(ok);
  EXPECT_EQ(got, 42);
  // Nothing more arrives: the wait times out and reports false.
  EXPECT_FALSE(signal->WaitFor([&] { return inbox.size() > 0; }, 20ms));
}

TEST(Config, RejectsInvalidValuesNamingTheField) {
  rt::ParticipantConfig c;
  c.domain_id = 233;
  try {
    c.Validate();
    FAIL() << "expected std::invalid_argument";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("domain_id"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("233"), std::string::npos);
  }
  EXPECT_THROW(rt::ParseTransport("tcp"), std::invalid_argument);
  EXPECT_EQ(rt::ParseTransport("shm"), rt::Transport::kShm);
  EXPECT_EQ(rt::ParseQosClass("latched"), rt::QosClass::kLatched);
  rt::LockstepMasterConfig m;
  EXPECT_THROW(m.Validate(), std::invalid_argument);  // no participants
  m.participants = {"a", "a"};
  EXPECT_THROW(m.Validate(), std::invalid_argument);  // duplicate
  m.participants = {"a"};
  m.step_s = 0.0;
  EXPECT_THROW(m.Validate(), std::invalid_argument);
  rt::ParticipantConfig missing;
  missing.qos_file = "/nonexistent/qos.xml";
  EXPECT_THROW(rt::Participant{missing}, std::runtime_error);
}

TEST(ShmFiles, PortNumberAndDomainFromTheFileName) {
  EXPECT_EQ(rt::ShmPortOfFile("fastrtps_port17410_el"), std::optional<int>(17410));
  EXPECT_EQ(rt::ShmPortOfFile("fastrtps_port7411"), std::optional<int>(7411));
  EXPECT_EQ(rt::ShmPortOfFile("sem.fastrtps_port7400_mutex"), std::optional<int>(7400));
  EXPECT_EQ(rt::ShmPortOfFile("fastrtps_0f873dbcc440df29_el"), std::nullopt);  // a segment
  EXPECT_EQ(rt::ShmPortOfFile("fastrtps_port_el"), std::nullopt);
  EXPECT_TRUE(rt::PortOfDomain(7400, 0));
  EXPECT_TRUE(rt::PortOfDomain(7649, 0));
  EXPECT_FALSE(rt::PortOfDomain(7650, 0));
  EXPECT_TRUE(rt::PortOfDomain(7650, 1));
  EXPECT_FALSE(rt::PortOfDomain(7399, 0));
}

TEST(Qos, ProfilesFromDeployXmlGiveTheDocumentedPolicies) {
  rt::ParticipantConfig c;
  c.domain_id = TestDomain(30);
  c.qos_file = RAILTWIN_SOURCE_DIR "/deploy/qos/railtwin_qos.xml";
  rt::Participant p(c);
  struct Expect {
    rt::QosClass qos;
    bool transient_local, keep_all;
    int depth;
  };
  for (const Expect& e : {Expect{rt::QosClass::kSensor, false, false, 512},
                          Expect{rt::QosClass::kCommand, false, false, 16},
                          Expect{rt::QosClass::kLatched, true, false, 1},
                          Expect{rt::QosClass::kLockstep, false, true, 0}}) {
    SCOPED_TRACE(std::string(rt::ToString(e.qos)));
    const std::string topic = "qos/" + std::string(rt::ToString(e.qos));
    rt::Publisher<msg::AxleState> pub(p, topic, e.qos);
    rt::Subscriber<msg::AxleState> sub(p, topic, e.qos);
    for (const rt::QosSummary& s : {pub.qos(), sub.qos()}) {
      EXPECT_TRUE(s.reliable);
      EXPECT_EQ(s.transient_local, e.transient_local);
      EXPECT_EQ(s.keep_all, e.keep_all);
      EXPECT_EQ(s.depth, e.depth);
      EXPECT_FALSE(s.data_sharing);
    }
  }
}

TEST(PubSub, VehicleFilterAndValidatorRejectAndCount) {
  rt::ParticipantConfig c;
  c.domain_id = TestDomain(21);
  rt::Participant p(c);
  rt::Publisher<msg::TorqueCommand> pub(p);
  rt::Subscriber<msg::TorqueCommand>::Options o;
  o.vehicle_id = 7;
  o.validator = [](const msg::TorqueCommand& m) { return std::isfinite(m.torque_Nm()); };
  rt::Subscriber<msg::TorqueCommand> sub(p, o);
  ASSERT_TRUE(pub.WaitForMatch(1, 10s));
  ASSERT_TRUE(sub.WaitForMatch(1, 10s));
  auto cmd = [](std::uint32_t v, double t) {
    msg::TorqueCommand m;
    m.vehicle_id(v);
    m.axle_index(1);
    m.torque_Nm(t);
    return m;
  };
  ASSERT_TRUE(pub.Write(cmd(1, 100.0)));                                     // other vehicle
  ASSERT_TRUE(pub.Write(cmd(7, std::numeric_limits<double>::quiet_NaN())));  // invalid
  ASSERT_TRUE(pub.Write(cmd(7, 250.0)));
  const auto got = sub.WaitTake(5s);
  ASSERT_TRUE(got.has_value());
  EXPECT_EQ(got->torque_Nm(), 250.0);
  EXPECT_TRUE(pub.WaitForAcknowledgments(5s));
  const auto st = sub.stats();
  EXPECT_EQ(st.received, 3u);
  EXPECT_EQ(st.rejected, 2u);
  EXPECT_EQ(pub.published(), 3u);
}

// Two estimators for one vehicle published identical keys and sequence numbers with different
// values and nobody noticed (issue 18, item 10). The rule: the writer of an instance owns it
// while it writes; a second writer's samples are counted as rival samples and dropped (or
// delivered, for the monitor); gaps in the owner's sequence numbers are counted.
TEST(PubSub, RivalWritersAndSequenceGapsAreCounted) {
  rt::ParticipantConfig c;
  c.domain_id = 173;
  rt::Participant p(c);
  rt::Publisher<msg::AdhesionEstimate> owner(p);
  rt::Publisher<msg::AdhesionEstimate> rival(p);
  rt::Subscriber<msg::AdhesionEstimate>::Options o;
  o.inbox_capacity = 1024;
  rt::Subscriber<msg::AdhesionEstimate> sub(p, o);
  o.deliver_rivals = true;
  rt::Subscriber<msg::AdhesionEstimate> monitor(p, o);
  ASSERT_TRUE(owner.WaitForMatch(2, 10s));
  ASSERT_TRUE(rival.WaitForMatch(2, 10s));
  ASSERT_TRUE(sub.WaitForMatch(2, 10s));
  auto est = [](std::uint64_t seq, double mu) {
    msg::AdhesionEstimate m;
    m.vehicle_id(1);
    m.axle_index(0);
    m.sequence_number(seq);
    m.mu_max(mu);
    return m;
  };
  for (std::uint64_t k : {0, 1, 2, 5, 6}) {  // 3 and 4 missing
    ASSERT_TRUE(owner.Write(est(k, 0.3)));
    ASSERT_TRUE(owner.WaitForAcknowledgments(5s));
    ASSERT_TRUE(rival.Write(est(k, 0.1)));  // same key and sequence, another value
    ASSERT_TRUE(rival.WaitForAcknowledgments(5s));
  }
  std::vector<double> got;
  while (auto m = sub.WaitTake(200ms)) got.push_back(m->mu_max());
  EXPECT_EQ(got, (std::vector<double>{0.3, 0.3, 0.3, 0.3, 0.3}));  // never the rival's values
  EXPECT_EQ(sub.stats().rival_samples, 5u);
  EXPECT_EQ(sub.stats().sequence_gaps, 2u);
  EXPECT_EQ(monitor.TakeAll().size(), 10u);
  EXPECT_EQ(monitor.stats().rival_samples, 5u);
  // Per topic, for the heartbeat.
  const auto totals = p.ReaderIntegrityTotals();
  ASSERT_EQ(totals.size(), 1u);
  EXPECT_EQ(totals[0].topic, std::string(rt::topic::kAdhesionEstimate));
  EXPECT_EQ(totals[0].rival_samples, 10u);
  EXPECT_EQ(totals[0].sequence_gaps, 4u);
}

// A writer that goes away hands its instances over at once: a restarted source is not a rival.
TEST(PubSub, AWriterThatLeftIsSucceededWithoutRivalSamples) {
  rt::ParticipantConfig c;
  c.domain_id = 174;
  rt::Participant p(c);
  rt::Subscriber<msg::AdhesionEstimate> sub(p);
  auto est = [](std::uint64_t seq) {
    msg::AdhesionEstimate m;
    m.vehicle_id(1);
    m.sequence_number(seq);
    return m;
  };
  {
    rt::Publisher<msg::AdhesionEstimate> first(p);
    ASSERT_TRUE(first.WaitForMatch(1, 10s));
    for (std::uint64_t k = 0; k < 3; ++k) ASSERT_TRUE(first.Write(est(k)));
    ASSERT_TRUE(first.WaitForAcknowledgments(5s));
  }
  ASSERT_TRUE(sub.WaitForMatch(0, 1s));
  for (int i = 0; i < 100 && sub.matched() > 0; ++i) std::this_thread::sleep_for(10ms);
  rt::Publisher<msg::AdhesionEstimate> second(p);
  ASSERT_TRUE(second.WaitForMatch(1, 10s));
  for (std::uint64_t k = 0; k < 3; ++k) ASSERT_TRUE(second.Write(est(k)));  // from 0 again
  ASSERT_TRUE(second.WaitForAcknowledgments(5s));
  std::size_t n = 0;
  while (sub.WaitTake(200ms)) ++n;
  EXPECT_EQ(n, 6u);
  EXPECT_EQ(sub.stats().rival_samples, 0u);
  EXPECT_EQ(sub.stats().sequence_gaps, 0u);
}

TEST(PubSub, TopicNameWithAnotherTypeIsRefused) {
  rt::ParticipantConfig c;
  c.domain_id = TestDomain(22);
  rt::Participant p(c);
  rt::Publisher<msg::AxleState> pub(p, "clash", rt::QosClass::kSensor);
  EXPECT_THROW((rt::Subscriber<msg::Heartbeat>(p, "clash", rt::QosClass::kLatched)),
               std::runtime_error);
}

}  // namespace
}  // namespace railtwin::dds_test
