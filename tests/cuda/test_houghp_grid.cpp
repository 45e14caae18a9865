// cv::HoughLinesP as the device runs it (cuda/kernels/houghp_ops.h), on the
// CPU: with one lane, and with several lanes as threads that meet at each
// step as a warp's lanes do, against cv::HoughLinesP itself -- the same
// segments in the same order -- on random edges, drawn lines, and the ring
// patches' edges that the segment finder hands to Hough.
#include "kernels/houghp_ops.h"
#include "patch_scenes.h"
#include "scene/scene.h"
#include "vision/segment_finder.h"

#include <gtest/gtest.h>
#include <opencv2/imgproc.hpp>

#include <algorithm>
#include <condition_variable>
#include <mutex>
#include <random>
#include <string>
#include <thread>
#include <vector>

namespace ops = vg::cuda_ops;

namespace {

struct Config {
  double theta_deg;
  int threshold;
  double min_length, max_gap;
};

// The host's preparation, as the kernel's: the mask and the points in scan order.
void prepare(const cv::Mat& edges, std::vector<uint8_t>& mask, std::vector<int>& points) {
  mask.assign(edges.total(), 0);
  points.clear();
  for (int y = 0; y < edges.rows; ++y)
    for (int x = 0; x < edges.cols; ++x)
      if (edges.at<uint8_t>(y, x)) {
        mask[size_t(y * edges.cols + x)] = 1;
        points.push_back(y * edges.cols + x);
      }
}

std::vector<cv::Vec4i> to_vec4(const std::vector<ops::HoughPSegment>& s, int n) {
  std::vector<cv::Vec4i> out;
  for (int k = 0; k < n; ++k) out.emplace_back(s[size_t(k)].x0, s[size_t(k)].y0, s[size_t(k)].x1, s[size_t(k)].y1);
  return out;
}

// What the kernel has before the transform: the grid, the table, the
// mask, the points and a zeroed accumulator.
struct Setup {
  ops::HoughPGrid g;
  std::vector<float> table;
  std::vector<uint8_t> mask;
  std::vector<int> points, acc;
  Setup(const cv::Mat& edges, const Config& s)
      : g(ops::houghp_grid(edges.cols, edges.rows, s.theta_deg * CV_PI / 180.0, s.threshold, s.min_length,
                           s.max_gap)),
        table(size_t(2 * g.numangle)),
        acc(size_t(ops::houghp_cells(g)), 0) {
    ops::make_houghp_table(s.theta_deg * CV_PI / 180.0, g.numangle, table.data());
    prepare(edges, mask, points);
  }
};

// Votes: int (the global-memory kernel's) or int16_t (the shared-memory one's).
template <class Votes = int>
std::vector<cv::Vec4i> one_lane(const cv::Mat& edges, const Config& s, int capacity, int* returned = nullptr) {
  Setup u(edges, s);
  std::vector<ops::HoughPSegment> out(static_cast<size_t>(capacity));
  std::vector<Votes> acc(u.acc.size(), 0);
  const int n = ops::houghp_lines(u.g, u.table.data(), u.mask.data(), u.points.data(), int(u.points.size()),
                                  acc.data(), out.data(), capacity, ops::OneLane{});
  if (returned) *returned = n;
  return to_vec4(out, std::min(n, capacity));
}

// Lanes as threads: a barrier for sync(), and strongest() through a shared
// table between two barriers.
class Barrier {
 public:
  explicit Barrier(int n) : n_(n) {}
  void wait() {
    std::unique_lock<std::mutex> lock(m_);
    const long gen = gen_;
    if (++waiting_ == n_) {
      waiting_ = 0;
      ++gen_;
      cv_.notify_all();
    } else {
      cv_.wait(lock, [&] { return gen_ != gen; });
    }
  }

 private:
  std::mutex m_;
  std::condition_variable cv_;
  int n_, waiting_ = 0;
  long gen_ = 0;
};

struct ThreadLanes {
  int id, count;
  Barrier* barrier;
  std::vector<std::pair<int, int>>* table;
  int lane() const { return id; }
  int lanes() const { return count; }
  void sync() const { barrier->wait(); }
  void strongest(int& votes, int& n) const {
    (*table)[size_t(id)] = {votes, n};
    barrier->wait();
    for (const auto& [v, a] : *table)
      if (v > votes || (v == votes && a < n)) votes = v, n = a;
    barrier->wait();  // read before the next step writes
  }
};

// A block's threads for the batched transform: a barrier for sync(), and
// strongest() and least() through a shared table between two barriers.
struct Published {
  bool good = false;
  int end_x[2] = {0, 0}, end_y[2] = {0, 0};
};

struct ThreadBlock : ThreadLanes {
  // The first `walkers` threads walk the line (a warp of the block on the
  // device), meeting at their own barrier; publish() tells the rest.
  int walkers;
  ThreadLanes walk;
  Published* box;
  bool walks() const { return id < walkers; }
  const ThreadLanes& walker() const { return walk; }
  void publish(bool& good, int* end_x, int* end_y) const {
    barrier->wait();  // the walkers are done
    if (id == 0) {
      box->good = good;
      for (int k = 0; k < 2; ++k) box->end_x[k] = end_x[k], box->end_y[k] = end_y[k];
    }
    barrier->wait();
    good = box->good;
    for (int k = 0; k < 2; ++k) end_x[k] = box->end_x[k], end_y[k] = box->end_y[k];
    barrier->wait();  // read before the next line's
  }
  int least(int v) const {
    (*table)[size_t(id)] = {v, 0};
    barrier->wait();
    int m = v;
    for (const auto& entry : *table) m = std::min(m, entry.first);
    barrier->wait();
    return m;
  }
};

// The batched transform (houghp_lines_batched) with `threads` threads, the
// pixels ordered first (houghp_order); Votes as one_lane's.
template <class Votes = int>
std::vector<cv::Vec4i> batched(const cv::Mat& edges, const Config& s, int threads, int capacity = 4096,
                               int* returned = nullptr) {
  Setup u(edges, s);
  std::vector<int> order(u.points.size());
  ops::houghp_order(u.points.data(), int(u.points.size()), order.data());
  std::vector<Votes> acc(u.acc.size(), 0);
  std::vector<int> cells(size_t(ops::kHoughBatch) * size_t(u.g.numangle)), votes(cells.size());
  std::vector<ops::HoughPSegment> out(static_cast<size_t>(capacity));
  Barrier barrier(threads);
  const int walkers = std::min(threads, 2);
  Barrier walk_barrier(walkers);
  std::vector<std::pair<int, int>> shared(static_cast<size_t>(threads)), walk_shared(static_cast<size_t>(walkers));
  Published box;
  std::vector<int> found(static_cast<size_t>(threads), -1);
  std::vector<std::thread> pool;
  for (int l = 0; l < threads; ++l)
    pool.emplace_back([&, l] {
      const ThreadBlock block{{l, threads, &barrier, &shared}, walkers, {l, walkers, &walk_barrier, &walk_shared}, &box};
      found[size_t(l)] = ops::houghp_lines_batched(u.g, u.table.data(), u.mask.data(), order.data(),
                                                   int(order.size()), acc.data(), cells.data(), votes.data(),
                                                   out.data(), capacity, block);
    });
  for (auto& t : pool) t.join();
  for (int l = 1; l < threads; ++l) EXPECT_EQ(found[size_t(l)], found[0]) << "thread " << l;
  if (returned) *returned = found[0];
  return to_vec4(out, std::min(found[0], capacity));
}

std::vector<cv::Vec4i> many_lanes(const cv::Mat& edges, const Config& s, int lanes) {
  Setup u(edges, s);
  std::vector<ops::HoughPSegment> out(1024);
  Barrier barrier(lanes);
  std::vector<std::pair<int, int>> shared(static_cast<size_t>(lanes));
  std::vector<int> found(static_cast<size_t>(lanes), -1);
  std::vector<std::thread> threads;
  for (int l = 0; l < lanes; ++l)
    threads.emplace_back([&, l] {
      found[size_t(l)] = ops::houghp_lines(u.g, u.table.data(), u.mask.data(), u.points.data(),
                                           int(u.points.size()), u.acc.data(), out.data(), 1024,
                                           ThreadLanes{l, lanes, &barrier, &shared});
    });
  for (auto& t : threads) t.join();
  for (int l = 1; l < lanes; ++l) EXPECT_EQ(found[size_t(l)], found[0]) << "lane " << l;
  return to_vec4(out, std::min(found[0], 1024));
}

std::vector<cv::Vec4i> opencv(const cv::Mat& edges, const Config& s) {
  std::vector<cv::Vec4i> lines;
  cv::HoughLinesP(edges, lines, 1.0, s.theta_deg * CV_PI / 180.0, s.threshold, s.min_length, s.max_gap);
  return lines;
}

// The same lines in the same order; how many.
int expect_same(const std::vector<cv::Vec4i>& got, const std::vector<cv::Vec4i>& want, const std::string& where) {
  EXPECT_EQ(got.size(), want.size()) << where;
  for (size_t k = 0; k < std::min(got.size(), want.size()); ++k) EXPECT_EQ(got[k], want[k]) << where << " line " << k;
  return int(want.size());
}

// Random edge pixels, drawn lines and arcs, as edges look.
cv::Mat random_edges(cv::Size size, std::mt19937& rng) {
  cv::Mat e = cv::Mat::zeros(size, CV_8U);
  std::uniform_int_distribution<int> ux(0, size.width - 1), uy(0, size.height - 1);
  const int lines = 3 + int(rng() % 10);
  for (int k = 0; k < lines; ++k)
    cv::line(e, {ux(rng), uy(rng)}, {ux(rng), uy(rng)}, cv::Scalar(255), 1 + int(rng() % 2));
  cv::circle(e, {ux(rng), uy(rng)}, 5 + int(rng() % 30), cv::Scalar(255), 1);
  const int dots = int(e.total() / 60);
  for (int k = 0; k < dots; ++k) e.at<uint8_t>(uy(rng), ux(rng)) = 255;
  return e;
}

}  // namespace

TEST(CudaHoughPGrid, OneLaneIsHoughLinesPOnRandomEdges) {
  std::mt19937 rng(11);
  const Config setups[] = {{2.0, 8, 8.64, 2.88}, {1.0, 24, 20.0, 3.0}, {1.0, 10, 5.0, 0.0}, {3.0, 15, 12.4, 6.5}};
  int lines_seen = 0;
  for (int t = 0; t < 60; ++t) {
    const cv::Size size = t % 3 == 0 ? cv::Size(83, 83) : (t % 3 == 1 ? cv::Size(213, 160) : cv::Size(57, 91));
    const cv::Mat e = random_edges(size, rng);
    for (const Config& s : setups) {
      lines_seen += expect_same(one_lane(e, s, 4096), opencv(e, s),
                                "image " + std::to_string(t) + " theta " + std::to_string(s.theta_deg));
    }
  }
  EXPECT_GE(lines_seen, 2000);
}

TEST(CudaHoughPGrid, OneLaneIsHoughLinesPOnTheRingPatches) {
  const vg::LandingParams params;
  const vg::SegmentParams& sp = params.segments;
  const int rn = sp.normalized_radius;
  const Config s{sp.hough_angle_step, sp.hough_threshold, sp.min_length * rn, sp.max_gap * rn};
  int patches = 0, lines_seen = 0;
  vg::test::for_each_ring_patch(params, 8, [&](uint32_t seed, const vg::SegmentFinder::RingPatch& patch) {
    lines_seen += expect_same(one_lane(patch.edges, s, 4096), opencv(patch.edges, s), "seed " + std::to_string(seed));
    expect_same(one_lane<int16_t>(patch.edges, s, 4096), opencv(patch.edges, s),
                "16-bit votes, seed " + std::to_string(seed));
    ++patches;
  });
  EXPECT_GE(patches, 8);
  EXPECT_GE(lines_seen, 60);
}

TEST(CudaHoughPGrid, LanesSharingTheAnglesGiveOneLanesLines) {
  std::mt19937 rng(3);
  const Config setups[] = {{2.0, 8, 8.64, 2.88}, {1.0, 12, 10.0, 3.0}};
  int lines_seen = 0;
  for (int t = 0; t < 6; ++t) {
    const cv::Mat e = random_edges(t % 2 ? cv::Size(83, 83) : cv::Size(120, 90), rng);
    for (const Config& s : setups)
      for (int lanes : {3, 8}) {
        lines_seen += expect_same(many_lanes(e, s, lanes), opencv(e, s),
                                  "image " + std::to_string(t) + " lanes " + std::to_string(lanes));
      }
  }
  EXPECT_GE(lines_seen, 100);
}

TEST(CudaHoughPGrid, AWarpsThirtyTwoLanesGiveOneLanesLines) {
  // As the kernel runs it: 32 lanes, most with nothing to vote at 90
  // angles but two or three each.
  std::mt19937 rng(17);
  const cv::Mat e = random_edges({83, 83}, rng);
  const Config s{2.0, 8, 8.64, 2.88};
  EXPECT_GE(expect_same(many_lanes(e, s, 32), opencv(e, s), "32 lanes"), 5);
}

TEST(CudaHoughPGrid, MoreLinesThanRoomSaysSo) {
  std::mt19937 rng(8);
  const cv::Mat e = random_edges({213, 160}, rng);
  const Config s{1.0, 10, 5.0, 2.0};
  const auto all = opencv(e, s);
  ASSERT_GE(all.size(), 6u);
  int n = 0;
  const auto first = one_lane(e, s, 5, &n);
  EXPECT_EQ(n, 6);  // capacity + 1: there were more
  ASSERT_EQ(first.size(), 5u);
  for (size_t k = 0; k < 5; ++k) EXPECT_EQ(first[k], all[k]);
  one_lane(e, s, int(all.size()), &n);
  EXPECT_EQ(n, int(all.size()));
}

TEST(CudaHoughPGrid, EveryVoteFallsInTheAccumulatorsRows) {
  // The accumulator keeps only the rhos pixels reach (acc_base, acc_rows):
  // every pixel's vote at every angle lands inside it, on the patches', the
  // frame search's and odd sizes.
  const std::pair<cv::Size, double> grids[] = {{{83, 83}, 2.0},   {{213, 160}, 1.0}, {{240, 135}, 1.0},
                                               {{960, 540}, 1.0}, {{1, 1}, 1.0},     {{3, 250}, 1.0},
                                               {{250, 3}, 3.0},   {{57, 91}, 0.5}};
  for (const auto& [size, theta_deg] : grids) {
    const ops::HoughPGrid g = ops::houghp_grid(size.width, size.height, theta_deg * CV_PI / 180.0, 10, 5, 2);
    std::vector<float> table(size_t(2 * g.numangle));
    ops::make_houghp_table(theta_deg * CV_PI / 180.0, g.numangle, table.data());
    ASSERT_GE(g.acc_base, 0);
    ASSERT_LE(g.acc_base + g.acc_rows, g.numrho) << "within cv::HoughLinesP's own rows";
    long lowest = 1L << 40, highest = -1;
    for (int n = 0; n < g.numangle; ++n)
      for (int y = 0; y < size.height; ++y)
        for (int x = 0; x < size.width; ++x) {
          const long cell = ops::houghp_cell(table.data(), g, x, y, n) - long(n) * g.acc_rows;
          lowest = std::min(lowest, cell);
          highest = std::max(highest, cell);
        }
    EXPECT_GE(lowest, 0) << size;
    EXPECT_LT(highest, g.acc_rows) << size;
  }
}

TEST(CudaHoughPGrid, OneLaneIsHoughLinesPOnTheFrameSearchsEdges) {
  // The frame search's Hough (1 degree, three times the threshold) on
  // close-range frames' edges, with 16-bit votes as the shared-memory kernel.
  const vg::SegmentFinder finder;
  const vg::SegmentParams& sp = finder.params();
  int frames = 0, lines_seen = 0;
  for (cv::Size size : {cv::Size(640, 480), cv::Size(1920, 1080)})
    for (uint32_t seed = 1; seed <= 3; ++seed) {
      vg::media::SceneParams p;
      p.frame = size;
      p.pattern = seed % 2 ? vg::Pattern::Cross : vg::Pattern::Triangles;
      p.diameter_px = 1.2f * float(size.height);
      p.center = {0.5f * float(size.width), 0.5f * float(size.height)};
      p.rotation_deg = 17.f * float(seed);
      p.noise_sigma = 3.f;
      p.distractors = 6;
      p.seed = seed;
      cv::Mat gray;
      cv::cvtColor(vg::media::render_scene(p).image, gray, cv::COLOR_BGR2GRAY);
      const vg::SegmentFinder::FrameEdges e = finder.frame_edges(gray);
      const double unit = 0.5 * std::min(e.edges.cols, e.edges.rows);
      const Config s{1.0, sp.hough_threshold * 3, sp.min_length * unit, sp.max_gap * unit};
      ASSERT_TRUE(ops::houghp_fits_int16(ops::houghp_grid(e.edges.cols, e.edges.rows, CV_PI / 180.0, s.threshold,
                                                          s.min_length, s.max_gap)));
      const std::string where = std::to_string(size.width) + " seed " + std::to_string(seed);
      lines_seen += expect_same(one_lane<int16_t>(e.edges, s, 4096), opencv(e.edges, s), where);
      ++frames;
    }
  EXPECT_EQ(frames, 6);
  EXPECT_GE(lines_seen, 100);
}

TEST(CudaHoughPGrid, TheBatchedTransformIsHoughLinesP) {
  // A block's threads voting a batch of pixels at once, with one thread and
  // with several: cv::HoughLinesP's lines in its order, on random edges
  // (dense ones find a line in most batches), the ring patches and the
  // frame search's close-range edges with 16-bit votes.
  std::mt19937 rng(23);
  const Config setups[] = {{2.0, 8, 8.64, 2.88}, {1.0, 24, 20.0, 3.0}, {1.0, 10, 5.0, 0.0}};
  int lines_seen = 0;
  for (int t = 0; t < 12; ++t) {
    const cv::Mat e = random_edges(t % 2 ? cv::Size(83, 83) : cv::Size(213, 160), rng);
    for (const Config& s : setups)
      for (int threads : {1, 6}) {
        lines_seen += expect_same(batched(e, s, threads), opencv(e, s),
                                  "image " + std::to_string(t) + " threads " + std::to_string(threads));
      }
  }
  EXPECT_GE(lines_seen, 400);
  // More threads than a batch has votes (a small last batch, 90 angles: as
  // most of the device's 256 threads then): the idle ones take part alike.
  {
    const cv::Mat e = random_edges({31, 29}, rng);
    const Config s{2.0, 6, 5.0, 1.0};
    EXPECT_GE(expect_same(batched(e, s, 128), opencv(e, s), "128 threads"), 1);
  }
  const vg::LandingParams params;
  const vg::SegmentParams& sp = params.segments;
  const int rn = sp.normalized_radius;
  const Config ring{sp.hough_angle_step, sp.hough_threshold, sp.min_length * rn, sp.max_gap * rn};
  int patches = 0;
  vg::test::for_each_ring_patch(params, 4, [&](uint32_t seed, const vg::SegmentFinder::RingPatch& patch) {
    expect_same(batched<int16_t>(patch.edges, ring, 4), opencv(patch.edges, ring), "ring seed " + std::to_string(seed));
    ++patches;
  });
  EXPECT_GE(patches, 4);
  const vg::SegmentFinder finder;
  int frame_lines = 0;
  for (uint32_t seed = 1; seed <= 2; ++seed) {
    vg::media::SceneParams p;
    p.frame = {640, 480};
    p.pattern = seed % 2 ? vg::Pattern::Cross : vg::Pattern::Triangles;
    p.diameter_px = 1.2f * 480.f;
    p.center = {320.f, 240.f};
    p.rotation_deg = 17.f * float(seed);
    p.noise_sigma = 3.f;
    p.distractors = 6;
    p.seed = seed;
    cv::Mat gray;
    cv::cvtColor(vg::media::render_scene(p).image, gray, cv::COLOR_BGR2GRAY);
    const vg::SegmentFinder::FrameEdges e = finder.frame_edges(gray);
    const double unit = 0.5 * std::min(e.edges.cols, e.edges.rows);
    const Config s{1.0, finder.params().hough_threshold * 3, finder.params().min_length * unit,
                   finder.params().max_gap * unit};
    frame_lines += expect_same(batched<int16_t>(e.edges, s, 8), opencv(e.edges, s), "frame seed " + std::to_string(seed));
  }
  EXPECT_GE(frame_lines, 20);
  // More lines than room: the first ones, and capacity + 1.
  const cv::Mat e = random_edges({213, 160}, rng);
  const Config s{1.0, 10, 5.0, 2.0};
  const auto all = opencv(e, s);
  ASSERT_GE(all.size(), 6u);
  int n = 0;
  const auto first = batched(e, s, 3, 5, &n);
  EXPECT_EQ(n, 6);
  ASSERT_EQ(first.size(), 5u);
  for (size_t k = 0; k < 5; ++k) EXPECT_EQ(first[k], all[k]);
}
