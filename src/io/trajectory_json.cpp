// trajectory.json (schema mechfab.trajectory/1): the simulate stage's output.
#include <nlohmann/json.hpp>

#include "mechfab/stage_io.hpp"

namespace mechfab {

std::string trajectory_to_json(const Trajectory& t) {
  using ordered = nlohmann::ordered_json;
  ordered doc;
  doc["schema"] = "mechfab.trajectory/1";
  doc["units"] = "scene SI: metres, radians, seconds, newtons";
  doc["geoms"] = t.geoms;
  ordered joints = ordered::array();
  for (const TrajectoryJoint& j : t.joints)
    joints.push_back(ordered{{"kind", j.kind == TrajectoryJoint::Kind::Hinge ? "hinge" : "fixjoint"},
                             {"index", j.index},
                             {"geom0", j.geom0},
                             {"geom1", j.geom1},
                             {"background", j.background}});
  doc["joints"] = std::move(joints);
  doc["duration_s"] = t.duration_s;
  doc["period_found"] = t.period_found;
  doc["period_start_s"] = t.period_start_s;
  doc["stop_reason"] = t.stop_reason;
  doc["max_relative_step_m"] = t.max_relative_step_m;
  doc["moved"] = t.moved;
  // The frames are dumped one by one after the rest: one document of every frame would hold
  // each number as a JSON node (1000 parts over 6000 frames: 4 GB for a 500 MB file). The
  // text is the same as the whole document's dump, "frames" being its last key.
  doc["frames"] = ordered::array();
  std::string out = doc.dump();
  out.resize(out.size() - 2);  // "]}"
  for (std::size_t k = 0; k < t.frames.size(); ++k) {
    const Frame& f = t.frames[k];
    ordered o;
    o["t"] = f.time_s;
    ordered poses = ordered::array();
    for (const Pose2& p : f.poses) poses.push_back(ordered::array({p.x_m, p.y_m, p.angle_rad}));
    o["poses"] = std::move(poses);
    ordered contacts = ordered::array();
    for (const FrameContact& c : f.contacts) contacts.push_back(ordered::array({c.a, c.b}));
    o["contacts"] = std::move(contacts);
    ordered loads = ordered::array();
    for (const JointLoad& l : f.loads)
      loads.push_back(ordered{{"joint", l.joint},
                              {"force_n", ordered::array({l.force_n.x, l.force_n.y})},
                              {"point_m", ordered::array({l.point_m.x, l.point_m.y})}});
    o["loads"] = std::move(loads);
    if (k) out += ',';
    out += o.dump();
  }
  out += "]}\n";
  return out;
}

}  // namespace mechfab
