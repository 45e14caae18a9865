#include "render/pattern_render.h"

#include "render/pattern_geometry.h"

#include <opencv2/imgproc.hpp>

#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <vector>

namespace vg::media {

namespace {

// fillPoly's fixed-point fraction bits: sub-pixel vertex placement.
constexpr int kShiftBits = 8;
constexpr double kShiftScale = 1 << kShiftBits;

std::vector<cv::Point2d> circle_polygon(double radius, int vertices) {
  std::vector<cv::Point2d> pts;
  pts.reserve(vertices);
  // Vertices slightly outside the circle so the polygon's area equals the disc's.
  const double step = 2.0 * CV_PI / vertices;
  const double r = radius * std::sqrt(step / std::sin(step));
  for (int i = 0; i < vertices; ++i) pts.emplace_back(r * std::cos(i * step), r * std::sin(i * step));
  return pts;
}

void fill(cv::Mat& canvas, const std::vector<cv::Point2d>& shape, double scale, cv::Point2d origin,
          uchar value) {
  std::vector<cv::Point> fixed;
  fixed.reserve(shape.size());
  for (const auto& p : shape) {
    const cv::Point2d q = origin + scale * p;
    fixed.emplace_back(cvRound(q.x * kShiftScale), cvRound(q.y * kShiftScale));
  }
  cv::fillPoly(canvas, std::vector<std::vector<cv::Point>>{fixed}, cv::Scalar(value), cv::LINE_8,
               kShiftBits);
}

std::string fmt(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3f", v);
  return buf;
}

}  // namespace

cv::Mat render_pattern(Pattern p, int side_px) {
  CV_Assert(side_px > 0);
  const PatternGeometry& g = pattern_geometry(p);
  // Supersample 4x, 2x for huge textures to keep the canvas under ~100 MB.
  const int k = side_px <= 2048 ? 4 : 2;
  cv::Mat fine(side_px * k, side_px * k, CV_8UC1, cv::Scalar(255));
  const double d_fine = k * side_px / g.field_side;
  // Coarse coordinate c maps to fine (c + 0.5) * k - 0.5; the centre is at c = side/2.
  const double c_fine = (0.5 * side_px + 0.5) * k - 0.5;
  const cv::Point2d origin(c_fine, c_fine);
  const int circle_vertices = std::max(64, static_cast<int>(2 * CV_PI * 0.5 * d_fine / 4));
  fill(fine, circle_polygon(g.ring_outer, circle_vertices), d_fine, origin, 0);
  fill(fine, circle_polygon(g.ring_inner, circle_vertices), d_fine, origin, 255);
  for (const auto& poly : g.polygons) fill(fine, poly, d_fine, origin, 0);
  cv::Mat out;
  cv::resize(fine, out, cv::Size(side_px, side_px), 0, 0, cv::INTER_AREA);
  return out;
}

bool write_svg(Pattern p, const std::string& path, double diameter_mm) {
  const PatternGeometry& g = pattern_geometry(p);
  const double side = g.field_side * diameter_mm;
  const double c = 0.5 * side;
  auto x = [&](double u) { return fmt(c + u * diameter_mm); };
  std::ostringstream s;
  s << "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n"
    << "<!-- vguide " << pattern_label(p) << " landing pattern, ring diameter D = "
    << fmt(diameter_mm) << " mm (see PATTERNS.md) -->\n"
    << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << fmt(side) << "mm\" height=\""
    << fmt(side) << "mm\" viewBox=\"0 0 " << fmt(side) << ' ' << fmt(side) << "\">\n"
    << "  <rect x=\"0\" y=\"0\" width=\"" << fmt(side) << "\" height=\"" << fmt(side)
    << "\" fill=\"#ffffff\"/>\n";
  // The ring as one even-odd path of two circles, each drawn as two half arcs.
  auto circle_path = [&](double r) {
    const std::string rr = fmt(r * diameter_mm);
    return "M " + x(-r) + ' ' + x(0) + " A " + rr + ' ' + rr + " 0 1 0 " + x(r) + ' ' + x(0) +
           " A " + rr + ' ' + rr + " 0 1 0 " + x(-r) + ' ' + x(0) + " Z ";
  };
  s << "  <path fill=\"#000000\" fill-rule=\"evenodd\" d=\"" << circle_path(g.ring_outer)
    << circle_path(g.ring_inner) << "\"/>\n";
  for (const auto& poly : g.polygons) {
    s << "  <polygon fill=\"#000000\" points=\"";
    for (size_t i = 0; i < poly.size(); ++i) s << (i ? " " : "") << x(poly[i].x) << ',' << x(poly[i].y);
    s << "\"/>\n";
  }
  s << "</svg>\n";
  std::ofstream f(path, std::ios::binary);
  f << s.str();
  return static_cast<bool>(f);
}

std::string pdf_a4(Pattern p, double diameter_mm) {
  const PatternGeometry& g = pattern_geometry(p);
  constexpr double kPtPerMm = 72.0 / 25.4;
  constexpr double kPageW = 595.0, kPageH = 842.0;
  const double d = diameter_mm * kPtPerMm;
  const cv::Point2d centre(0.5 * kPageW, 0.5 * kPageH);
  // Pattern units are y down; PDF user space is y up.
  auto pt = [&](cv::Point2d u) { return fmt(centre.x + u.x * d) + ' ' + fmt(centre.y - u.y * d); };

  std::ostringstream c;
  c << "0 g\n";
  // A circle as four Bezier quarter arcs (control distance k * r).
  auto circle = [&](double r) {
    const double k = 0.5522847498 * r;
    c << pt({r, 0}) << " m\n"
      << pt({r, -k}) << ' ' << pt({k, -r}) << ' ' << pt({0, -r}) << " c\n"
      << pt({-k, -r}) << ' ' << pt({-r, -k}) << ' ' << pt({-r, 0}) << " c\n"
      << pt({-r, k}) << ' ' << pt({-k, r}) << ' ' << pt({0, r}) << " c\n"
      << pt({k, r}) << ' ' << pt({r, k}) << ' ' << pt({r, 0}) << " c\nh\n";
  };
  circle(g.ring_outer);
  circle(g.ring_inner);
  c << "f*\n";  // even-odd: the inner circle cuts the hole
  for (const auto& poly : g.polygons) {
    for (size_t i = 0; i < poly.size(); ++i) c << pt(poly[i]) << (i ? " l\n" : " m\n");
    c << "h f\n";
  }
  // Caption, top of the page.
  char caption[160];
  std::snprintf(caption, sizeof caption,
                "vguide %s pattern - ring diameter D = %g mm - print at 100%% scale",
                pattern_label(p), diameter_mm);
  c << "BT /F1 11 Tf " << fmt(15 * kPtPerMm) << ' ' << fmt(kPageH - 15 * kPtPerMm) << " Td ("
    << caption << ") Tj ET\n";
  // 100 mm scale bar with 10 mm ticks, bottom of the page.
  const double bar_x = 15 * kPtPerMm, bar_y = 14 * kPtPerMm, bar_len = 100 * kPtPerMm;
  c << fmt(bar_x) << ' ' << fmt(bar_y) << ' ' << fmt(bar_len) << ' ' << fmt(1.5 * kPtPerMm)
    << " re f\n0.5 w\n";
  for (int mm = 0; mm <= 100; mm += 10) {
    const double tx = bar_x + mm * kPtPerMm;
    const double h = (mm % 50 == 0 ? 5 : 3) * kPtPerMm;
    c << fmt(tx) << ' ' << fmt(bar_y) << " m " << fmt(tx) << ' ' << fmt(bar_y + h) << " l S\n";
  }
  c << "BT /F1 9 Tf " << fmt(bar_x + bar_len + 3 * kPtPerMm) << ' ' << fmt(bar_y)
    << " Td (100 mm: check this bar with a ruler) Tj ET\n";
  const std::string content = c.str();

  const std::vector<std::string> objects = {
      "<< /Type /Catalog /Pages 2 0 R >>",
      "<< /Type /Pages /Kids [3 0 R] /Count 1 >>",
      "<< /Type /Page /Parent 2 0 R /MediaBox [0 0 595 842] /Contents 4 0 R "
      "/Resources << /Font << /F1 5 0 R >> >> >>",
      "<< /Length " + std::to_string(content.size()) + " >>\nstream\n" + content + "endstream",
      "<< /Type /Font /Subtype /Type1 /BaseFont /Helvetica >>",
  };
  std::string pdf = "%PDF-1.4\n%\xE2\xE3\xCF\xD3\n";  // binary comment: marks the file as binary
  std::vector<size_t> offsets;
  for (size_t i = 0; i < objects.size(); ++i) {
    offsets.push_back(pdf.size());
    pdf += std::to_string(i + 1) + " 0 obj\n" + objects[i] + "\nendobj\n";
  }
  const size_t xref = pdf.size();
  pdf += "xref\n0 " + std::to_string(objects.size() + 1) + "\n0000000000 65535 f \n";
  for (size_t off : offsets) {
    char entry[24];
    std::snprintf(entry, sizeof entry, "%010zu 00000 n \n", off);  // exactly 20 bytes
    pdf += entry;
  }
  pdf += "trailer\n<< /Size " + std::to_string(objects.size() + 1) + " /Root 1 0 R >>\nstartxref\n" +
         std::to_string(xref) + "\n%%EOF\n";
  return pdf;
}

bool write_pdf_a4(Pattern p, const std::string& path, double diameter_mm) {
  std::ofstream f(path, std::ios::binary);
  f << pdf_a4(p, diameter_mm);
  return static_cast<bool>(f);
}

}  // namespace vg::media
