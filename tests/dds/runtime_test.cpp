// In-process tests of railtwin::runtime: inbox, QoS profiles, config validation, filters.
#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <stdexcept>
#include <thread>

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
