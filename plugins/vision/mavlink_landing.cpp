#include "mavlink_landing.h"

#include <cstring>

namespace vg::mavlink {

namespace {

// MAVLink is little endian, as the machines we run on.
static_assert(__BYTE_ORDER__ == __ORDER_LITTLE_ENDIAN__, "mavlink_landing: big-endian hosts need byte swaps");

template <typename T>
void put(std::vector<uint8_t>& out, T v) {
  const size_t at = out.size();
  out.resize(at + sizeof(T));
  std::memcpy(out.data() + at, &v, sizeof(T));
}

}  // namespace

uint16_t crc_accumulate(uint8_t byte, uint16_t crc) {
  uint8_t tmp = byte ^ uint8_t(crc & 0xFF);
  tmp ^= uint8_t(tmp << 4);
  return uint16_t((crc >> 8) ^ (uint16_t(tmp) << 8) ^ (uint16_t(tmp) << 3) ^ (tmp >> 4));
}

uint16_t crc_x25(const uint8_t* data, size_t n, uint16_t crc) {
  for (size_t i = 0; i < n; ++i) crc = crc_accumulate(data[i], crc);
  return crc;
}

std::vector<uint8_t> payload(const LandingTarget& m) {
  std::vector<uint8_t> p;
  p.reserve(60);
  put(p, m.time_usec);
  put(p, m.angle_x);
  put(p, m.angle_y);
  put(p, m.distance);
  put(p, m.size_x);
  put(p, m.size_y);
  put(p, m.target_num);
  put(p, m.frame);
  put(p, m.x);
  put(p, m.y);
  put(p, m.z);
  for (float v : m.q) put(p, v);
  put(p, m.type);
  put(p, m.position_valid);
  return p;
}

std::vector<uint8_t> payload(const Heartbeat& m) {
  std::vector<uint8_t> p;
  put(p, m.custom_mode);
  put(p, m.type);
  put(p, m.autopilot);
  put(p, m.base_mode);
  put(p, m.system_status);
  put(p, m.mavlink_version);
  return p;
}

std::vector<uint8_t> Framer::frame(uint32_t msgid, uint8_t crc_extra, std::vector<uint8_t> body) {
  while (body.size() > 1 && body.back() == 0) body.pop_back();
  std::vector<uint8_t> f;
  f.reserve(12 + body.size());
  f.push_back(kStx);
  f.push_back(uint8_t(body.size()));
  f.push_back(0);  // incompat_flags: not signed
  f.push_back(0);  // compat_flags
  f.push_back(seq_++);
  f.push_back(system_id_);
  f.push_back(component_id_);
  f.push_back(uint8_t(msgid & 0xFF));
  f.push_back(uint8_t((msgid >> 8) & 0xFF));
  f.push_back(uint8_t((msgid >> 16) & 0xFF));
  f.insert(f.end(), body.begin(), body.end());
  uint16_t crc = crc_x25(f.data() + 1, f.size() - 1);
  crc = crc_accumulate(crc_extra, crc);
  f.push_back(uint8_t(crc & 0xFF));
  f.push_back(uint8_t(crc >> 8));
  return f;
}

}  // namespace vg::mavlink
