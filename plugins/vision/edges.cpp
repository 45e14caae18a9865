#include "edges.h"

#include <opencv2/core/hal/intrin.hpp>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace vg {

void downscale_area(const cv::Mat& src, int factor, cv::Mat& dst) {
  CV_Assert(src.type() == CV_8UC1 && factor >= 2);
  const int w = cvRound(src.cols / double(factor)), h = cvRound(src.rows / double(factor));
  if (w * factor > src.cols || h * factor > src.rows) {  // a last, partial block: OpenCV's own rule
    cv::resize(src, dst, {}, 1.0 / factor, 1.0 / factor, cv::INTER_AREA);
    return;
  }
  dst.create(h, w, CV_8U);
  const float scale = 1.f / float(factor * factor);
  if (factor <= 16) {
    // A block's sum fits 16 bits (16 x 16 x 255): the column sums in short
    // lanes, eight or sixteen a step where the compiler vectorises.
    thread_local std::vector<uint16_t> tls_sums16;
    std::vector<uint16_t>& sums = tls_sums16;
    sums.resize(size_t(src.cols));
    const int n = w * factor;
    for (int y = 0; y < h; ++y) {
      uint16_t* __restrict c = sums.data();
      const uint8_t* __restrict s0 = src.ptr<uint8_t>(y * factor);
      for (int x = 0; x < n; ++x) c[x] = s0[x];
      for (int k = 1; k < factor; ++k) {
        const uint8_t* __restrict s = src.ptr<uint8_t>(y * factor + k);
        for (int x = 0; x < n; ++x) c[x] = uint16_t(c[x] + s[x]);
      }
      uint8_t* d = dst.ptr<uint8_t>(y);
      if (factor == 3) {  // the frame search's at 640x480
        for (int x = 0; x < w; ++x)
          d[x] = cv::saturate_cast<uint8_t>(float(c[3 * x] + c[3 * x + 1] + c[3 * x + 2]) * scale);
        continue;
      }
      for (int x = 0; x < w; ++x) {
        int sum = 0;
        for (int k = 0; k < factor; ++k) sum += c[x * factor + k];
        d[x] = factor == 2 ? uint8_t((sum + 2) >> 2) : cv::saturate_cast<uint8_t>(float(sum) * scale);
      }
    }
    return;
  }
  thread_local std::vector<int> sums;
  sums.assign(size_t(src.cols), 0);
  for (int y = 0; y < h; ++y) {
    std::fill(sums.begin(), sums.end(), 0);
    for (int k = 0; k < factor; ++k) {
      const uint8_t* s = src.ptr<uint8_t>(y * factor + k);
      for (int x = 0; x < w * factor; ++x) sums[size_t(x)] += s[x];
    }
    uint8_t* d = dst.ptr<uint8_t>(y);
    for (int x = 0; x < w; ++x) {
      int sum = 0;
      for (int k = 0; k < factor; ++k) sum += sums[size_t(x * factor + k)];
      d[x] = factor == 2 ? uint8_t((sum + 2) >> 2) : cv::saturate_cast<uint8_t>(float(sum) * scale);
    }
  }
}

namespace {

inline int clamp_row(int y, int h) { return y < 0 ? 0 : y >= h ? h - 1 : y; }

// col[x] += add[x] - sub[x] over a row: the column sums one row further down.
void slide_columns(uint16_t* col, const uint8_t* add, const uint8_t* sub, int w) {
  int x = 0;
#if CV_SIMD128
  for (; x + 16 <= w; x += 16) {
    cv::v_uint16x8 a0, a1, s0, s1;
    cv::v_expand(cv::v_load(add + x), a0, a1);
    cv::v_expand(cv::v_load(sub + x), s0, s1);
    // Modulo 2^16: the sum after both is the true one, which fits.
    cv::v_store(col + x, cv::v_sub_wrap(cv::v_add_wrap(cv::v_load(col + x), a0), s0));
    cv::v_store(col + x + 8, cv::v_sub_wrap(cv::v_add_wrap(cv::v_load(col + x + 8), a1), s1));
  }
#endif
  for (; x < w; ++x) col[x] = uint16_t(col[x] + add[x] - sub[x]);
}

// sums[x] = padded[x] + ... + padded[x + K - 1], x < w: the windows along a
// row of column sums padded by K / 2 repeated values at each end.
template <int K>
void window_sums(const uint16_t* padded, int w, uint16_t* sums) {
  int x = 0;
#if CV_SIMD128
  for (; x + 8 <= w; x += 8) {
    cv::v_uint16x8 s = cv::v_load(padded + x);
    for (int j = 1; j < K; ++j) s = cv::v_add_wrap(s, cv::v_load(padded + x + j));
    cv::v_store(sums + x, s);
  }
#endif
  for (; x < w; ++x) {
    uint16_t s = 0;
    for (int j = 0; j < K; ++j) s = uint16_t(s + padded[x + j]);
    sums[x] = s;
  }
}

void window_sums(const uint16_t* padded, int k, int w, uint16_t* sums) {
  switch (k) {  // the window's width known to the compiler: the loads unrolled
    case 1: std::copy(padded, padded + w, sums); return;
    case 3: window_sums<3>(padded, w, sums); return;
    case 5: window_sums<5>(padded, w, sums); return;
    case 7: window_sums<7>(padded, w, sums); return;
    case 9: window_sums<9>(padded, w, sums); return;
    case 11: window_sums<11>(padded, w, sums); return;
    case 13: window_sums<13>(padded, w, sums); return;
    case 15: window_sums<15>(padded, w, sums); return;
  }
  CV_Error(cv::Error::StsBadArg, "box_mean: a 16-bit window of width " + std::to_string(k));
}

// dst[x] = round(sums[x] / area) = (sums[x] + area / 2) / area.
// 16-bit sums: the division as a multiplication's high half and a shift,
// (t * magic) >> (16 + shift) == t / area for every t a k x k window of bytes
// can give (found by trying each t; the tests compare every k with OpenCV).
struct Divider {
  int k, shift;
  uint16_t magic;
};
constexpr Divider kDividers[] = {{3, 0, 7282},  {5, 1, 5243},  {7, 1, 2675},   {9, 3, 6473},
                                 {11, 3, 4333}, {13, 7, 49637}, {15, 7, 37283}};

void normalise(const uint16_t* sums, int w, int k, uint8_t* dst) {
  const int area = k * k, half = area / 2;
  if (k == 1) {
    for (int x = 0; x < w; ++x) dst[x] = uint8_t(sums[x]);
    return;
  }
  const Divider* d = std::find_if(std::begin(kDividers), std::end(kDividers), [&](const Divider& v) { return v.k == k; });
  CV_Assert(d != std::end(kDividers));
  int x = 0;
#if CV_SIMD128
  const cv::v_uint16x8 magic = cv::v_setall_u16(d->magic), bias = cv::v_setall_u16(uint16_t(half));
  for (; x + 16 <= w; x += 16) {
    const cv::v_uint16x8 a = cv::v_mul_hi(cv::v_load(sums + x) + bias, magic) >> d->shift;
    const cv::v_uint16x8 b = cv::v_mul_hi(cv::v_load(sums + x + 8) + bias, magic) >> d->shift;
    // Each at most 255: a signed pack (one instruction; the unsigned one is not).
    cv::v_store(dst + x, cv::v_pack_u(cv::v_reinterpret_as_s16(a), cv::v_reinterpret_as_s16(b)));
  }
#endif
  for (; x < w; ++x) dst[x] = uint8_t((uint32_t(sums[x]) + uint32_t(half)) / uint32_t(area));
}

// col[x] = the sum of rows -r .. r of column x (the edge rows repeated), for
// a zeroed col: the column sums of row 0's window.
void first_column_sums(const cv::Mat& src, int r, uint16_t* col) {
  for (int i = -r; i <= r; ++i) {
    const uint8_t* row = src.ptr<uint8_t>(clamp_row(i, src.rows));
    for (int x = 0; x < src.cols; ++x) col[x] = uint16_t(col[x] + row[x]);
  }
}

void box_mean_16(const cv::Mat& src, int k, cv::Mat& dst) {
  const int w = src.cols, h = src.rows, r = k / 2;
  // Kept between calls, as the stages keep theirs.
  thread_local std::vector<uint16_t> tls_padded, tls_sums;
  std::vector<uint16_t>& padded = tls_padded;
  std::vector<uint16_t>& sums = tls_sums;
  padded.assign(size_t(w + 2 * r), 0);
  sums.resize(size_t(w));
  uint16_t* col = padded.data() + r;  // the column sums of the window's rows, in place
  first_column_sums(src, r, col);
  for (int y = 0; y < h; ++y) {
    for (int j = 0; j < r; ++j) padded[size_t(j)] = col[0], col[w + j] = col[w - 1];
    window_sums(padded.data(), k, w, sums.data());
    normalise(sums.data(), w, k, dst.ptr<uint8_t>(y));
    if (y + 1 < h)
      slide_columns(col, src.ptr<uint8_t>(clamp_row(y + r + 1, h)), src.ptr<uint8_t>(clamp_row(y - r, h)), w);
  }
}

#if CV_SIMD128
// Windows of 17..31: the column sums (at most 31 x 255) and sums of eight of
// them (at most 63240) still fit 16 bits; the window's sum is kept in 32-bit
// lanes, eight outputs a step, and slides by the next eight column sums in
// and the first eight out. The rounding is OpenCV's: the float product with
// 1 / k^2 rounded to nearest (k^2 is odd, so no sum is half way, and a
// float's error is far below the distance to one).
void box_mean_wide(const cv::Mat& src, int k, cv::Mat& dst) {
  const int w = src.cols, h = src.rows, r = k / 2;
  thread_local std::vector<uint16_t> tls_padded, tls_eights;
  std::vector<uint16_t>& padded = tls_padded;
  std::vector<uint16_t>& eights = tls_eights;
  const int n8 = w + k;  // the sums of eight a row needs: eights[i] = padded[i .. i + 7]
  padded.assign(size_t(n8 + 16), 0);
  eights.resize(size_t(n8 + 16));
  uint16_t* col = padded.data() + r;  // col[x] = padded[x + r]
  first_column_sums(src, r, col);
  const cv::v_float32x4 scale = cv::v_setall_f32(float(1.0 / (k * k)));
  const double scale_d = 1.0 / (k * k);
  for (int y = 0; y < h; ++y) {
    for (int j = 0; j < r; ++j) padded[size_t(j)] = col[0], col[w + j] = col[w - 1];
    const uint16_t* p = padded.data();
    uint16_t* e = eights.data();
    int i = 0;
    for (; i + 8 <= n8; i += 8) {
      cv::v_uint16x8 t = cv::v_load(p + i);
      for (int j = 1; j < 8; ++j) t = cv::v_add_wrap(t, cv::v_load(p + i + j));
      cv::v_store(e + i, t);
    }
    for (; i < n8; ++i) {
      uint16_t t = 0;
      for (int j = 0; j < 8; ++j) t = uint16_t(t + p[i + j]);
      e[i] = t;
    }
    // The windows of outputs 0..7.
    cv::v_uint32x4 lo = cv::v_setzero_u32(), hi = cv::v_setzero_u32();
    int j = 0;
    for (; j + 8 <= k; j += 8) {
      cv::v_uint32x4 a, b;
      cv::v_expand(cv::v_load(e + j), a, b);
      lo += a, hi += b;
    }
    for (; j < k; ++j) {
      cv::v_uint32x4 a, b;
      cv::v_expand(cv::v_load(p + j), a, b);
      lo += a, hi += b;
    }
    uint8_t* d = dst.ptr<uint8_t>(y);
    int x = 0;
    for (; x + 8 <= w; x += 8) {
      const cv::v_int32x4 a = cv::v_round(cv::v_cvt_f32(cv::v_reinterpret_as_s32(lo)) * scale);
      const cv::v_int32x4 b = cv::v_round(cv::v_cvt_f32(cv::v_reinterpret_as_s32(hi)) * scale);
      cv::v_pack_u_store(d + x, cv::v_pack(a, b));
      cv::v_uint32x4 in_lo, in_hi, out_lo, out_hi;
      cv::v_expand(cv::v_load(e + x + k), in_lo, in_hi);
      cv::v_expand(cv::v_load(e + x), out_lo, out_hi);
      lo = lo + in_lo - out_lo;
      hi = hi + in_hi - out_hi;
    }
    for (; x < w; ++x) {
      uint32_t t = 0;
      for (int q = 0; q < k; ++q) t += p[x + q];
      d[x] = cv::saturate_cast<uint8_t>(double(t) * scale_d);
    }
    if (y + 1 < h)
      slide_columns(col, src.ptr<uint8_t>(clamp_row(y + r + 1, h)), src.ptr<uint8_t>(clamp_row(y - r, h)), w);
  }
}
#endif

}  // namespace

void canny_l1(const cv::Mat& dx, const cv::Mat& dy, double low_thresh, double high_thresh, cv::Mat& edges) {
  CV_Assert(dx.type() == CV_16SC1 && dy.type() == CV_16SC1 && dx.size() == dy.size());
  if (low_thresh > high_thresh) std::swap(low_thresh, high_thresh);
  const int low = cvFloor(low_thresh), high = cvFloor(high_thresh);
  const int w = dx.cols, h = dx.rows;
  edges.create(dx.size(), CV_8U);
  // Magnitudes with a zero border (the neighbours outside the image count
  // 0), three rows kept; the map with a border of "no": 0 no, 1 weak peak,
  // 2 edge.
  constexpr uint8_t kNo = 0, kWeak = 1, kEdge = 2;
  const int mw = w + 2;
  thread_local std::vector<int16_t> tls_mag;
  thread_local std::vector<uint8_t> tls_map;
  thread_local std::vector<int> tls_stack;
  std::vector<int16_t>& mag = tls_mag;
  std::vector<uint8_t>& map = tls_map;
  std::vector<int>& stack = tls_stack;
  mag.assign(size_t(3 * mw + 16), 0);
  map.assign(size_t(mw * (h + 2)), kNo);
  stack.clear();
  auto mag_row = [&](int y, int16_t* out) {  // out[-1] and out[w] stay 0
    if (y < 0 || y >= h) {
      std::fill(out, out + w, int16_t(0));
      return;
    }
    const int16_t* gx = dx.ptr<int16_t>(y);
    const int16_t* gy = dy.ptr<int16_t>(y);
    int x = 0;
#if CV_SIMD128
    for (; x + 8 <= w; x += 8)
      cv::v_store(out + x, cv::v_reinterpret_as_s16(cv::v_abs(cv::v_load(gx + x)) + cv::v_abs(cv::v_load(gy + x))));
#endif
    for (; x < w; ++x) out[x] = int16_t(std::abs(gx[x]) + std::abs(gy[x]));
  };
  int16_t* rows[3] = {mag.data() + 1, mag.data() + 1 + mw, mag.data() + 1 + 2 * mw};
  mag_row(-1, rows[0]);
  mag_row(0, rows[1]);
  constexpr int kShift = 15;
  const int tg22 = int(0.4142135623730950488016887242097 * (1 << kShift) + 0.5);
  for (int y = 0; y < h; ++y) {
    mag_row(y + 1, rows[2]);
    const int16_t* up = rows[0];
    const int16_t* m = rows[1];
    const int16_t* down = rows[2];
    const int16_t* gx = dx.ptr<int16_t>(y);
    const int16_t* gy = dy.ptr<int16_t>(y);
    uint8_t* out = map.data() + size_t(y + 1) * mw + 1;
    int x = 0;
#if CV_SIMD128
    const cv::v_int16x8 vlow = cv::v_setall_s16(int16_t(std::max(-32768, std::min(low, 32767))));
    const cv::v_int16x8 vhigh = cv::v_setall_s16(int16_t(std::max(-32768, std::min(high, 32767))));
    const cv::v_int32x4 vtg22 = cv::v_setall_s32(tg22);
    const cv::v_int16x8 one = cv::v_setall_s16(1);
    for (; x + 8 <= w; x += 8) {
      const cv::v_int16x8 c = cv::v_load(m + x);
      const cv::v_int16x8 sx = cv::v_load(gx + x), sy = cv::v_load(gy + x);
      const cv::v_int16x8 ax = cv::v_reinterpret_as_s16(cv::v_abs(sx)), ay = cv::v_reinterpret_as_s16(cv::v_abs(sy));
      // The sector, in 32 bits as OpenCV computes it.
      cv::v_int32x4 ax0, ax1, ay0, ay1;
      cv::v_expand(ax, ax0, ax1);
      cv::v_expand(ay, ay0, ay1);
      const cv::v_int32x4 t22_0 = ax0 * vtg22, t22_1 = ax1 * vtg22;
      const cv::v_int32x4 y0 = ay0 << kShift, y1 = ay1 << kShift;
      const cv::v_int32x4 t67_0 = t22_0 + (ax0 << (kShift + 1)), t67_1 = t22_1 + (ax1 << (kShift + 1));
      const cv::v_int16x8 horizontal = cv::v_pack(cv::v_reinterpret_as_s32(y0 < t22_0), cv::v_reinterpret_as_s32(y1 < t22_1));
      const cv::v_int16x8 vertical = cv::v_pack(cv::v_reinterpret_as_s32(y0 > t67_0), cv::v_reinterpret_as_s32(y1 > t67_1));
      const cv::v_int16x8 negative = (sx ^ sy) < cv::v_setzero_s16();  // the gradient's sign: which diagonal
      const cv::v_int16x8 peak_h = (c > cv::v_load(m + x - 1)) & (c >= cv::v_load(m + x + 1));
      const cv::v_int16x8 peak_v = (c > cv::v_load(up + x)) & (c >= cv::v_load(down + x));
      const cv::v_int16x8 peak_d = cv::v_select(negative, (c > cv::v_load(up + x + 1)) & (c > cv::v_load(down + x - 1)),
                                                (c > cv::v_load(up + x - 1)) & (c > cv::v_load(down + x + 1)));
      const cv::v_int16x8 peak =
          cv::v_select(horizontal, peak_h, cv::v_select(vertical, peak_v, peak_d)) & (c > vlow);
      // 1 for a weak peak, 2 for a strong one.
      const cv::v_int16x8 code = (peak & one) + (peak & (c > vhigh) & one);
      cv::v_pack_u_store(out + x, code);
    }
#endif
    for (; x < w; ++x) {
      const int c = m[x];
      if (c <= low) continue;
      const int xs = gx[x], ys = gy[x];
      const long ax = std::abs(xs), ay = long(std::abs(ys)) << kShift;
      const long t22 = ax * tg22;
      bool peak;
      if (ay < t22) {
        peak = c > m[x - 1] && c >= m[x + 1];
      } else if (ay > t22 + (ax << (kShift + 1))) {
        peak = c > up[x] && c >= down[x];
      } else {
        const int sgn = (xs ^ ys) < 0 ? -1 : 1;
        peak = c > up[x - sgn] && c > down[x + sgn];
      }
      if (peak) out[x] = c > high ? kEdge : kWeak;
    }
    for (int i = 0; i < w; ++i)
      if (out[i] == kEdge) stack.push_back(int((y + 1) * mw + 1 + i));
    std::swap(rows[0], rows[1]);
    std::swap(rows[1], rows[2]);
  }
  // The weak peaks joined to an edge become edges (the border is "no").
  const int around[8] = {-mw - 1, -mw, -mw + 1, -1, 1, mw - 1, mw, mw + 1};
  while (!stack.empty()) {
    const int i = stack.back();
    stack.pop_back();
    for (int d : around)
      if (map[size_t(i + d)] == kWeak) {
        map[size_t(i + d)] = kEdge;
        stack.push_back(i + d);
      }
  }
  for (int y = 0; y < h; ++y) {
    const uint8_t* in = map.data() + size_t(y + 1) * mw + 1;
    uint8_t* e = edges.ptr<uint8_t>(y);
    int x = 0;
#if CV_SIMD128
    const cv::v_uint8x16 two = cv::v_setall_u8(kEdge);
    for (; x + 16 <= w; x += 16) cv::v_store(e + x, cv::v_load(in + x) == two);
#endif
    for (; x < w; ++x) e[x] = in[x] == kEdge ? 255 : 0;
  }
}

void gaussian3(const cv::Mat& src, cv::Mat& dst) {
  CV_Assert(src.type() == CV_8UC1 && !src.empty());
  const int w = src.cols, h = src.rows;
  // How far the view may read beyond itself: a pixel, where the whole image has it.
  cv::Size whole;
  cv::Point ofs;
  src.locateROI(whole, ofs);
  const bool up = ofs.y > 0, down = ofs.y + h < whole.height;
  const bool left = ofs.x > 0, right = ofs.x + w < whole.width;
  dst.create(src.size(), CV_8U);
  CV_Assert(dst.data != src.data);
  thread_local std::vector<uint16_t> tls_col;
  std::vector<uint16_t>& col_buf = tls_col;
  col_buf.resize(size_t(w + 2));
  uint16_t* col = col_buf.data() + 1;  // col[-1 .. w]: the vertical [1 2 1] sums
  for (int y = 0; y < h; ++y) {
    const uint8_t* b = src.ptr<uint8_t>(y);
    const uint8_t* a = y > 0 || up ? b - src.step[0] : b;
    const uint8_t* c = y + 1 < h || down ? b + src.step[0] : b;
    int x = 0;
#if CV_SIMD128
    for (; x + 16 <= w; x += 16) {
      cv::v_uint16x8 a0, a1, b0, b1, c0, c1;
      cv::v_expand(cv::v_load(a + x), a0, a1);
      cv::v_expand(cv::v_load(b + x), b0, b1);
      cv::v_expand(cv::v_load(c + x), c0, c1);
      cv::v_store(col + x, a0 + c0 + (b0 << 1));
      cv::v_store(col + x + 8, a1 + c1 + (b1 << 1));
    }
#endif
    for (; x < w; ++x) col[x] = uint16_t(a[x] + 2 * b[x] + c[x]);
    col[-1] = left ? uint16_t(a[-1] + 2 * b[-1] + c[-1]) : col[0];
    col[w] = right ? uint16_t(a[w] + 2 * b[w] + c[w]) : col[w - 1];
    uint8_t* d = dst.ptr<uint8_t>(y);
    x = 0;
#if CV_SIMD128
    const cv::v_uint16x8 half = cv::v_setall_u16(8);
    for (; x + 16 <= w; x += 16) {
      const cv::v_uint16x8 s0 = cv::v_load(col + x - 1) + cv::v_load(col + x + 1) + (cv::v_load(col + x) << 1);
      const cv::v_uint16x8 s1 = cv::v_load(col + x + 7) + cv::v_load(col + x + 9) + (cv::v_load(col + x + 8) << 1);
      // At most 255 each: a signed pack (one instruction; the unsigned one is not).
      cv::v_store(d + x, cv::v_pack_u(cv::v_reinterpret_as_s16((s0 + half) >> 4),
                                      cv::v_reinterpret_as_s16((s1 + half) >> 4)));
    }
#endif
    for (; x < w; ++x) d[x] = uint8_t((col[x - 1] + 2 * col[x] + col[x + 1] + 8) >> 4);
  }
}

void box_mean(const cv::Mat& src, int k, cv::Mat& dst) {
  CV_Assert(src.type() == CV_8UC1 && k >= 1 && k % 2 == 1 && !src.empty());
  const bool wide = k > 15;
#if CV_SIMD128
  const bool ours = k <= 31;  // binarize's 31 x 31 included: 25% faster than OpenCV's AVX2 here
#else
  const bool ours = !wide;
#endif
  if (!ours) {
    // Column sums past 16 bits: OpenCV's own.
    cv::boxFilter(src, dst, CV_8U, {k, k}, {-1, -1}, true, cv::BORDER_REPLICATE | cv::BORDER_ISOLATED);
    return;
  }
  dst.create(src.size(), CV_8U);
  CV_Assert(dst.data != src.data);
#if CV_SIMD128
  if (wide) {
    box_mean_wide(src, k, dst);
    return;
  }
#endif
  box_mean_16(src, k, dst);
}

}  // namespace vg
