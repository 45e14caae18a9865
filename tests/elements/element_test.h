// Shared by the element tests: frames rendered with the landing patterns,
// buffers in any of the formats, and GstHarness / bus helpers.
#pragma once

#include <gst/check/gstharness.h>
#include <gst/gst.h>
#include <gst/video/video.h>
#include <gtest/gtest.h>
#include <vguide/vgmeta.h>

#include <opencv2/core.hpp>

#include <memory>
#include <string>
#include <vector>

#include "vision/types.h"

namespace vgtest {

// A white frame with the pattern (field side `side` px) centred at `center`.
cv::Mat scene(vg::Pattern pattern, cv::Size frame, int side, cv::Point2f center);
// The usual test frame: 320x240, a 200 px field in the middle (ring radius 83 px).
cv::Mat default_scene(vg::Pattern pattern);

// The gray image as a buffer of `format` (gray in every colour channel, neutral
// chroma), with PTS `pts`.
GstBuffer* make_buffer(const cv::Mat& gray, GstVideoFormat format, GstClockTime pts = 0);
std::string caps_for(GstVideoFormat format, int width, int height);

// All formats the stages take.
const std::vector<GstVideoFormat>& supported_formats();

// A harness whose element posts on a bus we can read.
struct HarnessDeleter {
  void operator()(GstHarness* h) const { gst_harness_teardown(h); }
};
using Harness = std::unique_ptr<GstHarness, HarnessDeleter>;
Harness harness(const char* description);  // an element name or a parse line
// The bus of the harness's element (set by harness()).
GstBus* bus_of(GstHarness* h);

// The first error (message text + debug) on the bus, "" when none.
std::string first_error(GstBus* bus);
// All warnings' text.
std::string warnings(GstBus* bus);

struct BufferDeleter {
  void operator()(GstBuffer* b) const { gst_buffer_unref(b); }
};
using BufferPtr = std::unique_ptr<GstBuffer, BufferDeleter>;

// The bytes of the buffer's video planes (without padding), to compare frames.
std::vector<guint8> pixels(GstBuffer* buffer, const GstVideoInfo& info);

}  // namespace vgtest
