// QoS per topic as docs/telemetry.md documents it, read back from live Cyclone entities (dds_get_qos), and
// the generated loopback configuration accepted by Cyclone.
#include <gtest/gtest.h>
#include <unistd.h>

#include "focrt/telemetry/dds_config.hpp"
#include "focrt/telemetry/endpoint.hpp"

namespace ft = focrt::telemetry;

namespace {

// The table from docs/telemetry.md, written out independently of qos_for().
struct Expected {
  ft::TopicKind kind;
  bool reliable;
  bool transient_local;
  std::int32_t depth;
  bool xcdr1_only;
};
constexpr Expected kDocumented[] = {
    {ft::TopicKind::kMotorStates, true, false, 1000, false},
    {ft::TopicKind::kJointState, true, false, 1000, true},
    {ft::TopicKind::kMotorCommands, true, false, 1000, false},
    {ft::TopicKind::kJointCommands, true, false, 1000, false},
    {ft::TopicKind::kSupervisorStatus, true, true, 1, false},
    {ft::TopicKind::kFaultEvent, true, true, 1, false},
    {ft::TopicKind::kLoopStats, false, false, 1, false},
    {ft::TopicKind::kSetpoints, true, false, 1, false},
};

ft::DdsConfig test_config() {
  ft::DdsConfig c;
  c.domain_id = 41;  // a domain no other test uses
  return c;
}

template <class T>
ft::EntityQos writer_qos(const ft::Participant& p, ft::TopicKind kind) {
  std::string error;
  const std::string name = "rt/focrt/qos_test_" + std::to_string(getpid()) + "/" + ft::short_name(kind);
  auto w = ft::Writer<T>::create(p, name, ft::qos_for(kind), &error);
  EXPECT_TRUE(w.has_value()) << error;
  if (!w) return {};
  return ft::entity_qos(w->handle());
}

ft::EntityQos qos_of(const ft::Participant& p, ft::TopicKind kind) {
  switch (kind) {
    case ft::TopicKind::kMotorStates:
      return writer_qos<focrt_msg_MotorStates>(p, kind);
    case ft::TopicKind::kJointState:
      return writer_qos<sensor_msgs_msg_dds__JointState_>(p, kind);
    case ft::TopicKind::kMotorCommands:
      return writer_qos<focrt_msg_MotorCommands>(p, kind);
    case ft::TopicKind::kJointCommands:
      return writer_qos<focrt_msg_JointCommands>(p, kind);
    case ft::TopicKind::kSupervisorStatus:
      return writer_qos<focrt_msg_SupervisorStatus>(p, kind);
    case ft::TopicKind::kFaultEvent:
      return writer_qos<focrt_msg_FaultEvent>(p, kind);
    case ft::TopicKind::kLoopStats:
      return writer_qos<focrt_msg_LoopStats>(p, kind);
    case ft::TopicKind::kSetpoints:
      return writer_qos<focrt_msg_Setpoints>(p, kind);
  }
  return {};
}

}  // namespace

TEST(TelemetryQos, EveryTopicsWriterCarriesTheDocumentedQos) {
  std::string error;
  auto p = ft::Participant::create(test_config(), &error);
  ASSERT_TRUE(p.has_value()) << error;
  for (const Expected& e : kDocumented) {
    SCOPED_TRACE(ft::short_name(e.kind));
    const ft::EntityQos q = qos_of(*p, e.kind);
    ASSERT_TRUE(q.ok);
    EXPECT_EQ(q.spec.reliable, e.reliable);
    EXPECT_EQ(q.spec.transient_local, e.transient_local);
    EXPECT_EQ(q.spec.depth, e.depth);
    EXPECT_EQ(q.spec.xcdr1_only, e.xcdr1_only);
  }
}

TEST(TelemetryQos, ReaderCreatedWithASpecReportsThatSpec) {
  std::string error;
  auto p = ft::Participant::create(test_config(), &error);
  ASSERT_TRUE(p.has_value()) << error;
  ft::QosSpec spec;
  spec.reliable = true;
  spec.depth = 777;
  auto r = ft::Reader<focrt_msg_MotorStates>::create(*p, "rt/focrt/qos_reader/motor_states", spec, &error);
  ASSERT_TRUE(r.has_value()) << error;
  const ft::EntityQos q = ft::entity_qos(r->handle());
  ASSERT_TRUE(q.ok);
  EXPECT_TRUE(q.spec.reliable);
  EXPECT_EQ(q.spec.depth, 777);
  EXPECT_FALSE(q.spec.transient_local);
}

TEST(TelemetryQos, StateDepthComesFromTheDeployment) {
  EXPECT_EQ(ft::qos_for(ft::TopicKind::kMotorStates, 250).depth, 250);
  EXPECT_EQ(ft::qos_for(ft::TopicKind::kSupervisorStatus, 250).depth, 1);
}

TEST(DdsConfig, DefaultIsLoopbackUnicastOnly) {
  const std::string xml = ft::cyclone_config_xml(ft::DdsConfig{});
  EXPECT_NE(xml.find("<NetworkInterface name=\"lo\"/>"), std::string::npos) << xml;
  EXPECT_NE(xml.find("<AllowMulticast>false</AllowMulticast>"), std::string::npos) << xml;
  EXPECT_NE(xml.find("<ParticipantIndex>auto</ParticipantIndex>"), std::string::npos) << xml;
  EXPECT_NE(xml.find("<Peer address=\"127.0.0.1\"/>"), std::string::npos) << xml;
  EXPECT_NE(xml.find("<MaxAutoParticipantIndex>64</MaxAutoParticipantIndex>"), std::string::npos) << xml;
}

TEST(DdsConfig, AddressInterfaceUsesAddressAttributeAndIsEscaped) {
  ft::DdsConfig c;
  c.interfaces = {"192.168.1.5", "eth\"0"};
  const std::string xml = ft::cyclone_config_xml(c);
  EXPECT_NE(xml.find("<NetworkInterface address=\"192.168.1.5\"/>"), std::string::npos) << xml;
  EXPECT_NE(xml.find("name=\"eth&quot;0\""), std::string::npos) << xml;
}

TEST(DdsConfig, OverrideIsPassedThroughVerbatim) {
  ft::DdsConfig c;
  c.cyclone_config_override = "file:///etc/cyclone.xml";
  EXPECT_EQ(ft::cyclone_config_xml(c), "file:///etc/cyclone.xml");
}

TEST(DdsConfig, NonexistentInterfaceFailsParticipantCreationWithAReason) {
  ft::DdsConfig c;
  c.domain_id = 42;
  c.interfaces = {"no-such-if0"};
  std::string error;
  EXPECT_FALSE(ft::Participant::create(c, &error).has_value());
  EXPECT_NE(error.find("domain 42"), std::string::npos) << error;
}

TEST(TopicNames, FocrtTopicsLiveUnderTheRobotAndJointStatesUseTheRos2Name) {
  EXPECT_EQ(ft::dds_topic_name(ft::TopicKind::kMotorStates, "quad"), "rt/focrt/quad/motor_states");
  EXPECT_EQ(ft::dds_topic_name(ft::TopicKind::kFaultEvent, "quad"), "rt/focrt/quad/faults");
  EXPECT_EQ(ft::dds_topic_name(ft::TopicKind::kJointState, "quad"), "rt/joint_states");
  for (ft::TopicKind k : ft::kAllTopicKinds) EXPECT_EQ(ft::kind_from_short_name(ft::short_name(k)), k);
}
