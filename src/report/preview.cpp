// The report card's preview: the assembled mechanism at rest, seen from the viewer's ¾ view,
// drawn in software (orthographic, z-buffered, flat shaded) so that the report needs no
// browser feature to show what will be printed.
#include <algorithm>
#include <cmath>
#include <limits>

#include "mechfab/report.hpp"

namespace mechfab {
namespace {

struct V3 {
  double x = 0, y = 0, z = 0;
};
V3 operator-(V3 a, V3 b) { return {a.x - b.x, a.y - b.y, a.z - b.z}; }
double dot(V3 a, V3 b) { return a.x * b.x + a.y * b.y + a.z * b.z; }
V3 cross(V3 a, V3 b) { return {a.y * b.z - a.z * b.y, a.z * b.x - a.x * b.z, a.x * b.y - a.y * b.x}; }
V3 unit(V3 a) {
  const double n = std::sqrt(dot(a, a));
  return n > 0 ? V3{a.x / n, a.y / n, a.z / n} : a;
}

// A part's vertex in the world at its first pose (mm).
V3 placed(const ReportPart& p, const Vec3& v) {
  if (p.poses.empty()) return {v.x, v.y, v.z};
  const Pose2& q = p.poses.front();
  const double c = std::cos(q.angle_rad), s = std::sin(q.angle_rad);
  return {q.x_m + c * v.x - s * v.y, q.y_m + s * v.x + c * v.y, v.z};
}

}  // namespace

Image render_preview(const std::vector<ReportPart>& parts, const std::vector<Color>& colours, int width, int height,
                     std::span<const ReportPart> framing) {
  Image img{width, height, std::vector<std::uint8_t>(static_cast<std::size_t>(3 * width * height))};
  for (std::size_t i = 0; i < img.rgb.size(); i += 3) img.rgb[i] = 0xf3, img.rgb[i + 1] = 0xf4, img.rgb[i + 2] = 0xf6;
  // The viewer's ¾ view: looking along -eye, z up.
  const V3 eye = unit({0.55, -1.0, 0.75}), right = unit(cross({0, 0, 1}, eye)), up = cross(eye, right);
  const V3 light = unit({0.4, -0.5, 1.0});
  double x0 = 1e300, x1 = -1e300, y0 = 1e300, y1 = -1e300;
  for (const ReportPart& p : framing.empty() ? std::span<const ReportPart>(parts) : framing)
    for (const Vec3& v : p.mesh.vertices) {
      const V3 w = placed(p, v);
      x0 = std::min(x0, dot(w, right)), x1 = std::max(x1, dot(w, right));
      y0 = std::min(y0, dot(w, up)), y1 = std::max(y1, dot(w, up));
    }
  if (x0 > x1) return img;
  const double scale = 0.92 * std::min(width / std::max(x1 - x0, 1e-9), height / std::max(y1 - y0, 1e-9));
  const double cx = 0.5 * (x0 + x1), cy = 0.5 * (y0 + y1);
  const std::size_t n = static_cast<std::size_t>(width) * static_cast<std::size_t>(height);
  std::vector<double> depth(n, -std::numeric_limits<double>::infinity()), ghost(n, -std::numeric_limits<double>::infinity());
  std::vector<std::uint8_t> ghost_rgb(3 * n, 0);
  for (int pass = 0; pass < 2; ++pass)  // the moving parts, then the chassis (drawn see-through)
    for (std::size_t k = 0; k < parts.size(); ++k) {
      const ReportPart& p = parts[k];
      if (p.fixed != (pass == 1)) continue;
      const Color& c = k < colours.size() ? colours[k] : p.color;
      std::vector<V3> s(p.mesh.vertices.size());  // screen x, y and depth
      for (std::size_t v = 0; v < s.size(); ++v) {
        const V3 w = placed(p, p.mesh.vertices[v]);
        s[v] = {0.5 * width + (dot(w, right) - cx) * scale, 0.5 * height - (dot(w, up) - cy) * scale, dot(w, eye)};
      }
      for (const auto& t : p.mesh.triangles) {
        if (std::ranges::any_of(t, [&](int i) { return i < 0 || static_cast<std::size_t>(i) >= s.size(); })) continue;
        const V3 a = s[static_cast<std::size_t>(t[0])], b = s[static_cast<std::size_t>(t[1])], d = s[static_cast<std::size_t>(t[2])];
        const double area = (b.x - a.x) * (d.y - a.y) - (b.y - a.y) * (d.x - a.x);
        if (std::fabs(area) < 1e-12) continue;
        const V3 wa = placed(p, p.mesh.vertices[static_cast<std::size_t>(t[0])]);
        V3 normal = unit(cross(placed(p, p.mesh.vertices[static_cast<std::size_t>(t[1])]) - wa,
                               placed(p, p.mesh.vertices[static_cast<std::size_t>(t[2])]) - wa));
        if (dot(normal, eye) < 0) normal = {-normal.x, -normal.y, -normal.z};
        const double shade = 0.45 + 0.55 * std::max(0.0, dot(normal, light));
        const int px0 = std::max(0, static_cast<int>(std::floor(std::min({a.x, b.x, d.x}))));
        const int px1 = std::min(width - 1, static_cast<int>(std::ceil(std::max({a.x, b.x, d.x}))));
        const int py0 = std::max(0, static_cast<int>(std::floor(std::min({a.y, b.y, d.y}))));
        const int py1 = std::min(height - 1, static_cast<int>(std::ceil(std::max({a.y, b.y, d.y}))));
        for (int y = py0; y <= py1; ++y)
          for (int x = px0; x <= px1; ++x) {
            const double qx = x + 0.5, qy = y + 0.5;
            const double w0 = ((b.x - qx) * (d.y - qy) - (b.y - qy) * (d.x - qx)) / area;
            const double w1 = ((d.x - qx) * (a.y - qy) - (d.y - qy) * (a.x - qx)) / area;
            const double w2 = 1.0 - w0 - w1;
            if (w0 < 0 || w1 < 0 || w2 < 0) continue;
            const double z = w0 * a.z + w1 * b.z + w2 * d.z;
            const std::size_t at = static_cast<std::size_t>(y) * static_cast<std::size_t>(width) + static_cast<std::size_t>(x);
            std::vector<double>& buf = pass == 0 ? depth : ghost;
            if (z <= buf[at]) continue;
            buf[at] = z;
            std::uint8_t* out = pass == 0 ? &img.rgb[3 * at] : &ghost_rgb[3 * at];
            for (int ch = 0; ch < 3; ++ch)
              out[ch] = static_cast<std::uint8_t>(std::lround(255.0 * std::clamp(c[static_cast<std::size_t>(ch)] * shade, 0.0, 1.0)));
          }
      }
    }
  // The chassis' nearest surface over what lies behind it, once per pixel.
  for (std::size_t at = 0; at < n; ++at)
    if (ghost[at] > depth[at])
      for (int ch = 0; ch < 3; ++ch) {
        std::uint8_t& o = img.rgb[3 * at + static_cast<std::size_t>(ch)];
        o = static_cast<std::uint8_t>(std::lround(0.65 * o + 0.35 * ghost_rgb[3 * at + static_cast<std::size_t>(ch)]));
      }
  return img;
}

}  // namespace mechfab
