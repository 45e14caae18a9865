// Device memories (plugins/elements/vgdevicememory.h) with a stand-in device
// in host memory, so that what the CUDA stages rely on is checked without a
// GPU: a mask held on the device in the analysis meta is copied down once,
// at the first read, whoever reads it and however often; the CPU cannot
// write it; freed memories go back to the pool and are reused, so frames
// after the first allocate nothing; the pool is bounded; the meta passes
// the mask by reference through buffer copies; the device's failures are
// errors, not stale bytes. The stand-in device runs its work later, as a GPU
// does (a queue a stream, run when waited for), so that a memory marked
// written by queued work is checked to be read after that work by every
// reader: a CUDA stage's stream (waiting on the device, the host not), the
// CPU's copy down and the pool's next user (the host waiting).
#include "elements/vgdevicememory.h"

#include <vguide/vgmeta.h>

#include <gst/gst.h>
#include <gtest/gtest.h>

#include <cstring>
#include <functional>
#include <memory>
#include <set>
#include <vector>

namespace {

// A stand-in device's stream: work queued, run in order when waited for.
struct FakeStream {
  std::vector<std::function<void()>> queue;
  size_t done = 0;
  void run_to(size_t n) {
    while (done < n && done < queue.size()) queue[done++]();
  }
  void run_all() { run_to(queue.size()); }
};

// A fence: a place in a stream's queue.
struct FakeFence {
  FakeStream* stream = nullptr;
  size_t at = 0;
};

// A device that is host memory, counting what is asked of it.
struct FakeDevice : vgst::DeviceBackend {
  int allocs = 0, frees = 0, downloads = 0;
  bool fail_download = false;
  std::set<void*> live;
  gconstpointer context = nullptr;  // what its pointers are valid in
  gconstpointer owner() const override { return context; }
  void* alloc(size_t bytes, std::string& error) override {
    if (bytes > (1u << 26)) {
      error = "out of device memory";
      return nullptr;
    }
    ++allocs;
    void* p = g_malloc(bytes);
    live.insert(p);
    return p;
  }
  void free(void* device) override {
    ++frees;
    live.erase(device);
    g_free(device);
  }
  bool download(void* host, const void* device, size_t bytes, std::string& error) override {
    if (fail_download) {
      error = "the device fell off the bus";
      return false;
    }
    ++downloads;
    std::memcpy(host, device, bytes);
    return true;
  }
  int fences_made = 0, fences_freed = 0, host_syncs = 0, stream_waits = 0;
  bool fail_fence = false;
  void* fence_new(std::string& error) override {
    if (fail_fence) {
      error = "no events left";
      return nullptr;
    }
    ++fences_made;
    return new FakeFence;
  }
  void fence_free(void* fence) override {
    ++fences_freed;
    delete static_cast<FakeFence*>(fence);
  }
  bool fence_record(void* fence, void* stream, std::string&) override {
    auto* f = static_cast<FakeFence*>(fence);
    f->stream = static_cast<FakeStream*>(stream);
    f->at = f->stream->queue.size();
    return true;
  }
  bool fence_wait(void* fence, void* stream, std::string&) override {
    ++stream_waits;
    const FakeFence f = *static_cast<FakeFence*>(fence);
    static_cast<FakeStream*>(stream)->queue.push_back([f] { f.stream->run_to(f.at); });
    return true;
  }
  bool fence_sync(void* fence, std::string&) override {
    ++host_syncs;
    const auto* f = static_cast<FakeFence*>(fence);
    f->stream->run_to(f->at);
    return true;
  }
};

struct DeviceMemoryTest : ::testing::Test {
  void SetUp() override {
    gst_init(nullptr, nullptr);
    device = std::make_shared<FakeDevice>();
    allocator = vgst::device_allocator_new(device, 4);
  }
  void TearDown() override { gst_object_unref(allocator); }

  // A "device" result: the memory's device bytes written as a kernel would.
  GstMemory* result(gsize size, uint8_t value) {
    std::string error;
    GstMemory* m = vgst::device_memory_acquire(allocator, size, error);
    EXPECT_NE(m, nullptr) << error;
    std::memset(vgst::device_memory_pointer(m), value, size);
    return m;
  }

  // A result written by work queued on `stream` (a kernel not yet run), the
  // memory marked written there.
  GstMemory* queued_result(FakeStream& stream, gsize size, uint8_t value) {
    GstMemory* m = result(size, 0);
    uint8_t* p = static_cast<uint8_t*>(vgst::device_memory_pointer(m));
    stream.queue.push_back([p, size, value] { std::memset(p, value, size); });
    std::string error;
    EXPECT_TRUE(vgst::device_memory_written(m, &stream, error)) << error;
    return m;
  }

  std::shared_ptr<FakeDevice> device;
  GstAllocator* allocator = nullptr;
};

}  // namespace

TEST_F(DeviceMemoryTest, ReadsCopyDownOnceAndSeeTheDevicesBytes) {
  GstMemory* m = result(640 * 480, 255);
  EXPECT_EQ(device->downloads, 0) << "nothing comes down until someone reads";
  for (int i = 0; i < 3; ++i) {
    GstMapInfo info;
    ASSERT_TRUE(gst_memory_map(m, &info, GST_MAP_READ));
    ASSERT_EQ(info.size, gsize(640 * 480));
    EXPECT_EQ(info.data[0], 255);
    EXPECT_EQ(info.data[640 * 480 - 1], 255);
    EXPECT_NE(info.data, vgst::device_memory_pointer(m)) << "a host copy, not the device's memory";
    gst_memory_unmap(m, &info);
  }
  EXPECT_EQ(device->downloads, 1);
  gst_memory_unref(m);
}

TEST_F(DeviceMemoryTest, TheCpuCannotWriteIt) {
  GstMemory* m = result(100, 7);
  GstMapInfo info;
  EXPECT_FALSE(gst_memory_map(m, &info, GST_MAP_WRITE));
  EXPECT_FALSE(gst_memory_map(m, &info, GST_MAP_READWRITE));
  EXPECT_EQ(device->downloads, 0);
  gst_memory_unref(m);
}

TEST_F(DeviceMemoryTest, FramesAfterTheFirstAllocateNothing) {
  void* first = nullptr;
  for (int frame = 0; frame < 50; ++frame) {
    GstMemory* m = result(640 * 480, uint8_t(frame));
    if (frame == 0) first = vgst::device_memory_pointer(m);
    EXPECT_EQ(vgst::device_memory_pointer(m), first) << "frame " << frame << ": the pooled memory";
    GstMapInfo info;
    ASSERT_TRUE(gst_memory_map(m, &info, GST_MAP_READ));
    EXPECT_EQ(info.data[12345], uint8_t(frame)) << "frame " << frame << ": this frame's bytes, not a stale copy";
    gst_memory_unmap(m, &info);
    gst_memory_unref(m);
  }
  EXPECT_EQ(device->allocs, 1);
  EXPECT_EQ(vgst::device_allocator_stats(allocator).allocations, 1u);
  EXPECT_EQ(vgst::device_allocator_stats(allocator).downloads, 50u);
}

TEST_F(DeviceMemoryTest, ThePoolIsBoundedAndEverythingIsFreedAtTheEnd) {
  std::vector<GstMemory*> held;
  for (int i = 0; i < 10; ++i) held.push_back(result(4096, 1));  // ten frames in flight at once
  EXPECT_EQ(device->allocs, 10);
  for (GstMemory* m : held) gst_memory_unref(m);
  EXPECT_EQ(vgst::device_allocator_stats(allocator).pooled, 4u) << "the allocator keeps at most 4";
  EXPECT_EQ(device->frees, 6);
  gst_object_unref(allocator);  // the pool goes with the allocator
  allocator = vgst::device_allocator_new(device, 4);
  EXPECT_EQ(device->frees, 10);
  EXPECT_TRUE(device->live.empty());
}

TEST_F(DeviceMemoryTest, AFullPoolMakesRoomForTheFramesOwnSize) {
  // Frames of one size, then of another (a resolution change): the old
  // size's pooled memories make room, so the new size is reused, not
  // allocated every frame.
  std::vector<GstMemory*> held;
  for (int i = 0; i < 4; ++i) held.push_back(result(4096, 1));
  for (GstMemory* m : held) gst_memory_unref(m);
  EXPECT_EQ(vgst::device_allocator_stats(allocator).pooled, 4u);
  for (int frame = 0; frame < 20; ++frame) gst_memory_unref(result(8192, 2));
  EXPECT_EQ(vgst::device_allocator_stats(allocator).allocations, 5u) << "4 of the first size, 1 of the second";
  EXPECT_EQ(vgst::device_allocator_stats(allocator).pooled, 4u);
  EXPECT_EQ(device->frees, 1) << "one of the old size let go for it";
}

TEST_F(DeviceMemoryTest, ADevicePointerIsGivenOnlyInItsOwnContext) {
  // A CUDA stage reads the mask where it lies only when it lives in its own
  // GstCudaContext (vgcudaellipsefinder); another context's gets its copy down.
  static const int here = 0, elsewhere = 0;
  device->context = &here;
  GstMemory* m = result(1000, 3);
  EXPECT_EQ(vgst::device_memory_pointer_in(m, &here), vgst::device_memory_pointer(m));
  EXPECT_NE(vgst::device_memory_pointer_in(m, &here), nullptr);
  EXPECT_EQ(vgst::device_memory_pointer_in(m, &elsewhere), nullptr);
  EXPECT_EQ(vgst::device_memory_pointer_in(m, nullptr), nullptr);
  GstMemory* plain = gst_allocator_alloc(nullptr, 64, nullptr);
  EXPECT_EQ(vgst::device_memory_pointer_in(plain, &here), nullptr) << "system memory has no device pointer";
  gst_memory_unref(plain);
  gst_memory_unref(m);
}

TEST_F(DeviceMemoryTest, OtherSizesAndOtherMemoriesAreTold) {
  GstMemory* a = result(1000, 1);
  gst_memory_unref(a);
  GstMemory* b = result(2000, 2);  // another size: a fresh allocation, not the pooled one
  EXPECT_EQ(device->allocs, 2);
  gst_memory_unref(b);
  GstMemory* plain = gst_allocator_alloc(nullptr, 64, nullptr);
  EXPECT_EQ(vgst::device_memory_pointer(plain), nullptr) << "system memory has no device pointer";
  gst_memory_unref(plain);
  std::string error;
  EXPECT_EQ(vgst::device_memory_acquire(allocator, gsize(1) << 27, error), nullptr);
  EXPECT_NE(error.find("out of device memory"), std::string::npos) << error;
}

TEST_F(DeviceMemoryTest, AFailedCopyDownIsAnErrorNotStaleBytes) {
  GstMemory* m = result(256, 9);
  device->fail_download = true;
  GstMapInfo info;
  EXPECT_FALSE(gst_memory_map(m, &info, GST_MAP_READ));
  device->fail_download = false;
  ASSERT_TRUE(gst_memory_map(m, &info, GST_MAP_READ)) << "the next read tries again";
  EXPECT_EQ(info.data[255], 9);
  gst_memory_unmap(m, &info);
  gst_memory_unref(m);
}

TEST_F(DeviceMemoryTest, TheMetaPassesTheDeviceMaskByReference) {
  // A frame whose analysis meta holds a device mask, copied (as queue, tee
  // and writable buffers copy): both see the mask, one copy down for both.
  GstBuffer* frame = gst_buffer_new_allocate(nullptr, 64 * 48, nullptr);
  VgAnalysisMeta* meta = vg_analysis_meta_get_or_add(frame);
  ASSERT_NE(meta, nullptr);
  GstBuffer* mask = gst_buffer_new();
  gst_buffer_append_memory(mask, result(64 * 48, 255));
  ASSERT_TRUE(vg_analysis_meta_set_mask(meta, mask, 64, 48, 64));
  gst_buffer_unref(mask);
  GstBuffer* copy = gst_buffer_copy(frame);
  int seen = 0;
  for (GstBuffer* b : {frame, copy}) {
    const VgAnalysisMeta* m = gst_buffer_get_vg_analysis_meta(b);
    ASSERT_NE(m, nullptr);
    GstBuffer* got = nullptr;
    gint w = 0, h = 0, stride = 0;
    ASSERT_TRUE(vg_analysis_meta_get_mask(m, &got, &w, &h, &stride, nullptr, nullptr));
    EXPECT_EQ(w, 64);
    EXPECT_EQ(h, 48);
    EXPECT_NE(vgst::device_memory_pointer(gst_buffer_peek_memory(got, 0)), nullptr) << "still on the device";
    GstMapInfo info;
    ASSERT_TRUE(gst_buffer_map(got, &info, GST_MAP_READ));
    EXPECT_EQ(info.data[64 * 47 + 63], 255);
    gst_buffer_unmap(got, &info);
    ++seen;
  }
  EXPECT_EQ(seen, 2);
  EXPECT_EQ(device->downloads, 1);
  // A copy of the mask buffer itself (gst_buffer_copy, make_writable) shares
  // the device memory: nothing comes down for it.
  GstBuffer* got = nullptr;
  ASSERT_TRUE(vg_analysis_meta_get_mask(gst_buffer_get_vg_analysis_meta(frame), &got, nullptr, nullptr, nullptr,
                                        nullptr, nullptr));
  GstBuffer* mask_copy = gst_buffer_copy(got);
  EXPECT_EQ(vgst::device_memory_pointer(gst_buffer_peek_memory(mask_copy, 0)),
            vgst::device_memory_pointer(gst_buffer_peek_memory(got, 0)));
  gst_buffer_unref(mask_copy);
  EXPECT_EQ(device->downloads, 1);
  gst_buffer_unref(copy);
  gst_buffer_unref(frame);
}

TEST_F(DeviceMemoryTest, TheDeviceGrayTravelsWithTheFrameNotWithAnotherImage) {
  static const int context_a = 0, context_b = 0;  // two contexts: only their addresses matter
  const void* const kOwner = &context_a;
  GstBuffer* frame = gst_buffer_new_allocate(nullptr, 64 * 48, nullptr);
  EXPECT_EQ(vgst::device_gray_find(frame, 64, 48, kOwner), nullptr) << "none until a CUDA stage attaches it";
  GstMemory* gray = result(64 * 48, 77);
  const void* on_device = vgst::device_memory_pointer(gray);
  ASSERT_TRUE(vgst::device_gray_attach(frame, gray, 64, 48, kOwner));
  EXPECT_EQ(vgst::device_gray_find(frame, 64, 48, kOwner), on_device);
  EXPECT_EQ(vgst::device_gray_find(frame, 32, 24, kOwner), nullptr) << "another size is another image";
  EXPECT_EQ(vgst::device_gray_find(frame, 64, 48, &context_b), nullptr) << "another context cannot use the pointer";
  EXPECT_FALSE(vgst::device_gray_attach(frame, result(64 * 48, 1), 64, 48, kOwner)) << "one a frame";
  EXPECT_FALSE(vgst::device_gray_attach(frame, gst_allocator_alloc(nullptr, 64 * 48, nullptr), 64, 48, kOwner))
      << "only device memory";
  // Copies (queue, tee, a writable buffer) keep it...
  GstBuffer* copy = gst_buffer_copy(frame);
  EXPECT_EQ(vgst::device_gray_find(copy, 64, 48, kOwner), on_device);
  // ...a part of the buffer is not the frame.
  GstBuffer* part = gst_buffer_copy_region(frame, GST_BUFFER_COPY_ALL, 0, 100);
  EXPECT_EQ(vgst::device_gray_find(part, 64, 48, kOwner), nullptr);
  gst_buffer_unref(part);
  // ...a scaled or converted image does not get it.
  GstBuffer* scaled = gst_buffer_new_allocate(nullptr, 32 * 24, nullptr);
  GstMeta* meta = gst_buffer_get_meta(frame, vgst::gray_meta_api());
  ASSERT_NE(meta, nullptr);
  GstVideoMetaTransform scale{nullptr, nullptr};
  EXPECT_TRUE(meta->info->transform_func(scaled, meta, frame, gst_video_meta_transform_scale_get_quark(), &scale));
  EXPECT_EQ(vgst::device_gray_find(scaled, 64, 48, kOwner), nullptr);
  EXPECT_EQ(vgst::device_gray_find(scaled, 32, 24, kOwner), nullptr);
  EXPECT_TRUE(gst_meta_api_type_has_tag(vgst::gray_meta_api(), g_quark_from_string(GST_META_TAG_VIDEO_COLORSPACE_STR)))
      << "videoconvert drops it";
  gst_buffer_unref(scaled);
  gst_buffer_unref(copy);
  gst_buffer_unref(frame);
  EXPECT_EQ(device->downloads, 0) << "the gray never came down";
}

TEST_F(DeviceMemoryTest, AReaderStreamWaitsOnTheDeviceForTheMarkedWrite) {
  static const int here = 0;
  device->context = &here;
  FakeStream writer, reader;
  GstMemory* m = queued_result(writer, 4096, 200);
  const auto* raw = static_cast<const uint8_t*>(vgst::device_memory_pointer(m));
  EXPECT_EQ(raw[0], 0) << "the stand-in runs work late, as a GPU does";
  std::string error;
  const auto* p = static_cast<const uint8_t*>(vgst::device_memory_pointer_on(m, &here, &reader, error));
  ASSERT_EQ(p, raw) << error;
  int seen = -1;
  reader.queue.push_back([&] { seen = p[4095]; });  // the reader's kernel
  reader.run_all();
  EXPECT_EQ(seen, 200) << "the reader's work ran after the writer's";
  EXPECT_EQ(device->stream_waits, 1);
  EXPECT_EQ(device->host_syncs, 0) << "nothing waited on the host";
  EXPECT_EQ(vgst::device_allocator_stats(allocator).device_waits, 1u);
  EXPECT_EQ(vgst::device_allocator_stats(allocator).host_waits, 0u);
  gst_memory_unref(m);
}

TEST_F(DeviceMemoryTest, WithoutTheWaitAReaderWouldSeeStaleBytes) {
  // The stand-in's own check: a reader that skips the wait reads before the write lands.
  FakeStream writer, reader;
  GstMemory* m = queued_result(writer, 64, 7);
  const auto* p = static_cast<const uint8_t*>(vgst::device_memory_pointer(m));
  int seen = -1;
  reader.queue.push_back([&] { seen = p[0]; });
  reader.run_all();
  EXPECT_EQ(seen, 0);
  gst_memory_unref(m);  // the pool's return waits for the write
  EXPECT_EQ(writer.done, writer.queue.size());
}

TEST_F(DeviceMemoryTest, TheCpuCopyDownWaitsForTheMarkedWrite) {
  FakeStream writer;
  GstMemory* m = queued_result(writer, 640 * 480, 9);
  GstMapInfo info;
  ASSERT_TRUE(gst_memory_map(m, &info, GST_MAP_READ));
  EXPECT_EQ(info.data[640 * 480 - 1], 9) << "the host waited for the write, then copied down";
  gst_memory_unmap(m, &info);
  ASSERT_TRUE(gst_memory_map(m, &info, GST_MAP_READ));
  gst_memory_unmap(m, &info);
  EXPECT_EQ(device->host_syncs, 1) << "one wait";
  EXPECT_EQ(device->downloads, 1) << "one copy down";
  gst_memory_unref(m);
  EXPECT_EQ(device->host_syncs, 1) << "the write waited for is not waited for again";
}

TEST_F(DeviceMemoryTest, AStageWithoutAStreamWaitsOnTheHost) {
  static const int here = 0;
  device->context = &here;
  FakeStream writer;
  GstMemory* m = queued_result(writer, 128, 33);
  const auto* p = static_cast<const uint8_t*>(vgst::device_memory_pointer_in(m, &here));
  ASSERT_NE(p, nullptr);
  EXPECT_EQ(p[127], 33) << "the write landed before the pointer was given";
  EXPECT_EQ(device->host_syncs, 1);
  gst_memory_unref(m);
}

TEST_F(DeviceMemoryTest, APooledMemoryHasNoWritePendingAndKeepsItsFence) {
  FakeStream writer, reader;
  static const int here = 0;
  device->context = &here;
  for (int frame = 0; frame < 50; ++frame) {
    GstMemory* m = queued_result(writer, 1000, uint8_t(frame + 1));
    std::string error;
    const auto* p = static_cast<const uint8_t*>(vgst::device_memory_pointer_on(m, &here, &reader, error));
    ASSERT_NE(p, nullptr) << error;
    int seen = -1;
    reader.queue.push_back([&] { seen = p[500]; });
    reader.run_all();
    EXPECT_EQ(seen, frame + 1) << "frame " << frame;
    gst_memory_unref(m);
    EXPECT_EQ(writer.done, writer.queue.size()) << "frame " << frame << ": back in the pool with nothing pending";
  }
  EXPECT_EQ(device->allocs, 1);
  EXPECT_EQ(device->fences_made, 1) << "one fence, kept with the memory in the pool";
  EXPECT_EQ(vgst::device_allocator_stats(allocator).fences, 1u);
  EXPECT_EQ(device->stream_waits, 50);
  gst_object_unref(allocator);
  allocator = vgst::device_allocator_new(device, 4);
  EXPECT_EQ(device->fences_freed, 1) << "the fence goes with its memory";
}

TEST_F(DeviceMemoryTest, TheDeviceGrayIsReadAfterItsWrite) {
  static const int context = 0;
  device->context = &context;
  FakeStream writer, reader;
  GstBuffer* frame = gst_buffer_new_allocate(nullptr, 64 * 48, nullptr);
  ASSERT_TRUE(vgst::device_gray_attach(frame, queued_result(writer, 64 * 48, 61), 64, 48, &context));
  std::string error;
  const auto* p = static_cast<const uint8_t*>(vgst::device_gray_find_on(frame, 64, 48, &context, &reader, error));
  ASSERT_NE(p, nullptr) << error;
  int seen = -1;
  reader.queue.push_back([&] { seen = p[64 * 48 - 1]; });
  reader.run_all();
  EXPECT_EQ(seen, 61);
  EXPECT_EQ(device->host_syncs, 0);
  EXPECT_EQ(static_cast<const uint8_t*>(vgst::device_gray_find(frame, 64, 48, &context)), p);
  EXPECT_EQ(device->host_syncs, 1) << "a stage without a stream: the host waits";
  gst_buffer_unref(frame);
}

TEST_F(DeviceMemoryTest, AFenceThatCannotBeMadeIsAnError) {
  device->fail_fence = true;
  FakeStream writer;
  GstMemory* m = result(64, 1);
  std::string error;
  EXPECT_FALSE(vgst::device_memory_written(m, &writer, error));
  EXPECT_NE(error.find("no events left"), std::string::npos) << error;
  GstMemory* plain = gst_allocator_alloc(nullptr, 64, nullptr);
  error.clear();
  EXPECT_FALSE(vgst::device_memory_written(plain, &writer, error));
  EXPECT_FALSE(error.empty());
  gst_memory_unref(plain);
  gst_memory_unref(m);
}
