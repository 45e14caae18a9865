// How often a tracked frame needs the segment stage's second try (issue 4:
// vgcudasegmentfinder makes both tries' patches in one GPU run, a wait
// saved on each such frame): the bundled clips (or those given) through
// vg::LandingDetector, each frame after a detection tracked on its ring
// (run_tracked: the ring refitted, its ink outlines alone), and when that
// finds nothing the whole search (run). Prints, a clip: frames, tracked
// frames, those whose refit failed, and those whose first try matched
// nothing (the second tries). A simple tracker (the last detection's ring),
// not vgposeestimator's.
//
//   ninja -C build tests/bench/bench-tracked-tries && build/tests/bench/bench-tracked-tries [clip ...]
#include "vision/landing_detector.h"

#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include <cstdio>
#include <optional>
#include <string>
#include <vector>

int main(int argc, char** argv) {
  std::vector<std::string> clips;
  for (int a = 1; a < argc; ++a) clips.emplace_back(argv[a]);
  if (clips.empty())
    clips = {VGUIDE_MEDIA_DIR "/clips/landing-cross.mp4", VGUIDE_MEDIA_DIR "/clips/landing-triangles.mp4"};
  std::printf("  clip                        frames   tracked   refit failed   first try matched nothing\n");
  int failures = 0;
  for (const std::string& clip : clips) {
    cv::VideoCapture capture(clip);
    if (!capture.isOpened()) {
      std::printf("  %s: cannot be read\n", clip.c_str());
      ++failures;
      continue;
    }
    const vg::LandingDetector detector;
    cv::Mat frame, gray;
    std::optional<vg::Ellipse> last;
    int frames = 0, tracked = 0, refit_failed = 0, second_tries = 0;
    while (capture.read(frame)) {
      ++frames;
      cv::cvtColor(frame, gray, cv::COLOR_BGR2GRAY);
      vg::LandingResult r;
      bool found = false;
      if (last) {
        ++tracked;
        found = detector.run_tracked(gray, *last, r);
        if (!found && r.ellipses.empty()) ++refit_failed;
        else if (!found) ++second_tries;
      }
      if (!found) detector.run(gray, r);
      last.reset();
      for (const vg::Detection& d : r.detections)
        if (d.region >= 0 && size_t(d.region) < r.ellipses.size()) {
          last = r.ellipses[size_t(d.region)];
          break;
        }
    }
    const size_t slash = clip.find_last_of('/');
    std::printf("  %-27s %6d %9d %14d %27d\n", clip.substr(slash == std::string::npos ? 0 : slash + 1).c_str(), frames,
                tracked, refit_failed, second_tries);
  }
  return failures ? 1 : 0;
}
