#include "vgdevicememory.h"

#include <mutex>
#include <vector>

namespace vgst {
namespace {

GST_DEBUG_CATEGORY_STATIC (vg_device_memory_debug);
#define GST_CAT_DEFAULT vg_device_memory_debug

constexpr const char *kMemoryType = "VgDeviceMemory";

struct DeviceMemory {
  GstMemory mem;
  void *device;
  guint8 *host;       /* the copy down, made at the first map for reading */
  bool host_valid;
  void *fence;        /* made at the first write marked, kept with the memory in the pool */
  bool pending;       /* a write marked that the host has not waited for */
  std::mutex *lock;   /* the copy down's and the fence's */
};

struct Pooled {
  void *device;
  guint8 *host;
  void *fence;
  gsize size;
};

struct AllocatorState {
  std::shared_ptr<DeviceBackend> backend;
  guint pool_size = 8;
  std::mutex lock;
  std::vector<Pooled> pool;
  DeviceAllocatorStats stats;
};

}  // namespace
}  // namespace vgst

/* The GObject type: a GstAllocator with the state above. */
typedef struct {
  GstAllocator parent;
  vgst::AllocatorState *state;
} VgDeviceAllocator;

typedef struct {
  GstAllocatorClass parent_class;
} VgDeviceAllocatorClass;

G_DEFINE_TYPE (VgDeviceAllocator, vg_device_allocator, GST_TYPE_ALLOCATOR);

namespace vgst {
namespace {

AllocatorState & state_of (GstAllocator * allocator)
{
  return *reinterpret_cast<VgDeviceAllocator *> (allocator)->state;
}

/* The host waits for the memory's pending writes (under m.lock). */
bool
host_wait (AllocatorState & s, DeviceMemory & m, std::string & error)
{
  if (!m.pending)
    return true;
  if (!s.backend->fence_sync (m.fence, error))
    return false;
  m.pending = false;
  std::lock_guard<std::mutex> count (s.lock);
  ++s.stats.host_waits;
  return true;
}

gpointer
device_map (GstMemory * memory, gsize maxsize, GstMapFlags flags)
{
  (void) maxsize;
  auto *m = reinterpret_cast<DeviceMemory *> (memory);
  if (flags & GST_MAP_WRITE) {
    GST_WARNING ("a device memory is read-only to the CPU");
    return nullptr;
  }
  std::lock_guard<std::mutex> hold (*m->lock);
  if (!m->host_valid) {
    AllocatorState & s = state_of (memory->allocator);
    std::string error;
    if (!host_wait (s, *m, error)) {
      GST_ERROR ("waiting for a device memory's writes failed: %s", error.c_str ());
      return nullptr;
    }
    if (!m->host)
      m->host = static_cast<guint8 *> (g_malloc (memory->maxsize));
    if (!s.backend->download (m->host, m->device, memory->maxsize, error)) {
      GST_ERROR ("copying a device memory down failed: %s", error.c_str ());
      return nullptr;
    }
    m->host_valid = true;
    std::lock_guard<std::mutex> count (s.lock);
    ++s.stats.downloads;
  }
  return m->host;
}

void
device_unmap (GstMemory * memory)
{
  (void) memory;
}

GstMemory *
device_share (GstMemory * memory, gssize offset, gssize size)
{
  (void) memory, (void) offset, (void) size;
  return nullptr;  /* no sub-memories of a device image: GStreamer copies instead */
}

}  // namespace
}  // namespace vgst

static GstMemory *
vg_device_allocator_alloc (GstAllocator * allocator, gsize size, GstAllocationParams * params)
{
  (void) params;
  std::string error;
  GstMemory *m = vgst::device_memory_acquire (allocator, size, error);
  if (!m)
    GST_CAT_ERROR (vgst::vg_device_memory_debug, "%s", error.c_str ());
  return m;
}

static void
vg_device_allocator_free (GstAllocator * allocator, GstMemory * memory)
{
  auto *m = reinterpret_cast<vgst::DeviceMemory *> (memory);
  vgst::AllocatorState & s = vgst::state_of (allocator);
  void *device = m->device;
  guint8 *host = m->host;
  void *fence = m->fence;
  /* No write still pending into a memory that someone may take from the
   * pool (or that is freed). */
  {
    std::lock_guard<std::mutex> hold (*m->lock);
    std::string error;
    if (!vgst::host_wait (s, *m, error))
      GST_CAT_ERROR (vgst::vg_device_memory_debug, "waiting for a freed device memory's writes: %s", error.c_str ());
  }
  bool keep;
  vgst::Pooled evicted{nullptr, nullptr, nullptr, 0};
  {
    std::lock_guard<std::mutex> hold (s.lock);
    keep = s.pool.size () < s.pool_size;
    if (!keep) {
      /* Full: one of another size (frames of another size, gone by) makes
       * room, so the frames' own size stays pooled. */
      for (size_t i = 0; i < s.pool.size (); ++i)
        if (s.pool[i].size != memory->maxsize) {
          evicted = s.pool[i];
          s.pool.erase (s.pool.begin () + long (i));
          keep = true;
          break;
        }
    }
    if (keep) {
      s.pool.push_back ({device, host, fence, memory->maxsize});
      s.stats.pooled = guint (s.pool.size ());
    }
  }
  if (evicted.device) {
    if (evicted.fence)
      s.backend->fence_free (evicted.fence);
    s.backend->free (evicted.device);
    g_free (evicted.host);
  }
  if (!keep) {
    if (fence)
      s.backend->fence_free (fence);
    s.backend->free (device);
    g_free (host);
  }
  delete m->lock;
  g_slice_free (vgst::DeviceMemory, m);
}

static void
vg_device_allocator_finalize (GObject * object)
{
  auto *self = reinterpret_cast<VgDeviceAllocator *> (object);
  for (const vgst::Pooled & p : self->state->pool) {
    if (p.fence)
      self->state->backend->fence_free (p.fence);
    self->state->backend->free (p.device);
    g_free (p.host);
  }
  delete self->state;
  G_OBJECT_CLASS (vg_device_allocator_parent_class)->finalize (object);
}

static void
vg_device_allocator_class_init (VgDeviceAllocatorClass * klass)
{
  GST_ALLOCATOR_CLASS (klass)->alloc = vg_device_allocator_alloc;
  GST_ALLOCATOR_CLASS (klass)->free = vg_device_allocator_free;
  G_OBJECT_CLASS (klass)->finalize = vg_device_allocator_finalize;
  GST_DEBUG_CATEGORY_INIT (vgst::vg_device_memory_debug, "vgdevicememory", 0, "vguide device memory");
}

static void
vg_device_allocator_init (VgDeviceAllocator * self)
{
  auto *alloc = GST_ALLOCATOR (self);
  alloc->mem_type = vgst::kMemoryType;
  alloc->mem_map = vgst::device_map;
  alloc->mem_unmap = vgst::device_unmap;
  alloc->mem_share = vgst::device_share;
  GST_OBJECT_FLAG_SET (self, GST_ALLOCATOR_FLAG_CUSTOM_ALLOC);
  self->state = new vgst::AllocatorState ();
}

namespace vgst {

GstAllocator *
device_allocator_new (std::shared_ptr<DeviceBackend> backend, guint pool_size)
{
  auto *self = static_cast<VgDeviceAllocator *> (g_object_new (vg_device_allocator_get_type (), nullptr));
  gst_object_ref_sink (self);
  self->state->backend = std::move (backend);
  self->state->pool_size = pool_size;
  return GST_ALLOCATOR (self);
}

GstMemory *
device_memory_acquire (GstAllocator * allocator, gsize size, std::string & error)
{
  g_return_val_if_fail (G_TYPE_CHECK_INSTANCE_TYPE (allocator, vg_device_allocator_get_type ()), nullptr);
  AllocatorState & s = state_of (allocator);
  Pooled got{nullptr, nullptr, nullptr, 0};
  {
    std::lock_guard<std::mutex> hold (s.lock);
    for (size_t i = 0; i < s.pool.size (); ++i)
      if (s.pool[i].size == size) {
        got = s.pool[i];
        s.pool.erase (s.pool.begin () + long (i));
        s.stats.pooled = guint (s.pool.size ());
        break;
      }
  }
  if (!got.device) {
    got.device = s.backend->alloc (size, error);
    if (!got.device)
      return nullptr;
    got.size = size;
    std::lock_guard<std::mutex> hold (s.lock);
    ++s.stats.allocations;
  }
  auto *m = g_slice_new0 (DeviceMemory);
  /* Not NO_SHARE: a whole-buffer copy then takes a ref (the memory stays on
   * the device); a part of it, which mem_share refuses, is copied. */
  gst_memory_init (GST_MEMORY_CAST (m), GstMemoryFlags (GST_MEMORY_FLAG_READONLY),
      allocator, nullptr, size, 0, 0, size);
  m->device = got.device;
  m->host = got.host;  /* a pooled copy-down buffer, stale until the next map */
  m->host_valid = false;
  m->fence = got.fence;
  m->pending = false;
  m->lock = new std::mutex ();
  return GST_MEMORY_CAST (m);
}

void *
device_memory_pointer (GstMemory * memory)
{
  if (!memory || !gst_memory_is_type (memory, kMemoryType))
    return nullptr;
  return reinterpret_cast<DeviceMemory *> (memory)->device;
}

bool
device_memory_written (GstMemory * memory, void *stream, std::string & error)
{
  if (!device_memory_pointer (memory)) {
    error = "not a device memory";
    return false;
  }
  auto *m = reinterpret_cast<DeviceMemory *> (memory);
  AllocatorState & s = state_of (memory->allocator);
  std::lock_guard<std::mutex> hold (*m->lock);
  if (!m->fence) {
    m->fence = s.backend->fence_new (error);
    if (!m->fence)
      return false;
    std::lock_guard<std::mutex> count (s.lock);
    ++s.stats.fences;
  }
  if (!s.backend->fence_record (m->fence, stream, error))
    return false;
  m->pending = true;
  m->host_valid = false;
  return true;
}

namespace {

/* The memory's device pointer when it is `owner`'s, else nullptr. */
DeviceMemory *
owned (GstMemory * memory, gconstpointer owner)
{
  if (!device_memory_pointer (memory) || !owner || state_of (memory->allocator).backend->owner () != owner)
    return nullptr;
  return reinterpret_cast<DeviceMemory *> (memory);
}

/* The pointer once `stream` waits for the pending writes (with `stream`) or
 * the host has (without). */
void *
pointer_after_writes (DeviceMemory * m, void *stream, std::string & error)
{
  GstMemory *memory = GST_MEMORY_CAST (m);
  if (!stream) {
    std::lock_guard<std::mutex> hold (*m->lock);
    if (!host_wait (state_of (memory->allocator), *m, error))
      return nullptr;
    return m->device;
  }
  AllocatorState & s = state_of (memory->allocator);
  std::lock_guard<std::mutex> hold (*m->lock);
  if (m->pending) {
    if (!s.backend->fence_wait (m->fence, stream, error))
      return nullptr;
    std::lock_guard<std::mutex> count (s.lock);
    ++s.stats.device_waits;
  }
  return m->device;
}

}  // namespace

void *
device_memory_pointer_on (GstMemory * memory, gconstpointer owner, void *stream, std::string & error)
{
  DeviceMemory *m = owned (memory, owner);
  return m ? pointer_after_writes (m, stream, error) : nullptr;
}

void *
device_memory_pointer_in (GstMemory * memory, gconstpointer owner)
{
  DeviceMemory *m = owned (memory, owner);
  if (!m)
    return nullptr;
  std::string error;
  void *p = pointer_after_writes (m, nullptr, error);
  if (!p)
    GST_ERROR ("waiting for a device memory's writes failed: %s", error.c_str ());
  return p;
}

DeviceAllocatorStats
device_allocator_stats (GstAllocator * allocator)
{
  AllocatorState & s = state_of (allocator);
  std::lock_guard<std::mutex> hold (s.lock);
  return s.stats;
}

namespace {

struct DeviceGrayMeta {
  GstMeta meta;
  GstMemory *gray;
  int width, height;
  gconstpointer owner;
};

gboolean
gray_meta_init (GstMeta * meta, gpointer params, GstBuffer * buffer)
{
  (void) params, (void) buffer;
  auto *m = reinterpret_cast<DeviceGrayMeta *> (meta);
  m->gray = nullptr;
  m->width = m->height = 0;
  m->owner = nullptr;
  return TRUE;
}

void
gray_meta_free (GstMeta * meta, GstBuffer * buffer)
{
  (void) buffer;
  auto *m = reinterpret_cast<DeviceGrayMeta *> (meta);
  if (m->gray)
    gst_memory_unref (m->gray);
  m->gray = nullptr;
}

const GstMetaInfo *gray_meta_info ();

gboolean
gray_meta_transform (GstBuffer * dest, GstMeta * meta, GstBuffer * buffer, GQuark type, gpointer data)
{
  (void) buffer;
  if (!GST_META_TRANSFORM_IS_COPY (type))
    return TRUE;  /* another image (scaled, converted): the gray is not its */
  if (static_cast<GstMetaTransformCopy *> (data)->region)
    return TRUE;  /* a part of the buffer is not the frame */
  auto *m = reinterpret_cast<DeviceGrayMeta *> (meta);
  if (m->gray && !gst_buffer_get_meta (dest, gray_meta_api ()))
    device_gray_attach (dest, gst_memory_ref (m->gray), m->width, m->height, m->owner);
  return TRUE;
}

}  // namespace

GType
gray_meta_api ()
{
  static GType type = 0;
  static const gchar *tags[] = {GST_META_TAG_VIDEO_STR, GST_META_TAG_VIDEO_SIZE_STR,
      GST_META_TAG_VIDEO_COLORSPACE_STR, GST_META_TAG_VIDEO_ORIENTATION_STR, nullptr};
  if (g_once_init_enter (&type))
    g_once_init_leave (&type, gst_meta_api_type_register ("VgDeviceGrayMetaAPI", tags));
  return type;
}

namespace {

const GstMetaInfo *
gray_meta_info ()
{
  static const GstMetaInfo *info = nullptr;
  if (g_once_init_enter (&info)) {
    const GstMetaInfo *i = gst_meta_register (gray_meta_api (), "VgDeviceGrayMeta", sizeof (DeviceGrayMeta),
        gray_meta_init, gray_meta_free, gray_meta_transform);
    g_once_init_leave (&info, i);
  }
  return info;
}

}  // namespace

bool
device_gray_attach (GstBuffer * frame, GstMemory * gray, int width, int height, gconstpointer owner)
{
  if (!gray)
    return false;
  if (gst_buffer_get_meta (frame, gray_meta_api ()) || !device_memory_pointer (gray)
      || gsize (width) * gsize (height) > gray->size) {
    gst_memory_unref (gray);
    return false;
  }
  auto *m = reinterpret_cast<DeviceGrayMeta *> (gst_buffer_add_meta (frame, gray_meta_info (), nullptr));
  if (!m) {
    gst_memory_unref (gray);
    return false;
  }
  m->gray = gray;
  m->width = width;
  m->height = height;
  m->owner = owner;
  return true;
}

namespace {

GstMemory *
gray_memory (GstBuffer * frame, int width, int height, gconstpointer owner)
{
  auto *m = reinterpret_cast<DeviceGrayMeta *> (gst_buffer_get_meta (frame, gray_meta_api ()));
  if (!m || !m->gray || m->width != width || m->height != height || m->owner != owner)
    return nullptr;
  return m->gray;
}

}  // namespace

const void *
device_gray_find (GstBuffer * frame, int width, int height, gconstpointer owner)
{
  GstMemory *gray = gray_memory (frame, width, height, owner);
  if (!gray)
    return nullptr;
  std::string error;
  void *p = pointer_after_writes (reinterpret_cast<DeviceMemory *> (gray), nullptr, error);
  if (!p)
    GST_ERROR ("waiting for the frame's gray failed: %s", error.c_str ());
  return p;
}

GstMemory *
device_gray_memory (GstBuffer * frame, int width, int height, gconstpointer owner)
{
  GstMemory *gray = gray_memory (frame, width, height, owner);
  return gray ? gst_memory_ref (gray) : nullptr;
}

bool
device_gray_present (GstBuffer * frame, int width, int height, gconstpointer owner)
{
  return gray_memory (frame, width, height, owner) != nullptr;
}

const void *
device_gray_find_on (GstBuffer * frame, int width, int height, gconstpointer owner, void *stream,
    std::string & error)
{
  GstMemory *gray = gray_memory (frame, width, height, owner);
  return gray ? pointer_after_writes (reinterpret_cast<DeviceMemory *> (gray), stream, error) : nullptr;
}

}  // namespace vgst
