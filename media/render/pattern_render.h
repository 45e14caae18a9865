// Printable and raster renderings of the landing patterns (shared/PATTERNS.md).
#pragma once

#include "vision/types.h"

#include <opencv2/core.hpp>

#include <string>

namespace vg::media {

// Default ring diameter for the A4 PDF: the ring fits the page's 210 mm width
// with 15 mm to spare on each side.
constexpr double kDefaultDiameterMm = 180.0;

// The pattern on its white field, filling a side_px x side_px grey image
// (CV_8UC1, black ink on white), anti-aliased by 4x supersampling. As in
// PATTERNS.md: D = side_px / 1.2 and the centre is at (side_px/2, side_px/2) in
// OpenCV pixel coordinates (pixel centres at integers).
cv::Mat render_pattern(Pattern p, int side_px);

// The field as an SVG of side 1.2 * diameter_mm millimetres. False on I/O error.
bool write_svg(Pattern p, const std::string& path, double diameter_mm = kDefaultDiameterMm);

// One A4 page (595 x 842 pt), vector paths, the pattern centred, a caption
// giving D and a 100 mm scale bar for checking the print scale. Hand-written
// PDF 1.4. False on I/O error.
bool write_pdf_a4(Pattern p, const std::string& path, double diameter_mm = kDefaultDiameterMm);

// The same PDF as a string (what write_pdf_a4 writes).
std::string pdf_a4(Pattern p, double diameter_mm = kDefaultDiameterMm);

}  // namespace vg::media
