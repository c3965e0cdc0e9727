#pragma once
// A small mechanism for the report tests: a fixed base plate, a red bar turning about its
// centre and a blue block sliding to and fro, over 120 frames (4 s, one period).
#include <cmath>
#include <numbers>
#include <string>

#include "mechfab/report.hpp"

namespace mechfab::test {

// An axis-aligned box centred on x = y = 0 from z0 to z1, triangles counter-clockwise seen
// from outside.
inline Mesh box_mesh(double sx, double sy, double z0, double z1) {
  Mesh m;
  for (int k = 0; k < 8; ++k)
    m.vertices.push_back({(k & 1 ? 0.5 : -0.5) * sx, (k & 2 ? 0.5 : -0.5) * sy, k & 4 ? z1 : z0});
  m.triangles = {{0, 2, 1}, {1, 2, 3}, {4, 5, 6}, {5, 7, 6}, {0, 1, 4}, {1, 5, 4},
                 {2, 6, 3}, {3, 6, 7}, {0, 4, 2}, {2, 4, 6}, {1, 3, 5}, {3, 7, 5}};
  return m;
}

inline ReportData moving_boxes_report() {
  ReportData d;
  d.title = "two-boxes.phn";
  constexpr int kFrames = 120;
  constexpr double kPeriodS = 4.0;
  ReportPart bar{"P1 bar", {0.85, 0.12, 0.10, 1.0}, box_mesh(36, 10, 4, 10), {}, false};
  ReportPart block{"P2 block", {0.10, 0.30, 0.90, 1.0}, box_mesh(18, 18, 4, 10), {}, false};
  ReportPart base{"chassis", {0.62, 0.62, 0.62, 1.0}, box_mesh(130, 70, 0, 3), {}, true};
  for (int f = 0; f < kFrames; ++f) {
    const double t = kPeriodS * f / kFrames;
    const double phase = 2 * std::numbers::pi * t / kPeriodS;
    d.frame_times_s.push_back(t);
    bar.poses.push_back({-28.0, 0.0, phase});
    block.poses.push_back({28.0 + 14.0 * std::sin(phase), 6.0 * std::cos(phase), 0.0});
  }
  d.parts = {bar, block, base};
  d.summary_json = R"({"schema": "mechfab.summary/1",
    "scene": {"parts": 2, "warnings": ["Spring: 1 present, not fabricated"]},
    "stages": [{"name": "read", "status": "done"}, {"name": "simulate", "status": "done"},
               {"name": "chassis", "status": "not_implemented", "message": "not written yet"}],
    "status": "incomplete",
    "timings_ms": {"read": 1.25, "simulate": 12.5, "export": 3.0, "total": 17.0}})";
  d.scene_svg = R"(<svg xmlns="http://www.w3.org/2000/svg" width="100" height="50"><rect width="100" height="50" fill="#ccc"/></svg>)";
  d.graph_svg = R"(<svg xmlns="http://www.w3.org/2000/svg" width="60" height="60"><circle cx="30" cy="30" r="20" fill="#6a6"/></svg>)";
  d.depth_svg = R"(<svg xmlns="http://www.w3.org/2000/svg" width="80" height="20"><rect width="80" height="20" fill="#a66"/></svg>)";
  d.warnings = {"P2 block: a wall is 0.9 mm thin"};
  d.verification = {"P1 bar and P2 block keep at least 0.4 mm apart in every frame"};
  return d;
}

}  // namespace mechfab::test
