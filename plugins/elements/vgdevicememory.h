/* Device images as GstMemory (issue 4: the mask stays on the GPU inside the
 * analysis meta). A CUDA stage puts its result (the binarize mask) in a
 * VgDeviceMemory and the mask's GstBuffer holds it like any memory: the
 * meta, queue, tee and buffer copies pass it by reference. A CPU stage that
 * maps it for reading gets it copied down then, once (the copy is kept for
 * every later map); a CUDA stage takes the device pointer and copies
 * nothing. Memories come from their allocator's pool and go back to it when
 * freed, so a stream of frames allocates nothing after its first few.
 *
 * A memory's writer need not wait for its work: it marks the memory written
 * by the work queued on its stream (device_memory_written, a fence), and the
 * readers wait for that work where they read: a CUDA stage's stream on the
 * device (device_memory_pointer_on: nothing waits on the host), the CPU's
 * copy down and the memory's return to the pool on the host. A reader's
 * own work on the memory is done before it lets the memory go (every CUDA
 * stage waits for its stream before its frame moves on).
 *
 * What the device does (allocate, free, copy down, fences) is a
 * VgDeviceBackend: CUDA's in vgcudacommon (cuda_device_backend: a fence is a
 * cudaEvent_t), a host stand-in in the tests. */
#pragma once

#include <gst/gst.h>
#include <gst/video/video.h>

#include <memory>
#include <string>

namespace vgst {

class DeviceBackend {
 public:
  virtual ~DeviceBackend () = default;
  /* nullptr with `error` set when the device has no room. */
  virtual void *alloc (size_t bytes, std::string & error) = 0;
  virtual void free (void *device) = 0;
  /* Copies `bytes` from `device` to `host`, done when it returns. */
  virtual bool download (void *host, const void *device, size_t bytes, std::string & error) = 0;
  /* Fences (a cudaEvent_t on CUDA's): made once a memory, kept with it in
   * the pool. `stream` is the device's queue of work (a cudaStream_t). */
  virtual void *fence_new (std::string & error) = 0;
  virtual void fence_free (void *fence) = 0;
  /* The fence passes when the work queued on `stream` so far is done. */
  virtual bool fence_record (void *fence, void *stream, std::string & error) = 0;
  /* Work queued on `stream` after this waits, on the device, for the fence. */
  virtual bool fence_wait (void *fence, void *stream, std::string & error) = 0;
  /* Returns when the fence has passed (the host waits). */
  virtual bool fence_sync (void *fence, std::string & error) = 0;
  /* What the device pointers are valid in (the GstCudaContext), or nullptr. */
  virtual gconstpointer owner () const { return nullptr; }
};

/* An allocator (a GstAllocator: transfer full) whose memories live on
 * `backend`'s device; at most `pool_size` freed ones are kept for reuse. */
GstAllocator *device_allocator_new (std::shared_ptr<DeviceBackend> backend, guint pool_size = 8);

/* A memory of `size` bytes on the device, from the pool when one of that
 * size is free (its bytes then are the last user's). nullptr with `error`
 * set when the device has no room. Read-only to the CPU: a map for writing fails. */
GstMemory *device_memory_acquire (GstAllocator * allocator, gsize size, std::string & error);

/* The device pointer of a device memory; nullptr for any other memory. For
 * its writer (and tests): nothing waits for the memory's pending writes. */
void *device_memory_pointer (GstMemory * memory);
/* The memory's bytes are being written by the device work queued so far on
 * `stream` (the writer's, in the memory's context): its readers wait for
 * that work. False with `error` when the fence could not be made or
 * recorded (the writer must then wait for its stream itself). */
bool device_memory_written (GstMemory * memory, void *stream, std::string & error);
/* The device pointer for work queued on `stream` (a reader's, in `owner`'s
 * context) after this call: the stream waits, on the device, for the
 * memory's pending writes; nothing waits on the host. nullptr when the
 * memory is no device memory of `owner`'s backend (a pointer is usable only
 * in the context it was allocated in), or, with `error` set, when the wait
 * could not be queued. */
void *device_memory_pointer_on (GstMemory * memory, gconstpointer owner, void *stream, std::string & error);
/* The same for a reader without a stream: the host waits for the memory's
 * pending writes first (nullptr when that fails). */
void *device_memory_pointer_in (GstMemory * memory, gconstpointer owner);

/* How often this allocator allocated on the device and copied down (for tests
 * and the log). */
struct DeviceAllocatorStats {
  guint allocations = 0, downloads = 0, pooled = 0;
  guint fences = 0;       /* fences made (one a memory, kept in the pool) */
  guint host_waits = 0;   /* times the host waited for a memory's pending writes */
  guint device_waits = 0; /* times a reader's stream was made to wait for them */
};
DeviceAllocatorStats device_allocator_stats (GstAllocator * allocator);

/* The frame's gray image on the device, for the CUDA stages after the first
 * (issue 4: the frame goes up once a chain, not once a stage): the first
 * CUDA stage that has it (vgcudabinarize, which makes it from the frame)
 * attaches it to the frame's buffer in a device memory (`gray`, transfer
 * full, width*height bytes, rows packed); the later ones find it. It is
 * tagged as video, size and colourspace, so videoscale and videoconvert drop
 * it (their frame is another image); buffer copies keep it. A frame can have
 * one: a second attach is ignored (false). `owner` is the context the
 * memory lives in. */
bool device_gray_attach (GstBuffer * frame, GstMemory * gray, int width, int height, gconstpointer owner);
/* The device pointer of the frame's gray image when it has one of that size
 * made by `owner` (the GstCudaContext it lives in: a pointer is usable only
 * in its own context), else nullptr; the host waits for its pending writes. */
const void *device_gray_find (GstBuffer * frame, int width, int height, gconstpointer owner);
/* The memory itself (transfer full), for a reader that keeps it after the
 * frame (mapped for reading, it is copied down: the host waits); nullptr
 * when the frame has none of that size made by `owner`. */
GstMemory *device_gray_memory (GstBuffer * frame, int width, int height, gconstpointer owner);
/* Whether the frame has such a gray (nothing waits). */
bool device_gray_present (GstBuffer * frame, int width, int height, gconstpointer owner);
/* The same for work queued on `stream` after this call: the stream waits
 * for its writes on the device (device_memory_pointer_on). */
const void *device_gray_find_on (GstBuffer * frame, int width, int height, gconstpointer owner, void *stream,
    std::string & error);
/* Its meta's API type (tags: video, size, colourspace, orientation). */
GType gray_meta_api ();

}  // namespace vgst
