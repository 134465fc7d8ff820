#include "core/eval/plot_svg.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <sstream>

namespace artslam {

namespace {

// Pixel coordinates are printed with one decimal: sharp enough, and keeps the files small.
std::string px(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f", v);
  return buf;
}

std::string label(double v, int decimals) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.*f", decimals, std::abs(v) < 1e-12 ? 0.0 : v);
  return buf;
}

std::string escape_xml(const std::string& text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

// A "nice" tick step (1, 2 or 5 × 10^k) giving about `count` intervals over `range`.
double nice_step(double range, double count) {
  const double raw = range / count;
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0})
    if (raw <= m * magnitude) return m * magnitude;
  return 10.0 * magnitude;
}

int decimals_for(double step) {
  return std::max(0, static_cast<int>(-std::floor(std::log10(step) + 1e-9)));
}

// Viridis, sampled at 0, 1/4, 1/2, 3/4, 1 and interpolated linearly: perceptually even, colour-blind safe.
constexpr std::array<std::array<int, 3>, 5> kViridis = {
    {{0x44, 0x01, 0x54}, {0x3b, 0x52, 0x8b}, {0x21, 0x91, 0x8c}, {0x5e, 0xc9, 0x62}, {0xfd, 0xe7, 0x25}}};

std::string viridis(double u) {
  u = std::clamp(u, 0.0, 1.0) * 4.0;
  const auto i = std::min<std::size_t>(3, static_cast<std::size_t>(u));
  const double f = u - static_cast<double>(i);
  char buf[8];
  int c[3];
  for (std::size_t k = 0; k < 3; ++k)
    c[k] = static_cast<int>(std::lround(kViridis[i][k] * (1 - f) + kViridis[i + 1][k] * f));
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", c[0], c[1], c[2]);
  return buf;
}

// Data window [x0, x1] × [y0, y1] drawn into the pixel rectangle at (left, top), y pointing up.
struct Axes {
  double x0, x1, y0, y1;
  double left, top, width, height;
  double X(double x) const { return left + (x - x0) / (x1 - x0) * width; }
  double Y(double y) const { return top + (y1 - y) / (y1 - y0) * height; }
};

void header(std::ostringstream& out, int width, int height, std::string title) {
  if (title.size() > 110) title = title.substr(0, 107) + "...";  // about the width at 14 px
  out << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << width << "\" height=\"" << height
      << "\" viewBox=\"0 0 " << width << ' ' << height << "\" font-family=\"sans-serif\" font-size=\"12\">\n"
      << "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n"
      << "<text x=\"" << width / 2 << "\" y=\"22\" text-anchor=\"middle\" font-size=\"14\">"
      << escape_xml(title) << "</text>\n";
}

// Frame, grid, ticks with labels, axis titles.
void draw_axes(std::ostringstream& out, const Axes& a, double x_step, double y_step,
               const std::string& x_title, const std::string& y_title) {
  const double right = a.left + a.width, bottom = a.top + a.height;
  out << "<g stroke=\"#e4e4e4\" stroke-width=\"1\">\n";
  for (double x = std::ceil(a.x0 / x_step - 1e-9) * x_step; x <= a.x1 + 1e-9 * x_step; x += x_step)
    out << "<line x1=\"" << px(a.X(x)) << "\" y1=\"" << px(a.top) << "\" x2=\"" << px(a.X(x)) << "\" y2=\""
        << px(bottom) << "\"/>\n";
  for (double y = std::ceil(a.y0 / y_step - 1e-9) * y_step; y <= a.y1 + 1e-9 * y_step; y += y_step)
    out << "<line x1=\"" << px(a.left) << "\" y1=\"" << px(a.Y(y)) << "\" x2=\"" << px(right) << "\" y2=\""
        << px(a.Y(y)) << "\"/>\n";
  out << "</g>\n<g fill=\"#333\">\n";
  const int xd = decimals_for(x_step), yd = decimals_for(y_step);
  for (double x = std::ceil(a.x0 / x_step - 1e-9) * x_step; x <= a.x1 + 1e-9 * x_step; x += x_step)
    out << "<line x1=\"" << px(a.X(x)) << "\" y1=\"" << px(bottom) << "\" x2=\"" << px(a.X(x)) << "\" y2=\""
        << px(bottom + 5) << "\" stroke=\"#333\"/><text x=\"" << px(a.X(x)) << "\" y=\"" << px(bottom + 18)
        << "\" text-anchor=\"middle\">" << label(x, xd) << "</text>\n";
  for (double y = std::ceil(a.y0 / y_step - 1e-9) * y_step; y <= a.y1 + 1e-9 * y_step; y += y_step)
    out << "<line x1=\"" << px(a.left - 5) << "\" y1=\"" << px(a.Y(y)) << "\" x2=\"" << px(a.left)
        << "\" y2=\"" << px(a.Y(y)) << "\" stroke=\"#333\"/><text x=\"" << px(a.left - 8) << "\" y=\""
        << px(a.Y(y) + 4) << "\" text-anchor=\"end\">" << label(y, yd) << "</text>\n";
  out << "<text x=\"" << px(a.left + a.width / 2) << "\" y=\"" << px(bottom + 38)
      << "\" text-anchor=\"middle\">" << escape_xml(x_title) << "</text>\n";
  const double yx = a.left - 52, yy = a.top + a.height / 2;
  out << "<text x=\"" << px(yx) << "\" y=\"" << px(yy) << "\" text-anchor=\"middle\" transform=\"rotate(-90 "
      << px(yx) << ' ' << px(yy) << ")\">" << escape_xml(y_title) << "</text>\n</g>\n";
  out << "<rect x=\"" << px(a.left) << "\" y=\"" << px(a.top) << "\" width=\"" << px(a.width)
      << "\" height=\"" << px(a.height) << "\" fill=\"none\" stroke=\"#333\"/>\n";
}

// Polyline points, dropping those closer than `min_px` to the last kept one (the last always kept).
void polyline(std::ostringstream& out, const Axes& a, const std::vector<Eigen::Vector2d>& pts,
              std::size_t begin, std::size_t end, const std::string& style, double min_px = 0.7) {
  if (end - begin < 2) return;
  out << "<polyline fill=\"none\" " << style << " points=\"";
  double last_x = 1e300, last_y = 1e300;
  for (std::size_t i = begin; i < end; ++i) {
    const double x = a.X(pts[i].x()), y = a.Y(pts[i].y());
    if (i + 1 < end && std::hypot(x - last_x, y - last_y) < min_px) continue;
    out << px(x) << ',' << px(y) << ' ';
    last_x = x;
    last_y = y;
  }
  out << "\"/>\n";
}

}  // namespace

std::string trajectory_svg(const std::vector<Eigen::Vector2d>& gt_xy,
                           const std::vector<Eigen::Vector2d>& est_xy, const std::vector<double>& errors_m,
                           const std::string& title) {
  constexpr int kWidth = 820, kHeight = 720;
  Axes a{0, 1, 0, 1, 80, 40, 600, 600};

  // Equal scale: the larger extent fills the square plot area, the other is centred.
  Eigen::Vector2d lo(1e300, 1e300), hi(-1e300, -1e300);
  for (const auto* pts : {&gt_xy, &est_xy})
    for (const auto& p : *pts) {
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
  if (lo.x() > hi.x()) lo = hi = Eigen::Vector2d::Zero();
  const double half = 0.5 * std::max(1.0, 1.08 * (hi - lo).maxCoeff());
  const Eigen::Vector2d centre = 0.5 * (lo + hi);
  a.x0 = centre.x() - half;
  a.x1 = centre.x() + half;
  a.y0 = centre.y() - half;
  a.y1 = centre.y() + half;

  std::ostringstream out;
  header(out, kWidth, kHeight, title);
  const double step = nice_step(2 * half, 6);
  draw_axes(out, a, step, step, "x [m]", "y [m]");

  polyline(out, a, gt_xy, 0, gt_xy.size(), "stroke=\"#9a9a9a\" stroke-width=\"2.5\"");

  // The estimate in runs of one colour bin each (one polyline per run, not per segment: small files).
  const double max_err = errors_m.empty() ? 0.0 : *std::max_element(errors_m.begin(), errors_m.end());
  const double scale_max = max_err > 0 ? max_err : 1.0;
  constexpr int kBins = 32;
  auto bin_of = [&](std::size_t i) {
    const double e = 0.5 * (errors_m[i] + errors_m[i + 1]);
    return std::min(kBins - 1, static_cast<int>(e / scale_max * kBins));
  };
  const std::size_t n = std::min(est_xy.size(), errors_m.size());
  for (std::size_t begin = 0; begin + 1 < n;) {
    const int bin = bin_of(begin);
    std::size_t end = begin + 1;  // last point of the run
    while (end + 1 < n && bin_of(end) == bin) ++end;
    polyline(out, a, est_xy, begin, end + 1,
             "stroke=\"" + viridis((bin + 0.5) / kBins) + "\" stroke-width=\"2\" stroke-linejoin=\"round\"");
    begin = end;
  }
  if (!gt_xy.empty())
    out << "<circle cx=\"" << px(a.X(gt_xy[0].x())) << "\" cy=\"" << px(a.Y(gt_xy[0].y()))
        << "\" r=\"5\" fill=\"none\" stroke=\"black\" stroke-width=\"1.5\"/>\n";

  // Legend (top left, inside the frame).
  const double lx = a.left + 12, ly = a.top + 12;
  out << "<rect x=\"" << px(lx - 6) << "\" y=\"" << px(ly - 6)
      << "\" width=\"190\" height=\"60\" fill=\"white\" "
      << "fill-opacity=\"0.85\" stroke=\"#ccc\"/>\n"
      << "<line x1=\"" << px(lx) << "\" y1=\"" << px(ly + 6) << "\" x2=\"" << px(lx + 24) << "\" y2=\""
      << px(ly + 6) << "\" stroke=\"#9a9a9a\" stroke-width=\"2.5\"/><text x=\"" << px(lx + 32) << "\" y=\""
      << px(ly + 10) << "\">truth</text>\n"
      << "<line x1=\"" << px(lx) << "\" y1=\"" << px(ly + 24) << "\" x2=\"" << px(lx + 24) << "\" y2=\""
      << px(ly + 24) << "\" stroke=\"" << viridis(0.6) << "\" stroke-width=\"2\"/><text x=\"" << px(lx + 32)
      << "\" y=\"" << px(ly + 28) << "\">estimate, coloured by ATE</text>\n"
      << "<circle cx=\"" << px(lx + 12) << "\" cy=\"" << px(ly + 42)
      << "\" r=\"5\" fill=\"none\" stroke=\"black\" "
      << "stroke-width=\"1.5\"/><text x=\"" << px(lx + 32) << "\" y=\"" << px(ly + 46) << "\">start</text>\n";

  // Scale bar (bottom right, inside the frame): about a fifth of the width, a nice length.
  const double bar_m = nice_step(2 * half / 5, 1);
  const double bx1 = a.left + a.width - 16, bx0 = bx1 - bar_m / (2 * half) * a.width,
               by = a.top + a.height - 18;
  out << "<path d=\"M" << px(bx0) << ',' << px(by - 5) << " V" << px(by) << " H" << px(bx1) << " V"
      << px(by - 5) << "\" fill=\"none\" stroke=\"black\" stroke-width=\"2\"/><text x=\""
      << px(0.5 * (bx0 + bx1)) << "\" y=\"" << px(by - 8) << "\" text-anchor=\"middle\">"
      << label(bar_m, decimals_for(bar_m)) << " m</text>\n";

  // Colour bar (right of the frame), 0 at the bottom.
  const double cx = a.left + a.width + 30, cw = 18;
  out << "<defs><linearGradient id=\"ate\" x1=\"0\" y1=\"1\" x2=\"0\" y2=\"0\">";
  for (int i = 0; i <= 4; ++i)
    out << "<stop offset=\"" << i * 0.25 << "\" stop-color=\"" << viridis(i * 0.25) << "\"/>";
  out << "</linearGradient></defs>\n"
      << "<rect x=\"" << px(cx) << "\" y=\"" << px(a.top) << "\" width=\"" << px(cw) << "\" height=\""
      << px(a.height) << "\" fill=\"url(#ate)\" stroke=\"#333\"/>\n"
      << "<text x=\"" << px(cx + cw / 2) << "\" y=\"" << px(a.top - 8)
      << "\" text-anchor=\"middle\">ATE [m]</text>\n";
  const double cstep = nice_step(scale_max, 5);
  for (double v = 0; v <= scale_max * (1 + 1e-9); v += cstep) {
    const double y = a.top + a.height * (1 - v / scale_max);
    out << "<line x1=\"" << px(cx + cw) << "\" y1=\"" << px(y) << "\" x2=\"" << px(cx + cw + 5) << "\" y2=\""
        << px(y) << "\" stroke=\"#333\"/><text x=\"" << px(cx + cw + 8) << "\" y=\"" << px(y + 4) << "\">"
        << label(v, decimals_for(cstep)) << "</text>\n";
  }
  out << "</svg>\n";
  return out.str();
}

std::string error_over_distance_svg(const std::vector<double>& distance_m,
                                    const std::vector<double>& errors_m, const std::string& title) {
  constexpr int kWidth = 820, kHeight = 420;
  const std::size_t n = std::min(distance_m.size(), errors_m.size());
  double d_max = 0, e_max = 0, sum_sq = 0;
  for (std::size_t i = 0; i < n; ++i) {
    d_max = std::max(d_max, distance_m[i]);
    e_max = std::max(e_max, errors_m[i]);
    sum_sq += errors_m[i] * errors_m[i];
  }
  if (d_max <= 0) d_max = 1;
  // 10 % headroom above the largest error, so the curve never runs along the frame.
  const double y_top = e_max > 0 ? 1.1 * e_max : 1.0;
  const double y_step = nice_step(y_top, 5);
  const Axes a{0, d_max, 0, std::ceil(y_top / y_step) * y_step, 80, 40, 710, 315};

  std::ostringstream out;
  header(out, kWidth, kHeight, title);
  draw_axes(out, a, nice_step(d_max, 8), y_step, "distance travelled along the truth [m]",
            "ATE translation error [m]");

  // Per pixel column keep the lowest and highest error (in order): peaks survive, files stay small.
  std::vector<Eigen::Vector2d> pts;
  for (std::size_t i = 0; i < n;) {
    const double column = std::floor(a.X(distance_m[i]));
    std::size_t lo = i, hi = i, j = i;
    for (; j < n && std::floor(a.X(distance_m[j])) == column; ++j) {
      if (errors_m[j] < errors_m[lo]) lo = j;
      if (errors_m[j] > errors_m[hi]) hi = j;
    }
    for (std::size_t k : {std::min(lo, hi), std::max(lo, hi)}) pts.emplace_back(distance_m[k], errors_m[k]);
    if (lo == hi) pts.pop_back();
    i = j;
  }
  polyline(out, a, pts, 0, pts.size(), "stroke=\"#1f5fa8\" stroke-width=\"1.5\"", 0.0);

  if (n > 0) {
    const double rmse = std::sqrt(sum_sq / static_cast<double>(n));
    out << "<line x1=\"" << px(a.left) << "\" y1=\"" << px(a.Y(rmse)) << "\" x2=\"" << px(a.left + a.width)
        << "\" y2=\"" << px(a.Y(rmse))
        << "\" stroke=\"#d0402b\" stroke-width=\"1.2\" stroke-dasharray=\"6 4\"/>\n"
        << "<text x=\"" << px(a.left + a.width - 6) << "\" y=\"" << px(a.Y(rmse) - 6)
        << "\" text-anchor=\"end\" fill=\"#d0402b\">RMSE " << label(rmse, 3) << " m</text>\n";
  }
  out << "</svg>\n";
  return out.str();
}

}  // namespace artslam
