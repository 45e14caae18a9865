// MAVLink 2 framing of LANDING_TARGET and HEARTBEAT, byte by byte against
// the specification. (tests/elements/test_mavlink_sink.cpp decodes the sink's
// output with node-mavlink, a decoder written elsewhere.)
#include "vision/mavlink_landing.h"

#include <gtest/gtest.h>

#include <cstring>

namespace {

using namespace vg::mavlink;

float float_at(const std::vector<uint8_t>& b, size_t at) {
  float v;
  std::memcpy(&v, b.data() + at, 4);
  return v;
}

TEST(Mavlink, CrcIsMcrf4xx) {
  // The CRC catalogue's check value for CRC-16/MCRF4XX.
  const char* check = "123456789";
  EXPECT_EQ(crc_x25(reinterpret_cast<const uint8_t*>(check), 9), 0x6F91);
}

TEST(Mavlink, LandingTargetPayloadInWireOrder) {
  LandingTarget m;
  m.time_usec = 0x0102030405060708ull;
  m.angle_x = 0.25f;
  m.angle_y = -0.5f;
  m.distance = 12.5f;
  m.size_x = 0.1f;
  m.size_y = 0.2f;
  m.target_num = 3;
  m.frame = kFrameBodyFrd;
  m.x = 1.f, m.y = 2.f, m.z = 3.f;
  m.position_valid = 1;
  const auto p = payload(m);
  ASSERT_EQ(p.size(), 60u);
  EXPECT_EQ(p[0], 0x08);
  EXPECT_EQ(p[7], 0x01);
  EXPECT_FLOAT_EQ(float_at(p, 8), 0.25f);
  EXPECT_FLOAT_EQ(float_at(p, 12), -0.5f);
  EXPECT_FLOAT_EQ(float_at(p, 16), 12.5f);
  EXPECT_FLOAT_EQ(float_at(p, 24), 0.2f);
  EXPECT_EQ(p[28], 3);
  EXPECT_EQ(p[29], 12);
  EXPECT_FLOAT_EQ(float_at(p, 30), 1.f);
  EXPECT_FLOAT_EQ(float_at(p, 38), 3.f);
  EXPECT_FLOAT_EQ(float_at(p, 42), 1.f);  // q.w
  EXPECT_EQ(p[58], kTargetVisionFiducial);
  EXPECT_EQ(p[59], 1);
}

TEST(Mavlink, FrameHeaderTruncationAndCrcExtra) {
  Framer framer(7, 42);
  const auto f = framer.frame(Heartbeat{});
  // Heartbeat payload: custom_mode 0, type 18, autopilot 8, base_mode 0, status 4, version 3.
  const std::vector<uint8_t> expected_head = {0xFD, 9, 0, 0, 0, 7, 42, 0, 0, 0};
  ASSERT_EQ(f.size(), 10u + 9u + 2u);
  EXPECT_EQ(std::vector<uint8_t>(f.begin(), f.begin() + 10), expected_head);
  uint16_t crc = crc_x25(f.data() + 1, f.size() - 3);
  crc = crc_accumulate(kHeartbeatCrcExtra, crc);
  EXPECT_EQ(f[f.size() - 2], crc & 0xFF);
  EXPECT_EQ(f[f.size() - 1], crc >> 8);

  // Trailing zeros are cut: from x to position_valid all zero, the frame byte (12) ends it.
  LandingTarget m;
  m.type = 0;
  m.position_valid = 0;
  m.q[0] = 0;
  m.distance = 1.f;
  const auto t = framer.frame(m);
  EXPECT_EQ(t[1], 30u);  // up to the frame field
  EXPECT_EQ(t[4], 1u);   // sequence advances
  EXPECT_EQ(t[7], 149u);
}

}  // namespace
