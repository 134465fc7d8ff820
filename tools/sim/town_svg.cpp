#include "tools/sim/town_svg.hpp"

#include <cmath>
#include <fstream>
#include <stdexcept>

namespace artslam::sim {

namespace {
const char* fill_of(Material m) {
  switch (m) {
    case Material::kFacade: return "#b9a58c";
    case Material::kConcrete: return "#a0a0a0";
    case Material::kGlass: return "#8fb3c9";
    case Material::kCarPaint: return "#c0504d";
    case Material::kMetal: return "#404040";
    case Material::kVegetation: return "#6aa84f";
    case Material::kBark: return "#7f6000";
    default: return "#999999";
  }
}
}  // namespace

void write_town_svg(const std::filesystem::path& file, const Town& town, const std::vector<Eigen::Vector2d>& path) {
  const World& w = *town.world;
  Eigen::Vector2d lo = w.min_xy(), hi = w.max_xy();
  for (const auto& p : path) lo = lo.cwiseMin(p), hi = hi.cwiseMax(p);
  const double margin = 10, size = 900;
  const double scale = size / std::max(hi.x() - lo.x(), hi.y() - lo.y()) ;
  const double W = (hi.x() - lo.x()) * scale + 2 * margin, H = (hi.y() - lo.y()) * scale + 2 * margin + 30;
  auto X = [&](double x) { return margin + (x - lo.x()) * scale; };
  auto Y = [&](double y) { return margin + (hi.y() - y) * scale; };  // north up

  std::ofstream out(file);
  if (!out) throw std::runtime_error(file.string() + ": cannot create file");
  out.setf(std::ios::fixed);
  out.precision(1);
  out << "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" << W << "\" height=\"" << H << "\" viewBox=\"0 0 " << W
      << ' ' << H << "\">\n<rect width=\"100%\" height=\"100%\" fill=\"#e8f0e0\"/>\n";
  out << "<g stroke=\"#c8c8c8\" stroke-width=\"" << town.street_width * scale << "\" stroke-linecap=\"square\">\n";
  for (const auto& [a, b] : town.streets)
    out << "<line x1=\"" << X(a.x()) << "\" y1=\"" << Y(a.y()) << "\" x2=\"" << X(b.x()) << "\" y2=\"" << Y(b.y())
        << "\"/>\n";
  out << "</g>\n<g stroke=\"none\">\n";
  for (const auto& b : w.boxes()) {
    if (b.z_max - b.z_min < 0.6) continue;  // sidewalks and curbs would hide the streets
    const double c = std::cos(b.yaw), s = std::sin(b.yaw);
    out << "<polygon fill=\"" << fill_of(b.material) << "\" points=\"";
    for (auto [sx, sy] : {std::pair{-1, -1}, {1, -1}, {1, 1}, {-1, 1}}) {
      const Eigen::Vector2d local(sx * b.half_size.x(), sy * b.half_size.y());
      const Eigen::Vector2d p = b.center + Eigen::Vector2d(c * local.x() - s * local.y(), s * local.x() + c * local.y());
      out << X(p.x()) << ',' << Y(p.y()) << ' ';
    }
    out << "\"/>\n";
  }
  for (const auto& e : w.ellipsoids())
    out << "<circle cx=\"" << X(e.center.x()) << "\" cy=\"" << Y(e.center.y()) << "\" r=\"" << e.radii.x() * scale
        << "\" fill=\"" << fill_of(e.material) << "\" fill-opacity=\"0.8\"/>\n";
  for (const auto& cy : w.cylinders())
    if (cy.radius > 0.08)
      out << "<circle cx=\"" << X(cy.center.x()) << "\" cy=\"" << Y(cy.center.y()) << "\" r=\""
          << std::max(1.0, cy.radius * scale) << "\" fill=\"" << fill_of(cy.material) << "\"/>\n";
  out << "</g>\n<g stroke-width=\"2.5\" fill=\"none\">\n";
  for (std::size_t i = 1; i < path.size(); ++i) {
    const double f = static_cast<double>(i) / static_cast<double>(path.size());
    const int r = static_cast<int>(255 * f), b = static_cast<int>(255 * (1 - f));
    out << "<line x1=\"" << X(path[i - 1].x()) << "\" y1=\"" << Y(path[i - 1].y()) << "\" x2=\"" << X(path[i].x())
        << "\" y2=\"" << Y(path[i].y()) << "\" stroke=\"rgb(" << r << ",40," << b << ")\"/>\n";
  }
  out << "</g>\n";
  if (!path.empty())
    out << "<circle cx=\"" << X(path[0].x()) << "\" cy=\"" << Y(path[0].y()) << "\" r=\"6\" fill=\"none\" "
        << "stroke=\"black\" stroke-width=\"2\"/>\n";
  // Scale bar: 50 m.
  const double bar = 50 * scale;
  out << "<line x1=\"" << margin << "\" y1=\"" << H - 15 << "\" x2=\"" << margin + bar << "\" y2=\"" << H - 15
      << "\" stroke=\"black\" stroke-width=\"3\"/>\n<text x=\"" << margin + bar + 6 << "\" y=\"" << H - 10
      << "\" font-family=\"sans-serif\" font-size=\"14\">50 m · path blue → red · start ○ · north up</text>\n</svg>\n";
}

}  // namespace artslam::sim
