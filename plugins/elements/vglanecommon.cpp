#include "vglanecommon.h"

#include "vgcommon.h"

#include <opencv2/imgproc.hpp>

namespace vgst {

cv::Mat
frame_bgr (GstVideoFrame * frame, cv::Mat & storage)
{
  const vg::FrameView v = frame_view (frame);
  auto plane = [&](int p, int rows, int cols, int type) {
    return cv::Mat (rows, cols, type, const_cast < uint8_t * >(v.planes[p]), size_t (v.strides[p]));
  };
  switch (GST_VIDEO_FRAME_FORMAT (frame)) {
    case GST_VIDEO_FORMAT_BGR:
      /* Not through `storage`: it would keep pointing into this frame. */
      return plane (0, v.height, v.width, CV_8UC3);
    case GST_VIDEO_FORMAT_RGB:
      cv::cvtColor (plane (0, v.height, v.width, CV_8UC3), storage, cv::COLOR_RGB2BGR);
      break;
    case GST_VIDEO_FORMAT_BGRA:
    case GST_VIDEO_FORMAT_BGRx:
      cv::cvtColor (plane (0, v.height, v.width, CV_8UC4), storage, cv::COLOR_BGRA2BGR);
      break;
    case GST_VIDEO_FORMAT_RGBA:
    case GST_VIDEO_FORMAT_RGBx:
      cv::cvtColor (plane (0, v.height, v.width, CV_8UC4), storage, cv::COLOR_RGBA2BGR);
      break;
    case GST_VIDEO_FORMAT_I420: {
      /* Planes with their own strides: gathered into one I420 block. */
      cv::Mat yuv (v.height * 3 / 2, v.width, CV_8U);
      plane (0, v.height, v.width, CV_8U).copyTo (yuv.rowRange (0, v.height));
      const int cw = v.width / 2, ch = v.height / 2;
      cv::Mat u = plane (1, ch, cw, CV_8U), w = plane (2, ch, cw, CV_8U);
      cv::Mat chroma = yuv.rowRange (v.height, v.height + v.height / 2);
      u.clone ().reshape (1, 1).copyTo (chroma.reshape (1, 1).colRange (0, cw * ch));
      w.clone ().reshape (1, 1).copyTo (chroma.reshape (1, 1).colRange (cw * ch, 2 * cw * ch));
      cv::cvtColor (yuv, storage, cv::COLOR_YUV2BGR_I420);
      break;
    }
    case GST_VIDEO_FORMAT_NV12:
      cv::cvtColorTwoPlane (plane (0, v.height, v.width, CV_8U),
          plane (1, v.height / 2, v.width / 2, CV_8UC2), storage, cv::COLOR_YUV2BGR_NV12);
      break;
    default:                   /* GRAY8 */
      cv::cvtColor (plane (0, v.height, v.width, CV_8U), storage, cv::COLOR_GRAY2BGR);
      break;
  }
  return storage;
}

}  // namespace vgst
