// MAVLink 2 framing for the two messages vgmavlinksink sends, packed from the
// specification (common.xml / minimal.xml): LANDING_TARGET (#149) and
// HEARTBEAT (#0). A frame is
//   0xFD len incompat compat seq sysid compid msgid(3, LE) payload crc(2, LE)
// with the payload's trailing zero bytes cut (MAVLink 2 truncation, at least
// one byte kept) and the CRC-16/MCRF4XX (X.25) over everything after 0xFD
// followed by the message's CRC_EXTRA byte.
#pragma once

#include <cstddef>
#include <cstdint>
#include <vector>

namespace vg::mavlink {

constexpr uint8_t kStx = 0xFD;
constexpr uint32_t kHeartbeatId = 0;
constexpr uint8_t kHeartbeatCrcExtra = 50;
constexpr uint32_t kLandingTargetId = 149;
constexpr uint8_t kLandingTargetCrcExtra = 200;

// MAV_FRAME and the other enums used here.
constexpr uint8_t kFrameLocalNed = 1;
constexpr uint8_t kFrameBodyFrd = 12;
constexpr uint8_t kTargetVisionFiducial = 2;  // LANDING_TARGET_TYPE_VISION_FIDUCIAL
constexpr uint8_t kTypeOnboardController = 18;  // MAV_TYPE_ONBOARD_CONTROLLER
constexpr uint8_t kAutopilotInvalid = 8;        // MAV_AUTOPILOT_INVALID
constexpr uint8_t kStateActive = 4;             // MAV_STATE_ACTIVE
constexpr uint8_t kCompIdOnboardComputer = 191; // MAV_COMP_ID_ONBOARD_COMPUTER

// CRC-16/MCRF4XX, as MAVLink's crc_accumulate: init 0xFFFF.
uint16_t crc_accumulate(uint8_t byte, uint16_t crc);
uint16_t crc_x25(const uint8_t* data, size_t n, uint16_t crc = 0xFFFF);

struct LandingTarget {
  uint64_t time_usec = 0;
  uint8_t target_num = 0;
  uint8_t frame = kFrameBodyFrd;
  float angle_x = 0, angle_y = 0;  // rad, the target's offset from the image centre
  float distance = 0;              // m
  float size_x = 0, size_y = 0;    // rad, the target's angular size
  // Extensions.
  float x = 0, y = 0, z = 0;       // m, in `frame`
  float q[4] = {1, 0, 0, 0};       // w x y z: the target's orientation
  uint8_t type = kTargetVisionFiducial;
  uint8_t position_valid = 0;
};

struct Heartbeat {
  uint32_t custom_mode = 0;
  uint8_t type = kTypeOnboardController;
  uint8_t autopilot = kAutopilotInvalid;
  uint8_t base_mode = 0;
  uint8_t system_status = kStateActive;
  uint8_t mavlink_version = 3;
};

// The payloads in wire order (fields sorted by size, extensions last), little endian.
std::vector<uint8_t> payload(const LandingTarget& m);  // 60 bytes
std::vector<uint8_t> payload(const Heartbeat& m);      // 9 bytes

// Frames messages with one system and component id and a running sequence.
class Framer {
 public:
  Framer(uint8_t system_id = 1, uint8_t component_id = kCompIdOnboardComputer)
      : system_id_(system_id), component_id_(component_id) {}
  std::vector<uint8_t> frame(const LandingTarget& m) { return frame(kLandingTargetId, kLandingTargetCrcExtra, payload(m)); }
  std::vector<uint8_t> frame(const Heartbeat& m) { return frame(kHeartbeatId, kHeartbeatCrcExtra, payload(m)); }
  std::vector<uint8_t> frame(uint32_t msgid, uint8_t crc_extra, std::vector<uint8_t> payload);
  uint8_t next_sequence() const { return seq_; }

 private:
  uint8_t system_id_, component_id_;
  uint8_t seq_ = 0;
};

}  // namespace vg::mavlink
