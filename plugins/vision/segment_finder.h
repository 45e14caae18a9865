// Stage 3: straight edge segments. Canny and probabilistic Hough inside each
// ellipse (the ellipse is first mapped to a circle of a fixed size, so one set
// of parameters fits every distance and tilt), or over the whole frame.
#pragma once

#include "types.h"

#include <functional>
#include <limits>
#include <optional>
#include <string>

namespace vg {

enum class SegmentScope { Ellipses, Frame, EllipsesThenFrame };
// The whole-frame search's Hough: OpenCV's probabilistic transform
// (cv::HoughLinesP), or the deterministic transform of peaks
// (hough_peak_segments), which a GPU can run too.
enum class FrameHough { Probabilistic, Peaks };

struct SegmentParams {
  SegmentScope scope = SegmentScope::EllipsesThenFrame;
  double canny_low = 0;          // 0 = from the region's contrast
  double canny_high = 0;         // 0 = from the region's contrast
  int hough_threshold = 8;       // votes, in the normalised region
  double hough_angle_step = 2.0; // degrees, Hough's angle resolution in the rings (refine() then fits each segment to its edge); the frame search uses 1
  bool thicken_edges = true;     // dilate a ring's edges before Hough, so a wandering side comes out in one piece
  float min_length = 0.18f;      // fraction of the normalised radius (ellipses) or of min(w, h) / 2 (frame)
  float max_gap = 0.06f;         // same units as min_length
  float region_radius = 0.8f;    // fraction of the outer radius searched (within the ring's hole when it was seen)
  // A ring whose inside is textured (see ring_interior_roughness, geometry.h)
  // holds no pattern: it is not searched. 0 = every ring is searched.
  float max_interior_roughness = 0.07f;
  bool outline_segments = true;
  // Canny and Hough inside the rings; off, the ink outlines' sides alone (a
  // tracked frame, whose ring is where the tracker said: see LandingParams).
  bool ring_hough = true;  // also the straight sides of the ink outlines inside each ring
  int normalized_radius = 48;    // px, the radius an ellipse is resampled to
  int frame_min_edge = 150;      // frame fallback: Canny's high threshold at least this (ink-on-paper edges)
  int frame_max_segments = 48;   // the frame fallback keeps its longest segments
  FrameHough frame_hough = FrameHough::Probabilistic;
  int frame_max_side = 240;      // px, the frame fallback works on the frame scaled to this
  // The frame fallback runs only when an ink region of the binary mask spans
  // at least this fraction of the frame's shorter side (ink_extent): a
  // pattern larger than the frame always does, a textured ground with small
  // distractors rarely. 0 = always.
  float frame_min_extent = 0.5f;
};

// A region of interest: a polygon in fractions of the frame's width and height
// ((0, 0) the top-left corner, (1, 1) the bottom-right); empty = the frame.
using RegionPolygon = std::vector<cv::Point2f>;

// The road ahead of a car's camera: a trapezoid whose bottom edge lies on the
// frame's bottom, `bottom_width` of the frame wide and centred under the
// vanishing point, whose sides run towards the vanishing point, cut at `top`
// of the way from the bottom up to it (1 = the vanishing point itself).
RegionPolygon road_trapezoid(cv::Point2f vanishing_point, float bottom_width, float top);

// "x,y x,y x,y ..." (fractions, at least three points, at most 64) as a
// polygon; an empty string is the whole frame. On a malformed text: nothing,
// and `error` says what is wrong.
std::optional<RegionPolygon> parse_region(const std::string& text, std::string& error);

// The longest side of the bounding box of any 8-connected ink region of
// `mask` (non-zero = ink), in px, measured on the mask pooled into 4 x 4
// cells (a cell is ink when any of its pixels is): at least the exact
// extent, at most 6 px more where regions stay apart in the cells. Counting
// stops once a region reaches `enough`.
int ink_extent(const cv::Mat& mask, int enough = std::numeric_limits<int>::max());

// Hough segments by peaks, deterministic in any order of work: every edge
// pixel of `edges` (CV_8U, nonzero) votes at every angle (rho 1 px, theta 1
// degree, cv::HoughLinesP's table and rounding); a cell with at least
// `threshold` votes that is the largest within kHoughPeakReach cells either
// way (4 degrees, 4 px: an edge's neighbouring cells are that edge again;
// past either end of the angles, the other end's with rho negated; ties to
// the first in scan order) is a line; each edge pixel
// within a pixel across a line belongs to the strongest such line (ties to
// the first in scan order: the probabilistic transform removes a found
// segment's pixels from the votes, this does the like at once); each line is
// walked across the image a pixel at a time, and its runs of the pixels it
// owns with gaps of at most `max_gap` px and at least `min_length` px long
// are its segments, lines in scan order. cuda/kernels/hough_ops.h is the same.
constexpr int kHoughPeakReach = 4;
std::vector<cv::Vec4i> hough_peak_segments(const cv::Mat& edges, int threshold, double min_length, double max_gap);

// A Hough segment (`seg`, the gradients' pixels) moved onto the edge it came
// from, to a fraction of a pixel: at steps of about 1.5 px along it, the
// peak across it of the gradient's component across it (seven samples, a
// parabola through the three about the strongest), then fit_line_robust
// through the peaks (1 px outliers, at least three) and the ends projected
// onto that line. False where there is no such line. The rings' and the
// frame's searches refine every segment so (cuda/kernels/refine_ops.h is the
// same on the device).
bool refine_on_gradients(const cv::Mat& dx, const cv::Mat& dy, const cv::Vec4i& seg, cv::Vec4f& out);

// The straight sides of the ink shapes inside a ring's patch (its own Otsu
// threshold, inverted, inside `disc`; the blobs' outlines and each one's
// polygon): appended to `out` as segments at least `min_length` long. The
// rings' search runs it on each patch (cuda/kernels/outline_ops.h is the
// same on the device).
void outline_edges(const cv::Mat& patch, const cv::Mat& disc, double min_length, std::vector<cv::Vec4i>& out);

// What the rings' search and the decision on its segments read of the frame
// for one ring: ring_patches (the interior's roughness), make_patch (the
// patch's corners reach 1.21 of the larger semi-axis at the defaults),
// segments_from_patches, and LineJoiner::run and PatternMatcher::run on the
// lines found in the ring (the sides refined on the gray, the figure's
// samples): a square about the ring's centre, kRingReadReach of its larger
// semi-axis plus kRingReadPad px either way, clipped to the frame.
// (tests/unit/test_ring_reads.cpp holds every stage to it: the same answers
// with the frame outside blanked.) vgcudasegmentfinder copies only such a
// window of a tracked frame's gray down from the GPU.
constexpr float kRingReadReach = 1.5f;
constexpr int kRingReadPad = 8;
cv::Rect ring_read_box(const Ellipse& ring, cv::Size frame);

class SegmentFinder {
 public:
  explicit SegmentFinder(SegmentParams params = {}, RegionPolygon region = {})
      : params_(params), region_(std::move(region)) {}
  const SegmentParams& params() const { return params_; }
  // Only edges inside the region are searched in the frame, and only rings
  // whose centre lies inside it.
  const RegionPolygon& region() const { return region_; }
  // The rings' search, in three steps so another device can do the
  // per-pixel one: ring_patches says which rings are searched and how (the
  // affine map from a patch of patch_side() px, a circle of
  // normalized_radius, to the ring; the disc searched); make_patch resamples
  // the ring into its patch, blurs it, makes its Sobel gradients and its
  // Canny edges inside the disc (thickened when thicken_edges; none without
  // ring_hough); segments_from_patches finds each patch's segments (Hough,
  // the ink outlines, each refined on the gradients) in the frame's pixels.
  struct RingPatch {
    int ellipse = 0;          // the ring's index
    cv::Matx23d to_image;     // patch -> frame
    cv::Mat disc;             // CV_8U, 255 where the patch is searched
    cv::Mat blurred, dx, dy;  // the resampled patch, blurred (CV_8U); its gradients (CV_16S)
    cv::Mat edges;            // CV_8U, 255 = edge (empty without ring_hough)
    // Hough's segments on the edges when another device found them
    // (cv::HoughLinesP's, in its order); segments_from_patches then runs no Hough.
    std::vector<cv::Vec4i> lines;
    bool lines_given = false;
    // The ink outlines' sides (outline_edges') when another device found
    // them; the blurred patch is then not needed.
    std::vector<cv::Vec4i> outline_lines;
    bool outlines_given = false;
    // The refined segments (refine_on_gradients' of the Hough lines, then of
    // the outlines' sides, those it drops left out) when another device made
    // them; segments_from_patches then needs neither the gradients nor the lines.
    std::vector<cv::Vec4f> refined;
    bool refined_given = false;
  };
  int patch_half() const;
  int patch_side() const { return 2 * patch_half() + 1; }
  // Whether ring_read_box bounds this finder's reads: its patches reach no
  // further into the frame than the defaults' (region_radius and
  // patch_half() / normalized_radius no larger), which the box was measured
  // for (tests/unit/test_ring_reads.cpp).
  bool reads_within_ring_read_boxes() const;
  // `roughness`, when given, holds each ellipse's ring_interior_roughness
  // as another device measured it (the gray is then not read here).
  std::vector<RingPatch> ring_patches(const cv::Mat& gray, const std::vector<Ellipse>& ellipses,
                                      const std::vector<float>* roughness = nullptr) const;
  void make_patch(const cv::Mat& gray, RingPatch& patch) const;
  std::vector<Segment> segments_from_patches(const cv::Mat& gray, std::vector<RingPatch>& patches) const;
  // Stands in for make_patch on every patch (another device's).
  using PatchFunc = std::function<void(std::vector<RingPatch>& patches)>;
  // Segments inside each ellipse, tagged with the ellipse's index.
  std::vector<Segment> in_ellipses(const cv::Mat& gray, const std::vector<Ellipse>& ellipses,
                                   const PatchFunc& patches_elsewhere = {},
                                   const std::vector<float>* roughness = nullptr) const;
  // Segments over the whole frame, tagged kFrameRegion: frame_edges, then
  // segments_from_edges.
  std::vector<Segment> in_frame(const cv::Mat& gray) const;
  // Whether the frame fallback is worth running on a frame with this binary
  // mask (frame_min_extent); true without a mask.
  bool frame_search_wanted(const cv::Mat& mask) const;

  // The frame search's per-pixel work, which another device may do instead:
  // the frame scaled down by a whole factor (to frame_max_side), a 5x5
  // Gaussian, Sobel gradients, Canny (thresholds from the gradients unless
  // set) and the region of interest.
  struct FrameEdges {
    int factor = 1;     // the frame is `factor` times the edges' size
    cv::Size size;      // the edges' and gradients' size (frame_edges sets it)
    cv::Mat dx, dy;     // CV_16S Sobel gradients of the blurred, scaled frame
    cv::Mat edges;      // CV_8U, 255 = edge, inside the region
    // The Hough's segments (edges' pixels), when another device made them
    // (frame_hough Peaks): segments_from_edges then takes these.
    std::optional<std::vector<cv::Vec4i>> lines;
    // With `lines`, each one's refine_on_gradients, line for line, when
    // another device refined them too (ok = false: dropped): the gradients
    // are then not needed.
    struct Refined {
      cv::Vec4f segment;
      bool ok;
    };
    std::optional<std::vector<Refined>> refined;
  };
  int frame_factor(cv::Size frame) const;
  // The region of interest at the edges' size (CV_8U, 255 inside); empty: none.
  cv::Mat frame_region(cv::Size edges_size) const;
  // Canny's thresholds for these gradients, as the frame search picks them.
  void frame_thresholds(const cv::Mat& dx, const cv::Mat& dy, double& low, double& high) const;
  FrameEdges frame_edges(const cv::Mat& gray) const;
  // Hough on the edges, each segment refined on the gradients, in frame pixels.
  std::vector<Segment> segments_from_edges(FrameEdges& edges) const;

 private:
  SegmentParams params_;
  RegionPolygon region_;
};

}  // namespace vg
