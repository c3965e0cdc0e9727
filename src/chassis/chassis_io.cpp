// chassis.svg and chassis-density.png (paper Fig. 8: forces, densities, final shape).
#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "mechfab/chassis.hpp"
#include "mechfab/image_io.hpp"
#include "mechfab/polygon.hpp"

namespace mechfab {
namespace {

std::string path_of(const Region& r, double y_flip) {
  std::string d;
  for (const Loop& l : r) {
    for (std::size_t i = 0; i < l.size(); ++i) d += fmt::format("{}{:.2f} {:.2f} ", i ? "L" : "M", l[i].x, y_flip - l[i].y);
    d += "Z ";
  }
  return d;
}

double largest_force(const Chassis& c) {
  double f = 0.0;
  for (const ChassisAxle& a : c.axles) f = std::max(f, std::hypot(a.max_force_n.x, a.max_force_n.y));
  return f;
}

}  // namespace

std::string chassis_to_svg(const Chassis& c) {
  const double w = c.nx * c.res_mm, h = c.ny * c.res_mm;
  const double x0 = c.origin_mm.x, y0 = c.origin_mm.y;
  const double flip = 2.0 * y0 + h;  // y up in the scene, down in SVG
  std::string s = fmt::format(
      "<svg xmlns=\"http://www.w3.org/2000/svg\" viewBox=\"{:.2f} {:.2f} {:.2f} {:.2f}\" width=\"{:.0f}mm\" "
      "height=\"{:.0f}mm\">\n",
      x0, y0, w, h, w, h);
  s += fmt::format("<title>mechfab chassis: outline, base, background axles and their largest force</title>\n");
  s += fmt::format("<path d=\"{}\" fill=\"#9bb7d4\" fill-rule=\"nonzero\" stroke=\"#1f4e79\" stroke-width=\"0.3\"/>\n",
                   path_of(c.outline_mm, flip));
  if (!c.posts_mm.empty())
    s += fmt::format("<path d=\"{}\" fill=\"#5b7fa6\" stroke=\"none\"><title>posts through all levels</title></path>\n",
                     path_of(c.posts_mm, flip));
  if (!c.base_mm.empty())
    s += fmt::format("<path d=\"{}\" fill=\"#8b5a2b\" stroke=\"none\"><title>base</title></path>\n",
                     path_of(c.base_mm, flip));
  const double fmax = std::max(largest_force(c), 1e-12), arrow = 0.15 * std::max(w, h);
  for (const ChassisAxle& a : c.axles) {
    const double x = a.world_mm.x, y = flip - a.world_mm.y;
    s += fmt::format("<circle cx=\"{:.2f}\" cy=\"{:.2f}\" r=\"2.5\" fill=\"#c00000\"><title>axle of {}</title></circle>\n",
                     x, y, node_name(a.part));
    const double k = arrow / fmax;
    s += fmt::format("<line x1=\"{:.2f}\" y1=\"{:.2f}\" x2=\"{:.2f}\" y2=\"{:.2f}\" stroke=\"#c00000\" "
                     "stroke-width=\"0.6\"><title>largest force {:.3g} N</title></line>\n",
                     x, y, x + k * a.max_force_n.x, y - k * a.max_force_n.y,
                     std::hypot(a.max_force_n.x, a.max_force_n.y));
  }
  s += "</svg>\n";
  return s;
}

std::string chassis_density_png(const Chassis& c) {
  const int k = std::clamp(600 / std::max(1, std::max(c.nx, c.ny)), 1, 8);  // pixels per element
  Image img;
  img.width = c.nx * k;
  img.height = c.ny * k;
  img.rgb.assign(static_cast<std::size_t>(img.width) * static_cast<std::size_t>(img.height) * 3u, 255);
  auto put = [&](int x, int y, int r, int g, int b) {
    if (x < 0 || y < 0 || x >= img.width || y >= img.height) return;
    const std::size_t at = (static_cast<std::size_t>(y) * static_cast<std::size_t>(img.width) + static_cast<std::size_t>(x)) * 3u;
    img.rgb[at] = static_cast<std::uint8_t>(r);
    img.rgb[at + 1] = static_cast<std::uint8_t>(g);
    img.rgb[at + 2] = static_cast<std::uint8_t>(b);
  };
  std::vector<char> in(static_cast<std::size_t>(img.width) * static_cast<std::size_t>(img.height), 0);
  for (int y = 0; y < img.height; ++y) {
    // Scanline fill of the outline (non-zero rule): crossings of this row, in x order.
    const double wy = c.origin_mm.y + (img.height - y - 0.5) * c.res_mm / k;
    std::vector<std::pair<double, int>> cross;
    for (const Loop& l : c.outline_mm)
      for (std::size_t m = 0, n = l.size(); m < n; ++m)
        if (const auto hit = crossing_at_height(l[m], l[(m + 1) % n], wy)) cross.push_back({hit->x, hit->direction});
    std::sort(cross.begin(), cross.end());
    std::size_t next = 0;
    int winding = 0;
    for (int x = 0; x < img.width; ++x) {
      const double wx = c.origin_mm.x + (x + 0.5) * c.res_mm / k;
      while (next < cross.size() && cross[next].first < wx) winding += cross[next++].second;
      in[static_cast<std::size_t>(y * img.width + x)] = winding != 0;
    }
    for (int x = 0; x < img.width; ++x) {
      const int i = x / k, j = c.ny - 1 - y / k;
      const std::size_t e = static_cast<std::size_t>(j * c.nx + i);
      if (e < c.passive.size() && c.passive[e] == 1) {
        put(x, y, 139, 90, 43);
      } else if (e < c.density.size()) {
        const int v = static_cast<int>(std::lround(255.0 * (1.0 - std::clamp(c.density[e], 0.0, 1.0))));
        put(x, y, v, v, v);
      }
    }
  }
  // The final outline in blue: pixels inside with a neighbour outside.
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      if (!in[static_cast<std::size_t>(y * img.width + x)]) continue;
      bool edge = false;
      for (const auto& [dx, dy] : {std::pair{1, 0}, {-1, 0}, {0, 1}, {0, -1}}) {
        const int a = x + dx, b = y + dy;
        edge = edge || a < 0 || b < 0 || a >= img.width || b >= img.height ||
               !in[static_cast<std::size_t>(b * img.width + a)];
      }
      if (edge) put(x, y, 31, 78, 200);
    }
  // Axles in red, each with its largest force.
  const double fmax = std::max(largest_force(c), 1e-12);
  for (const ChassisAxle& a : c.axles) {
    const double px = (a.world_mm.x - c.origin_mm.x) / c.res_mm * k, py = img.height - (a.world_mm.y - c.origin_mm.y) / c.res_mm * k;
    for (int dy = -3; dy <= 3; ++dy)
      for (int dx = -3; dx <= 3; ++dx)
        if (dx * dx + dy * dy <= 9) put(static_cast<int>(px) + dx, static_cast<int>(py) + dy, 200, 0, 0);
    const double len = 0.15 * std::max(img.width, img.height) / fmax;
    const int steps = 200;
    for (int t = 0; t <= steps; ++t) {
      const double u = static_cast<double>(t) / steps;
      put(static_cast<int>(px + u * len * a.max_force_n.x), static_cast<int>(py - u * len * a.max_force_n.y), 200, 0, 0);
    }
  }
  return png_bytes(img);
}

}  // namespace mechfab
